// main() defined through a macro: the site defines main() itself.
#define ENTRY main
void ENTRY() {}
void mainImage(out vec4 c, in vec2 p) { c = vec4(1.0); }
