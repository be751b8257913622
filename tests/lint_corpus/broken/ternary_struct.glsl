// ?: with struct operands: ANGLE refuses them (a common ray-marcher idiom).
struct Hit { float d; vec3 col; };
Hit closer(Hit a, Hit b)
{
    return a.d < b.d ? a : b;
}
void mainImage(out vec4 c, in vec2 f) {
    Hit h = closer(Hit(1.0, vec3(1)), Hit(2.0, vec3(0)));
    c = vec4(h.col, 1.0);
}
