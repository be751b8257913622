// A two-note chord, one note per ear: 440 Hz on the left, 660 Hz on the right, each at half
// amplitude, with a short fade-in so the first samples do not click.
const float TAU = 6.283185307179586;

vec2 mainSound(int samp, float time)
{
    float fade = min(1.0, time * 20.0);
    float left = 0.5 * sin(TAU * 440.0 * time);
    float right = 0.5 * sin(TAU * 660.0 * time);
    return vec2(left, right) * fade;
}
