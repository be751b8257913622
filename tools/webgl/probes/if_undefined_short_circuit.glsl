// undefined names in the operands #if never evaluates are allowed (ESSL 3.00 section 3.4)
#if defined(NOT_A_MACRO) && NOT_A_MACRO > 1
#define A 2.0
#elif 1 || ALSO_NOT_A_MACRO
#define A 1.0
#endif
#if 0
#if YET_ANOTHER
#endif
#elif 1
#else
#endif
#if 1
#elif NOT_EVALUATED_AFTER_A_TAKEN_BRANCH
#endif
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(u / iResolution.xy * A, 0.0, 1.0);
}
