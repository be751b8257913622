// an undefined name in #if: WebGL2 rejects it, glslang reads it as 0
#if NOT_A_MACRO
#define SCALE 2.0
#else
#define SCALE 1.0
#endif
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(u / iResolution.xy * SCALE, 0.0, 1.0);
}
