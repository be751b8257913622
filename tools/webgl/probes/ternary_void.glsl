// ?: with void operands.
float g = 0.0;
void up() { g += 1.0; }
void down() { g -= 1.0; }
void mainImage(out vec4 c, in vec2 f) {
    f.x > 1.0 ? up() : down();
    c = vec4(g);
}
