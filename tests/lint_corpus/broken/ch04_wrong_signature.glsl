// Chapter 4 - lighting
//
// How much light a surface catches depends on the angle it meets the light
// at: head-on is brightest, edge-on (90 degrees or more) gets nothing. The
// cosine of that angle is just dot(normal, directionToLight), which we clamp
// at zero because a surface cannot receive negative light.

// Which light to use:
//   0 = directional light (like the sun: same direction everywhere)
//   1 = point light (light comes from one position in the scene)
//   2 = cartoon: the point light, quantised into a few flat bands
#define LIGHT_MODE 1

const float AMBIENT = 0.05;     // a little light everywhere so shadows are not pitch black
const float TOON_LEVELS = 3.0;  // number of bands in cartoon mode

// Central differences give the more precise normals (see chapter 3).
#define CENTRAL_DIFFERENCES

const int MAX_STEPS = 100;      // give up after this many steps
const float SURFACE_DIST = 0.01; // closer than this counts as a hit
const float MAX_DIST = 100.0;   // rays that travel further hit nothing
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
        vec3 p = rayOrigin + rayDir * travelled;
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

// Where the point light is: circling above the scene every 4 seconds,
// the opposite way round to the sphere.
vec3 getLightPosition() {
    float angle = -(iTime + 1.0) * PI * 0.5;
    return vec3(4.0 * cos(angle), 4.0, -4.0 + 4.0 * sin(angle));
}

// The colour of a surface point lit by our single light.
vec3 getLighting(vec3 p, vec3 normal, vec3 colour) {
#if LIGHT_MODE == 0
    // Directional: a fixed-height sun swinging around the sky.
    float angle = -(iTime + 1.0) * PI * 0.5;
    vec3 toLight = normalize(vec3(cos(angle), 0.5, sin(angle)));
#else
    // Point light: the direction depends on where p is.
    vec3 toLight = normalize(getLightPosition() - p);
#endif
    float diffuse = clamp(dot(normal, toLight), 0.0, 1.0);
#if LIGHT_MODE == 2
    // Scale up, round up to a whole number, scale back down: flat bands.
    diffuse = ceil(diffuse * TOON_LEVELS) / TOON_LEVELS;
#endif
    return colour * (AMBIENT + (1.0 - AMBIENT) * diffuse);
}

void mainImage(out vec4 fragColor, in vec3 fragCoord) {
    // Pixel position with (0, 0) at the centre of the screen; y runs -0.5..0.5.
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / iResolution.y;

    // A camera 2 units above the ground, looking down -z and slightly down.
    vec3 rayOrigin = vec3(0.0, 2.0, 0.0);
    vec3 rayDir = normalize(vec3(uv.x, uv.y - 0.25, -1.0));

    float d = rayMarch(rayOrigin, rayDir);

    // The point the ray hit, its normal, and how brightly it is lit.
    vec3 hitPoint = rayOrigin + rayDir * d;
    vec3 normal = getNormal(hitPoint);
    vec3 col = getLighting(hitPoint, normal, getClosestObject(hitPoint).colour);

    // Fog: the further the ray went, the more the colour fades into the sky.
    float fog = clamp(d / MAX_DIST, 0.0, 1.0);
    col = mix(col, FOG_COLOUR, fog);

    // Gamma correction: our maths is in linear light, screens expect sRGB-ish.
    col = pow(col, vec3(1.0 / 2.2));
    fragColor = vec4(col, 1.0);
}
