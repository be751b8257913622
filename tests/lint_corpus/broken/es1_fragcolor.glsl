void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    gl_FragColor = vec4(1.0, 0.0, 0.0, 1.0);
}
