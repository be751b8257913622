// A float switch.
void mainImage(out vec4 c, in vec2 f) {
    float v = 0.0;
    switch (f.x) {
        case 1.0: v = 1.0; break;
        default: v = 0.5;
    }
    c = vec4(v);
}
