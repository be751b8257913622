// A function whose return type is a struct defined in the same declaration: ANGLE accepts it,
// Mesa refused it; the renderer splits the struct from the function.
struct R { float x; vec2 y; } make(float v)
{
    R r;
    r.x = v;
    r.y = vec2(v * 0.5, 1.0 - v);
    return r;
}
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    R r = make(fragCoord.x / iResolution.x);
    fragColor = vec4(r.x, r.y, 1.0);
}
