//! Explaining a pixel (`phong probe`): which triangle covers it, where its colour was
//! computed, and docs/model.md's formula with the numbers filled in. The pixel's value is
//! computed by the same code as the image's, so the two are equal.

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::material::Material;
use crate::options::RenderOptions;
use crate::raster::{rasterize_tile, Bins, Setups, Visibility, NO_PAINT, TILE};
use crate::scene::Scene;
use crate::shading::fragment::ProbedAt;
use crate::shading::vertex::Transformed;
use crate::shading::{explain, Explanation, Illumination, ShadingModel};
use glam::Vec3;

/// What a pixel shows and why.
#[derive(Clone, Debug)]
pub struct Probe {
    /// The pixel, from the top-left corner.
    pub x: u32,
    /// Its row, 0 at the top.
    pub y: u32,
    /// The 8-bit value written there.
    pub rgb: [u8; 3],
    /// The triangle that covers it, or none (the background shows).
    pub hit: Option<Hit>,
    /// The frame's lighting, in eye space.
    pub lighting: Illumination,
    /// The shading model.
    pub shading: ShadingModel,
}

/// The triangle a pixel shows.
#[derive(Clone, Debug)]
pub struct Hit {
    /// Which object of the scene.
    pub object: usize,
    /// Which triangle of its mesh.
    pub triangle: usize,
    /// Its vertices (indices into the mesh).
    pub vertices: [u32; 3],
    /// The window depth at the pixel (0 near, 1 far).
    pub depth: f32,
    /// Whether the pixel shows the triangle's back (clockwise in NDC).
    pub back: bool,
    /// Whether it was lit with the normal reversed (two-sided lighting of a back).
    pub reversed: bool,
    /// The object's material.
    pub material: Material,
    /// Where the colour was computed.
    pub how: How,
}

/// Where a pixel's colour was computed, by shading model.
#[derive(Clone, Debug)]
pub enum How {
    /// Once for the triangle, at its centroid `p` (eye space) with its face normal.
    Flat {
        /// The centroid.
        p: Vec3,
        /// The lighting there.
        explanation: Explanation,
    },
    /// At the three vertices, then interpolated with `weights` (perspective-correct).
    Gouraud {
        /// Each vertex's eye-space position and lighting.
        vertices: Box<[(Vec3, Explanation); 3]>,
        /// The vertices' weights at the pixel.
        weights: [f32; 3],
        /// The interpolated colour, before encoding.
        color: Vec3,
    },
    /// At the pixel, from the interpolated position `p` and normal.
    Phong {
        /// The interpolated eye-space position.
        p: Vec3,
        /// The lighting there.
        explanation: Explanation,
    },
}

/// Renders `scene` as [`crate::render`] would and explains pixel `(x, y)`.
///
/// # Errors
/// As [`Prober::new`] and [`Prober::at`].
pub fn probe(scene: &Scene, options: &RenderOptions, x: u32, y: u32) -> Result<Probe> {
    Prober::new(scene, options)?.at(x, y)
}

/// A frame set up once, to explain many of its pixels.
pub struct Prober<'a> {
    options: RenderOptions,
    frame: Frame<'a>,
    transformed: Transformed,
    setups: Setups,
    bins: Bins,
    /// The last tile rasterised and its visibility: pixels asked in order share tiles.
    tile: std::cell::RefCell<Option<(usize, Visibility)>>,
}

impl<'a> Prober<'a> {
    /// Runs the frame's stages up to binning.
    ///
    /// # Errors
    /// As [`crate::render`]; [`Error::Invalid`] for anti-aliasing (a pixel is then the mean
    /// of many samples).
    pub fn new(scene: &'a Scene, options: &RenderOptions) -> Result<Self> {
        // The frame checks the options and the scene first, as `render` does.
        let frame = Frame::new(scene, options, false)?;
        if options.aa != 1 {
            return Err(Error::invalid("aa", "a probe explains one sample per pixel: leave anti-aliasing off"));
        }
        let mut transformed = Transformed::default();
        frame.vertex(&mut transformed);
        let mut setups = Setups::default();
        frame.setup(&transformed, &mut setups);
        let mut bins = Bins::default();
        bins.fill(&setups, options.width, options.height);
        Ok(Self { options: *options, frame, transformed, setups, bins, tile: std::cell::RefCell::new(None) })
    }

    /// Explains pixel `(x, y)`.
    ///
    /// # Errors
    /// [`Error::Invalid`] for a pixel outside the image.
    pub fn at(&self, x: u32, y: u32) -> Result<Probe> {
        let options = &self.options;
        if x >= options.width || y >= options.height {
            return Err(Error::invalid(
                "at",
                format!("pixel {x},{y} is outside the {}x{} image", options.width, options.height),
            ));
        }
        let (frame, transformed) = (&self.frame, &self.transformed);
        let triangles = transformed.triangles(&frame.objects);
        // The pixel's tile, rasterised with setup ids as labels: which triangle wins a pixel
        // does not depend on the labels.
        let (tx, ty) = (x as usize / TILE, y as usize / TILE);
        let (x0, y0) = ((tx * TILE) as i32, (ty * TILE) as i32);
        let (w, h) = ((options.width as i32 - x0).min(TILE as i32), (options.height as i32 - y0).min(TILE as i32));
        let t = ty * self.bins.tiles_x + tx;
        let mut tile = self.tile.borrow_mut();
        if tile.as_ref().is_none_or(|(last, _)| *last != t) {
            let mut vis = Visibility::new();
            let ids = |id, _: &crate::raster::Setup| id;
            rasterize_tile(&mut vis, (&self.setups, triangles), self.bins.lists(t), x0, y0, w, h, ids, NO_PAINT);
            *tile = Some((t, vis));
        }
        let vis = &tile.as_ref().expect("just rasterised").1;
        let background = frame.background;
        let sh = frame.shader(transformed, &self.setups);
        let (px, py) = (x as usize - tx * TILE, y as usize - ty * TILE);
        let lighting = frame.lighting.clone();
        let Some(found) = sh.probe(vis, x0, y0, px, py) else {
            return Ok(Probe { x, y, rgb: background, hit: None, lighting, shading: options.shading });
        };
        let object = transformed.object_of(found.prim);
        let o = &frame.objects[object];
        let triangle = (found.prim - transformed.first_triangle[object]) as usize;
        let vertices = o.mesh.triangles[triangle];
        let tinted = !o.mesh.colors.is_empty();
        // The material where the pixel was lit: tinted there by the vertex colours if any.
        let mut material = o.material;
        let reversed = lighting.two_sided && found.back;
        let how = match found.at {
            ProbedAt::Flat { p, n } => {
                if tinted {
                    material = material.tinted(crate::shading::faces::flat_tint(o.mesh, &vertices));
                }
                How::Flat { p, explanation: explain(p, n, &lighting, &material) }
            }
            ProbedAt::Phong { p, n, tint } => {
                material = tint.map_or(material, |t| material.tinted(t));
                How::Phong { p, explanation: explain(p, n, &lighting, &material) }
            }
            ProbedAt::Gouraud { weights, color } => {
                let (view, nm) = transformed.view_of(object);
                let vertices = vertices.map(|v| {
                    let (p, n) = (o.mesh.positions[v as usize], o.mesh.normals[v as usize]);
                    let e = (view * p.extend(1.0)).truncate();
                    let n = nm * n;
                    let m = if tinted { material.tinted(o.mesh.colors[v as usize]) } else { material };
                    (e, explain(e, if reversed { -n } else { n }, &lighting, &m))
                });
                How::Gouraud { vertices: Box::new(vertices), weights, color }
            }
        };
        let hit = Hit { object, triangle, vertices, depth: found.depth, back: found.back, reversed, material, how };
        Ok(Probe { x, y, rgb: found.rgb, hit: Some(hit), lighting, shading: options.shading })
    }
}
