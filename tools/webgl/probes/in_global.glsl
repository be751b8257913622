// a WebGL1 port's varying rewritten as `in`: the site's vertex shader has no such output
in vec2 vUv;
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(vUv, 0, 1);
}
