// `sample` is a reserved word in GLSL ES 3.00 (and a keyword in 3.20); community code uses it.
void mainImage(out vec4 o, in vec2 u)
{
    float sample = u.x / iResolution.x;
    o = vec4(sample);
}
