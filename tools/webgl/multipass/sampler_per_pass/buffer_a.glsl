// A fine checker the later passes read with different filters.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    ivec2 p = ivec2(fragCoord);
    fragColor = vec4(float((p.x + p.y) % 2), float((p.x / 3) % 2), fract(fragCoord.x / 7.0), 1.0);
}
