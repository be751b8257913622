// Buffer B: a horizontal 9-tap Gaussian blur of Buffer A (drawn earlier this frame).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    const float w[5] = float[5](0.227027, 0.1945946, 0.1216216, 0.054054, 0.016216);
    vec2 px = 1.0 / iResolution.xy;
    vec2 uv = fragCoord * px;
    vec4 sum = texture(iChannel0, uv) * w[0];
    for (int i = 1; i < 5; i++) {
        vec2 o = vec2(float(i) * 2.0 * px.x, 0.0);
        sum += (texture(iChannel0, uv + o) + texture(iChannel0, uv - o)) * w[i];
    }
    fragColor = sum;
}
