// Declared but never read: ANGLE counts only the uniforms a shader uses.
uniform vec4 u[5000];
void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }
