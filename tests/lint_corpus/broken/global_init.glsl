float t = iTime * 0.5;
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(t);
}
