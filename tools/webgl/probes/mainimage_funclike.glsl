// A function-like macro around the whole signature.
#define ENTRY(c, p) void mainImage(out vec4 c, in vec2 p)
ENTRY(col, pos)
{
    col = vec4(pos / iResolution.xy, 0.0, 1.0);
}
