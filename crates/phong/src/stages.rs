//! The pipeline one stage at a time, for the per-stage benchmarks (`benches/stages.rs`):
//! [`Stages::new`] runs a whole frame once, then each method re-runs one stage on the output
//! the stage before it left. Not part of the library's API.

use crate::error::Result;
use crate::frame::Frame;
use crate::options::RenderOptions;
use crate::raster::{Bins, Setups, Visibility, TILE};
use crate::scene::Scene;
use crate::shading::fragment::Batch;
use crate::shading::vertex::Transformed;
use rayon::prelude::*;

/// A frame held between its stages.
pub struct Stages<'a> {
    frame: Frame<'a>,
    transformed: Transformed,
    setups: Setups,
    bins: Bins,
    /// Each tile's visibility, as `raster` left it.
    tiles: Vec<Visibility>,
}

impl<'a> Stages<'a> {
    /// Checks the scene and runs every stage once.
    ///
    /// # Errors
    /// As [`crate::render`].
    pub fn new(scene: &'a Scene, options: &RenderOptions) -> Result<Self> {
        let mut s = Self {
            frame: Frame::new(scene, options, false)?,
            transformed: Transformed::default(),
            setups: Setups::default(),
            bins: Bins::default(),
            tiles: Vec::new(),
        };
        s.vertex();
        s.setup();
        s.bin();
        s.raster();
        s.shade();
        Ok(s)
    }

    /// Transforms and (flat, Gouraud) lights the vertices.
    pub fn vertex(&mut self) {
        self.frame.vertex(&mut self.transformed);
    }

    /// Clips and sets up the triangles; returns how many reached the rasteriser.
    pub fn setup(&mut self) -> usize {
        self.frame.setup(&self.transformed, &mut self.setups);
        self.setups.len()
    }

    /// Bins the set-up triangles into tiles.
    pub fn bin(&mut self) {
        self.bins.fill(&self.setups, self.frame.viewport.width, self.frame.viewport.height);
    }

    fn tile(&self, t: usize) -> (i32, i32, i32, i32) {
        let (w, h) = (self.frame.viewport.width as usize, self.frame.viewport.height as usize);
        let (x0, y0) = ((t % self.bins.tiles_x) * TILE, (t / self.bins.tiles_x) * TILE);
        (x0 as i32, y0 as i32, TILE.min(w - x0) as i32, TILE.min(h - y0) as i32)
    }

    /// Rasterises every tile (coverage and depth), in parallel, keeping each visibility buffer.
    pub fn raster(&mut self) {
        let n = self.bins.tiles;
        if self.tiles.len() != n {
            self.tiles = (0..n).map(|_| Visibility::new()).collect();
        }
        let mut tiles = std::mem::take(&mut self.tiles);
        let shader = self.frame.shader(&self.transformed, &self.setups);
        tiles.par_iter_mut().enumerate().for_each(|(t, vis)| {
            let (x0, y0, w, h) = self.tile(t);
            shader.rasterize(vis, self.bins.lists(t), (x0, y0), (w, h));
        });
        self.tiles = tiles;
    }

    /// Shades every tile from its visibility, in parallel; returns a byte of the result so
    /// the work cannot be optimised away.
    pub fn shade(&mut self) -> u8 {
        let shader = self.frame.shader(&self.transformed, &self.setups);
        self.tiles
            .par_iter()
            .enumerate()
            .map_init(Batch::new, |batch, (t, vis)| {
                let (x0, y0, w, h) = self.tile(t);
                let mut rgb = vec![0u8; (w * h * 3) as usize];
                let mut rows: Vec<&mut [u8]> = rgb.chunks_exact_mut(w as usize * 3).collect();
                shader.shade_tile(vis, batch, x0, y0, &mut rows);
                rgb[rgb.len() / 2]
            })
            .reduce(|| 0, u8::wrapping_add)
    }
}
