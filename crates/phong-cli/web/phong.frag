// Phong shading (fragment.rs, `shade_phong`): each pixel lit with the interpolated position
// and the interpolated normal, renormalised by shade().
in vec3 vPos;
in vec3 vNrm;
in vec3 vTint;
uniform int Srgb;
uniform int TwoSided;
out vec4 fragColor;
vec3 encode(vec3 c) {
    if (Srgb == 0) return c;
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
    vec3 n = TwoSided != 0 && !gl_FrontFacing ? -vNrm : vNrm;   // two-sided: the back with -N
    //> exercise phong-shading: light this pixel: shade() at the interpolated eye-space
    //>     position vPos with the interpolated normal n and the interpolated tint vTint.
    //> vec3 c = vec3(0.0);
    vec3 c = shade(vPos, n, vTint);
    //< exercise phong-shading
    fragColor = vec4(encode(c), 1.0);
}
