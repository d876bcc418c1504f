//! Shading: the illumination model (what colour a point gets) and the shading models (where
//! it is evaluated). Two enums keep "Phong" unambiguous: [`SpecularModel::Phong`] is the
//! `R.V` term of the illumination model, [`ShadingModel::Phong`] is per-pixel evaluation.

pub(crate) mod faces;
pub(crate) mod fragment;
mod illumination;
pub(crate) mod vertex;

pub use illumination::{explain, illuminate, Explanation, Illumination, LightTerms};
pub use vertex::normal_matrix;

/// Which specular term the illumination model uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SpecularModel {
    /// Phong's `(R.V)^s` with `R = reflect(-L, N)`.
    #[default]
    Phong,
    /// The lecture's "versión para pobres", Blinn's half vector: `(N.H)^s`, `H = normalize(L + V)`.
    Blinn,
}

/// Where the illumination model is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ShadingModel {
    /// Once per triangle, at its centroid, with its face normal.
    Flat,
    /// At each vertex with its normal; colours interpolated across the triangle.
    Gouraud,
    /// At each pixel, with the interpolated, renormalised normal.
    #[default]
    Phong,
}
