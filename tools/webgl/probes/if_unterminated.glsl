// An #if without its #endif: the error belongs at the #if
void mainImage(out vec4 o, in vec2 u)
{
#if 1
    o = vec4(1.0);
}
