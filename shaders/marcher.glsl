// A compact ray marcher with soft shadows and ambient occlusion: the benchmark's "draw-heavy"
// reference (about 20-30 ms a 640x360 frame on llvmpipe), and an example of a full scene.

const int   MAX_STEPS    = 128;
const float SURFACE_DIST = 0.001;
const float MAX_DIST     = 40.0;

float sdBox(vec3 p, vec3 b)
{
    vec3 q = abs(p) - b;
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}

float smin(float a, float b, float k)
{
    float h = clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
    return mix(b, a, h) - k * h * (1.0 - h);
}

float map(vec3 p)
{
    float ground = p.y + 1.0;
    vec3 c = vec3(1.6 * cos(iTime), 0.0, 1.6 * sin(iTime));
    float ball = length(p - c) - 0.7;
    vec3 q = p - vec3(0.0, -0.3, 0.0);
    float a = iTime * 0.5;
    q.xz = mat2(cos(a), -sin(a), sin(a), cos(a)) * q.xz;
    float box = sdBox(q, vec3(0.6)) - 0.05;
    return min(ground, smin(ball, box, 0.4));
}

vec3 normalAt(vec3 p)
{
    vec2 e = vec2(0.001, 0.0);
    return normalize(vec3(map(p + e.xyy) - map(p - e.xyy),
                          map(p + e.yxy) - map(p - e.yxy),
                          map(p + e.yyx) - map(p - e.yyx)));
}

float march(vec3 ro, vec3 rd)
{
    float t = 0.0;
    for (int i = 0; i < MAX_STEPS; i++) {
        float d = map(ro + rd * t);
        if (d < SURFACE_DIST * t || t > MAX_DIST) break;
        t += d;
    }
    return t;
}

float softShadow(vec3 ro, vec3 rd, float k)
{
    float res = 1.0;
    float t = 0.02;
    for (int i = 0; i < 64; i++) {
        float h = map(ro + rd * t);
        res = min(res, k * h / t);
        t += clamp(h, 0.01, 0.5);
        if (res < 0.001 || t > 20.0) break;
    }
    return clamp(res, 0.0, 1.0);
}

float ambientOcclusion(vec3 p, vec3 n)
{
    float occ = 0.0;
    float weight = 1.0;
    for (int i = 1; i <= 5; i++) {
        float h = 0.03 * float(i * i);
        occ += (h - map(p + n * h)) * weight;
        weight *= 0.7;
    }
    return clamp(1.0 - 2.0 * occ, 0.0, 1.0);
}

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    vec3 ro = vec3(0.0, 1.2, -5.0);
    vec3 rd = normalize(vec3(uv, 1.6) + vec3(0.0, -0.25, 0.0));
    vec3 sky = vec3(0.55, 0.7, 0.9) - 0.3 * rd.y;
    vec3 col = sky;
    float t = march(ro, rd);
    if (t < MAX_DIST) {
        vec3 p = ro + rd * t;
        vec3 n = normalAt(p);
        vec3 light = normalize(vec3(0.6, 0.8, -0.4));
        float diff = max(dot(n, light), 0.0) * softShadow(p + n * 0.002, light, 12.0);
        float ao = ambientOcclusion(p, n);
        vec3 albedo = p.y < -0.99 ? vec3(0.4 + 0.3 * mod(floor(p.x) + floor(p.z), 2.0))
                                  : vec3(0.9, 0.45, 0.3);
        col = albedo * (diff * vec3(1.0, 0.95, 0.85) + ao * 0.25 * vec3(0.5, 0.6, 0.8));
        col = mix(col, sky, 1.0 - exp(-0.002 * t * t));
    }
    fragColor = vec4(pow(col, vec3(0.4545)), 1.0);
}
