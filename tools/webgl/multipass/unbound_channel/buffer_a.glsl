// iChannel1 is unbound here; the Image pass binds Buffer A on unit 1 after this pass. The site
// detaches every unit after each pass, so iChannel1 reads (0, 0, 0, 1), never a stale texture.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    fragColor = 0.5 * texture(iChannel0, uv) + 0.5 * texture(iChannel1, uv) + vec4(0.0, 0.0, 0.02, 0.0);
}
