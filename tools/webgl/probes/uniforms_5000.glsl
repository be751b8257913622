// More uniform vectors than any WebGL2 allows (4096).
uniform vec4 u[5000];
void mainImage(out vec4 c, in vec2 f) { c = u[int(f.x)]; }
