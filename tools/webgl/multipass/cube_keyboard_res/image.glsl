// Left: Cube A (the keyboard's resolution as Cube A saw it); right: as the Image pass sees it.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec3 d = normalize(vec3(uv * 2.0 - 1.0, 1.0));
    vec3 r = iChannelResolution[1];
    fragColor = uv.x < 0.5 ? vec4(texture(iChannel0, d).rgb, 1.0)
                           : vec4(r.x / 256.0, r.y / 3.0, r.z, 1.0);
}
