struct S { float a; int b; };
void mainImage(out vec4 o, in vec2 u)
{
    S s = S(1, 2);     // int -> float in a struct constructor is not allowed
    o = vec4(s.a);
}
