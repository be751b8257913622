out vec4 color;
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(1.0);
}
void main()
{
    mainImage(color, gl_FragCoord.xy);
}
