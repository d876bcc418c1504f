//! How to draw a scene: the image size, the lecture's choices (shading, specular, culling),
//! anti-aliasing, the output encoding and the budgets that bound a frame's time and memory.
//! Checked once per frame, before any stage runs.

use crate::color::Encoding;
use crate::error::{Error, Result};
use crate::raster::Cull;
use crate::shading::{ShadingModel, SpecularModel};

/// The largest width or height accepted.
pub const MAX_SIZE: u32 = 16384;

/// How to draw a scene: image size and the choices of the lecture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Width in pixels, 1 to [`MAX_SIZE`].
    pub width: u32,
    /// Height in pixels, 1 to [`MAX_SIZE`].
    pub height: u32,
    /// Where the illumination is evaluated.
    pub shading: ShadingModel,
    /// Which specular term.
    pub specular: SpecularModel,
    /// Which faces to skip.
    pub cull: Cull,
    /// Anti-aliasing: samples per pixel, on a square grid (1, 4, 9, ... 64; 1 is off, as
    /// docs/model.md). Supersampling: the scene is rendered `sqrt(aa)` times wider and higher, and
    /// each pixel is the mean of its block of samples, so edges, highlights and small
    /// triangles are all smoothed, at `aa` times the cost.
    pub aa: u32,
    /// How colours become 8 bits: linear as docs/model.md says, or sRGB for display.
    pub encoding: Encoding,
    /// The most bytes the frame's pictures may take (the image, and with anti-aliasing the
    /// supersampled one): checked before they are allocated.
    pub max_image_bytes: u64,
    /// The most tile-bin entries (one per triangle per 64 x 64 tile its bounds touch) a
    /// frame may have: the time a frame can take grows with them (20k triangles that each
    /// cover a 2048 x 2048 image are 20M entries and 11 s). Binning memory does not: a frame
    /// of many entries is binned and drawn in passes.
    pub max_bin_entries: u64,
    /// The most pixels the triangles' bounds may cover, summed over the frame's triangles:
    /// what bounds the time of overdraw (100k copies of one triangle, 8 s at 512 x 512 on
    /// this project's 2-core machine, were 10^10 pixels). A mesh of any size seen whole
    /// covers the image a few times over.
    pub max_fill: u64,
}

/// [`RenderOptions::max_fill`] by default: 16384 x 16384 sixteen times over, some seconds
/// of drawing at worst.
pub const DEFAULT_MAX_FILL: u64 = 1 << 32;

/// [`RenderOptions::max_image_bytes`] by default: every size up to [`MAX_SIZE`] square, and
/// anti-aliasing up to 8192 x 8192 with 4 samples.
pub const DEFAULT_MAX_IMAGE_BYTES: u64 = 1 << 30;

/// [`RenderOptions::max_bin_entries`] by default: half a minute of drawing at worst on this
/// project's 2-core machine (20M entries of full-tile triangles took 11 s), and 5 times what
/// a 10M-triangle mesh at 1080p needs.
pub const DEFAULT_MAX_BIN_ENTRIES: u64 = 1 << 26;

impl Default for RenderOptions {
    /// 512 x 512, Phong shading, Phong specular, no culling, no anti-aliasing, linear output.
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            shading: ShadingModel::Phong,
            specular: SpecularModel::Phong,
            cull: Cull::None,
            aa: 1,
            encoding: Encoding::Linear,
            max_image_bytes: DEFAULT_MAX_IMAGE_BYTES,
            max_bin_entries: DEFAULT_MAX_BIN_ENTRIES,
            max_fill: DEFAULT_MAX_FILL,
        }
    }
}

/// The most samples per pixel [`RenderOptions::aa`] takes (an 8 x 8 grid).
pub const MAX_AA: u32 = 64;

impl RenderOptions {
    /// Checks the size and the anti-aliasing.
    ///
    /// # Errors
    /// [`Error::Invalid`] when a side is 0 or over [`MAX_SIZE`], when `aa` is not a square
    /// from 1 to [`MAX_AA`], or when the supersampled image would be over [`MAX_SIZE`].
    pub fn validate(&self) -> Result<()> {
        for (what, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > MAX_SIZE {
                return Err(Error::invalid("size", format!("{what} {v} is not from 1 to {MAX_SIZE}")));
            }
        }
        let k = self.aa_grid();
        if self.aa == 0 || self.aa > MAX_AA || k * k != self.aa {
            return Err(Error::invalid(
                "aa",
                format!("{} samples per pixel: use a square grid, 1 (off), 4, 9, 16, 25, 36, 49 or 64", self.aa),
            ));
        }
        if self.width.max(self.height) * k > MAX_SIZE {
            return Err(Error::invalid(
                "aa",
                format!(
                    "{}x{} with {} samples per pixel renders {}x{}, over {MAX_SIZE}; use fewer samples or a smaller size",
                    self.width,
                    self.height,
                    self.aa,
                    self.width * k,
                    self.height * k
                ),
            ));
        }
        let pixels = u64::from(self.width) * u64::from(self.height);
        let bytes = 3 * pixels * if k > 1 { 1 + u64::from(self.aa) } else { 1 };
        if bytes > self.max_image_bytes {
            return Err(Error::invalid(
                "size",
                format!(
                    "{}x{} with {} samples per pixel takes {bytes} bytes of image, over the image budget of {} (raise it with --max-image-size)",
                    self.width, self.height, self.aa, self.max_image_bytes
                ),
            ));
        }
        Ok(())
    }

    /// Samples per side of a pixel: `sqrt(aa)`, rounded down.
    #[must_use]
    pub fn aa_grid(&self) -> u32 {
        self.aa.isqrt()
    }
}
