// A nested #ifdef left open inside a closed #if
#if 1
#ifdef GL_ES
float k = 1.0;
#endif
#if 0
float j;
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(k);
}
#endif
