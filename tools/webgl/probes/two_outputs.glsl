// a second fragment output next to the site's
out vec4 extraColor;
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(1);
    extraColor = vec4(0);
}
