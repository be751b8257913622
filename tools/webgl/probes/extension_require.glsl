#extension GL_EXT_shader_texture_lod : require
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(1);
}
