// Samples a bundled image (media/testcard.png, made for this project, CC0) on a waving plane:
// the top half of the card is red and green ramps to the right, so orientation shows at a glance.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec2 p = uv * vec2(2.0, 1.5) + vec2(0.05 * sin(uv.y * 12.0 + iTime * 2.0), 0.0);
    vec3 col = texture(iChannel0, p).rgb;       // wrap = repeat: the card tiles
    col *= 0.85 + 0.15 * sin(uv.x * 20.0 - iTime * 3.0);
    fragColor = vec4(col, 1.0);
}
