// Image: the vertical half of the blur, over Buffer B; the left third shows the sharp source.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    const float w[5] = float[5](0.227027, 0.1945946, 0.1216216, 0.054054, 0.016216);
    vec2 px = 1.0 / iResolution.xy;
    vec2 uv = fragCoord * px;
    if (uv.x < 1.0 / 3.0) {
        fragColor = vec4(texture(iChannel1, uv).rgb, 1.0);
        return;
    }
    vec4 sum = texture(iChannel0, uv) * w[0];
    for (int i = 1; i < 5; i++) {
        vec2 o = vec2(0.0, float(i) * 2.0 * px.y);
        sum += (texture(iChannel0, uv + o) + texture(iChannel0, uv - o)) * w[i];
    }
    fragColor = vec4(sum.rgb, 1.0);
}
