// A WebGL 1 shader ported by macros, as many older Shadertoy shaders are: the names are
// #defined away, so they are not ES 1.00 leftovers.
#define texture2D texture
#define iGlobalTime iTime
#define PI 3.14159265
precision highp float;

vec3 palette(float t) { return 0.5 + 0.5 * cos(2.0 * PI * (t + vec3(0.0, 0.33, 0.67))); }

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec3 tex = texture2D(iChannel0, uv).rgb;   // unbound: black, still valid
    fragColor = vec4(palette(uv.x + iGlobalTime * 0.1) + tex, 1.0);
}
