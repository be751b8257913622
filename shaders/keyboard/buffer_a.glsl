// Buffer A keeps a dot's position in texel (0,0) and moves it with the arrow keys
// (keyCodes 37 left, 38 up, 39 right, 40 down), read from the keyboard texture.
const int KEY_LEFT = 37;
const int KEY_UP = 38;
const int KEY_RIGHT = 39;
const int KEY_DOWN = 40;

float key(int code)
{
    return texelFetch(iChannel1, ivec2(code, 0), 0).x;
}

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    if (ivec2(fragCoord) != ivec2(0, 0)) discard;
    vec2 pos = iFrame == 0 ? iResolution.xy * 0.5 : texelFetch(iChannel0, ivec2(0), 0).xy;
    vec2 dir = vec2(key(KEY_RIGHT) - key(KEY_LEFT), key(KEY_UP) - key(KEY_DOWN));
    pos = clamp(pos + dir * 120.0 * iTimeDelta, vec2(0.0), iResolution.xy);
    fragColor = vec4(pos, 0.0, 1.0);
}
