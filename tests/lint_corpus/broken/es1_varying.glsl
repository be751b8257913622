varying vec2 vUv;
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(vUv, 0.0, 1.0);
}
