// int to uint is not implicit in ES 3.00
void mainImage(out vec4 o, in vec2 u)
{
    uint x = 1;
    o = vec4(float(x));
}
