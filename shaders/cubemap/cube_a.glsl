// Cube A: a sky with a sun and a horizon band, rendered once into the six faces of a cubemap.
void mainCubemap(out vec4 fragColor, in vec2 fragCoord, in vec3 rayOri, in vec3 rayDir)
{
    vec3 d = normalize(rayDir);
    vec3 sunDir = normalize(vec3(0.6, 0.5, -0.6));
    vec3 sky = mix(vec3(0.85, 0.75, 0.65), vec3(0.2, 0.45, 0.85), clamp(d.y * 1.5, 0.0, 1.0));
    vec3 ground = vec3(0.25, 0.22, 0.2) * (0.6 + 0.4 * step(0.0, sin(d.x * 20.0) * sin(d.z * 20.0)));
    vec3 col = d.y > 0.0 ? sky : ground;
    col += vec3(1.0, 0.9, 0.6) * pow(max(dot(d, sunDir), 0.0), 200.0) * 4.0;
    fragColor = vec4(col, 1.0);
}
