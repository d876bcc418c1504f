//! The rasteriser: from clip-space triangles to a per-tile visibility buffer.
//!
//! Stages, one file each, in the order they run:
//! `clip` (near/far and guard-band planes, in homogeneous space) -> `setup` (snap to fixed
//! point, edge functions, the top-left rule) -> `bin` (which 64x64 tiles each triangle
//! touches) -> `rasterize` (per tile: coverage, depth test LESS, nearest triangle per pixel,
//! and for Gouraud its colour there, painted as the test passes). Lighting happens after, once
//! per visible pixel (`crate::shading`).
//!
//! Conventions (docs/model.md): pixel centres at `(x + 0.5, y + 0.5)`, row 0 at the top (NDC
//! y = +1), window depth `z_ndc / 2 + 1/2` against a buffer cleared to 1 (the far plane).

mod bin;
mod clip;
mod rasterize;
mod setup;

pub(crate) use bin::{Bins, PASS_ENTRIES};

#[cfg(test)]
pub(crate) use rasterize::by_id;
pub(crate) use rasterize::{rasterize_tile, ColorPlanes, Visibility, EMPTY, LANE, NO_PAINT};
pub(crate) use setup::{setup_triangles, Barycentrics, Plane, Planes, Setup, Setups, Viewport, MAX_TRIANGLES, NO_WALK};

/// Which faces to skip. A front face is counter-clockwise in normalised device coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Cull {
    /// Draw both sides (docs/model.md's default).
    #[default]
    None,
    /// Skip faces seen from behind.
    Back,
    /// Skip faces seen from the front.
    Front,
}

/// Bits of sub-pixel precision of snapped vertex positions (as llvmpipe's `FIXED_ORDER`).
pub(crate) const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed point.
pub(crate) const ONE: i64 = 1 << SUBPIXEL_BITS;
/// Tile edge in pixels: a tile's visibility buffer (64 x 64 x 16 bytes = 64 KiB) stays in L2.
pub(crate) const TILE: usize = 64;

#[cfg(test)]
mod tests;
