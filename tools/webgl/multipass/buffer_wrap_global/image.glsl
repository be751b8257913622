// Left: Buffer A past its edge, asking for clamp (the site repeats: Buffer B's input loaded
// last); middle: Buffer B; right: Buffer A on iChannel0 (nearest) magnified, which the site
// filters linearly (iChannel2's filter, set on the same texture after iChannel0's).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec4 c;
    if (uv.x < 0.33) c = texture(iChannel0, uv * 2.5 - 0.7);
    else if (uv.x < 0.66) c = texture(iChannel1, uv);
    else c = texture(iChannel0, uv * 0.07 + 0.3);
    fragColor = vec4(c.rgb, 1.0);
}
