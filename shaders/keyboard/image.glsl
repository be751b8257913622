// Draws the dot Buffer A moves; the background turns warm while the space bar (32) is toggled on.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 pos = texelFetch(iChannel0, ivec2(0), 0).xy;
    float toggled = texelFetch(iChannel1, ivec2(32, 2), 0).x;
    vec3 bg = mix(vec3(0.1, 0.12, 0.2), vec3(0.3, 0.15, 0.1), toggled);
    float dot_ = smoothstep(12.0, 10.0, length(fragCoord - pos));
    fragColor = vec4(mix(bg, vec3(1.0, 0.85, 0.3), dot_), 1.0);
}
