// Buffer A: feedback of itself (alpha kept).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 prev = texture(iChannel0, fragCoord / iResolution.xy);
    float n = hash12(fragCoord * SCALE + float(iFrame));
    fragColor = mix(prev, vec4(n), iFrame == 0 ? 1.0 : 0.05);
}
