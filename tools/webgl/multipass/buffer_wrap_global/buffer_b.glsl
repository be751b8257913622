// Reads Buffer A past its edge, asking for repeat.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = texture(iChannel0, fragCoord / iResolution.xy * 1.8 - 0.4);
}
