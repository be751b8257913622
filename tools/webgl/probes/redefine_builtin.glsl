// redefining a built-in with its own signature
float length(vec2 v) { return abs(v.x) + abs(v.y); }
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(length(u / iResolution.xy));
}
