// a non-void function that can fall off its end
float f(float x) { if (x > 0.5) return 1.0; }
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(f(u.x / iResolution.x));
}
