// dynamic indexing of the site's uniform arrays
void mainImage(out vec4 o, in vec2 u)
{
    int i = int(u.x) & 3;
    o = vec4(iChannelResolution[i] + iChannelTime[i], 1);
}
