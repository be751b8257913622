// a macro name with a double underscore (only a warning in both?)
#define MY__SCALE 0.5
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(MY__SCALE);
}
