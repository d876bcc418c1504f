//! Triangle setup: the divide by `w`, the viewport transform, snapping to fixed point, and
//! the three edge functions with the top-left fill rule.
//!
//! Edge function `k` is zero on the edge opposite vertex `k` and equals twice the triangle's
//! area at vertex `k`, so `E_k / area2` is vertex `k`'s screen-space barycentric weight. The
//! functions are exact in 64-bit integers: two triangles sharing an edge evaluate it
//! identically, and the top-left rule gives each pixel centre on it to exactly one of them.
//!
//! Depth and the perspective-correct barycentrics are affine (or ratios of affine) functions
//! of the pixel position, so setup turns them into planes once per triangle; the rasteriser
//! and the shader then evaluate a plane with two multiply-adds per pixel.

use super::clip::{clip_triangle, outcode, Clipped};
use super::{Cull, ONE};
use glam::{Vec3, Vec4};
use rayon::prelude::*;
use wide::{f32x8, f64x4};

/// An affine function of the pixel position, `at + dx (x - x0) + dy (y - y0)`, where
/// `(x0, y0)` is the top-left pixel of the triangle's bounds (so values stay small and f32
/// keeps its precision at any image size).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Plane {
    pub at: f32,
    pub dx: f32,
    pub dy: f32,
}

/// A triangle ready to rasterise.
#[derive(Clone, Debug)]
pub(crate) struct Setup {
    /// Edge functions `E_k(X, Y) = a_k X + b_k Y + c_k` over fixed-point pixel coordinates,
    /// `>= 0` inside: `c_k` includes the fill rule (one less on edges that are neither top
    /// nor left, so their pixel centres fall outside).
    pub a: [i32; 3],
    pub b: [i32; 3],
    pub c: [i64; 3],
    /// Inclusive pixel bounds `[x0, y0, x1, y1]`, within the image.
    pub bounds: [i32; 4],
    /// Window depth.
    pub z: Plane,
    /// How rows are walked. Without a horizontal edge, a triangle's left (or right) side is
    /// one long edge from its top to its bottom vertex, and the other side is two short
    /// edges that meet at the middle vertex: `long` is the long edge, `short` the upper and
    /// lower short edges, `split` the first pixel row at or below the middle vertex, and
    /// `long_left` whether the long edge bounds spans on the left. `long == NO_WALK` marks a
    /// triangle with a horizontal edge, which the rasteriser walks with all three edges.
    pub long: u8,
    pub short: [u8; 2],
    pub long_left: bool,
    /// On the frame's leading side ([`Viewport::clockwise_first`]): counter-clockwise in NDC (a
    /// front face), or clockwise when the frame leads with those. The rasteriser draws the
    /// leading side first, and the other after it, judged against what the first drew.
    pub leads: bool,
    pub split: i32,
    /// Index of the source triangle.
    pub prim: u32,
    /// For a piece of a clipped triangle: index into [`Part::clipped`] of its vertices'
    /// barycentrics in the source triangle; [`NOT_CLIPPED`] otherwise.
    pub clipped: u32,
}

/// [`Setup::clipped`] of a whole triangle.
pub(crate) const NOT_CLIPPED: u32 = u32::MAX;

/// A back face set up only in part, until a tile needs it whole ([`Setups::resolve`]): its
/// pixel bounds, a lower bound of the depths it would write, and its source triangle.
/// ("Back" is the side that does not lead, [`Setup::leads`]: clockwise faces unless the
/// frame leads with them.)
///
/// Half of a closed mesh's faces or more face away, and behind the front faces a tile
/// draws first nearly all of them are skipped on their bounds and depth alone
/// (`rasterize`): the 20k sphere at 512x512 sets up 19.8k triangles, 16.3k back-face tile
/// entries, of which the tiles resolve the 2.6k that the silhouette crosses. A quarter of a
/// whole setup's size, it is also a quarter of the memory for setup to write and for
/// binning and the tiles to read.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Back {
    pub bounds: [i32; 4],
    pub z: f32,
    pub prim: u32,
}

/// A setup's perspective-correct barycentrics: `b_k = num[k] / den` (k = 1, 2; `b_0 = 1 - b_1 -
/// b_2`). Kept beside the setups, not in them, and only for the shadings that interpolate:
/// binning and the rasteriser stride through the setups, and a smaller record moves less
/// (136 bytes padded to 200: the 100k torus's binning 35% slower, setup and tiles 8%).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Barycentrics {
    pub num: [Plane; 2],
    pub den: Plane,
}

/// A triangle's attributes as `N` lanes of planes over the pixel position: their values at
/// the triangle's `origin` (its bounds' top-left pixel) and their steps per pixel in x and y.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Planes<const N: usize> {
    pub at: [f32; N],
    pub dx: [f32; N],
    pub dy: [f32; N],
    pub origin: [i32; 2],
}

impl<const N: usize> Default for Planes<N> {
    fn default() -> Self {
        Self { at: [0.0; N], dx: [0.0; N], dy: [0.0; N], origin: [0; 2] }
    }
}

impl<const N: usize> Planes<N> {
    /// The planes of the setup `s` whose barycentrics are `b`: `lanes(den, n1, n2)` maps the
    /// barycentric planes' values, then their x steps, then their y steps, to the lanes'.
    #[inline]
    pub fn new(s: &Setup, b: &Barycentrics, lanes: impl Fn(f32, f32, f32) -> [f32; N]) -> Self {
        let Barycentrics { num: [n1, n2], den } = b;
        Self {
            at: lanes(den.at, n1.at, n2.at),
            dx: lanes(den.dx, n1.dx, n2.dx),
            dy: lanes(den.dy, n1.dy, n2.dy),
            origin: [s.bounds[0], s.bounds[1]],
        }
    }
}

/// The set-up triangles of a frame, in draw order, as the per-chunk lists setup made them
/// (not concatenated: copying 100k 120-byte setups into one list cost a fifth of setup on the
/// 100k torus). A setup's id is `chunk << ID_SHIFT | index in the chunk`, or for a [`Back`]
/// `chunk << ID_SHIFT | (BACKS + index)`. Within a chunk, whole setups and backs each keep
/// the draw order, and binning merges them by source triangle.
#[derive(Default)]
pub(crate) struct Setups {
    parts: Vec<Part>,
    used: usize,
    /// Per-frame scratch kept for the next frame: outcode and window position per vertex.
    codes: Vec<u8>,
    screen: Vec<Screen>,
    /// What the frame was set up for (for [`Setups::resolve`]).
    viewport: Viewport,
}

/// One chunk's setups, and the barycentrics (in their source triangle) of the vertices of its
/// clipped pieces.
#[derive(Default)]
pub(crate) struct Part {
    pub tris: Vec<Setup>,
    /// The back faces set up in part, in draw order.
    pub backs: Vec<Back>,
    pub clipped: Vec<[Vec3; 3]>,
    /// Each setup's barycentrics, where the viewport wants them.
    pub bary: Vec<Barycentrics>,
}

/// Source triangles per setup chunk; a chunk makes at most 7 pieces per triangle, so its
/// setups' indices fit the id's low 14 bits. (Small enough that the 20k sphere's ten chunks
/// spread evenly over two threads; with 8192 it had three.)
const CHUNK: usize = 2048;
const ID_SHIFT: u32 = 14;
/// Where a chunk's [`Back`]s' indices start: past its at most `7 CHUNK` whole setups, so the
/// `CHUNK` backs end at `1 << ID_SHIFT`.
const BACKS: u32 = 7 * CHUNK as u32;
const _: () = assert!(BACKS as usize + CHUNK == 1 << ID_SHIFT);

/// The most triangles one frame takes: the chunk number must leave the id `u32::MAX` free,
/// which marks empty pixels.
pub(crate) const MAX_TRIANGLES: usize = CHUNK * ((1 << (32 - ID_SHIFT)) - 1);

impl Setups {
    /// The image the setups are for.
    #[inline]
    pub(crate) fn viewport(&self) -> &Viewport {
        &self.viewport
    }

    /// Whether the frame leads with clockwise faces ([`Viewport::clockwise_first`]): a setup
    /// is counter-clockwise in NDC where [`Setup::leads`] differs from it.
    #[inline]
    pub fn clockwise_first(&self) -> bool {
        self.viewport.clockwise_first
    }

    /// The setup with id `id` (a whole one: see [`Setups::back`]).
    #[inline]
    pub fn get(&self, id: u32) -> &Setup {
        &self.parts[(id >> ID_SHIFT) as usize].tris[(id & ((1 << ID_SHIFT) - 1)) as usize]
    }

    /// Whether `id` is a [`Back`]'s.
    #[inline]
    pub fn is_back(id: u32) -> bool {
        id & ((1 << ID_SHIFT) - 1) >= BACKS
    }

    /// The [`Back`] with id `id`, if it is one.
    #[inline]
    pub fn back(&self, id: u32) -> Option<&Back> {
        let index = (id & ((1 << ID_SHIFT) - 1)).checked_sub(BACKS)?;
        Some(&self.parts[(id >> ID_SHIFT) as usize].backs[index as usize])
    }

    /// The barycentrics of the setup `id` (set up for a viewport that wanted them).
    #[inline]
    pub fn bary(&self, id: u32) -> &Barycentrics {
        &self.parts[(id >> ID_SHIFT) as usize].bary[(id & ((1 << ID_SHIFT) - 1)) as usize]
    }

    /// The chunks in draw order, each with the id of its first whole setup (the others
    /// follow by one) and of its first [`Back`] (likewise).
    pub fn chunks(&self) -> impl Iterator<Item = ([u32; 2], &Part)> {
        self.parts[..self.used].iter().enumerate().map(|(c, p)| {
            let first = (c as u32) << ID_SHIFT;
            ([first, first + BACKS], p)
        })
    }

    /// How many setups there are, whole or [`Back`].
    pub fn len(&self) -> usize {
        self.parts[..self.used].iter().map(|p| p.tris.len() + p.backs.len()).sum()
    }

    /// The whole setup of the back face `b` (and its barycentrics if the frame wants them and
    /// `barycentrics`), the one setup would have made: `triangles` are the frame's, as set up.
    pub fn resolve(&self, b: &Back, triangles: &[[u32; 3]], barycentrics: bool) -> Option<(Setup, Barycentrics)> {
        let [i0, i1, i2] = triangles[b.prim as usize].map(|i| i as usize);
        let v = [self.screen[i0], self.screen[i1], self.screen[i2]];
        let viewport = Viewport { barycentrics: barycentrics && self.viewport.barycentrics, ..self.viewport };
        match setup_one(v, b.prim, NOT_CLIPPED, &viewport, false)? {
            Made::Whole(s, bary) => Some((s, bary)),
            Made::Back(_) => None,
        }
    }

    /// A vertex attribute of the piece `s` (whose id is `id`) as `[v0, v1 - v0, v2 - v0]`, so
    /// that its value at piece barycentrics `(b1, b2)` is `v0 + b1 (v1 - v0) + b2 (v2 - v0)`.
    /// `values` are the source triangle's; a clipped piece's corners are their barycentric
    /// combinations.
    #[inline]
    pub fn corners<T>(&self, id: u32, s: &Setup, values: [T; 3]) -> [T; 3]
    where
        T: Copy + std::ops::Mul<f32, Output = T> + std::ops::Add<Output = T> + std::ops::Sub<Output = T>,
    {
        let v = if s.clipped == NOT_CLIPPED {
            values
        } else {
            self.parts[(id >> ID_SHIFT) as usize].clipped[s.clipped as usize]
                .map(|b| values[0] * b.x + values[1] * b.y + values[2] * b.z)
        };
        [v[0], v[1] - v[0], v[2] - v[0]]
    }
}

/// What setup is for: the image size, which faces to skip, whether the fragment stage will
/// need perspective-correct barycentrics (Gouraud and Phong do, flat does not).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Viewport {
    pub width: u32,
    pub height: u32,
    pub cull: Cull,
    pub barycentrics: bool,
    /// Whether clockwise faces lead ([`Setup::leads`]; set only without culling, see
    /// `Frame::new`). The image is
    /// the same either way; the frame is faster when the leading side is the one that shows
    /// (see `Renderer`), which for a mesh wound inside out, or seen from inside, is the
    /// clockwise one.
    pub clockwise_first: bool,
}

/// Sets up every triangle of `clip` (clip-space positions) indexed by `triangles`, in order
/// (a clipped triangle gives its fan in order), dropping culled, empty and off-screen ones.
pub(crate) fn setup_triangles(clip: &[Vec4], triangles: &[[u32; 3]], viewport: Viewport, setups: &mut Setups) {
    // Chunks keep the output order independent of the thread count.
    // Outcodes once per vertex rather than once per corner (a third of the work on a mesh
    // where each vertex has six triangles).
    codes_and_screen(clip, &viewport, &mut setups.codes, &mut setups.screen);
    setups.viewport = viewport;
    let (codes, screen) = (&setups.codes, &setups.screen);
    let chunks = triangles.len().div_ceil(CHUNK);
    assert!(triangles.len() <= MAX_TRIANGLES, "render checks the triangle count");
    if setups.parts.len() < chunks {
        setups.parts.resize_with(chunks, Part::default);
    }
    setups.used = chunks;
    setups.parts[..chunks].par_iter_mut().zip(triangles.par_chunks(CHUNK)).enumerate().for_each(
        |(chunk, (part, tris))| setup_chunk(part, (chunk * CHUNK) as u32, tris, clip, codes, screen, &viewport),
    );
}

/// Sets up the triangles `tris`, the first of which is triangle `first`, into `part`. (Not
/// inlined into its parallel loop, so that profiles name it.)
#[inline(never)]
fn setup_chunk(
    part: &mut Part,
    first: u32,
    tris: &[[u32; 3]],
    clip: &[Vec4],
    codes: &[u8],
    screen: &[Screen],
    viewport: &Viewport,
) {
    let Part { tris: out, clipped, bary, backs } = part;
    out.clear();
    backs.clear();
    out.reserve(tris.len());
    clipped.clear();
    bary.clear();
    // Back faces of whole triangles are set up in part (unless culling picks a side: then
    // what is left is drawn anyway).
    let defer = viewport.cull == Cull::None;
    for (i, &[i0, i1, i2]) in tris.iter().enumerate() {
        let prim = first + i as u32;
        let (i0, i1, i2) = (i0 as usize, i1 as usize, i2 as usize);
        let c = [codes[i0], codes[i1], codes[i2]];
        if c[0] & c[1] & c[2] != 0 {
            continue; // wholly outside one plane
        }
        // Inside every plane (nearly all triangles): no clip-space positions needed.
        if c[0] | c[1] | c[2] == 0 {
            match setup_one([screen[i0], screen[i1], screen[i2]], prim, NOT_CLIPPED, viewport, defer) {
                Some(Made::Whole(s, b)) => {
                    out.push(s);
                    if viewport.barycentrics {
                        bary.push(b);
                    }
                }
                Some(Made::Back(b)) => backs.push(b),
                None => {}
            }
            continue;
        }
        if let Clipped::Polygon(poly) = clip_triangle([clip[i0], clip[i1], clip[i2]], c) {
            for k in 1..poly.len() - 1 {
                let v = [poly[0], poly[k], poly[k + 1]];
                let index = clipped.len() as u32;
                if let Some(Made::Whole(s, b)) =
                    setup_one(v.map(|v| Screen::of(v.pos, viewport)), prim, index, viewport, false)
                {
                    clipped.push(v.map(|v| v.bary));
                    out.push(s);
                    if viewport.barycentrics {
                        bary.push(b);
                    }
                }
            }
        }
    }
}

/// [`Setup::long`] of a triangle with a horizontal edge.
pub(crate) const NO_WALK: u8 = u8::MAX;

/// A vertex in window coordinates: snapped fixed-point x and y, window depth, `1 / w`.
/// Computed once per vertex rather than once per corner (a vertex has six triangles in a
/// closed mesh); only meaningful for vertices inside every clip plane.
#[derive(Clone, Copy, Debug, Default)]
struct Screen {
    x: i32,
    y: i32,
    z: f32,
    inv_w: f32,
}

impl Screen {
    /// The divide by `w`, the viewport transform (x right, y down: row 0 at the top) and the
    /// snap to 1/256 pixel.
    #[inline]
    fn of(v: Vec4, viewport: &Viewport) -> Self {
        let (w2, h2) = (viewport.width as f32 * 0.5, viewport.height as f32 * 0.5);
        let inv_w = 1.0 / v.w;
        let (x, y) = (v.x * inv_w, v.y * inv_w);
        let (xw, yw) = (x * w2 + w2, h2 - y * h2);
        Self {
            x: round_to_i64(xw * ONE as f32) as i32,
            y: round_to_i64(yw * ONE as f32) as i32,
            z: v.z * inv_w * 0.5 + 0.5,
            inv_w,
        }
    }

    /// [`Screen::of`] for eight vertices, with the same operations in lanes, so the same
    /// values (rounding half away from zero; truncation to `i32` is the `i64` one's for every
    /// vertex inside the guard band, the only ones whose window position is used).
    #[inline]
    fn of_x8(v: &[Vec4; 8], viewport: &Viewport) -> [Self; 8] {
        let lane = |f: fn(&Vec4) -> f32| f32x8::from(std::array::from_fn::<f32, 8, _>(|k| f(&v[k])));
        let (x, y, z, w) = (lane(|v| v.x), lane(|v| v.y), lane(|v| v.z), lane(|v| v.w));
        let (w2, h2) = (f32x8::splat(viewport.width as f32 * 0.5), f32x8::splat(viewport.height as f32 * 0.5));
        let inv_w = f32x8::ONE / w;
        let (x, y) = (x * inv_w, y * inv_w);
        let (xw, yw) = (x * w2 + w2, h2 - y * h2);
        let half = f32x8::splat(0.5);
        let snap = |v: f32x8| {
            let v = v * f32x8::splat(ONE as f32);
            (v + half.copysign(v)).fast_trunc_int().to_array()
        };
        let (sx, sy) = (snap(xw), snap(yw));
        let z = (z * inv_w * half + half).to_array();
        let inv_w = inv_w.to_array();
        std::array::from_fn(|k| Self { x: sx[k], y: sy[k], z: z[k], inv_w: inv_w[k] })
    }
}

/// Each vertex's outcode and window position ([`Screen::of`]), into `codes` and `screen`:
/// in parallel, eight window positions at a time. (Through `par_extend(map)`, a call and a
/// division per vertex: 0.40 ms of the 100k torus's setup at 512x512, 2 threads.)
fn codes_and_screen(clip: &[Vec4], viewport: &Viewport, codes: &mut Vec<u8>, screen: &mut Vec<Screen>) {
    const CHUNK: usize = 4096;
    // Same sizes from frame to frame keep the old contents: no clearing.
    codes.resize(clip.len(), 0);
    screen.resize(clip.len(), Screen::default());
    let outputs = codes.par_chunks_mut(CHUNK).zip(screen.par_chunks_mut(CHUNK));
    outputs.zip(clip.par_chunks(CHUNK)).for_each(|((codes, screen), clip)| {
        for (c, &p) in codes.iter_mut().zip(clip) {
            *c = outcode(p);
        }
        let mut groups = screen.chunks_exact_mut(8).zip(clip.chunks_exact(8));
        for (s, p) in &mut groups {
            s.copy_from_slice(&Screen::of_x8(p.try_into().expect("eight"), viewport));
        }
        let rest = screen.len() / 8 * 8;
        for (s, &p) in screen[rest..].iter_mut().zip(&clip[rest..]) {
            *s = Screen::of(p, viewport);
        }
    });
}

/// Whether an edge with inward normal `(a, b)` is a top or a left edge (y grows downwards):
/// left edges have the inside to their right (`a > 0`), top edges are horizontal with the
/// inside below (`a == 0`, `b > 0`).
#[inline]
fn is_top_left(a: i64, b: i64) -> bool {
    a > 0 || (a == 0 && b > 0)
}

/// `round(v)` without a call into libm (x86-64's baseline has no rounding instruction);
/// halves go away from zero.
#[inline]
fn round_to_i64(v: f32) -> i64 {
    (v + 0.5f32.copysign(v)) as i64
}

/// A lower bound of the depths the rasteriser writes for a triangle with window depths `z`
/// at its vertices, snapped extents `x` and `y` and twice its area `area2` (fixed point),
/// from these alone, without its planes.
///
/// At a covered pixel the exact plane lies between the least and the greatest `z`. The
/// float plane differs from it by the rounding of its coefficients to f32 and of its
/// evaluation `(at + dy fy) + dx fx`: at most `4.1 u S`, `u = 2^-24`, `S = |at| + |dx| fx +
/// |dy| fy`, with `fx, fy` at most the extents in pixels. `|dx| = |(z1 - z0) a1 + (z2 - z0)
/// a2| ONE / area2 <= 2 dz y ONE / area2` (`a_k` are differences of y), the same for `dy`
/// with x, and `|at| <= max |z| + |dx| x + |dy| y` (the plane's origin and the vertices lie
/// in the bounds), so `S <= max |z| + 8 dz (x y + ONE (x + y)) / area2`. Taken as
/// `5 u S + 2 u` below the least `z`, which also covers this function's own rounding.
/// Slivers, whose `S` is large, get a low bound: they are then resolved and checked
/// exactly. (`tests::a_back_faces_depth_floor_is_below_every_depth_it_writes`, and
/// `tests::a_back_faces_depth_floor_holds_where_its_plane_rounds_below_its_vertices`, which
/// fails without a margin.)
#[inline]
fn depth_floor(z: [f32; 3], x: i64, y: i64, area2: i64) -> f32 {
    let (lo, hi) = (z[0].min(z[1]).min(z[2]), z[0].max(z[1]).max(z[2]));
    let (x, y) = (x as f64, y as f64);
    let dz = f64::from(hi) - f64::from(lo);
    let s = f64::from(lo.abs().max(hi.abs())) + 8.0 * dz * (x * y + ONE as f64 * (x + y)) / area2 as f64;
    let u = f64::from(f32::EPSILON) / 2.0;
    (f64::from(lo) - (5.0 * s + 2.0) * u) as f32
}

/// Always inlined: called, it took its vertices through memory, and a 16-byte load of them
/// across two of the caller's 16-byte stores failed to forward (16% of its `perf` samples on
/// the 100k torus; 20.1 -> 19.2 ms per frame at 512x512 on one thread). With `defer`, a back
/// face is set up only in part, as a [`Back`].
#[inline(always)]
fn setup_one(v: [Screen; 3], prim: u32, clipped: u32, viewport: &Viewport, defer: bool) -> Option<Made> {
    // Written out index by index: with `[_; 3].map` and loops over k, LLVM called
    // `array::map` out of line through the stack and spilled most of the rest (the 100k
    // torus at 512x512, one thread: setup 8.2 -> 5.5 ms, best of 200).
    let Viewport { width, height, cull, barycentrics, clockwise_first } = *viewport;
    let (x0v, x1v, x2v) = (i64::from(v[0].x), i64::from(v[1].x), i64::from(v[2].x));
    let (y0v, y1v, y2v) = (i64::from(v[0].y), i64::from(v[1].y), i64::from(v[2].y));
    // Bounds first: most triangles of a dense mesh cover no pixel centre at all and stop here.
    // Pixel x is a candidate when its centre x * ONE + ONE / 2 lies within the snapped bounds.
    let half = ONE / 2;
    let lo = |m: i64| (m - half + ONE - 1).div_euclid(ONE);
    let hi = |m: i64| (m - half).div_euclid(ONE);
    let x0 = lo(x0v.min(x1v).min(x2v)).max(0);
    let y0 = lo(y0v.min(y1v).min(y2v)).max(0);
    let x1 = hi(x0v.max(x1v).max(x2v)).min(i64::from(width) - 1);
    let y1 = hi(y0v.max(y1v).max(y2v)).min(i64::from(height) - 1);
    if x0 > x1 || y0 > y1 {
        return None;
    }
    // Edge k runs from vertex k + 1 to vertex k + 2 (mod 3), opposite vertex k.
    let mut a = [y1v - y2v, y2v - y0v, y0v - y1v];
    let mut b = [x2v - x1v, x0v - x2v, x1v - x0v];
    let mut c = [
        (y2v - y1v) * x1v - (x2v - x1v) * y1v,
        (y0v - y2v) * x2v - (x0v - x2v) * y2v,
        (y1v - y0v) * x0v - (x1v - x0v) * y0v,
    ];
    let area2 = a[0] * x0v + b[0] * y0v + c[0];
    if area2 == 0 {
        return None;
    }
    // Counter-clockwise in NDC is clockwise on screen (y flips): negative area2 here.
    let ccw = area2 < 0;
    match cull {
        Cull::Back if !ccw => return None,
        Cull::Front if ccw => return None,
        _ => {}
    }
    let leads = ccw != clockwise_first;
    if defer && !leads {
        let bounds = [x0 as i32, y0 as i32, x1 as i32, y1 as i32];
        let x = x0v.max(x1v).max(x2v) - x0v.min(x1v).min(x2v);
        let y = y0v.max(y1v).max(y2v) - y0v.min(y1v).min(y2v);
        let z = depth_floor([v[0].z, v[1].z, v[2].z], x, y, area2.abs());
        return Some(Made::Back(Back { bounds, z, prim }));
    }
    if ccw {
        a = [-a[0], -a[1], -a[2]];
        b = [-b[0], -b[1], -b[2]];
        c = [-c[0], -c[1], -c[2]];
    }
    let area2 = area2.abs();
    // Screen-space barycentric k at the centre of pixel (x0 + x, y0 + y) is
    // E_k / area2 = (a_k ONE x + b_k ONE y + E_k(corner)) / area2: an affine function, and so
    // is any sum of the l_k weighted by per-vertex values.
    let (cx, cy) = (x0 * ONE + half, y0 * ONE + half);
    let inv_area = 1.0 / area2 as f64;
    // l_k's plane in lanes (at, dx, dy, 0): each plane below is then a few lane-wise f64
    // operations, the same as the scalar ones in the same order, so the same values.
    let inv_area = f64x4::splat(inv_area);
    let l = |k: usize| {
        f64x4::from([(a[k] * cx + b[k] * cy + c[k]) as f64, (a[k] * ONE) as f64, (b[k] * ONE) as f64, 0.0]) * inv_area
    };
    let l = [l(0), l(1), l(2)];
    let plane = |p: f64x4| {
        let [at, dx, dy, _] = p.to_array();
        Plane { at: at as f32, dx: dx as f32, dy: dy as f32 }
    };
    let weighted = |w: [f32; 3]| {
        let w = w.map(|w| f64x4::splat(f64::from(w)));
        plane(l[0] * w[0] + l[1] * w[1] + l[2] * w[2])
    };
    let z = weighted([v[0].z, v[1].z, v[2].z]);
    // Perspective-correct barycentrics (only the Gouraud and Phong fragment stages need them).
    let (num, den) = if barycentrics {
        let iw = [v[0].inv_w, v[1].inv_w, v[2].inv_w];
        // b_k's numerator is l_k / w_k alone: one product per term, not a weighted sum of zeros.
        let one = |k: usize| plane(l[k] * f64x4::splat(f64::from(iw[k])));
        ([one(1), one(2)], weighted(iw))
    } else {
        ([Plane::default(); 2], Plane::default())
    };
    // The fill rule, folded into c: a pixel on an edge that is neither top nor left is out.
    c[0] -= i64::from(!is_top_left(a[0], b[0]));
    c[1] -= i64::from(!is_top_left(a[1], b[1]));
    c[2] -= i64::from(!is_top_left(a[2], b[2]));
    // The long edge is the one opposite the middle vertex in y; with all three y distinct no
    // edge is horizontal (a horizontal edge has a = 0).
    let (long, short, long_left, split) = if a[0] == 0 || a[1] == 0 || a[2] == 0 {
        (NO_WALK, [NO_WALK; 2], false, 0)
    } else {
        // All three y are distinct here.
        let ys = [y0v, y1v, y2v];
        let top = if y0v < y1v && y0v < y2v {
            0
        } else if y1v < y2v {
            1
        } else {
            2
        };
        let bottom = if y0v > y1v && y0v > y2v {
            0
        } else if y1v > y2v {
            1
        } else {
            2
        };
        let mid = 3 - top - bottom;
        // Edge k is opposite vertex k: top-mid is opposite the bottom vertex, mid-bottom
        // opposite the top one. Rows whose centre is at or below the middle vertex are the
        // lower half (at its exact height both halves give the same span).
        let split = (ys[mid] - half + ONE - 1).div_euclid(ONE);
        (mid as u8, [bottom as u8, top as u8], a[mid] > 0, split as i32)
    };
    let setup = Setup {
        long,
        short,
        long_left,
        leads,
        split,
        a: [a[0] as i32, a[1] as i32, a[2] as i32],
        b: [b[0] as i32, b[1] as i32, b[2] as i32],
        c,
        bounds: [x0 as i32, y0 as i32, x1 as i32, y1 as i32],
        z,
        prim,
        clipped,
    };
    Some(Made::Whole(setup, Barycentrics { num, den }))
}

/// What [`setup_one`] makes of a triangle.
enum Made {
    Whole(Setup, Barycentrics),
    Back(Back),
}

#[cfg(test)]
mod tests {
    use super::{Screen, Vec4, Viewport};

    /// Eight window positions at a time are the scalar ones, bit for bit: random vertices over
    /// the guard band at several image sizes, and vertices whose snapped coordinates fall on
    /// halves of 1/256 pixel (where rounding away from zero shows).
    #[test]
    fn window_positions_in_lanes_are_the_scalar_ones() {
        let mut next = crate::xorshift(0x2545_f491_4f6c_dd1du64);
        let mut rnd = || (next() >> 40) as f32 / (1u64 << 24) as f32;
        for (width, height) in [(512, 512), (1920, 1080), (7, 3), (16384, 16384)] {
            let viewport = Viewport { width, height, ..Viewport::default() };
            for round in 0..200 {
                let v: [Vec4; 8] = std::array::from_fn(|k| {
                    let w = 0.1 + 10.0 * rnd();
                    if round % 4 == 0 {
                        // x on a half step: x_ndc = 2 (m + 1/2) / (256 width) - 1.
                        let m = (rnd() * 256.0 * width as f32) as i64 - k as i64;
                        let x = 2.0 * (m as f32 + 0.5) / (256.0 * width as f32) - 1.0;
                        Vec4::new(x * w, -x * w, (2.0 * rnd() - 1.0) * w, w)
                    } else {
                        Vec4::new((4.0 * rnd() - 2.0) * w, (4.0 * rnd() - 2.0) * w, (2.0 * rnd() - 1.0) * w, w)
                    }
                });
                let lanes = Screen::of_x8(&v, &viewport);
                for (k, v) in v.iter().enumerate() {
                    let (a, b) = (Screen::of(*v, &viewport), lanes[k]);
                    assert_eq!((a.x, a.y), (b.x, b.y), "{v} at {width}x{height}");
                    assert_eq!((a.z.to_bits(), a.inv_w.to_bits()), (b.z.to_bits(), b.inv_w.to_bits()), "{v}");
                }
            }
        }
    }
}
