void mainImage(out vec4 o, in vec2 u)
{
    float a[3] = float[](1., 2., 3.);
    o = vec4(float(a.length()) / 3.0);
}
