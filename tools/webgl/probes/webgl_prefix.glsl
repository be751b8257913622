// identifiers starting with webgl_ are reserved by WebGL
void mainImage(out vec4 o, in vec2 u)
{
    float webgl_x = 1.0;
    o = vec4(webgl_x);
}
