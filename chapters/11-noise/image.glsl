// Chapter 11 - noise and a procedural material
//
// Noise is randomness with no sharp edges: pick a random value at every
// corner of a grid and blend smoothly in between (value noise). Adding
// several layers, each twice as fine and half as strong, gives fractal
// Brownian motion (fbm) - detail at every scale, like rock or clouds.
// We use it to bend the stripes of a sine wave into marble veins, computed
// from the 3D position on the surface, so the sponge looks carved from a
// block of marble rather than painted.

const int FBM_OCTAVES = 5;      // layers of noise; 1 gives soft blobs
const float MARBLE_SCALE = 1.5; // size of the marble pattern
const float MARBLE_TURBULENCE = 5.0; // how much the noise bends the veins

const int MENGER_ITERATIONS = 3; // levels of holes; try 1, 2, 3 ... 6

const float BLEND_K = 0.4;      // blend radius; 0.0 gives the sharp versions

// Comment this out to switch ambient occlusion off and compare.
#define AMBIENT_OCCLUSION

const int AO_STEPS = 5;         // samples along the normal
const float AO_STEP = 0.15;     // distance between samples
const float AO_STRENGTH = 2.0;  // how dark the creases get

// Comment this out for hard, sharp-edged shadows.
#define SOFT_SHADOWS

const float SHADOW_SOFTNESS = 8.0;  // larger = sharper soft shadows

// Uncomment to give every cell a sphere in a different place (chapter 6).
// #define DIFFERENT_CELLS

const float CELL_SIZE = 4.0;    // width and depth of one repeated cell

// Which light to use:
//   0 = directional light (like the sun: same direction everywhere)
//   1 = point light (light comes from one position in the scene)
//   2 = cartoon: the point light, quantised into a few flat bands
#define LIGHT_MODE 0

const float AMBIENT = 0.25;     // a little light everywhere so shadows are not pitch black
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

// Signed distance from p to a sphere of the given radius at the origin.
float sphereSDF(vec3 p, float radius) {
    return length(p) - radius;
}

// Signed distance from p to a box at the origin (size = half its width,
// height and depth).
float boxSDF(vec3 p, vec3 size) {
    vec3 q = abs(p) - size;
    return length(max(q, 0.0)) + min(max(q.x, max(q.y, q.z)), 0.0);
}

// Translation: to move a shape by offset, move the sample point by -offset.
vec3 translate(vec3 p, vec3 offset) {
    return p - offset;
}

// Uniform scale: sample the shape at p / s. The distance that comes back is
// measured in the shape's shrunken units, so multiply it by s afterwards.
vec3 scale(vec3 p, float s) {
    return p / s;
}

// Repetition: fold x and z into one cell centred on the origin.
vec3 repeatXZ(vec3 p, float cellSize) {
    vec3 q = p;
    q.xz = mod(p.xz + 0.5 * cellSize, cellSize) - 0.5 * cellSize;
    return q;
}

// Rotation by Euler angles in degrees: x = pitch (about the x axis),
// y = roll (about the z axis), z = yaw (about the y axis). The point is
// rotated by the inverse, which turns the shape forwards.
vec3 rotate(vec3 p, vec3 anglesDegrees) {
    vec3 a = radians(anglesDegrees);
    float cp = cos(a.x), sp = sin(a.x);
    float cr = cos(a.y), sr = sin(a.y);
    float cy = cos(a.z), sy = sin(a.z);
    mat3 pitch = mat3(1.0, 0.0, 0.0,  0.0, cp, sp,  0.0, -sp, cp);
    mat3 roll  = mat3(cr, sr, 0.0,  -sr, cr, 0.0,  0.0, 0.0, 1.0);
    mat3 yaw   = mat3(cy, 0.0, -sy,  0.0, 1.0, 0.0,  sy, 0.0, cy);
    mat3 m = yaw * pitch * roll;
    return transpose(m) * p;   // the inverse of a rotation is its transpose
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

// Smooth union: like min(), but blended over a distance k. h says how
// much of a we take (1 = all a, 0 = all b); the colours blend the same way.
ClosestObject smoothUnionObject(ClosestObject a, ClosestObject b, float k) {
    float h = clamp(0.5 + 0.5 * (b.dist - a.dist) / k, 0.0, 1.0);
    float d = mix(b.dist, a.dist, h) - k * h * (1.0 - h);
    return ClosestObject(d, mix(b.colour, a.colour, h));
}

// Smooth intersection: like max(), keeping only what is inside both.
ClosestObject smoothIntersectObject(ClosestObject a, ClosestObject b, float k) {
    float h = clamp(0.5 - 0.5 * (b.dist - a.dist) / k, 0.0, 1.0);
    float d = mix(b.dist, a.dist, h) + k * h * (1.0 - h);
    return ClosestObject(d, mix(b.colour, a.colour, h));
}

// Smooth subtraction: a with b carved out, i.e. a intersected with
// "everything outside b" (b's distance negated).
ClosestObject smoothSubtractObject(ClosestObject a, ClosestObject b, float k) {
    return smoothIntersectObject(a, ClosestObject(-b.dist, b.colour), k);
}

// A pseudo-random number in 0..1 for a 3D point. Built only from fract,
// dot and multiplications (Dave Hoskins' "hash without sine"), so it gives
// the same values on every GPU.
float hash13(vec3 p) {
    p = fract(p * 0.1031);
    p += dot(p, p.zyx + 31.32);
    return fract((p.x + p.y) * p.z);
}

// Value noise: random values at the corners of each unit cube, blended
// smoothly across it. Returns 0..1.
float valueNoise(vec3 p) {
    vec3 cell = floor(p);
    vec3 f = fract(p);
    vec3 u = f * f * (3.0 - 2.0 * f);     // smooth fade, no creases at cell borders
    vec2 e = vec2(1.0, 0.0);
    float x00 = mix(hash13(cell + e.yyy), hash13(cell + e.xyy), u.x);
    float x10 = mix(hash13(cell + e.yxy), hash13(cell + e.xxy), u.x);
    float x01 = mix(hash13(cell + e.yyx), hash13(cell + e.xyx), u.x);
    float x11 = mix(hash13(cell + e.yxx), hash13(cell + e.xxx), u.x);
    return mix(mix(x00, x10, u.y), mix(x01, x11, u.y), u.z);
}

// Fractal Brownian motion: octaves of noise, each twice the frequency and
// half the amplitude of the one before. Returns roughly 0..1.
float fbm(vec3 p) {
    float sum = 0.0;
    float amplitude = 0.5;
    for (int i = 0; i < FBM_OCTAVES; i++) {
        sum += amplitude * valueNoise(p);
        p = p * 2.03 + vec3(1.7, 9.2, 5.3);  // not exactly 2, to hide the grid
        amplitude *= 0.5;
    }
    return sum;
}

// Marble: stripes of a sine wave, pushed around by fbm into veins.
vec3 marble(vec3 p) {
    vec3 q = p * MARBLE_SCALE;
    float veins = sin(3.0 * q.x + 1.5 * q.y + MARBLE_TURBULENCE * fbm(q));
    // Dark where the sine crosses zero: thin veins in pale stone.
    float v = smoothstep(0.0, 0.35, abs(veins));
    vec3 stone = mix(vec3(0.05, 0.18, 0.15), vec3(0.9, 0.88, 0.82), v);
    return stone * (0.8 + 0.4 * fbm(q * 4.0));  // a little cloudiness
}

// The Menger sponge: a cube of half-size 1 at the origin, with a cross of
// square tunnels cut through it at every level, each level three times
// finer than the last.
float mengerSDF(vec3 p) {
    float d = boxSDF(p, vec3(1.0));
    float s = 1.0;
    for (int i = 0; i < MENGER_ITERATIONS; i++) {
        // Fold space into the cells of this level (cells of size 2 / s).
        vec3 a = mod(p * s, 2.0) - 1.0;
        s *= 3.0;
        // Distance to a cross of three infinite square bars, in cell units.
        vec3 r = abs(1.0 - 3.0 * abs(a));
        float bars = (min(max(r.x, r.y), min(max(r.y, r.z), max(r.z, r.x))) - 1.0) / s;
        d = max(d, bars);     // subtract the bars from what is left
    }
    return d;
}

// A two-colour checkerboard with one-unit squares.
vec3 checkerboard(vec3 p) {
    float check = mod(floor(p.x) + floor(p.z), 2.0);
    return mix(vec3(0.85, 0.85, 0.8), vec3(0.2, 0.24, 0.3), check);
}

// The whole scene: distance and colour of the closest surface.
ClosestObject getClosestObject(vec3 p) {
    // The sponge, scaled up a little, resting on the ground and turning a
    // quarter turn every 4 seconds (which brings a cube back to the start).
    float s = 1.2;
    vec3 q = rotate(translate(p, vec3(0.0, s, -4.5)), vec3(0.0, 0.0, 22.5 * iTime));
    ClosestObject sponge = ClosestObject(
        mengerSDF(scale(q, s)) * s, marble(q));

    ClosestObject ground = ClosestObject(planeSDF(p, 0.0), checkerboard(p));
    return unionObject(sponge, ground);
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

// The camera stands still in front of the three objects.
vec3 getCameraPosition() {
    return vec3(0.0, 2.2, 0.0);
}

// Where the point light is: circling every 4 seconds, ahead of the camera.
vec3 getLightPosition() {
    float angle = -(iTime + 1.0) * PI * 0.5;
    return getCameraPosition() + vec3(4.0 * cos(angle), 2.0, -4.0 + 4.0 * sin(angle));
}

// How much light reaches p along toLight (1 = fully lit, 0 = in shadow),
// marching at most maxDist (the distance to the light).
float getShadow(vec3 p, vec3 toLight, float maxDist) {
    float lit = 1.0;
    float travelled = SURFACE_DIST * 10.0;   // start a little off the surface
    for (int i = 0; i < MAX_STEPS; i++) {
        float d = getClosestObject(p + toLight * travelled).dist;
        if (d < SURFACE_DIST) {
            return 0.0;                       // blocked: hard shadow
        }
#ifdef SOFT_SHADOWS
        // The closer the miss (relative to how far along we are), the
        // darker: d / travelled is roughly the angle the blocker covers.
        lit = min(lit, SHADOW_SOFTNESS * d / travelled);
#endif
        travelled += d;
        if (travelled > maxDist) {
            break;
        }
    }
    return clamp(lit, 0.0, 1.0);
}

// How open the sky is above p (1 = fully open, 0 = completely enclosed).
float getAmbientOcclusion(vec3 p, vec3 normal) {
    float occlusion = 0.0;
    float weight = 1.0;
    for (int i = 1; i <= AO_STEPS; i++) {
        float stepDist = AO_STEP * float(i);
        float d = getClosestObject(p + normal * stepDist).dist;
        occlusion += weight * (stepDist - d);  // how much closer the scene is than the step
        weight *= 0.5;                          // nearby samples matter most
    }
    return clamp(1.0 - AO_STRENGTH * occlusion, 0.0, 1.0);
}

// The colour of a surface point lit by our single light.
vec3 getLighting(vec3 p, vec3 normal, vec3 colour) {
#if LIGHT_MODE == 0
    // Directional: a fixed-height sun swinging around the sky.
    float angle = -(iTime + 1.0) * PI * 0.5;
    vec3 toLight = normalize(vec3(cos(angle), 0.5, sin(angle)));
    float lightDist = MAX_DIST;
#else
    // Point light: the direction depends on where p is.
    vec3 toLight = normalize(getLightPosition() - p);
    float lightDist = length(getLightPosition() - p);
#endif
    float diffuse = clamp(dot(normal, toLight), 0.0, 1.0);
    // Lift the start point off the surface along the normal so the shadow
    // ray does not immediately "hit" the surface it starts on.
    diffuse *= getShadow(p + normal * SURFACE_DIST * 2.0, toLight, lightDist);
#if LIGHT_MODE == 2
    // Scale up, round up to a whole number, scale back down: flat bands.
    diffuse = ceil(diffuse * TOON_LEVELS) / TOON_LEVELS;
#endif
    float ao = 1.0;
#ifdef AMBIENT_OCCLUSION
    ao = getAmbientOcclusion(p, normal);
#endif
    // Occlusion dims the light that comes from the whole sky (the ambient);
    // the sun's share is already handled by the shadow ray.
    return colour * (AMBIENT * ao + (1.0 - AMBIENT) * diffuse);
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    // Pixel position with (0, 0) at the centre of the screen; y runs -0.5..0.5.
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / iResolution.y;

    // The flying camera, looking down -z and slightly down.
    vec3 rayOrigin = getCameraPosition();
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
