//! The one point light of the lecture: `La`, `Ld`, `Ls` and a position, in eye or world space.

use crate::color::Rgb;
use glam::{DMat4, Vec3};

/// The frame a light position is given in.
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

/// A point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Ambient intensity `La`.
    pub la: Rgb,
    /// Diffuse intensity `Ld`.
    pub ld: Rgb,
    /// Specular intensity `Ls`.
    pub ls: Rgb,
    /// Position, in `space`.
    pub position: Vec3,
    /// The frame of `position`.
    pub space: LightSpace,
}

impl Default for Light {
    /// The lecture's light: white `La`, `Ld`, `Ls`, at (10, 10, 0) in eye space.
    fn default() -> Self {
        Self {
            la: Vec3::ONE,
            ld: Vec3::ONE,
            ls: Vec3::ONE,
            position: Vec3::new(10.0, 10.0, 0.0),
            space: LightSpace::Eye,
        }
    }
}

impl Light {
    /// The position in eye space, given the camera's `view_from_world`.
    #[must_use]
    pub fn position_in_view(&self, view_from_world: &DMat4) -> Vec3 {
        match self.space {
            LightSpace::Eye => self.position,
            LightSpace::World => view_from_world.transform_point3(self.position.as_dvec3()).as_vec3(),
        }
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

    /// The same light with its position moved to eye space, as [`crate::shading::illuminate`] wants it.
    #[must_use]
    pub fn in_view(&self, view_from_world: &DMat4) -> Self {
        Self { position: self.position_in_view(view_from_world), space: LightSpace::Eye, ..*self }
    }
}

/// Which of the three terms of the Phong model to show (the lecture's slides show each alone).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Terms {
    /// `La Ka`.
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
    pub fn parse(list: &str) -> Result<Self, String> {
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
