// `packed` is a keyword of desktop GLSL (Mesa refuses it as a name), an ordinary name in
// WebGL2's GLSL ES 3.00; so are the dmat types and the atomic* functions of later GLSL.
float packed = 0.25;
float atomicAdd(float a, float b) { return a + b; }
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 dmat3 = fragCoord / iResolution.xy;
    fragColor = vec4(atomicAdd(dmat3.x, packed), dmat3.y, packed, 1.0);
}
