// More uniform vectors than WebGL2 guarantees (224), fewer than SwiftShader allows (4096):
// lint warns (ST022), WebGL2 here compiles.
uniform vec4 u[300];
void mainImage(out vec4 c, in vec2 f) { c = u[int(f.x)]; }
