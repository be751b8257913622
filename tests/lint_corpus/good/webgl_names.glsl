// what WebGL2 accepts although glslang (or an older lint) did not: `shared` and `texture2D` as
// names, precision qualifiers on mainImage's parameters, non-ASCII the compiler never sees
#define LABEL "é"
#if 0
    naïve code that is never compiled
#endif
float shared = 0.5; // a keyword of GLSL ES 3.10 only

void mainImage(out mediump vec4 fragColor, in mediump vec2 fragCoord)
{
    float texture2D = 1.0;
    fragColor = vec4(fragCoord / iResolution.xy, shared * texture2D, 1.0);
}
