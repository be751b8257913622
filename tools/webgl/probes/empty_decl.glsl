// an empty declaration
float;
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(1);
}
