// Reads Buffer A nearest and magnified.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = texture(iChannel0, (fragCoord * 0.37 + 0.3) / iResolution.xy);
}
