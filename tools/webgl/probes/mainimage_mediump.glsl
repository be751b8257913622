// precision qualifiers on mainImage's parameters (the site's prototype has none)
void mainImage(out mediump vec4 o, in mediump vec2 u)
{
    o = vec4(u / iResolution.xy, 0, 1);
}
