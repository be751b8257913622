// Shows the fractions a rounded read loses, magnified.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec4 v = texture(iChannel0, fragCoord / iResolution.xy);
    fragColor = vec4(fract(v.x), fract(v.y * 1000.0 + 0.5), fract(v.z * 10.0 + 0.5),
                     1.0) * step(0.5, fract(v.w));
}
