void mainImage(out vec4 o, in vec2 u)
{
    float x = u.x > 1.0 ? 1 : 0.5;
    o = vec4(x);
}
