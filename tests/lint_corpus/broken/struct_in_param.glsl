// A struct defined inside a parameter's type.
float first(struct P { float a; } p) { return p.a; }
void mainImage(out vec4 c, in vec2 f) {
    c = vec4(0.0);
}
