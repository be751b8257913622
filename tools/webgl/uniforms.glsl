// Every uniform the site sets, one per 16-pixel column band, as a value v in 0..1 written with
// 16 bits: red = high byte, green = low byte. Rendered here and in WebGL2 with the same
// non-default FrameInputs (compare.py), it shows both sides receive the same values.
vec2 enc(float v)
{
    v = clamp(v, 0.0, 1.0) * 255.0;
    return vec2(floor(v) / 255.0, fract(v));
}
void mainImage(out vec4 o, in vec2 u)
{
    int band = int(u.x) / 16;
    float v = 0.0;
    if (band == 0) v = iResolution.x / 1000.0;
    else if (band == 1) v = iResolution.y / 1000.0;
    else if (band == 2) v = iResolution.z * 0.5;
    else if (band == 3) v = iTime / 10.0;
    else if (band == 4) v = iTimeDelta * 10.0;
    else if (band == 5) v = iFrameRate / 100.0;
    else if (band == 6) v = float(iFrame) / 1000.0;
    else if (band == 7) v = iMouse.x / 400.0;
    else if (band == 8) v = iMouse.y / 400.0;
    else if (band == 9) v = 0.5 + iMouse.z / 800.0;
    else if (band == 10) v = 0.5 + iMouse.w / 800.0;
    else if (band == 11) v = iDate.x / 4000.0;
    else if (band == 12) v = iDate.y / 12.0;
    else if (band == 13) v = iDate.z / 31.0;
    else if (band == 14) v = iDate.w / 86400.0;
    else if (band == 15) v = iSampleRate / 100000.0;
    else if (band == 16) v = 0.5 + iChannelTime[int(u.y) & 3];
    else if (band == 17) v = 0.5 + iChannelResolution[int(u.y) & 3].x;
    else if (band == 18) v = 0.5 + float(iCh0.loaded) + iCh1.size.x;
    o = vec4(enc(v), float(band) / 20.0, 1);
}
