// #pragma STDGL invariant(all) is for vertex shaders; ANGLE refuses it in a fragment shader.
#pragma STDGL invariant(all)
void mainImage(out vec4 c, in vec2 f) {
    c = vec4(1.0);
}
