// an int where a float is expected, in a built-in call
void mainImage(out vec4 o, in vec2 u)
{
    o = texture(iChannel0, u / iResolution.xy, 0);
}
