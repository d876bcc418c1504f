//! One frame's context, made once from the scene and the options, and the stages that run on
//! it, each taking the one before's output:
//!
//! ```text
//! Frame::new (scene + options)  -> Frame        the objects, projection, lighting, viewport
//! Frame::vertex                 -> Transformed  clip positions + Varyings (flat / Gouraud / Phong)
//! Frame::setup (clip, setup)    -> Setups       fixed point, edge functions, barycentric planes
//! Bins::fill_rows (bin)         -> Bins         each tile's setups, in draw order
//! Shader::draw_tile             -> pixels       rasterise (Visibility), then shade
//! resolve::downsample           -> Image        anti-aliasing's blocks, encoded
//! ```
//!
//! `render.rs` (frames as the library draws them), `probe.rs` (one pixel explained) and
//! `stages.rs` (each stage timed alone) all run these same functions.

use crate::color::Encoding;
use crate::error::{Error, Result};
use crate::options::RenderOptions;
use crate::raster::{rasterize_tile, setup_triangles, Cull, Setups, Viewport, Visibility, MAX_TRIANGLES};
use crate::scene::Scene;
use crate::shading::fragment::{Batch, Shader};
use crate::shading::vertex::{DrawObject, Eager, Transformed, Varyings};
use crate::shading::{Illumination, ShadingModel};

/// What every stage of one frame reads: the scene in eye space and the frame's choices.
pub(crate) struct Frame<'a> {
    /// The objects, with their meshes, materials and `view_from_object`.
    pub objects: Vec<DrawObject<'a>>,
    /// The projection, for the image's aspect.
    pub clip_from_view: glam::DMat4,
    /// The lights, the viewer and the specular term, in eye space.
    pub lighting: Illumination,
    /// Where the illumination is evaluated: only the vertex stage reads it, once, to choose
    /// its [`Varyings`]; the stages after it follow those.
    pub shading: ShadingModel,
    pub encoding: Encoding,
    /// The background, encoded as the image's pixels.
    pub background: [u8; 3],
    /// What setup and the rasteriser need: size, culling, barycentrics, the side that leads.
    pub viewport: Viewport,
}

impl<'a> Frame<'a> {
    /// Checks `options` and `scene` and makes the frame's context. `clockwise_first`: whether
    /// the frame leads with clockwise faces (see `Renderer`; the image is the same either way).
    ///
    /// # Errors
    /// As [`crate::render()`].
    pub(crate) fn new(scene: &'a Scene, options: &RenderOptions, clockwise_first: bool) -> Result<Self> {
        options.validate()?;
        scene.validate()?;
        let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
        if triangles > MAX_TRIANGLES {
            return Err(Error::invalid(
                "scene",
                format!("{triangles} triangles; one frame takes at most {MAX_TRIANGLES}"),
            ));
        }
        let view_from_world = scene.camera.view_from_world();
        let clip_from_view = scene.camera.clip_from_view(f64::from(options.width) / f64::from(options.height));
        let objects = scene
            .objects
            .iter()
            .map(|o| DrawObject {
                mesh: &o.mesh,
                view_from_object: view_from_world * o.world_from_object,
                material: o.material,
            })
            .collect();
        Ok(Self {
            objects,
            clip_from_view,
            lighting: Illumination::new(scene, options.specular),
            shading: options.shading,
            encoding: options.encoding,
            background: options.encoding.encode(scene.background),
            viewport: Viewport {
                width: options.width,
                height: options.height,
                cull: options.cull,
                // Whether setup makes barycentrics is the varyings' to say (`Frame::setup`).
                barycentrics: true,
                // With culling, the side left is drawn anyway.
                clockwise_first: clockwise_first && options.cull == Cull::None,
            },
        })
    }

    /// Which faces flat shading lights in the vertex stage: those of the side that leads, or
    /// with front faces culled, all.
    fn eager(&self) -> Eager {
        match self.viewport.cull {
            Cull::Front => Eager::Every,
            _ if self.viewport.clockwise_first => Eager::Clockwise,
            _ => Eager::CounterClockwise,
        }
    }

    /// The vertex stage, into `out` (whose memory it keeps).
    pub(crate) fn vertex(&self, out: &mut Transformed) {
        out.fill(self, self.eager());
    }

    /// Clipping and setup of the vertex stage's triangles, into `out`: with the
    /// perspective-correct barycentrics the varyings are interpolated by (flat shading's
    /// colours per face need none).
    pub(crate) fn setup(&self, vertices: &Transformed, out: &mut Setups) {
        let barycentrics = !matches!(vertices.varyings, Varyings::Flat(_));
        let viewport = Viewport { barycentrics, ..self.viewport };
        setup_triangles(&vertices.clip, vertices.triangles(&self.objects), viewport, out);
    }

    /// The fragment stage for the set-up triangles.
    pub(crate) fn shader<'s>(&'s self, vertices: &'s Transformed, setups: &'s Setups) -> Shader<'s> {
        Shader::new(self, vertices, setups)
    }
}

impl Shader<'_> {
    /// Rasterises the tile at `(x0, y0)` (`rows`: its part of each image row, `w` RGB pixels
    /// each) from its bin `lists` into `vis`, then shades it into `rows`.
    pub(crate) fn draw_tile<'l>(
        &self,
        (vis, batch): (&mut Visibility, &mut Batch),
        lists: impl IntoIterator<Item = &'l [u32]>,
        (x0, y0): (i32, i32),
        rows: &mut [&mut [u8]],
    ) {
        self.rasterize(vis, lists, (x0, y0), (rows[0].len() as i32 / 3, rows.len() as i32));
        self.shade_tile(vis, batch, x0, y0, rows);
    }

    /// The raster half of [`Shader::draw_tile`], for a tile of `w x h` pixels: what each
    /// pixel shows, labelled and (Gouraud, linear) painted as this shading wants.
    pub(crate) fn rasterize<'l>(
        &self,
        vis: &mut Visibility,
        lists: impl IntoIterator<Item = &'l [u32]>,
        (x0, y0): (i32, i32),
        (w, h): (i32, i32),
    ) {
        let (label, paint) = (self.label(), self.paint());
        rasterize_tile(vis, (self.setups, self.triangles), lists, x0, y0, w, h, &label, paint.as_ref());
    }
}
