// Conway's game of life in Buffer A, which reads itself: each frame sees the previous one.
// Frame 0 seeds the board from a hash of the cell position (no sin(), so every GPU agrees).

float seed(vec2 cell)
{
    uvec2 q = uvec2(cell) * uvec2(1597334673u, 3812015801u);
    uint n = (q.x ^ q.y) * 1597334673u;
    return float(n >> 8) / 16777216.0;
}

float alive(vec2 cell)
{
    vec2 wrapped = mod(cell, iResolution.xy);
    return texelFetch(iChannel0, ivec2(wrapped), 0).x;
}

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 cell = floor(fragCoord);
    if (iFrame == 0) {
        fragColor = vec4(step(0.7, seed(cell)), 0.0, 0.0, 1.0);
        return;
    }
    float n = 0.0;
    for (int y = -1; y <= 1; y++)
        for (int x = -1; x <= 1; x++)
            if (x != 0 || y != 0) n += alive(cell + vec2(x, y));
    float me = alive(cell);
    float next = (n == 3.0 || (me > 0.5 && n == 2.0)) ? 1.0 : 0.0;
    // green remembers recent life, for a trail in the Image pass
    float trail = max(next, texelFetch(iChannel0, ivec2(cell), 0).y * 0.92);
    fragColor = vec4(next, trail, 0.0, 1.0);
}
