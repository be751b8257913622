// `buffer` and `shared` are keywords of ES 3.10
void mainImage(out vec4 o, in vec2 u)
{
    float buffer = 1.0;
    o = vec4(buffer);
}
