// Flat shading (vertex.rs, `light_faces`): each triangle is lit once, at its centroid, with its
// face normal; every corner carries both, so the colour does not depend on which vertex
// provokes it.
in vec3 in_pos;
in vec3 in_nrm;   // the face normal, normalize(cross(b - a, c - a))
in vec3 in_lit;   // the centroid, (a + b + c) / 3
in vec3 in_tint;  // the face's tint, the mean of its vertex colours (white without them)
uniform mat4 MV, P;
uniform mat3 NM;  // the normal matrix: inverse transpose of MV's 3x3
uniform int TwoSided;
flat out vec3 vColor;
flat out vec3 vBack;
void main() {
    gl_Position = P * (MV * vec4(in_pos, 1.0));
    //> exercise flat: light the triangle once: at its centroid in_lit and with its face normal
    //>     in_nrm, both taken to eye space (MV for points, NM for normals), with shade(P, N, in_tint).
    //> vec3 p = vec3(0.0), n = vec3(0.0, 0.0, 1.0);
    vec3 p = (MV * vec4(in_lit, 1.0)).xyz;
    vec3 n = NM * in_nrm;
    //< exercise flat
    vColor = shade(p, n, in_tint);
    vBack = TwoSided != 0 ? shade(p, -n, in_tint) : vColor;   // two-sided: the back lit with -N
}
