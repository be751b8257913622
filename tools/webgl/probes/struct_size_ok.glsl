// A struct just under 64 KiB: vec4[2048] and vec4[2047].
struct Big { vec4 a[2048]; vec4 b[2047]; };
void mainImage(out vec4 c, in vec2 f) {
    Big big;
    big.a[int(f.x)] = vec4(1.0);
    c = big.a[0];
}
