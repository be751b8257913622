// macro names beginning with GL_ are reserved
#define GL_FOO 1
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(GL_FOO);
}
