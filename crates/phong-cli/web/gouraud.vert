// Gouraud shading (vertex.rs, `light_vertices`): each vertex lit with its own normal; the
// colours are interpolated across the triangle.
in vec3 in_pos;
in vec3 in_nrm;
in vec3 in_tint;   // the vertex colour (white without one)
uniform mat4 MV, P;
uniform mat3 NM;
uniform int TwoSided;
out vec3 vColor;
out vec3 vBack;
void main() {
    vec4 eye = MV * vec4(in_pos, 1.0);
    gl_Position = P * eye;
    vColor = shade(eye.xyz, NM * in_nrm, in_tint);
    vBack = TwoSided != 0 ? shade(eye.xyz, -(NM * in_nrm), in_tint) : vColor;
}
