// A test scene for the golden checks: a red sphere on a checkered floor under a sun.
// The knobs below are what tests/test_golden_mutations.py nudges.
#define LIGHT_ANGLE 40.0          // sun direction about the vertical axis, degrees
#define RADIUS 1.0                // sphere radius
#define SPHERE_COLOUR vec3(0.9, 0.3, 0.2)

float sceneSDF(vec3 p) {
    // circles at a steady speed, so every frame differs from the next
    vec3 c = vec3(sin(iTime * 1.5) * 1.2, 1.0, -5.0 + cos(iTime * 1.5) * 1.2);
    float sphere = length(p - c) - RADIUS;
    return min(sphere, p.y);
}

vec3 normalAt(vec3 p) {
    vec2 e = vec2(0.001, 0.0);
    return normalize(vec3(sceneSDF(p + e.xyy) - sceneSDF(p - e.xyy),
                          sceneSDF(p + e.yxy) - sceneSDF(p - e.yxy),
                          sceneSDF(p + e.yyx) - sceneSDF(p - e.yyx)));
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / iResolution.y;
    // the mouse pans the camera sideways (iMouse.x in pixels; 0 = centre)
    float pan = iMouse.z > 0.0 ? (iMouse.x / iResolution.x - 0.5) * 2.0 : 0.0;
    vec3 ro = vec3(pan, 1.5, 0.0);
    vec3 rd = normalize(vec3(uv.x, uv.y - 0.2, -1.0));
    float t = 0.0;
    for (int i = 0; i < 96; i++) {
        float d = sceneSDF(ro + rd * t);
        t += d;
        if (d < 0.001 || t > 40.0) break;
    }
    vec3 sky = vec3(0.6, 0.75, 0.9);
    vec3 col = sky;
    if (t < 40.0) {
        vec3 p = ro + rd * t;
        vec3 n = normalAt(p);
        float a = radians(LIGHT_ANGLE);
        vec3 sun = normalize(vec3(cos(a), 0.8, sin(a)));
        vec3 albedo = p.y > 0.01 ? SPHERE_COLOUR
                    : mix(vec3(0.8), vec3(0.25), mod(floor(p.x) + floor(p.z), 2.0));
        col = albedo * (0.1 + 0.9 * max(dot(n, sun), 0.0));
        col = mix(col, sky, clamp(t / 40.0, 0.0, 1.0));
    }
    fragColor = vec4(pow(col, vec3(1.0 / 2.2)), 1.0);
}
