// The comma operator with a struct operand that contains an array.
struct S { float v[2]; };
void mainImage(out vec4 c, in vec2 f) {
    S s = S(float[2](1.0, 2.0));
    float x = (s, 1.0);
    c = vec4(x);
}
