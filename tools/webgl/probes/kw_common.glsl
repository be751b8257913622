void mainImage(out vec4 o, in vec2 u)
{
    float common = 0.5;
    o = vec4(common);
}
