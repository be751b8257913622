// Green where B saw A one frame behind (B drawn first), red where it saw this frame's A.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 b = texelFetch(iChannel0, ivec2(fragCoord), 0);
    float lag = b.z - b.x;
    fragColor = vec4(lag == 0.0 ? 1.0 : 0.0, lag == 1.0 ? 1.0 : 0.0, fract(b.y / 16.0), 1.0);
}
