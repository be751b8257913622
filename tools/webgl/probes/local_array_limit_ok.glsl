// 16383 floats = 65532 bytes: just under ANGLE's 64 KiB limit for one private variable
void mainImage(out vec4 o, in vec2 u)
{
    float a[16383];
    a[int(u.x)] = 1.0;
    o = vec4(a[int(u.y)]);
}
