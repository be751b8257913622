// Buffer A: the frame number, and Buffer B's last output (feedback through B).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 b = texelFetch(iChannel0, ivec2(fragCoord), 0);
    fragColor = vec4(float(iFrame), b.x, 0.0, 1.0);
}
