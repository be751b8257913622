// Cube A's faces: ray direction and the face's own fragCoord, so a face drawn turned or
// mirrored shows.
void mainCubemap(out vec4 fragColor, in vec2 fragCoord, in vec3 rayOri, in vec3 rayDir)
{
    vec2 f = fragCoord / iResolution.xy;
    fragColor = vec4(0.5 + 0.5 * rayDir.xy, f.x * f.y, 1.0);
    if (f.x < 0.25 && f.y < 0.5) fragColor = vec4(1.0, 0.0, float(iFrame % 2), 1.0);
}
