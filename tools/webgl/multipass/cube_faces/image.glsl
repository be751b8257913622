// Cube A as a panorama, read with mipmaps (rebuilt after each draw), and iChannelResolution.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    float lon = (uv.x * 2.0 - 1.0) * 3.14159265;
    float lat = (uv.y - 0.5) * 3.14159265;
    vec3 d = vec3(cos(lat) * sin(lon), sin(lat), cos(lat) * cos(lon));
    fragColor = vec4(texture(iChannel0, d).rgb, 1.0);
    if (uv.x < 0.05) fragColor = vec4(iChannelResolution[0].xy / 2048.0, iCh0.size.x / 2048.0, 1.0);
}
