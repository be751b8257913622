// arrays of arrays are GLSL ES 3.10
void mainImage(out vec4 o, in vec2 u)
{
    float a[2][2];
    a[0][0] = 1.0;
    o = vec4(a[0][0]);
}
