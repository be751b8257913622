// mainImage renamed by a macro: the site's main() calls mainImage, which is then never
// defined, and WebGL2 refuses the shader.
#define mainImage myEntry
void mainImage(out vec4 c, in vec2 p)
{
    c = vec4(1.0);
}
