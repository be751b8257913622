// mainImage with unnamed parameters: legal GLSL; the image stays the wrapper's black
void mainImage(out vec4, in vec2)
{
}
