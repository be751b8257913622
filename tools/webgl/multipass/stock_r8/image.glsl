// The file has colour in every channel; the site keeps red alone (alpha 1).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec4 t = uv.x < 0.5 ? texture(iChannel0, uv * 2.0) : textureLod(iChannel1, uv, 1.5);
    fragColor = vec4(t.r, t.g + 0.5 * (1.0 - t.a), t.b + iChannelResolution[0].x / 64.0, 1.0);
}
