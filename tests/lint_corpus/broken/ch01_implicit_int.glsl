// Chapter 1 - a basic ray marcher
//
// For every pixel we shoot a ray from the camera into the scene and "march"
// along it: ask the scene how far away the nearest surface is, step forward
// by exactly that much (we can never overshoot), and repeat until we are
// close enough to call it a hit. The grey level of a pixel is how far its
// ray travelled: near surfaces are bright, far ones fade to black.

const int MAX_STEPS = 100;      // give up after this many steps
const float SURFACE_DIST = 0.01; // closer than this counts as a hit
const float MAX_DIST = 20.0;    // rays that travel further hit nothing
const float PI = 3.14159265;

// Signed distance from p to a sphere: negative inside, 0 on the surface.
float sphereSDF(vec3 p, vec3 centre, float radius) {
    return length(p - centre) - radius;
}

// Signed distance from p to a horizontal plane at the given height.
float planeSDF(vec3 p, float height) {
    return p.y - height;
}

// The union of two shapes: whichever surface is closer wins.
float unionSDF(float a, float b) {
    return min(a, b);
}

// The whole scene as one distance function.
float getDistanceToScene(vec3 p) {
    float angle = iTime * PI * 0.5;          // one revolution every 4 seconds
    vec3 centre = vec3(2.0 * cos(angle), 1.0, -6.0 + 2.0 * sin(angle));
    float sphere = sphereSDF(p, centre, 1.0);
    float ground = planeSDF(p, 0.0);
    return unionSDF(sphere, ground);
}

// March from rayOrigin along rayDir; return the distance travelled.
float rayMarch(vec3 rayOrigin, vec3 rayDir) {
    float travelled = 0;
    for (int i = 0; i < MAX_STEPS; i++) {
        vec3 p = rayOrigin + rayDir * travelled;
        float d = getDistanceToScene(p);
        travelled += d;
        if (d < SURFACE_DIST || travelled > MAX_DIST) {
            break;
        }
    }
    return travelled;
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    // Pixel position with (0, 0) at the centre of the screen; y runs -0.5..0.5.
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / iResolution.y;

    // A camera 2 units above the ground, looking down -z and slightly down.
    vec3 rayOrigin = vec3(0.0, 2.0, 0.0);
    vec3 rayDir = normalize(vec3(uv.x, uv.y - 0.25, -1.0));

    float d = rayMarch(rayOrigin, rayDir);

    // Shade of grey from the distance travelled.
    vec3 col = vec3(1.0 - clamp(d / MAX_DIST, 0.0, 1.0));
    fragColor = vec4(col, 1.0);
}
