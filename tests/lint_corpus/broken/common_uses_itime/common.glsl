// Common is compiled on its own with only iDate and iSampleRate: iTime is undeclared here.
float wave(float x)
{
    return sin(x + iTime);
}
