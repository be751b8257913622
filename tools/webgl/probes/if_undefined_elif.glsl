// an undefined name in an #elif that is evaluated
#if 0
#define B 2.0
#elif UNDEFINED_IN_ELIF
#define B 3.0
#else
#define B 1.0
#endif
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(u / iResolution.xy * B, 0.0, 1.0);
}
