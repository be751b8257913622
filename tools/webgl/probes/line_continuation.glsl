// backslash line continuation in a macro (ES 3.00)
#define ADD(a, b) \
    ((a) + (b))
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(ADD(0.25, 0.5));
    o.x = undefinedAfterContinuation;
}
