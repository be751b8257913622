// redeclaring a parameter in the function's outermost block
void mainImage(out vec4 o, in vec2 u)
{
    vec2 u = vec2(0);
    o = vec4(u, 0, 1);
}
