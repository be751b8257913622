// a local variable hiding a user function, then calling it
float f(float x) { return x; }
void mainImage(out vec4 o, in vec2 u)
{
    float f = 1.0;
    o = vec4(f(2.0));
}
