// The comma operator with a void operand.
float g = 0.0;
void up() { g += 1.0; }
void mainImage(out vec4 c, in vec2 f) {
    float x = (up(), 1.0);
    c = vec4(x + g);
}
