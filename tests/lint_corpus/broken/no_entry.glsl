// A pass without mainImage
vec3 palette(float t) { return vec3(t); }
