// Buffer B: what it sees of Buffer A. The site draws B first here (shadertoy.toml's order, the
// JSON's pass order), so A is last frame's: x = iFrame - 1.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 a = texelFetch(iChannel0, ivec2(fragCoord), 0);
    fragColor = vec4(a.x, a.y, float(iFrame), 1.0);
}
