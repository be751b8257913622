// A vertical tab in the code: glslang's message quoting it was cut at the \v (splitlines).
void mainImage(out vec4 c, in vec2 f) {
    c = vec4(1.0)  + 1;
}
