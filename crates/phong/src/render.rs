//! The one place that strings the stages together:
//! vertex stage -> clip and setup -> bin -> per tile (rasterise, then shade) -> image.

use crate::color::Encoding;
use crate::error::{Error, Result};
use crate::output::Image;
use crate::raster::Setups;
use crate::raster::{rasterize_tile, setup_triangles, Bins, Cull, Target, Visibility, MAX_TRIANGLES, TILE};
use crate::scene::Scene;
use crate::shading::fragment::{Batch, Shader};
use crate::shading::vertex::{DrawObject, Eager, Transformed};
use crate::shading::{Illumination, ShadingModel, SpecularModel};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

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
    /// Whether the next frame leads with clockwise faces ([`Target::clockwise_first`]).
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

/// Keeps the pool's other threads awake and looking for the frame's work until `done`.
///
/// A rayon thread with nothing to do sleeps after some 30 rounds of looking (tens of us),
/// and a frame has gaps that long: between its stages, and where one thread finishes its
/// share before the other. Each sleep costs a wake-up when work comes (a system call and
/// the wake-up's delay, in these VMs tens of us): `perf stat` counted 12 context switches a
/// frame on the 512x512 sphere, 2 threads, and 11% of the time in the kernel. Here each
/// other thread runs one job that takes the frame's work as it comes (`rayon::yield_now`)
/// and otherwise spins. Frames alternating in one process, 2 threads, 150 pairs: the
/// 512x512 sphere 0.92-0.97 of the time, the torus 0.94-1.00, the 1080p ones 0.94-1.00.
///
/// When frames are drawn in parallel (a batch of files, a contact sheet's cells), the
/// keepers take the other frames' work too. A keeper gives up after 1 ms with nothing to
/// take, so that no nesting of frames can hold a thread in it for long.
fn keep_awake<'s>(s: &rayon::Scope<'s>, done: &'s AtomicBool) {
    let here = rayon::current_thread_index();
    s.spawn_broadcast(move |_, thread| {
        if Some(thread.index()) == here {
            return;
        }
        let mut idle_since: Option<Instant> = None;
        while !done.load(Ordering::Acquire) {
            if rayon::yield_now() == Some(rayon::Yield::Executed) {
                idle_since = None;
            } else if idle_since.get_or_insert_with(Instant::now).elapsed() > KEEP_AWAKE_IDLE {
                return;
            } else {
                std::hint::spin_loop();
            }
        }
    });
}

/// How long [`keep_awake`]'s threads wait with nothing to take before they give up.
const KEEP_AWAKE_IDLE: Duration = Duration::from_millis(1);

/// What the vertex stage takes from the scene: the objects in eye space, the projection and
/// the lighting in eye space.
pub(crate) struct FrameInputs<'a> {
    pub objects: Vec<DrawObject<'a>>,
    pub clip_from_view: glam::DMat4,
    pub lighting: Illumination,
}

impl<'a> FrameInputs<'a> {
    pub(crate) fn new(scene: &'a Scene, options: &RenderOptions) -> Self {
        let view_from_world = scene.camera.view_from_world();
        let clip_from_view = scene.camera.clip_from_view(f64::from(options.width) / f64::from(options.height));
        let lighting = Illumination::new(scene, options.specular);
        let objects = scene
            .objects
            .iter()
            .map(|o| DrawObject {
                mesh: &o.mesh,
                view_from_object: view_from_world * o.world_from_object,
                material: o.material,
            })
            .collect();
        Self { objects, clip_from_view, lighting }
    }
}

/// What setup needs of the options: the image size, the culling, whether the fragment
/// stage will want perspective-correct barycentrics (Gouraud and Phong do, flat does not),
/// and which side leads (clockwise faces only if asked and nothing is culled: with culling,
/// the side left is drawn anyway).
pub(crate) fn target(options: &RenderOptions, clockwise_first: bool) -> Target {
    Target {
        width: options.width,
        height: options.height,
        cull: options.cull,
        barycentrics: options.shading != ShadingModel::Flat,
        clockwise_first: clockwise_first && options.cull == Cull::None,
    }
}

/// Which faces flat shading lights in the vertex stage: those of the side that leads, or
/// with front faces culled, all.
pub(crate) fn eager(target: &Target) -> Eager {
    match target.cull {
        Cull::Front => Eager::Every,
        _ if target.clockwise_first => Eager::Clockwise,
        _ => Eager::CounterClockwise,
    }
}

/// The fragment stage for a frame's set-up triangles.
pub(crate) fn shader<'a>(
    transformed: &'a Transformed,
    (objects, lighting): (&'a [DrawObject<'a>], &'a Illumination),
    triangles: &'a [[u32; 3]],
    setups: &'a Setups,
    options: &RenderOptions,
    background: [u8; 3],
) -> Shader<'a> {
    Shader {
        transformed,
        objects,
        lighting,
        triangles,
        setups,
        shading: options.shading,
        background,
        encoding: options.encoding,
        textured: options.shading != crate::ShadingModel::Phong && objects.iter().any(|o| o.mesh.textured()),
    }
}

fn render_with(renderer: &mut Renderer, scene: &Scene, options: &RenderOptions, image: &mut Image) -> Result<()> {
    let start = std::time::Instant::now();
    options.validate()?;
    scene.validate()?;
    let triangles: usize = scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    if triangles > MAX_TRIANGLES {
        return Err(Error::invalid("scene", format!("{triangles} triangles; one frame takes at most {MAX_TRIANGLES}")));
    }
    let (width, height) = (options.width, options.height);
    let FrameInputs { objects, clip_from_view, lighting } = FrameInputs::new(scene, options);

    let Renderer { transformed, setups, bins, stats, clockwise_first, pass_entries, .. } = renderer;
    let target = target(options, *clockwise_first);
    transformed.fill(&objects, &clip_from_view, &lighting, (options.shading, options.encoding), eager(&target));
    let vertex_done = std::time::Instant::now();
    let (transformed, setups_out, bins_out) = (&*transformed, setups, bins);
    let triangles = transformed.triangles(&objects);
    setup_triangles(&transformed.clip, triangles, target, setups_out);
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
    let background = options.encoding.encode(scene.background);
    let drawn = [AtomicUsize::new(0), AtomicUsize::new(0)];
    for rows in passes {
        if !whole {
            let bin_start = Instant::now();
            bins_out.fill_rows(setups_out, width, all_rows, rows.clone(), u64::MAX);
            bin_time += bin_start.elapsed();
        }
        let (setups, bins) = (&*setups_out, &*bins_out);
        let shader = shader(transformed, (&objects, &lighting), triangles, setups, options, background);
        let (label, paint) = (shader.label(), shader.paint());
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
                let t = first + tx;
                TILE_BUFFERS.with_borrow_mut(|(vis, batch)| {
                    let (x0, tw, th) = ((tx * TILE) as i32, rows[0].len() as i32 / 3, rows.len() as i32);
                    rasterize_tile(
                        vis,
                        (setups, triangles),
                        bins.lists(t),
                        x0,
                        y0 as i32,
                        tw,
                        th,
                        &label,
                        paint.as_ref(),
                    );
                    shader.shade_tile(vis, batch, x0, y0 as i32, rows);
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
    // either way). Back faces are set up in part, drawn after the front ones and mostly
    // skipped: right for a closed mesh seen from outside, but on one wound inside out, or
    // seen from inside, every face that shows is a back face, and the frame took twice as
    // long (the 20k sphere wound inside out at 512x512, 2 threads: flat 2.4 ms, Gouraud
    // 2.6 ms, against 1.2 and 1.4 ms for the sphere). Leading with the side that showed,
    // frames alternating: inside-out sphere 0.56 (512x512 Gouraud) and 0.73 (1080p Phong)
    // of the time, inside-out torus 0.63. The rule: a quarter as many back faces wrote a
    // pixel as front faces were drawn (the inside-out sphere: 6052 against 16262 tile
    // entries, its far side; once turned, 0 against 6446).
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

/// `image`'s buffer resized to `len` bytes, its old contents kept: for a caller that writes
/// every byte, so a frame of the same size needs no fresh (or zeroed) memory.
fn reuse_buffer(image: &mut Image, len: usize) -> Vec<u8> {
    let mut data = std::mem::take(&mut image.data);
    data.resize(len, 0);
    data
}

/// Each `k x k` block of `samples` to one pixel of `out`: the mean of its linear 8-bit
/// values, rounded (or, for sRGB, the mean encoded), rows in parallel.
fn downsample(samples: &Image, k: u32, encoding: Encoding, out: &mut Image) {
    let (k, sw) = (k as usize, samples.width as usize);
    let (width, height) = (samples.width / k as u32, samples.height / k as u32);
    let w = width as usize;
    let n = (k * k) as u32;
    let mut data = reuse_buffer(out, w * height as usize * 3);
    data.par_chunks_mut(w * 3).enumerate().for_each(|(y, row)| {
        let mut sums = vec![0u32; w * 3];
        for sy in y * k..(y + 1) * k {
            let src = &samples.data[sy * sw * 3..(sy + 1) * sw * 3];
            for (x, sum) in sums.chunks_exact_mut(3).enumerate() {
                for px in src[x * k * 3..(x + 1) * k * 3].chunks_exact(3) {
                    sum[0] += u32::from(px[0]);
                    sum[1] += u32::from(px[1]);
                    sum[2] += u32::from(px[2]);
                }
            }
        }
        for (out, sum) in row.chunks_exact_mut(3).zip(sums.chunks_exact(3)) {
            let rgb = match encoding {
                Encoding::Linear => [0, 1, 2].map(|i| ((sum[i] + n / 2) / n) as u8),
                Encoding::Srgb => {
                    let mean = |i: usize| sum[i] as f32 / (255 * n) as f32;
                    encoding.encode(glam::Vec3::new(mean(0), mean(1), mean(2)))
                }
            };
            out.copy_from_slice(&rgb);
        }
    });
    *out = Image { width, height, data };
}

#[cfg(test)]
mod tests {
    use super::{fill_empty_runs, tile_rows, RenderOptions, Renderer, TILE};
    use crate::color::Encoding;
    use crate::raster::Cull;
    use crate::shading::{ShadingModel, SpecularModel};
    use crate::{Material, Mesh, Scene};
    use glam::{DMat4, DVec3, Vec3};

    /// Which side leads (`Target::clockwise_first`) changes only the time a frame takes: a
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
