// A function never called that calls a function only declared.
float helper(float x);
float unused(float x) { return helper(x) * 2.0; }
void mainImage(out vec4 c, in vec2 f) {
    c = vec4(1.0);
}
