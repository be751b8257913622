// Overloaded hashes calling one another (a call graph with a "cycle" by name only), a
// prototype with its body further down, structs, const arrays, switch and integer maths.
float hash(float n) { return fract(sin(n) * 43758.5453); }
float hash(vec2 p) { return hash(dot(p, vec2(127.1, 311.7))); }
vec2 hash(vec2 p, float s) { return vec2(hash(p), hash(p + s)); }

struct Hit { float d; int id; };
const vec3 COLS[3] = vec3[3](vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1));

Hit scene(vec3 p);

vec3 shade(int id)
{
    switch (id) {
        case 0: return COLS[0];
        case 1: return COLS[1];
        default: return COLS[2];
    }
}

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    Hit h = scene(vec3(uv, 0.0));
    uint bits = uint(iFrame) ^ 0x5bd1e995u;
    float grain = float(bits & 255u) / 255.0 * 0.0 + hash(fragCoord, 1.0).x * 0.05;
    st_assert(h.d < 1e9);
    fragColor = vec4(shade(h.id) * smoothstep(0.1, 0.0, h.d) + grain, 1.0);
}

Hit scene(vec3 p)
{
    float d = length(p) - 0.5;
    return Hit(d, int(mod(floor(p.x * 3.0 + 3.0), 3.0)));
}
