// More uniform vectors than the 224 WebGL2 guarantees.
uniform vec4 palette[256];
void mainImage(out vec4 c, in vec2 f) { c = palette[int(f.x) % 256]; }
