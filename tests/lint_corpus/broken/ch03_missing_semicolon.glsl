// Chapter 3 - normals
//
// A normal is the direction pointing straight out of a surface. A distance
// function gives it to us for free: the distance grows fastest in the
// direction away from the surface, so the change in distance along x, y and
// z (the gradient) *is* the normal once normalised. We show it as a colour:
// x -> red, y -> green, z -> blue (remapped from -1..1 to 0..1).

// Comment this line out to use the cheaper (but less precise) forward
// differences instead of central differences.
#define CENTRAL_DIFFERENCES

const int MAX_STEPS = 100;      // give up after this many steps
const float SURFACE_DIST = 0.01; // closer than this counts as a hit
const float MAX_DIST = 20.0;    // rays that travel further hit nothing
const float PI = 3.14159265;
const vec3 FOG_COLOUR = vec3(0.62, 0.74, 0.86);

// What we know about the nearest surface to a point.
struct ClosestObject {
    float dist;   // signed distance to it
    vec3 colour;  // its colour at the closest point
};

// Signed distance from p to a sphere: negative inside, 0 on the surface.
float sphereSDF(vec3 p, vec3 centre, float radius) {
    return length(p - centre) - radius;
}

// Signed distance from p to a horizontal plane at the given height.
float planeSDF(vec3 p, float height) {
    return p.y - height;
}

// The union of two objects: whichever surface is closer wins, colour and all.
ClosestObject unionObject(ClosestObject a, ClosestObject b) {
    if (a.dist < b.dist) {
        return a;
    }
    return b;
}

// A two-colour checkerboard with one-unit squares.
vec3 checkerboard(vec3 p) {
    float check = mod(floor(p.x) + floor(p.z), 2.0);
    return mix(vec3(0.85, 0.85, 0.8), vec3(0.2, 0.24, 0.3), check);
}

// The whole scene: distance and colour of the closest surface.
ClosestObject getClosestObject(vec3 p) {
    float angle = iTime * PI * 0.5;          // one revolution every 4 seconds
    vec3 centre = vec3(2.0 * cos(angle), 1.0, -6.0 + 2.0 * sin(angle));
    ClosestObject sphere = ClosestObject(sphereSDF(p, centre, 1.0), vec3(0.9, 0.25, 0.2));
    ClosestObject ground = ClosestObject(planeSDF(p, 0.0), checkerboard(p));
    return unionObject(sphere, ground);
}

// March from rayOrigin along rayDir; return the distance travelled.
float rayMarch(vec3 rayOrigin, vec3 rayDir) {
    float travelled = 0.0;
    for (int i = 0; i < MAX_STEPS; i++) {
        vec3 p = rayOrigin + rayDir * travelled
        float d = getClosestObject(p).dist;
        travelled += d;
        if (d < SURFACE_DIST || travelled > MAX_DIST) {
            break;
        }
    }
    return travelled;
}

// The surface normal at p, from the gradient of the distance field.
vec3 getNormal(vec3 p) {
    vec2 e = vec2(0.001, 0.0);   // a small step along one axis at a time
#ifdef CENTRAL_DIFFERENCES
    // Step both ways and take the difference: error shrinks with e * e.
    vec3 n = vec3(
        getClosestObject(p + e.xyy).dist - getClosestObject(p - e.xyy).dist,
        getClosestObject(p + e.yxy).dist - getClosestObject(p - e.yxy).dist,
        getClosestObject(p + e.yyx).dist - getClosestObject(p - e.yyx).dist);
#else
    // Step forward only and compare with the distance at p itself.
    float d = getClosestObject(p).dist;
    vec3 n = vec3(
        getClosestObject(p + e.xyy).dist - d,
        getClosestObject(p + e.yxy).dist - d,
        getClosestObject(p + e.yyx).dist - d);
#endif
    return normalize(n);
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    // Pixel position with (0, 0) at the centre of the screen; y runs -0.5..0.5.
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / iResolution.y;

    // A camera 2 units above the ground, looking down -z and slightly down.
    vec3 rayOrigin = vec3(0.0, 2.0, 0.0);
    vec3 rayDir = normalize(vec3(uv.x, uv.y - 0.25, -1.0));

    float d = rayMarch(rayOrigin, rayDir);

    // The point the ray hit, and the surface normal there shown as a colour.
    vec3 hitPoint = rayOrigin + rayDir * d;
    vec3 normal = getNormal(hitPoint);
    vec3 col = normal * 0.5 + 0.5;

    // Fog: the further the ray went, the more the colour fades into the sky.
    float fog = clamp(d / MAX_DIST, 0.0, 1.0);
    col = mix(col, FOG_COLOUR, fog);
    fragColor = vec4(col, 1.0);
}
