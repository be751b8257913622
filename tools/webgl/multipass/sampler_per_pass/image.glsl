// Buffer A through mipmaps (a pass of its own filter), Buffer B linear and repeated.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec4 a = textureLod(iChannel0, uv, 2.3);
    vec4 b = texture(iChannel1, uv * 2.5 + 0.1);
    fragColor = uv.x < 0.5 ? vec4(a.rgb, 1.0) : vec4(b.rgb, 1.0);
}
