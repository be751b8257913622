// a local variable named like a built-in function hides it
void mainImage(out vec4 o, in vec2 u)
{
    float dot = u.x / iResolution.x;
    o = vec4(dot);
}
