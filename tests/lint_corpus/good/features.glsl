// The rest of the site's uniforms and ES 3.00 built-ins a community shader uses; non-ASCII
// text is fine in comments: café, naïve, π ≈ 3.14159.
#if HW_PERFORMANCE == 0
#define STEPS 32
#else
#define STEPS 96
#endif

mat2 rot(float a) { float c = cos(a), s = sin(a); return mat2(c, -s, s, c); }

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.xy;
    vec2 m = iMouse.xy / max(iResolution.xy, vec2(1.0));
    vec4 t = texelFetch(iChannel1, ivec2(fragCoord) % ivec2(max(iChannelResolution[1].xy, vec2(1.0))), 0);
    vec4 l = textureLod(iChannel2, uv, 2.0) + textureGrad(iChannel3, uv, dFdx(uv), dFdy(uv));
    float acc = 0.0;
    for (int i = 0; i < STEPS; i++) {
        vec2 p = rot(float(i) * 0.1 + iTime + iTimeDelta * float(iFrame)) * (uv - m);
        acc += 0.01 / (0.01 + dot(p, p)) * (iDate.w > 0.0 ? 1.0 : 0.5) / float(STEPS);
    }
    fragColor = vec4(vec3(acc) + 0.0 * (t.rgb + l.rgb) + iFrameRate * 0.0 + iChannelTime[0] * 0.0
                     + iSampleRate * 0.0, 1.0);
    fragColor.rgb += 0.0 * float(__LINE__) + 0.0 * iCh0.size.x;
}
