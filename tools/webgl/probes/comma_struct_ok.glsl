// The comma operator with a struct operand without arrays: accepted.
struct S { float v; };
void mainImage(out vec4 c, in vec2 f) {
    S s = S(1.0);
    float x = (s, 2.0);
    c = vec4(x);
}
