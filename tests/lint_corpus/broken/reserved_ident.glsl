#define HELPER__SCALE 2.0
float my__hash(float x) { return fract(sin(x) * 43758.5453 * HELPER__SCALE); }
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(my__hash(fragCoord.x));
}
