void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec3 col = vec3(0.5);
    col = col * 2;
    fragColor = vec4(col, 1.0);
}
