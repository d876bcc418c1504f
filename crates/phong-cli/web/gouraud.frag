// Gouraud shading's fragment stage: the interpolated colour (the back's, with two-sided lighting), encoded.
in vec3 vColor;
in vec3 vBack;
uniform int Srgb;
out vec4 fragColor;
vec3 encode(vec3 c) {
    if (Srgb == 0) return c;
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
    fragColor = vec4(encode(gl_FrontFacing ? vColor : vBack), 1.0);
}
