// a macro whose replacement names an undefined macro
#define QUALITY (LEVEL + 1)
#if QUALITY > 1
#define C 2.0
#else
#define C 1.0
#endif
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(u / iResolution.xy * C, 0.0, 1.0);
}
