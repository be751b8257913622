// A uint switch with int case labels.
void mainImage(out vec4 c, in vec2 f) {
    uint u = uint(f.x);
    float v = 0.0;
    switch (u) {
        case 1: v = 1.0; break;
        default: v = 0.5;
    }
    c = vec4(v);
}
