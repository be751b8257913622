// An interface block's members take no initialisers: the zero-init rewrite made them a syntax
// error. (Compiled only: WebGL2 refuses to draw with no buffer bound to the block.)
uniform Params { float gain; vec2 offset; } params;
layout(std140) uniform More { float k; };
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(params.gain + k, params.offset, 1.0);
}
