// Common: pasted into every pass; compiled alone it sees only iDate and iSampleRate.
#define SCALE 4.0
float hash12(vec2 p)
{
    vec3 p3 = fract(vec3(p.xyx) * 0.1031);
    p3 += dot(p3, p3.yzx + 33.33);
    return fract((p3.x + p3.y) * p3.z);
}
