// a switch ending in a case label with no statement after it
void mainImage(out vec4 o, in vec2 u)
{
    int k = int(u.x) % 3;
    o = vec4(0);
    switch (k) {
        case 0: o.r = 1.0; break;
        case 1: o.g = 1.0; break;
        default:
    }
}
