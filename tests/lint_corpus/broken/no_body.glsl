float sdScene(vec3 p);
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(sdScene(vec3(fragCoord, 0.0)));
}
