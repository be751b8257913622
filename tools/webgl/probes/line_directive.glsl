// #line changes the line numbers the compiler reports
#line 100
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(undefinedName);
}
