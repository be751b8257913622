// a decimal integer literal larger than 2^32-1
void mainImage(out vec4 o, in vec2 u)
{
    int big = 5000000000;
    o = vec4(float(big));
}
