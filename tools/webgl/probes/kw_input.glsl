void mainImage(out vec4 o, in vec2 u)
{
    vec2 input = u / iResolution.xy;
    o = vec4(input, 0, 1);
}
