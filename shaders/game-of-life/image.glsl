// Shows Buffer A: live cells white, recently dead ones fading teal.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 s = texelFetch(iChannel0, ivec2(fragCoord), 0);
    vec3 col = mix(vec3(0.02, 0.03, 0.05), vec3(0.1, 0.55, 0.6), s.y);
    fragColor = vec4(mix(col, vec3(1.0), s.x), 1.0);
}
