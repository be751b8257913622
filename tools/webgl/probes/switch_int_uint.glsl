// An int switch with a uint case label.
void mainImage(out vec4 c, in vec2 f) {
    int i = int(f.x);
    float v = 0.0;
    switch (i) {
        case 1u: v = 1.0; break;
        default: v = 0.5;
    }
    c = vec4(v);
}
