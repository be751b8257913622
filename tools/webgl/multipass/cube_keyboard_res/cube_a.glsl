// Writes the keyboard's iChannelResolution (scaled) and the direction into every face.
void mainCubemap(out vec4 fragColor, in vec2 fragCoord, in vec3 rayOri, in vec3 rayDir)
{
    vec3 r = iChannelResolution[1];
    fragColor = vec4(r.x / 256.0, r.y / 3.0, normalize(rayDir).z * 0.5 + 0.5, 1.0);
}
