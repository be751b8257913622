// `shared` is a keyword of GLSL ES 3.10 only; in ES 3.00 it is an ordinary name
void mainImage(out vec4 o, in vec2 u)
{
    float shared = 1.0;
    o = vec4(shared);
}
