// ints in a vector constructor are converted (allowed)
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(1, 0, 0, 1) * vec4(ivec4(1));
}
