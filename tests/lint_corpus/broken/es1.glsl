// A WebGL 1 shader pasted as is
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec4 c = texture2D(iChannel0, uv);
    fragColor = c * abs(sin(iGlobalTime));
}
