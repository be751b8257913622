// Size-coded style: short names, uninitialised locals, implicit fragCoord parameter
// qualifiers, comma expressions and a for loop with an empty body.
#define R iResolution
#define T iTime
void mainImage(out vec4 O, vec2 U)
{
    vec4 d, i;
    vec2 u = (U + U - R.xy) / R.y;
    for (O *= 0.; i.w++ < 64.; O += .002 / abs(d.w) * (1. + cos(i.w * .1 + T + vec4(0, 1, 2, 0))))
        d = vec4(u * i.w * .05, i.w * .05 - 2., 0), d.w = length(d.xyz) - 1. + .1 * sin(3. * d.x + T);
    O = tanh(O * O);
}
