// a WebGL 1 varying rewritten as `in`: the site's vertex shader has no such output
in vec2 vUv;
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    fragColor = vec4(vUv, 0.0, 1.0);
}
