// A lone CR inside a line ends it for ANGLE: the error below is on line 5, not 4.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(1.0);    float x = 1;
}
