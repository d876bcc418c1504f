// Phong shading: the vertex stage only places the vertex and hands on its eye-space
// position and normal (fragment.rs, `PhongPlanes`), interpolated for each pixel.
in vec3 in_pos;
in vec3 in_nrm;
in vec3 in_tint;   // the vertex colour (white without one)
uniform mat4 MV, P;
uniform mat3 NM;
out vec3 vPos;
out vec3 vNrm;
out vec3 vTint;
void main() {
    vec4 eye = MV * vec4(in_pos, 1.0);
    gl_Position = P * eye;
    vPos = eye.xyz;
    vNrm = NM * in_nrm;
    vTint = in_tint;
}
