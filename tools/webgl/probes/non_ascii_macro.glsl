// non-ASCII in the body of a macro that is never used
#define LABEL é
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(1);
}
