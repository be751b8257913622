// mainSound reads its own iChannel0 (a texture) and iChannelResolution.
vec2 mainSound(int samp, float time)
{
    ivec2 size = ivec2(iChannelResolution[0].xy);
    vec4 t = texelFetch(iChannel0, ivec2(samp % max(size.x, 1), (samp / 16) % max(size.y, 1)), 0);
    return vec2(t.r, t.g) * 2.0 - 1.0 + vec2(0.0, iChannelResolution[0].x / 1024.0);
}
