float fib(float n)
{
    return n < 2.0 ? n : fib(n - 1.0) + fib(n - 2.0);
}
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(fib(8.0) / 21.0);
}
