// integer division by a constant zero (folded at compile time)
void mainImage(out vec4 o, in vec2 u)
{
    int z = 1 / 0;
    o = vec4(float(z));
}
