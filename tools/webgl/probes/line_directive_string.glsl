// #line with a source-string number: the compiler reports string 3, line 201
#line 200 3
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(undefinedName);
}
