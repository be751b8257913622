// a comment with non-ASCII: ÄÖÜ αβγ — allowed
/* and a block comment: ∑ */
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(1); // π
}
