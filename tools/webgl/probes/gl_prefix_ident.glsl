// identifiers starting with gl_ are reserved
void mainImage(out vec4 o, in vec2 u)
{
    float gl_x = 1.0;
    o = vec4(gl_x);
}
