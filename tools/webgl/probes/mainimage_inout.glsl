// inout instead of out in mainImage
void mainImage(inout vec4 o, in vec2 u)
{
    o = vec4(1);
}
