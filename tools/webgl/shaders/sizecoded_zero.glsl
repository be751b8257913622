// Size-coded style that relies on WebGL's zero-initialised locals: `d`, `p`, `t` and the loop
// counter are never initialised. ANGLE zeroes them; a desktop driver may not.
void mainImage(out vec4 O, vec2 U)
{
    vec4 d, p;
    float t, i;
    vec2 r = iResolution.xy;
    d.yw++;                                   // d = (0, 1, 0, 1) only if d started at zero
    for (; i++ < 48.; t += p.w)
        p = vec4((U + U - r) / r.y * t, t - 3., 0),
        p.xz *= mat2(cos(iTime * .5 + vec4(0, 11, 33, 0))),
        p.w = length(max(abs(p.xyz) - .7, 0.)) - .1;
    O = d * exp(-.15 * t * t) + .1 * d.wzyx * t;
}
