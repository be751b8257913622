// An anonymous struct's members take no initialisers (the zero-init rewrite made them a
// syntax error); the variable itself is zeroed, as ANGLE does.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    struct { float a; vec3 b; } s;
    s.b.x += fragCoord.x / iResolution.x;
    fragColor = vec4(s.a, s.b.x, s.b.z + 0.5, 1.0);
}
