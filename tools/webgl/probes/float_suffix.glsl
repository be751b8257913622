// `f` suffixes are GLSL ES 3.00
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(0.5f, 1.0F, 2e-1f, 1);
}
