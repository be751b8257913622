#include "noise.glsl"
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(noise(fragCoord), 0.0, 0.0, 1.0);
}
