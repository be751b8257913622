// hex literal with the top bit set, as an int (allowed: bit pattern)
void mainImage(out vec4 o, in vec2 u)
{
    int m = 0xFFFFFFFF;
    uint h = uint(u.x) * 0x9E3779B9u;
    o = vec4(float(h >> 24) / 255.0, float(m & 1), 0, 1);
}
