// `filter`, `input`, `output`, `active`, `common`, `partition`: reserved in GLSL ES 3.00.
void mainImage(out vec4 o, in vec2 u)
{
    float filter = u.x / iResolution.x;
    o = vec4(filter);
}
