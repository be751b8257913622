// The comma operator with an array operand.
void mainImage(out vec4 c, in vec2 f) {
    float a[2] = float[2](1.0, 2.0);
    float x = (a, 1.0);
    c = vec4(x);
}
