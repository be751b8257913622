// non-ASCII inside a preprocessor line (not a comment)
#define GREETING 1 // comment π
#if 0
    unused é
#endif
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(GREETING);
}
