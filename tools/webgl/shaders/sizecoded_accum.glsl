// Accumulators left uninitialised (golf style): `c` and `s` are summed into without an
// initialiser, and the local array `h` is read before every element is written.
void mainImage(out vec4 O, vec2 U)
{
    vec3 c;
    float s;
    float h[4];
    vec2 uv = U / iResolution.xy;
    h[0] = uv.x;
    h[2] = uv.y;
    for (int k = 0; k < 4; k++) {
        s += h[k];
        c += vec3(h[k], h[(k + 1) & 3], h[(k + 2) & 3]) * .4;
    }
    O = vec4(c, 1) + s * .1;
}
