// iChannel0 is unbound here, while Buffer A bound a texture on unit 0 just before.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec4 a = texture(iChannel0, uv);
    vec4 b = texture(iChannel1, uv);
    fragColor = uv.x < 0.5 ? vec4(a.rgb, 1.0) + vec4(0.0, 0.0, 0.0, 0.0) * a.a : b;
    if (uv.y < 0.1) fragColor = vec4(a.a, b.a, 0.0, 1.0);
}
