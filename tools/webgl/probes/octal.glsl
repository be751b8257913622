// 010 is octal (8) in GLSL ES 3.00; 09 is an error
void mainImage(out vec4 o, in vec2 u)
{
    int a = 010;
    int b = 09;
    o = vec4(float(a + b));
}
