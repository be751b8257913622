// A classic plasma: a few sine waves of fragCoord and time, mapped through a cosine palette.
// Cheap to draw; used as a trivial-shader reference in the benchmark.

vec3 palette(float t)
{
    return 0.5 + 0.5 * cos(6.28318 * (t + vec3(0.0, 0.33, 0.67)));
}

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    float v = sin(uv.x * 3.0 + iTime)
            + sin((uv.y * 3.0 + iTime) * 0.7)
            + sin(length(uv * 4.0) - iTime * 1.3);
    fragColor = vec4(palette(v * 0.25 + iTime * 0.05), 1.0);
}
