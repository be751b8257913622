#extension GL_OES_standard_derivatives : enable
// a WebGL1 port keeping its #extension line
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(fwidth(u.x));
}
