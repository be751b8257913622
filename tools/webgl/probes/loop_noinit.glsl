// a for loop whose counter has no initialiser (zero in WebGL)
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(0);
    for (int i; i < 4; i++) o += 0.25;
}
