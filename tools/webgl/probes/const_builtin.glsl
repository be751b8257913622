// constant expressions built from built-in calls (ES 3.00 allows them)
const float PI = acos(-1.0);
const vec3 L = normalize(vec3(1.0, 2.0, 3.0));
const float E = exp(1.0) + pow(2.0, 0.5) + length(vec2(3, 4));
void mainImage(out vec4 o, in vec2 u)
{
    o = vec4(L * PI / E, 1);
}
