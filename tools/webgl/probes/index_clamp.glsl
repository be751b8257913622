// Out-of-range dynamic indices: ANGLE clamps them into arrays and matrix columns (reads and
// writes); vector indices agree already. Columns: index -2 .. 5; rows: what is indexed.
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    int i = int(fragCoord.x * 8.0 / iResolution.x) - 2;
    int row = int(fragCoord.y * 6.0 / iResolution.y);
    float a[4] = float[4](0.1, 0.2, 0.3, 0.4);
    mat3 m = mat3(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9);
    mat2 ms[2] = mat2[2](mat2(0.1), mat2(0.2, 0.3, 0.4, 0.5));
    vec4 v = vec4(0.1, 0.2, 0.3, 0.4);
    struct S { float x[3]; } s;
    s.x = float[3](0.7, 0.8, 0.9);
    float r = 0.0;
    if (row == 0) r = a[i];
    else if (row == 1) r = m[i].y;
    else if (row == 2) r = v[i] + m[1][i];
    else if (row == 3) r = ms[1][i].x + ms[i][0].y;
    else if (row == 4) r = s.x[i];
    else { float b[4] = a; b[i] = 0.9; r = b[0] + b[3] * 0.5; }
    fragColor = vec4(r, fract(r * 7.0), 0.5, 1.0);
}
