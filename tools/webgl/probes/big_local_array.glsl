// a local array of 100000 floats (ANGLE limits private variable sizes in WebGL?)
void mainImage(out vec4 o, in vec2 u)
{
    float a[100000];
    a[int(u.x)] = 1.0;
    o = vec4(a[int(u.y)]);
}
