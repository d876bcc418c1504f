//! Drawing frames: [`render`] and the [`Renderer`] that keeps a frame's buffers for the next.
//! A frame runs [`Frame`]'s stages (see `frame.rs`) and draws its tiles in parallel bands of
//! the image, straight into it; with anti-aliasing, [`crate::resolve`] makes the pixels.

use crate::color::Encoding;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::options::RenderOptions;
use crate::output::{reuse_buffer, Image};
use crate::pool::keep_awake;
use crate::raster::{Bins, Cull, Setups, Visibility, TILE};
use crate::resolve::downsample;
use crate::scene::Scene;
use crate::shading::fragment::Batch;
use crate::shading::vertex::Transformed;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// Renders `scene` on the current rayon thread pool. The image is the same whatever the
/// number of threads. (To render many frames, a [`Renderer`] keeps its memory between them.)
///
/// # Errors
/// An invalid size, camera, light, material or mesh ([`Error::Invalid`], [`Error::EmptyMesh`]).
pub fn render(scene: &Scene, options: &RenderOptions) -> Result<Image> {
    Renderer::new().render(scene, options)
}

/// A renderer that keeps its per-frame buffers (transformed vertices, set-up triangles, tile
/// bins) from one frame to the next: for viewers, turntables and benchmarks.
#[derive(Default)]
pub struct Renderer {
    transformed: Transformed,
    setups: Setups,
    bins: Bins,
    stats: FrameStats,
    /// The supersampled image of the last anti-aliased frame.
    samples: Image,
    /// Whether the next frame leads with clockwise faces ([`crate::raster::Viewport::clockwise_first`]).
    clockwise_first: bool,
    /// The most bin entries a pass holds, when not [`crate::raster::PASS_ENTRIES`] (tests
    /// make passes small to see they change no pixel).
    pass_entries: Option<u64>,
}

/// Where the last frame's time went, stage by stage (wall time).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Checking the scene and the vertex stage (transforms, per-vertex or per-face lighting).
    pub vertex: std::time::Duration,
    /// Clipping and triangle setup.
    pub setup: std::time::Duration,
    /// Binning triangles into tiles.
    pub bin: std::time::Duration,
    /// Rasterising and shading the tiles (they are interleaved, tile by tile).
    pub tiles: std::time::Duration,
    /// Triangles that reached the rasteriser (after clipping, culling and empty ones).
    pub triangles_set_up: usize,
    /// Triangles drawn into a tile, counted once per tile: 0 when nothing of the scene can
    /// show (a degenerate mesh, or one outside the view), so that a caller can say so rather
    /// than hand over a blank image in silence.
    pub drawn: usize,
}

impl Renderer {
    /// A renderer with empty buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// As [`render`], reusing this renderer's memory.
    ///
    /// # Errors
    /// As [`render`].
    pub fn render(&mut self, scene: &Scene, options: &RenderOptions) -> Result<Image> {
        let mut image = Image::default();
        self.render_into(scene, options, &mut image)?;
        Ok(image)
    }

    /// As [`Renderer::render`], into `image`, reusing its memory when it already has the
    /// size: for viewers, turntables and benchmarks that draw frame after frame. (A fresh
    /// 8K image is 100 MB of new pages each frame: 0.8 s of system time over 11 frames;
    /// reusing it, the 8K frame went from 192 to 185 ms on 2 threads.)
    /// On error `image` is left as it was.
    ///
    /// # Errors
    /// As [`render`].
    pub fn render_into(&mut self, scene: &Scene, options: &RenderOptions, image: &mut Image) -> Result<()> {
        // The whole frame runs on one of the pool's threads (in place when called from one).
        // Called from outside the pool, each of a frame's parallel stages was a job sent to
        // the pool and a sleep until it came back: about 9 us each more than from inside
        // (six stages: 66 against 14 us on 2 threads). Frames alternating in one process,
        // 2 threads: the 512x512 sphere 0.97-0.98 of the time, the 1080p sphere and torus
        // 0.98-0.99.
        let done = AtomicBool::new(false);
        rayon::scope(|s| {
            keep_awake(s, &done);
            let result = self.render_here(scene, options, image);
            done.store(true, Ordering::Release);
            result
        })
    }

    /// [`Renderer::render_into`] on the calling thread.
    fn render_here(&mut self, scene: &Scene, options: &RenderOptions, image: &mut Image) -> Result<()> {
        options.validate()?;
        let k = options.aa_grid();
        if k == 1 {
            return render_with(self, scene, options, image);
        }
        // Supersampling: the samples are kept linear, averaged, and only then encoded, so
        // sRGB output averages light, not encoded values.
        let big = RenderOptions {
            width: options.width * k,
            height: options.height * k,
            aa: 1,
            encoding: Encoding::Linear,
            ..*options
        };
        let mut samples = std::mem::take(&mut self.samples);
        let done = render_with(self, scene, &big, &mut samples);
        if done.is_ok() {
            downsample(&samples, k, options.encoding, image);
        }
        self.samples = samples;
        done
    }

    /// The stage times of the last frame this renderer drew.
    #[must_use]
    pub fn last_frame(&self) -> FrameStats {
        self.stats
    }
}

/// One frame at `options`' size into `image`: the stages of [`Frame`], with the tiles drawn in
/// parallel bands, in passes of tile rows when the bins would hold too many entries.
fn render_with(renderer: &mut Renderer, scene: &Scene, options: &RenderOptions, image: &mut Image) -> Result<()> {
    let start = std::time::Instant::now();
    let Renderer { transformed, setups, bins, stats, clockwise_first, pass_entries, .. } = renderer;
    let frame = Frame::new(scene, options, *clockwise_first)?;
    let (width, height) = (options.width, options.height);
    frame.vertex(transformed);
    let vertex_done = std::time::Instant::now();
    let (transformed, setups_out, bins_out) = (&*transformed, setups, bins);
    frame.setup(transformed, setups_out);
    let setup_done = std::time::Instant::now();
    let too_many = |entries: u64| {
        Error::invalid(
            "scene",
            format!(
                "{} triangles at {width}x{height} make {entries} tile-bin entries, over the budget of {} (raise it with --max-bin-entries, or render smaller)",
                setups_out.len(),
                options.max_bin_entries
            ),
        )
    };
    // One pass, binned at once, unless it would hold more than a pass may: then passes of
    // tile rows, each binned in its turn.
    let per_pass = pass_entries.unwrap_or(crate::raster::PASS_ENTRIES);
    let all_rows = (height as usize).div_ceil(TILE);
    let bin_start = Instant::now();
    let whole = bins_out.fill_rows(setups_out, width, all_rows, 0..all_rows, per_pass.min(options.max_bin_entries));
    let mut bin_time = bin_start.elapsed();
    let (passes, area) = if whole {
        (std::iter::once(0..all_rows).collect(), bins_out.area)
    } else {
        Bins::passes_of(setups_out, height, options.max_bin_entries, per_pass).map_err(too_many)?
    };
    if area > options.max_fill {
        return Err(Error::invalid(
            "scene",
            format!(
                "{} triangles at {width}x{height} cover {area} pixels with their bounds, over the fill budget of {} (overdraw; raise it with --max-fill)",
                setups_out.len(),
                options.max_fill
            ),
        ));
    }
    let (w, h) = (width as usize, height as usize);
    // Each tile shades or fills all its pixels.
    let mut data = reuse_buffer(image, w * h * 3);
    let drawn = [AtomicUsize::new(0), AtomicUsize::new(0)];
    for rows in passes {
        if !whole {
            let bin_start = Instant::now();
            bins_out.fill_rows(setups_out, width, all_rows, rows.clone(), u64::MAX);
            bin_time += bin_start.elapsed();
        }
        let (setups, bins) = (&*setups_out, &*bins_out);
        let shader = frame.shader(transformed, setups);
        // One band of tiles per task, a contiguous slice of the image; within a band each
        // tile is a task too (rayon steals), so a few heavy tiles do not hold a whole band
        // back. Tiles shade straight into the image, through their rows' slices of the band
        // (a tile-sized buffer and its copy cost 5% of the 1080p flat sphere).
        let background = shader.background_image_row(w);
        let band_bytes = TILE * w * 3;
        let part = &mut data[rows.start * band_bytes..(rows.end * band_bytes).min(w * h * 3)];
        part.par_chunks_mut(band_bytes).enumerate().for_each(|(ty, band)| {
            let ty = rows.start + ty;
            let first = ty * bins.tiles_x;
            // Tiles nothing touches get no clearing, rasterising or shading (at 1080p most
            // tiles of a centred mesh are empty): their runs are filled with the background
            // first, a row of each run at once.
            let empty: Vec<bool> = (first..first + bins.tiles_x).map(|t| bins.is_empty(t)).collect();
            if fill_empty_runs(band, w, &background, &empty) {
                return;
            }
            let (y0, rows) = (ty * TILE, band.len() / (w * 3));
            tile_rows(band, w, bins.tiles_x).par_chunks_mut(rows).enumerate().for_each(|(tx, rows)| {
                if empty[tx] {
                    return;
                }
                TILE_BUFFERS.with_borrow_mut(|(vis, batch)| {
                    shader.draw_tile((vis, batch), bins.lists(first + tx), ((tx * TILE) as i32, y0 as i32), rows);
                    for (all, tile) in drawn.iter().zip(vis.drawn) {
                        all.fetch_add(tile as usize, Ordering::Relaxed);
                    }
                });
            });
        });
    }
    let bin_done = setup_done + bin_time;
    let setups = &*setups_out;
    // The next frame leads with the other side if this one's showed (the image is the same
    // either way): back faces are set up in part and drawn after the front ones, which is
    // right for a closed mesh seen from outside, but on one wound inside out, or seen from
    // inside, every face that shows is a back face. The rule: a quarter as many back faces
    // wrote a pixel as front faces were drawn (docs/perf-notes.md, "The side that leads").
    let [first, second] = drawn.map(AtomicUsize::into_inner);
    if options.cull == Cull::None && second > first / 4 {
        *clockwise_first = !*clockwise_first;
    }
    *stats = FrameStats {
        vertex: vertex_done - start,
        setup: setup_done - vertex_done,
        bin: bin_done - setup_done,
        tiles: bin_done.elapsed(),
        triangles_set_up: setups.len(),
        drawn: first + second,
    };
    *image = Image { width, height, data };
    Ok(())
}

thread_local! {
    /// Each thread's tile buffers, kept from tile to tile and frame to frame. (Made per rayon
    /// job with `for_each_init`, they were 34 to 86 fresh 32 KB buffers a frame, filled and
    /// then cleared again, on the 1080p sphere with 2 threads. Frame times moved within
    /// noise, -3% to +2%; a drawn frame now allocates only what its sizes need.)
    /// Rasterising and shading a tile start no parallel work, so a thread never borrows its
    /// buffers twice.
    static TILE_BUFFERS: std::cell::RefCell<(Visibility, Batch)> =
        std::cell::RefCell::new((Visibility::new(), Batch::new()));
}

/// Fills the runs of empty tiles (`empty[tx]`, one per tile across) of `band` (`TILE` image
/// rows of `w` RGB pixels, or fewer at the bottom) with `background` (one image row of it);
/// returns whether every tile was empty. (Tile by tile, the 1080p Phong sphere spent 7% of
/// its frame in `memmove`, a call per 192-byte tile row.)
fn fill_empty_runs(band: &mut [u8], w: usize, background: &[u8], empty: &[bool]) -> bool {
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    let mut tx = 0;
    while tx < empty.len() {
        let start = tx;
        while tx < empty.len() && empty[tx] {
            tx += 1;
        }
        if tx > start {
            runs.push(start * TILE * 3..(tx * TILE).min(w) * 3);
        } else {
            tx += 1;
        }
    }
    for row in band.chunks_exact_mut(w * 3) {
        for run in &runs {
            row[run.clone()].copy_from_slice(&background[run.clone()]);
        }
    }
    runs.len() == 1 && runs[0] == (0..w * 3)
}

/// A band of tile rows (`TILE` image rows of `w` RGB pixels, or fewer at the bottom) cut
/// into its tiles: tile by tile, its part of each image row (one vector for the band, where
/// a vector per tile was 510 allocations a frame at 1080p).
fn tile_rows(band: &mut [u8], w: usize, tiles_x: usize) -> Vec<&mut [u8]> {
    let rows = band.len() / (w * 3);
    let mut tiles: Vec<&mut [u8]> = std::iter::repeat_with(<&mut [u8]>::default).take(rows * tiles_x).collect();
    for (y, mut row) in band.chunks_exact_mut(w * 3).enumerate() {
        for tx in 0..tiles_x {
            let (part, rest) = row.split_at_mut((TILE * 3).min(row.len()));
            tiles[tx * rows + y] = part;
            row = rest;
        }
    }
    tiles
}

#[cfg(test)]
mod tests {
    use super::{fill_empty_runs, tile_rows, RenderOptions, Renderer, TILE};
    use crate::color::Encoding;
    use crate::raster::Cull;
    use crate::shading::{ShadingModel, SpecularModel};
    use crate::{Material, Mesh, Scene};
    use glam::{DMat4, DVec3, Vec3};

    /// Which side leads (`Viewport::clockwise_first`) changes only the time a frame takes: a
    /// sphere from outside, wound inside out (mirrored), and seen from inside, a clipped
    /// torus and a plane seen from behind, in every shading and encoding, come out the
    /// same either way. And a renderer comes to lead with the side that shows.
    #[test]
    fn the_side_that_leads_changes_no_pixel() {
        let mut scenes = Vec::new();
        for (mesh, eye) in [
            ("sphere:24x12", Vec3::new(0.3, 0.4, 3.0)),
            ("sphere:24x12", Vec3::new(0.1, 0.05, 0.2)),
            ("torus:32x24", Vec3::new(0.4, 0.9, 1.1)),
            ("plane", Vec3::new(0.2, 0.3, -2.0)),
        ] {
            let mut scene = Scene::single(Mesh::load(mesh).unwrap(), Material::named("ruby").unwrap());
            scene.camera.eye = eye;
            scenes.push(scene.clone());
            // Mirrored in x: every face's winding flips.
            scene.objects[0].world_from_object =
                DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0)) * scene.objects[0].world_from_object;
            scenes.push(scene);
        }
        for (i, scene) in scenes.iter().enumerate() {
            for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
                for encoding in [Encoding::Linear, Encoding::Srgb] {
                    let options = RenderOptions {
                        width: 97,
                        height: 75,
                        shading,
                        specular: SpecularModel::Blinn,
                        encoding,
                        ..RenderOptions::default()
                    };
                    let lead = |clockwise_first| {
                        let mut r = Renderer { clockwise_first, ..Renderer::default() };
                        r.render(scene, &options).unwrap()
                    };
                    assert!(lead(false) == lead(true), "scene {i}, {shading:?}, {encoding:?}");
                }
            }
        }
        // The mirrored sphere from outside shows its clockwise faces: the renderer turns to
        // them after a frame, and keeps to them; the sphere's own ones it keeps.
        let options = RenderOptions { width: 64, height: 64, cull: Cull::None, ..RenderOptions::default() };
        for (scene, clockwise) in [(&scenes[0], false), (&scenes[1], true)] {
            let mut r = Renderer::new();
            for _ in 0..3 {
                r.render(scene, &options).unwrap();
                assert_eq!(r.clockwise_first, clockwise);
            }
        }
    }

    /// A frame drawn in passes of a few tile rows (as one of very many bin entries is) is the
    /// frame drawn in one, pixel for pixel; and a frame over the bin budget is refused.
    #[test]
    fn passes_change_no_pixel() {
        for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
            let scene = Scene::single(Mesh::load("torus:48x32").unwrap(), Material::named("jade").unwrap());
            let options = RenderOptions { width: 300, height: 333, shading, ..RenderOptions::default() };
            let whole = Renderer::new().render(&scene, &options).unwrap();
            for per_pass in [1, 50, 400] {
                let mut r = Renderer { pass_entries: Some(per_pass), ..Renderer::default() };
                assert!(r.render(&scene, &options).unwrap() == whole, "{shading:?}, {per_pass} entries a pass");
            }
            let tight = RenderOptions { max_bin_entries: 100, ..options };
            let e = Renderer::new().render(&scene, &tight).unwrap_err().to_string();
            assert!(e.contains("--max-bin-entries"), "{e}");
            // The fill budget, in a frame of one pass and of many: the torus's bounds cover
            // more than its 300 x 333 pixels once, and less than 16 times.
            for per_pass in [None, Some(50)] {
                let fill = |max_fill| {
                    let mut r = Renderer { pass_entries: per_pass, ..Renderer::default() };
                    r.render(&scene, &RenderOptions { max_fill, ..options })
                };
                assert!(fill(16 * 300 * 333).is_ok(), "{per_pass:?}");
                let e = fill(300 * 333).unwrap_err().to_string();
                assert!(e.contains("--max-fill"), "{per_pass:?}: {e}");
            }
        }
    }

    /// A band 2.5 tiles wide and 3 rows high (the image's last band), tiles 0 and 2 empty:
    /// exactly their pixels get the background, and the band is not all empty.
    #[test]
    fn empty_tiles_get_the_background_and_only_they() {
        let (w, rows) = (2 * TILE + TILE / 2, 3);
        let background: Vec<u8> = [7u8, 8, 9].repeat(w);
        let mut band = vec![0u8; w * 3 * rows];
        assert!(!fill_empty_runs(&mut band, w, &background, &[true, false, true]));
        for (y, row) in band.chunks_exact(w * 3).enumerate() {
            for x in 0..w {
                let want: &[u8] = if x / TILE == 1 { &[0, 0, 0] } else { &[7, 8, 9] };
                assert_eq!(&row[3 * x..3 * x + 3], want, "pixel ({x}, {y})");
            }
        }
        // All empty: one run over the whole row, and the band says so.
        let mut band = vec![0u8; w * 3 * rows];
        assert!(fill_empty_runs(&mut band, w, &background, &[true; 3]));
        assert!(band.chunks_exact(3).all(|p| p == [7, 8, 9]));
        // Nothing empty: nothing written.
        let mut band = vec![0u8; w * 3 * rows];
        assert!(!fill_empty_runs(&mut band, w, &background, &[false; 3]));
        assert!(band.iter().all(|&b| b == 0));
    }

    /// Tile `tx`'s rows are the band's rows cut at its columns, in order, the last tile narrower.
    #[test]
    fn tile_rows_are_each_tiles_part_of_each_row() {
        let (w, rows) = (TILE + 5, 2);
        let mut band: Vec<u8> = (0..w * 3 * rows).map(|i| (i % 251) as u8).collect();
        let copy = band.clone();
        let tiles = tile_rows(&mut band, w, 2);
        assert_eq!(tiles.len(), 2 * rows);
        for tx in 0..2 {
            for y in 0..rows {
                let (x0, x1) = (tx * TILE, ((tx + 1) * TILE).min(w));
                assert_eq!(&*tiles[tx * rows + y], &copy[(y * w + x0) * 3..(y * w + x1) * 3], "tile {tx}, row {y}");
            }
        }
    }
}
