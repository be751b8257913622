void mainImage(out vec4 o, in vec2 u)
{
    if (u.x < 10.0) discard;
    o = vec4(1);
}
