// mainImage's parameter types written through macros, as a real community shader does: the
// preprocessor expands them before the compiler sees the signature.
#define V vec2
#define W vec4
#define OUT out W
void mainImage(OUT c, in V p)
{
    c = W(p / iResolution.xy, 0.25, 1.0);
}
