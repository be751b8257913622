// A mirror ball and the sky around it, both looked up in Cube A (a samplerCube).
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    float a = iTime * 0.3;
    vec3 ro = vec3(3.0 * sin(a), 0.4, -3.0 * cos(a));
    vec3 fw = normalize(-ro);
    vec3 rt = normalize(cross(vec3(0.0, 1.0, 0.0), fw));
    vec3 up = cross(fw, rt);
    vec3 rd = normalize(uv.x * rt + uv.y * up + 1.5 * fw);
    vec3 col = texture(iChannel0, rd).rgb;
    // ray-sphere intersection with a unit sphere at the origin
    float b = dot(ro, rd);
    float c = dot(ro, ro) - 1.0;
    float h = b * b - c;
    if (h > 0.0) {
        float t = -b - sqrt(h);
        vec3 n = normalize(ro + rd * t);
        col = texture(iChannel0, reflect(rd, n)).rgb * 0.9;
    }
    fragColor = vec4(pow(col, vec3(0.4545)), 1.0);
}
