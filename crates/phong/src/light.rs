//! Lights: the lecture's one point light and OpenGL's fixed-function kinds beyond it
//! (docs/model.md, "Several lights"): point or directional, in eye or world space, with their
//! own `La`, `Ld`, `Ls`, distance attenuation and an optional spot cone.

use crate::color::Rgb;
use crate::error::{Error, Result};
use glam::{DMat3, DMat4, Vec3};

/// The frame a light's position or direction is given in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum LightSpace {
    /// Eye space: the light moves with the camera (the lecture's and docs/model.md's default).
    #[default]
    Eye,
    /// World space: the light stays put while the camera moves.
    World,
}

/// Where a light's rays come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A point light at `position` (homogeneous `w = 1`): `L = normalize(position - P)`.
    Point {
        /// Its position.
        position: Vec3,
    },
    /// A light at infinity (`w = 0`): `L` is `direction`, normalised, the same at every point.
    Directional {
        /// The direction towards the light (any length > 0).
        direction: Vec3,
    },
}

/// A spot cone (GL's `GL_SPOT_*`): no light outside `cutoff_deg` of `direction`, and inside it
/// `cos^exponent` of the angle from the axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    /// The cone's axis, from the light outwards (any length > 0), in the light's space.
    pub direction: Vec3,
    /// The half angle of the cone in degrees, 0 to 90.
    pub cutoff_deg: f32,
    /// The fall-off exponent, at least 0 (0: even light over the cone).
    pub exponent: f32,
}

/// One light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Point or directional, with its position or direction.
    pub kind: LightKind,
    /// The frame of the position or direction (and of the spot's axis).
    pub space: LightSpace,
    /// Ambient intensity `La`.
    pub la: Rgb,
    /// Diffuse intensity `Ld`.
    pub ld: Rgb,
    /// Specular intensity `Ls`.
    pub ls: Rgb,
    /// `(kc, kl, kq)`: a point light's intensities are divided by `kc + kl d + kq d^2` at
    /// distance `d`. `(1, 0, 0)`, no attenuation, by default; directional lights ignore it.
    pub attenuation: Vec3,
    /// A spot cone, or none (light in every direction).
    pub spot: Option<Spot>,
}

/// The lecture's light position, (10, 10, 0) in eye space.
pub const LECTURE_LIGHT: Vec3 = Vec3::new(10.0, 10.0, 0.0);

/// The most lights a scene may have. Not OpenGL's 8: a frame's time grows by one lighting of
/// every pixel per light, and this keeps a hostile scene file's frame within minutes.
pub const MAX_LIGHTS: usize = 256;

impl Default for Light {
    /// The lecture's light: white `La`, `Ld`, `Ls`, a point at (10, 10, 0) in eye space.
    fn default() -> Self {
        Self::point(LECTURE_LIGHT)
    }
}

impl Light {
    /// A white point light at `position`, in eye space, with no attenuation or spot.
    #[must_use]
    pub fn point(position: Vec3) -> Self {
        Self {
            kind: LightKind::Point { position },
            space: LightSpace::Eye,
            la: Vec3::ONE,
            ld: Vec3::ONE,
            ls: Vec3::ONE,
            attenuation: Vec3::X,
            spot: None,
        }
    }

    /// A white directional light shining from `direction` (towards the light), in eye space.
    #[must_use]
    pub fn directional(direction: Vec3) -> Self {
        Self { kind: LightKind::Directional { direction }, ..Self::point(Vec3::ZERO) }
    }

    /// The same light in `space`.
    #[must_use]
    pub fn in_space(self, space: LightSpace) -> Self {
        Self { space, ..self }
    }

    /// The position of a point light, or the direction of a directional one: the vector its
    /// kind carries.
    #[must_use]
    pub fn vector(&self) -> Vec3 {
        match self.kind {
            LightKind::Point { position } => position,
            LightKind::Directional { direction } => direction,
        }
    }

    /// The same light with its kind's vector replaced (a point's position, a direction).
    #[must_use]
    pub fn with_vector(self, v: Vec3) -> Self {
        let kind = match self.kind {
            LightKind::Point { .. } => LightKind::Point { position: v },
            LightKind::Directional { .. } => LightKind::Directional { direction: v },
        };
        Self { kind, ..self }
    }

    /// The position of a point light in eye space, given the camera's `view_from_world`
    /// (a directional light has none).
    #[must_use]
    pub fn position_in_view(&self, view_from_world: &DMat4) -> Option<Vec3> {
        match self.kind {
            LightKind::Point { position } => Some(match self.space {
                LightSpace::Eye => position,
                LightSpace::World => view_from_world.transform_point3(position.as_dvec3()).as_vec3(),
            }),
            LightKind::Directional { .. } => None,
        }
    }

    /// The same light with its position, direction and spot axis moved to eye space:
    /// positions through `view_from_world`, directions through its 3x3, in f64 and rounded
    /// once (as the references upload them).
    #[must_use]
    pub fn in_view(&self, view_from_world: &DMat4) -> Self {
        let direction = |d: Vec3| match self.space {
            LightSpace::Eye => d,
            LightSpace::World => (DMat3::from_mat4(*view_from_world) * d.as_dvec3()).as_vec3(),
        };
        let kind = match self.kind {
            LightKind::Point { .. } => {
                LightKind::Point { position: self.position_in_view(view_from_world).expect("a point light") }
            }
            LightKind::Directional { direction: d } => LightKind::Directional { direction: direction(d) },
        };
        let spot = self.spot.map(|s| Spot { direction: direction(s.direction), ..s });
        Self { kind, space: LightSpace::Eye, spot, ..*self }
    }

    /// The same light showing only some of the lecture's three terms: the intensity of each
    /// term left out is zero (`La = 0` removes `La Ka`, and so on), which is exactly the sum
    /// with that term dropped.
    #[must_use]
    pub fn with_terms(&self, terms: Terms) -> Self {
        let keep = |on: bool, v: Rgb| if on { v } else { Vec3::ZERO };
        Self {
            la: keep(terms.ambient, self.la),
            ld: keep(terms.diffuse, self.ld),
            ls: keep(terms.specular, self.ls),
            ..*self
        }
    }

    /// Whether this is the lecture's kind of light: a point with no attenuation and no spot
    /// (any position, space and intensities).
    #[must_use]
    pub fn is_plain_point(&self) -> bool {
        matches!(self.kind, LightKind::Point { .. }) && self.attenuation == Vec3::X && self.spot.is_none()
    }

    /// Checks that every number is finite, the intensities and attenuation are not negative,
    /// the attenuation is not zero, a direction is not zero, and a spot's cutoff is 0 to 90
    /// degrees with an exponent of at least 0 (GL's ranges, less its cap of 128 on exponents).
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the light (`what`) and the field.
    pub fn validate(&self, what: &str) -> Result<()> {
        let bad = |field: &str, msg: String| Err(Error::invalid(what, format!("{field} {msg}")));
        let v = self.vector();
        if !v.is_finite() {
            return bad("position", format!("{v} is not finite"));
        }
        if matches!(self.kind, LightKind::Directional { .. }) && v == Vec3::ZERO {
            return bad("direction", "is zero: it must point towards the light".into());
        }
        for (field, c) in [("la", self.la), ("ld", self.ld), ("ls", self.ls), ("attenuation", self.attenuation)] {
            if !c.is_finite() || c.min_element() < 0.0 {
                return bad(field, format!("{c} is not finite and at least 0"));
            }
        }
        if self.attenuation == Vec3::ZERO {
            return bad("attenuation", "is 0,0,0: the light would be infinite".into());
        }
        if let Some(s) = self.spot {
            if !s.direction.is_finite() || s.direction == Vec3::ZERO {
                return bad("spot direction", format!("{} is not a finite, non-zero vector", s.direction));
            }
            if !(0.0..=90.0).contains(&s.cutoff_deg) {
                return bad("spot cutoff", format!("{} is not from 0 to 90 degrees (or 180: no spot)", s.cutoff_deg));
            }
            if !s.exponent.is_finite() || s.exponent < 0.0 {
                return bad("spot exponent", format!("{} is not a finite number >= 0", s.exponent));
            }
        }
        Ok(())
    }
}

/// Where the viewer stands for the specular term (GL's `GL_LIGHT_MODEL_LOCAL_VIEWER`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Viewer {
    /// At the camera: `V = normalize(-P)` (the lecture's and the default).
    #[default]
    Local,
    /// At infinity down +Z: `V = (0, 0, 1)` everywhere (GL's default).
    Infinite,
}

/// Which of the three terms of the Phong model to show (the lecture's slides show each alone).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Terms {
    /// `La Ka` (and the global ambient `Ga Ka`).
    pub ambient: bool,
    /// `Kd Ld (L.N)`.
    pub diffuse: bool,
    /// `Ks Ls (R.V)^s` or `(N.H)^s`.
    pub specular: bool,
}

impl Default for Terms {
    /// All three.
    fn default() -> Self {
        Self::ALL
    }
}

impl Terms {
    /// All three terms: the full model.
    pub const ALL: Self = Self { ambient: true, diffuse: true, specular: true };

    /// Parses a comma-separated list of `ambient`, `diffuse`, `specular` (or `all`, or `none`),
    /// in English or Spanish (`ambiente`, `difusa`, `especular`, `todos`, `ninguno`), any case.
    ///
    /// # Errors
    /// A message naming the word that is none of these.
    pub fn parse(list: &str) -> std::result::Result<Self, String> {
        let mut t = Self { ambient: false, diffuse: false, specular: false };
        for word in list.split(',').map(|w| w.trim().to_lowercase()) {
            match word.as_str() {
                "ambient" | "ambiente" | "a" => t.ambient = true,
                "diffuse" | "difusa" | "difuso" | "d" => t.diffuse = true,
                "specular" | "especular" | "s" => t.specular = true,
                "all" | "todos" | "todas" => t = Self::ALL,
                "none" | "ninguno" => {}
                _ => return Err(format!("'{word}' is not a term: use ambient, diffuse, specular, all or none")),
            }
        }
        Ok(t)
    }
}
