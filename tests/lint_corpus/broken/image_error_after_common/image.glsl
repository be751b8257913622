void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    float v = sq(fragCoord.x);
    fragColor = vec4(v, undefinedThing, 0.0, 1.0);
}
