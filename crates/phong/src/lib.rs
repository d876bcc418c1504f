#![doc = include_str!("../../../README.md")]
//!
//! # Conventions
//!
//! Right-handed, Y up, column vectors; transforms are named destination-from-source
//! (`view_from_world`). Eye space has the camera at the origin looking down -Z; front faces
//! are counter-clockwise. Pixel centres are at `(x + 0.5, y + 0.5)`, row 0 at the top; edge
//! pixels follow the top-left rule. Colours are linear and written as `round(255 c)`.
//! `docs/model.md` is the definition of every image.

pub mod camera;
pub mod color;
pub mod error;
#[cfg(feature = "figures")]
pub mod figure;
mod frame;
pub mod input;
pub mod light;
pub mod material;
pub mod mesh;
mod options;
mod output;
mod overrides;
mod pool;
pub mod probe;
mod raster;
mod render;
mod resolve;
pub mod scene;
#[cfg(feature = "scene-files")]
mod scene_file;
pub mod shading;
#[doc(hidden)]
pub mod stages;
pub mod texture;

pub use camera::Camera;
pub use color::Encoding;
pub use error::{Error, Result};
pub use light::{Light, LightKind, LightSpace, Spot, Terms, Viewer};
pub use material::Material;
pub use mesh::Mesh;
pub use options::{
    RenderOptions, DEFAULT_MAX_BIN_ENTRIES, DEFAULT_MAX_FILL, DEFAULT_MAX_IMAGE_BYTES, MAX_AA, MAX_SIZE,
};
pub use output::{remove_unfinished_files, write_atomically, Image, Sequence};
pub use overrides::{CameraOverrides, MaterialOverrides, Overrides};
pub use raster::Cull;
pub use render::{render, FrameStats, Renderer};
pub use scene::{Object, Scene};
pub use shading::{ShadingModel, SpecularModel};
pub use texture::Texture;

/// The tests' pseudo-random numbers: xorshift64, the same sequence for a seed on every run.
#[cfg(test)]
pub(crate) fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}
