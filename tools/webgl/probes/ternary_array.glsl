// ?: with array operands.
void mainImage(out vec4 c, in vec2 f) {
    float a[2] = float[2](1.0, 2.0);
    float b[2] = float[2](3.0, 4.0);
    float x[2] = f.x > 1.0 ? a : b;
    c = vec4(x[0]);
}
