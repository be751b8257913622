// A struct defined together with its variable, local and global, left uninitialised: ANGLE
// zero-initialises it like any variable (it read garbage on llvmpipe).
struct G { float a; vec3 b; } g;
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    struct S { float a; vec2 b[2]; } s, t[2];
    s.a += fragCoord.x / iResolution.x;
    s.b[1] += 0.5;
    t[1].a += 0.25;
    g.b.y += fragCoord.y / iResolution.y;
    fragColor = vec4(s.a, g.b.y + t[0].a, s.b[1].x + t[1].a + g.a, 1.0);
}
