// Gouraud shading (vertex.rs, `light_vertices`): each vertex lit with its own normal; the
// colours are interpolated across the triangle.
in vec3 in_pos;
in vec3 in_nrm;
uniform mat4 MV, P;
uniform mat3 NM;
uniform int TwoSided;
out vec3 vColor;
out vec3 vBack;
void main() {
    vec4 eye = MV * vec4(in_pos, 1.0);
    gl_Position = P * eye;
    vColor = shade(eye.xyz, NM * in_nrm);
    vBack = TwoSided != 0 ? shade(eye.xyz, -(NM * in_nrm)) : vColor;
}
