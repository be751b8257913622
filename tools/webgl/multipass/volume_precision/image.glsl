// A volume voxel of 200/255 read at full precision (0.7843138; llvmpipe's mediump sampler3D
// gives 0.78418), magnified; and the volume's iChannelResolution.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 v = texture(iChannel0, vec3(fragCoord / iResolution.xy, 0.5));
    fragColor = vec4(fract((v.x - 0.78) * 1000.0), fract((v.y - 0.2) * 1000.0),
                     fract(v.z * 1000.0), 1.0);
    if (fragCoord.x < 4.0) fragColor = vec4(iChannelResolution[0] / 8.0, 1.0);
}
