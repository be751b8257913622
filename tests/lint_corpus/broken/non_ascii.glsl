// dégradé — comments may hold any text
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    float α = 0.5;
    fragColor = vec4(1.0);
}
