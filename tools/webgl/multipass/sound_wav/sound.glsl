// The WAV export's arithmetic: exact values (+-1, +-0.5, 0, the smallest steps) by sample index.
vec2 mainSound(int samp, float time)
{
    int k = samp % 8;
    float v = k == 0 ? 1.0 : k == 1 ? -1.0 : k == 2 ? 0.5 : k == 3 ? -0.5 : k == 4 ? 0.0
            : k == 5 ? 1.0 / 65536.0 : k == 6 ? -1.0 / 32768.0 : 0.99999;
    return vec2(v, -v);
}
