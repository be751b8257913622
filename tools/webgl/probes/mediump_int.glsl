// User mediump / lowp variables: WebGL2 computes them at full precision. llvmpipe converts a
// mediump or lowp int to a 16-bit float (float(i) of 707600 is inf), so the renderer makes
// every precision qualifier highp.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    mediump int i = int(fragCoord.x) * 30000;
    lowp int j = int(fragCoord.y) * 3000;
    mediump float a = float(i) / 2.0e6;
    lowp float b = float(j) / 1.2e5;
    precision mediump float;
    float c = fract(float(i) / 700000.0 + iTime * 0.123);
    fragColor = vec4(a, b, c, 1.0);
}
