// a data table of 4096 vec4 = 64 KiB exactly: WebGL wants one variable smaller than that
vec4 table[4096];
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    table[int(fragCoord.x) & 4095] = vec4(1.0);
    fragColor = table[int(fragCoord.y) & 4095];
}
