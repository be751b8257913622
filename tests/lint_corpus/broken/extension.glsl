#extension GL_OES_standard_derivatives : enable
// a WebGL 1 port keeping its #extension line (fwidth is built into GLSL ES 3.00)
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(fwidth(fragCoord.x));
}
