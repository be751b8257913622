// ES 3.00: redeclaring or overloading a built-in function is an error
float mod(float a, int b) { return a - float(b) * floor(a / float(b)); }
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(mod(u.x, 3));
}
