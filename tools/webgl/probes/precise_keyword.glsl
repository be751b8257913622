// `precise` is a keyword only from ES 3.20 on: usable as a name in ES 3.00?
void mainImage(out vec4 o, in vec2 u)
{
    float precise = 1.0;
    o = vec4(precise);
}
