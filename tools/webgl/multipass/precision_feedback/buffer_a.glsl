// Texel reads at full precision: frame 0 stores values a 16-bit read would round
// (7076.65 -> 7076, 0.1 -> 0.099976); later frames read them back and add 0.01 to z.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 v = texelFetch(iChannel0, ivec2(fragCoord), 0);
    if (iFrame == 0) v = vec4(7076.65, 0.1, 0.0, 12345.678);
    else v.z += 0.01;
    fragColor = v;
}
