// The picture that goes with the sound: the two waves drawn as they play.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    float t = iTime + uv.x * 0.01;
    float l = 0.5 + 0.2 * sin(6.2831853 * 440.0 * t);
    float r = 0.5 + 0.2 * sin(6.2831853 * 660.0 * t);
    float px = 2.0 / iResolution.y;
    vec3 col = vec3(0.05, 0.06, 0.09);
    col += vec3(1.0, 0.4, 0.3) * smoothstep(px, 0.0, abs(uv.y - l));
    col += vec3(0.3, 0.7, 1.0) * smoothstep(px, 0.0, abs(uv.y - r));
    fragColor = vec4(col, 1.0);
}
