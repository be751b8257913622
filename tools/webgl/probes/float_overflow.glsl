// a float literal beyond the float range
void mainImage(out vec4 o, in vec2 u)
{
    float huge = 1e40;
    o = vec4(huge > 1.0 ? 1.0 : 0.0);
}
