//! The camera: `lookAt` and `gluPerspective`, as docs/model.md defines them (right-handed, Y up,
//! column vectors, looking down -Z in eye space, depth mapped to [-1, 1] in NDC).

use crate::error::{Error, Result};
use glam::{DMat4, DVec4, Vec3};

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where the camera is, in world space.
    pub eye: Vec3,
    /// The point it looks at.
    pub target: Vec3,
    /// Which way is up (need not be orthogonal to the view direction, only not parallel to it).
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f32,
    /// Distance to the near plane, > 0.
    pub near: f32,
    /// Distance to the far plane, > near.
    pub far: f32,
}

impl Default for Camera {
    /// docs/model.md's default: eye (0, 0, 3), target origin, up +Y, fovy 45, near 0.1, far 100.
    fn default() -> Self {
        Self { eye: Vec3::new(0.0, 0.0, 3.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 45.0, near: 0.1, far: 100.0 }
    }
}

impl Camera {
    /// Checks that the camera defines a view: finite values, eye != target, up not along the
    /// view direction, 0 < fov < 180, 0 < near < far.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the offending field.
    pub fn validate(&self) -> Result<()> {
        for (what, v) in [("eye", self.eye), ("target", self.target), ("up", self.up)] {
            if !v.is_finite() {
                return Err(Error::invalid(what, format!("{v} is not finite")));
            }
        }
        // In f64: in f32 the squares of a distance of 1e38 overflow, and a view direction
        // that is plainly not along up came out as the zero vector, "parallel" to it.
        let forward = self.target.as_dvec3() - self.eye.as_dvec3();
        if forward.length_squared() < 1e-20 {
            return Err(Error::invalid("eye", "the eye is at the target: there is no view direction"));
        }
        let up = self.up.as_dvec3();
        if forward.normalize().cross(up.normalize_or_zero()).length() < 1e-6 {
            return Err(Error::invalid(
                "up",
                format!("{} is parallel to the view direction {}: pick another up vector", self.up, forward),
            ));
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) {
            return Err(Error::invalid("fov", format!("{} is not in (0, 180) degrees", self.fov_y_deg)));
        }
        if !(self.near > 0.0 && self.near.is_finite()) {
            return Err(Error::invalid("near", format!("{} is not a finite distance > 0", self.near)));
        }
        if !(self.far > self.near && self.far.is_finite()) {
            return Err(Error::invalid("far", format!("{} is not finite and beyond near ({})", self.far, self.near)));
        }
        Ok(())
    }

    /// `lookAt(eye, target, up)`, in f64 (the renderer rounds the composed matrices to f32
    /// once, as the references do when they upload uniforms).
    #[must_use]
    pub fn view_from_world(&self) -> DMat4 {
        let (eye, target, up) = (self.eye.as_dvec3(), self.target.as_dvec3(), self.up.as_dvec3());
        let f = (target - eye).normalize(); // forward
        let s = f.cross(up).normalize(); // side (+X of the eye)
        let u = s.cross(f); // true up (+Y of the eye)
                            // Rows s, u, -f; translation -R * eye. glam's constructors take columns.
        DMat4::from_cols(
            DVec4::new(s.x, u.x, -f.x, 0.0),
            DVec4::new(s.y, u.y, -f.y, 0.0),
            DVec4::new(s.z, u.z, -f.z, 0.0),
            DVec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
        )
    }

    /// `gluPerspective(fovy, aspect, near, far)`; `aspect` is width / height.
    #[must_use]
    pub fn clip_from_view(&self, aspect: f64) -> DMat4 {
        let (n, fa) = (f64::from(self.near), f64::from(self.far));
        let f = 1.0 / (f64::from(self.fov_y_deg).to_radians() / 2.0).tan();
        DMat4::from_cols(
            DVec4::new(f / aspect, 0.0, 0.0, 0.0),
            DVec4::new(0.0, f, 0.0, 0.0),
            DVec4::new(0.0, 0.0, (fa + n) / (n - fa), -1.0),
            DVec4::new(0.0, 0.0, 2.0 * fa * n / (n - fa), 0.0),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn default_view_puts_the_origin_three_units_ahead() {
        let v = Camera::default().view_from_world();
        assert!((v.transform_point3(DVec3::ZERO) - DVec3::new(0.0, 0.0, -3.0)).length() < 1e-12);
        // An oblique camera: the target lands on the -Z axis at the right distance.
        let c = Camera { eye: Vec3::new(1.0, 2.0, 3.0), target: Vec3::new(-1.0, 0.5, 0.0), ..Camera::default() };
        let t = c.view_from_world().transform_point3(c.target.as_dvec3());
        let d = (c.eye - c.target).length() as f64;
        assert!((t - DVec3::new(0.0, 0.0, -d)).length() < 1e-6, "{t}");
    }

    #[test]
    fn perspective_maps_near_and_far_to_minus_one_and_one() {
        let c = Camera::default();
        let p = c.clip_from_view(1.0);
        let ndc = |z: f32| p.project_point3(DVec3::new(0.0, 0.0, -f64::from(z))).z;
        assert!((ndc(c.near) + 1.0).abs() < 1e-9);
        assert!((ndc(c.far) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn looking_along_up_is_an_error() {
        let c = Camera { eye: Vec3::new(0.0, 5.0, 0.0), ..Camera::default() };
        assert!(c.validate().unwrap_err().to_string().contains("parallel"));
    }
}
