void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    float samplerExternalOES = 1.0; // reserved by ANGLE
    fragColor = vec4(samplerExternalOES);
}
