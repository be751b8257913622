// A struct named with the gl_ prefix.
struct gl_Thing { float a; };
void mainImage(out vec4 c, in vec2 f) {
    gl_Thing t = gl_Thing(1.0);
    c = vec4(t.a);
}
