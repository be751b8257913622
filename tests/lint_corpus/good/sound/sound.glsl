// A 440 Hz tone with a decaying envelope every half second.
vec2 mainSound(int samp, float time)
{
    float env = exp(-8.0 * mod(time, 0.5));
    return vec2(sin(6.2831 * 440.0 * time) * env * 0.3);
}
