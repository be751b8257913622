// A site uniform redeclared through a macro.
#define U uniform
U float iTime;
void mainImage(out vec4 c, in vec2 p) { c = vec4(iTime); }
