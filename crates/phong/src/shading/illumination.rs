//! The Phong illumination model, in eye space, as one pure function (MODEL.md, and the
//! lecture's slides "Luz ambiente", "Reflexión difusa", "Reflexión especular").
//!
//! Symbols: `p` surface point, `n` unit normal, `l` unit vector to the light, `v` unit vector
//! to the viewer (the camera sits at the origin), `r` the mirror direction of `l`, `h` the half
//! vector, `s` the shininess exponent.

use super::SpecularModel;
use crate::color::Rgb;
use crate::light::Light;
use crate::material::Material;
use glam::Vec3;

/// The colour of eye-space point `p` with normal `n` (any length > 0; it is normalised here),
/// lit by `light` whose position is in eye space, clamped to `[0, 1]` per channel.
#[must_use]
#[inline]
pub fn illuminate(p: Vec3, n: Vec3, light: &Light, material: &Material, specular: SpecularModel) -> Rgb {
    let n = n.normalize_or_zero();
    let l = (light.position - p).normalize_or_zero(); // L = normalize(Light.Position - P)
    let v = (-p).normalize_or_zero(); // V = normalize(-P): local viewer at the origin
    let n_dot_l = n.dot(l);

    let ambient = light.la * material.ka; // Ia = La * Ka
    let diffuse = material.kd * light.ld * n_dot_l.max(0.0); // Id = Kd * Ld * (L.N)
    let mut color = ambient + diffuse;
    if n_dot_l > 0.0 {
        // Is = Ks * Ls * (R.V)^s, or (N.H)^s with the half vector; none below the horizon.
        let cos = match specular {
            SpecularModel::Phong => (2.0 * n_dot_l * n - l).dot(v), // R = reflect(-L, N)
            SpecularModel::Blinn => {
                let h = l + v; // the lecture's H = L + V, normalised; zero length: no highlight
                if h.length_squared() > 0.0 {
                    n.dot(h.normalize())
                } else {
                    0.0
                }
            }
        };
        color += material.ks * light.ls * cos.max(0.0).powf(material.shininess);
    }
    color.clamp(Vec3::ZERO, Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(ka: f32, kd: f32, ks: f32, s: f32) -> Material {
        Material { ka: Vec3::splat(ka), kd: Vec3::splat(kd), ks: Vec3::splat(ks), shininess: s }
    }

    fn light_at(position: Vec3) -> Light {
        Light { position, ..Light::default() }
    }

    /// A plane facing the camera, the light straight behind the camera: N.L = 1, and the
    /// mirror direction points back at the eye, so R.V = N.H = 1.
    #[test]
    fn head_on_light_gives_ambient_plus_diffuse_plus_specular() {
        let p = Vec3::new(0.0, 0.0, -3.0);
        let light = light_at(Vec3::ZERO);
        let m = mat(0.1, 0.5, 0.3, 20.0);
        for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
            let c = illuminate(p, Vec3::Z, &light, &m, spec);
            assert!((c - Vec3::splat(0.1 + 0.5 + 0.3)).abs().max_element() < 1e-6, "{c}");
        }
        // Without specular reflectance the plane gets exactly Ka La + Kd Ld.
        let c = illuminate(p, Vec3::Z, &light, &mat(0.0, 0.75, 0.0, 1.0), SpecularModel::Phong);
        assert_eq!(c, Vec3::splat(0.75));
    }

    /// Light at 60 degrees from the normal: diffuse is Kd * cos 60 = Kd / 2.
    #[test]
    fn diffuse_follows_lamberts_cosine() {
        let p = Vec3::ZERO + Vec3::new(0.0, 0.0, -1.0);
        let dir = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
        let light = light_at(p + 1000.0 * dir);
        let c = illuminate(p, Vec3::Z, &light, &mat(0.0, 0.8, 0.0, 1.0), SpecularModel::Phong);
        assert!((c.x - 0.4).abs() < 1e-4, "{c}");
    }

    /// A light below the surface's horizon: no diffuse and no specular, however the viewer
    /// stands (here exactly on the mirror direction of the light).
    #[test]
    fn nothing_but_ambient_below_the_horizon() {
        let p = Vec3::new(0.0, 0.0, -2.0);
        let n = Vec3::Z;
        let light = light_at(p + Vec3::new(1.0, 0.0, -0.01)); // just under the plane
        let m = mat(0.2, 0.7, 1.0, 1.0);
        for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
            assert_eq!(illuminate(p, n, &light, &m, spec), Vec3::splat(0.2));
        }
    }

    /// For a viewer on the normal, Phong's highlight peaks where the light is on the normal too
    /// (R = V), and Blinn's at the same place (H = N). Off-peak, with the light at angle θ from
    /// the normal and the viewer on it: R.V = cos θ, N.H = cos(θ/2).
    #[test]
    fn phong_and_blinn_highlights_peak_and_fall_off_as_closed_forms_say() {
        let p = Vec3::new(0.0, 0.0, -1000.0); // far away: directions barely change over the test
        let n = Vec3::Z;
        let s = 8.0;
        let m = mat(0.0, 0.0, 1.0, s);
        let at = |theta: f32| {
            let dir = Vec3::new(theta.sin(), 0.0, theta.cos());
            light_at(p + 1.0e6 * dir)
        };
        for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
            let peak = illuminate(p, n, &at(0.0), &m, spec).x;
            assert!((peak - 1.0).abs() < 1e-5);
            assert!(illuminate(p, n, &at(0.2), &m, spec).x < peak);
        }
        let theta = 0.5f32;
        let phong = illuminate(p, n, &at(theta), &m, SpecularModel::Phong).x;
        let blinn = illuminate(p, n, &at(theta), &m, SpecularModel::Blinn).x;
        assert!((phong - theta.cos().powf(s)).abs() < 1e-3, "{phong}");
        assert!((blinn - (theta / 2.0).cos().powf(s)).abs() < 1e-3, "{blinn}");
        assert!(blinn > phong, "the half-vector highlight is wider for the same exponent");
    }

    /// With exponent 0 the highlight is Ks Ls wherever N.L > 0, even when R.V <= 0
    /// (MODEL.md takes pow(0, 0) as 1).
    #[test]
    fn zero_exponent_is_a_flat_highlight() {
        let p = Vec3::new(0.0, 0.0, -1.0);
        let light = light_at(p + Vec3::new(1.0, 0.0, 0.001)); // grazing
        let c = illuminate(p, Vec3::Z, &light, &mat(0.0, 0.0, 0.5, 0.0), SpecularModel::Phong);
        assert!((c.x - 0.5).abs() < 1e-6);
    }

    #[test]
    fn channels_are_independent_and_clamped() {
        let m = Material { ka: Vec3::new(1.0, 0.0, 0.5), kd: Vec3::new(1.0, 0.0, 0.0), ks: Vec3::ZERO, shininess: 1.0 };
        let c = illuminate(Vec3::new(0.0, 0.0, -1.0), Vec3::Z, &light_at(Vec3::ZERO), &m, SpecularModel::Phong);
        assert_eq!(c, Vec3::new(1.0, 0.0, 0.5));
    }
}
