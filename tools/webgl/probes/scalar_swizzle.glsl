// swizzling a scalar is not GLSL ES 3.00
void mainImage(out vec4 o, in vec2 u)
{
    float a = 0.5;
    o = vec4(a.xxx, 1);
}
