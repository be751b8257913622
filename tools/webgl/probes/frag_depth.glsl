void mainImage(out vec4 o, in vec2 u)
{
    gl_FragDepth = 0.5;
    o = vec4(1);
}
