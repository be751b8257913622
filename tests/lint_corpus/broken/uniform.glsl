// Uniforms copied from a desktop GL port
uniform vec3 iResolution;
uniform float iTime;
uniform float speed;
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(fragCoord / iResolution.xy, sin(iTime * speed), 1.0);
}
