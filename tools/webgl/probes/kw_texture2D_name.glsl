// `texture2D` is no built-in in ES 3.00, so it is a free name for a variable
void mainImage(out vec4 o, in vec2 u)
{
    float texture2D = 1.0;
    o = vec4(texture2D);
}
