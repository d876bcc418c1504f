// The Phong illumination model in eye space, the camera at the origin: line for line
// phong's `illuminate` (crates/phong/src/shading/illumination.rs), docs/model.md's
// "Several lights". Each line names what it follows there.
#define MAXL 16
uniform int NumLights;
uniform vec4 LightPos[MAXL];      // eye space; w = 0: a directional light, xyz towards it
uniform vec3 La[MAXL], Ld[MAXL], Ls[MAXL];
uniform vec3 Attenuation[MAXL];   // kc, kl, kq (Light::attenuation)
uniform vec4 SpotCone[MAXL];      // xyz: the axis (eye space), w: cos(cutoff); w < -1: no spot
uniform float SpotExponent[MAXL];
uniform vec3 GlobalAmbient;       // Ga
uniform int InfiniteViewer;       // Viewer::Infinite
uniform int Blinn;                // SpecularModel::Blinn: (N.H)^s, else (R.V)^s
uniform vec3 MaterialKa, MaterialKd, Ks, Ke;
uniform float Shininess;

// x^e with 0^0 = 1, as Rust's powf.
float powz(float x, float e) { return e == 0.0 ? 1.0 : pow(x, e); }

// T: the vertex colour that tints Ka and Kd (Material::tinted), white where there is none.
vec3 shade(vec3 P, vec3 N, vec3 T) {
    vec3 Ka = MaterialKa * T, Kd = MaterialKd * T;            // Material::tinted
    N = normalize(N);                                         // normal_and_viewer
    vec3 V = InfiniteViewer != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-P);
    vec3 color = Ke + Ka * GlobalAmbient;                     // Ke + Ka Ga
    for (int i = 0; i < NumLights; i++) {                     // light_terms, light by light
        vec3 L;
        float att = 1.0;
        if (LightPos[i].w == 0.0) {
            L = normalize(LightPos[i].xyz);                   // LightKind::Directional
        } else {
            vec3 d = LightPos[i].xyz - P;                     // L = normalize(Light.Position - P)
            float dist = length(d);
            L = d / dist;
            att = 1.0 / (Attenuation[i].x + Attenuation[i].y * dist + Attenuation[i].z * dist * dist);
        }
        float spot = 1.0;
        if (SpotCone[i].w >= -1.0) {                          // light.spot
            float c = dot(-L, SpotCone[i].xyz);
            spot = c >= SpotCone[i].w ? powz(max(c, 0.0), SpotExponent[i]) : 0.0;
        }
        float NdotL = dot(N, L);
        //> exercise phong-model: the lecture's three terms, for light i (La[i], Ld[i], Ls[i]).
        //>     Ambient La Ka; diffuse Kd Ld max(N.L, 0); specular Ks Ls max(R.V, 0)^Shininess
        //>     where N.L > 0, with R = reflect(-L, N) (or, where Blinn != 0, N.H with H = normalize(L + V)).
        //> vec3 ambient = vec3(0.0), diffuse = vec3(0.0), specular = vec3(0.0);
        vec3 ambient = La[i] * Ka;                            // Ia = La * Ka
        vec3 diffuse = Kd * Ld[i] * max(NdotL, 0.0);          // Id = Kd * Ld * (L.N)
        vec3 specular = vec3(0.0);
        if (NdotL > 0.0) {                                    // none below the horizon
            float c;
            if (Blinn != 0) {
                //> exercise half-vector: the lecture's "version for the poor": c = N.H, with
                //>     H = normalize(L + V) (and no highlight where L + V is zero).
                //> c = 0.0;
                vec3 H = L + V;                               // H = L + V, normalised
                c = dot(H, H) > 0.0 ? dot(N, normalize(H)) : 0.0;
                //< exercise half-vector
            } else {
                c = dot(reflect(-L, N), V);                   // R = reflect(-L, N): R.V
            }
            specular = Ks * Ls[i] * powz(max(c, 0.0), Shininess); // Is = Ks * Ls * (R.V)^s
        }
        //< exercise phong-model
        color += att * spot * ((ambient + diffuse) + specular); // LightTerms::sum
    }
    return clamp(color, 0.0, 1.0);
}
