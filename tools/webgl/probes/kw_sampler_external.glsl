// `samplerExternalOES` is a reserved type name in ANGLE even without its extension
void mainImage(out vec4 o, in vec2 u)
{
    float samplerExternalOES = 1.0;
    o = vec4(samplerExternalOES);
}
