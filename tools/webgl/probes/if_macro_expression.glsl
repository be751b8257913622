// a macro whose replacement is an expression of defined macros: fine
#define LEVEL 2
#define QUALITY (LEVEL * 2 + 1)
#if QUALITY == 5 && HW_PERFORMANCE == 1
#define D 2.0
#else
#define D 1.0
#endif
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(u / iResolution.xy * D, 0.0, 1.0);
}
