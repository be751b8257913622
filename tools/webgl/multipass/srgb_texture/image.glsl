// Left: the texels (nearest) and their alpha below; right: linear filtering of the same file.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec4 t = texture(iChannel0, fract(uv * 2.0));
    vec4 l = texture(iChannel1, uv * 1.7 - 0.2);
    fragColor = uv.x < 0.5 ? (uv.y < 0.5 ? vec4(t.aaa, 1.0) : vec4(t.rgb, 1.0)) : vec4(l.rgb, 1.0);
}
