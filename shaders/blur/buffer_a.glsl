// Buffer A: a sharp animated pattern to blur (rings and a moving bar).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    float rings = step(0.5, fract(length(uv) * 4.0 - iTime * 0.5));
    float bar = step(abs(uv.x - sin(iTime)), 0.08);
    fragColor = vec4(rings, bar, 1.0 - rings, 1.0);
}
