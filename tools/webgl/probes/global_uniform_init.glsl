// a global initialised from a uniform in a const-qualified global
const float T = iTime;
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(T);
}
