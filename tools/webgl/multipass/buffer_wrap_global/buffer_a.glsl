// A coarse colour ramp and checker.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    ivec2 p = ivec2(fragCoord) / 8;
    fragColor = vec4(uv.x, uv.y, float((p.x + p.y) % 2), 1.0);
}
