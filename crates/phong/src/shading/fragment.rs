//! The fragment stage: one colour per visible pixel of a tile, from its visibility buffer.
//!
//! Flat shading looks up its triangle's colour; Gouraud's colours were painted by the
//! rasteriser from planes this stage made (`Shader::paint`; in sRGB they are interpolated
//! here, run by run); Phong interpolates eye-space position and normal, gathers them for the
//! whole tile, then lights them 32 at a time (`illuminate_groups`). Attributes are
//! interpolated perspective-correct, from the source triangle's three vertices even when it
//! was clipped.

use super::illumination::Illumination;
use super::illumination::{illuminate_groups, illuminate_x8, Vec3x8};
use super::ShadingModel;
use crate::color::{srgb_from_linear, to_rgb8_x8, Encoding};
use crate::raster::{Barycentrics, ColorPlanes, Plane, Planes, Setup, Setups, Visibility, EMPTY, LANE, TILE};
use crate::shading::vertex::{DrawObject, LateLight, Transformed, LATE};
use wide::{f32x8, i32x8, CmpEq};

/// What shading a tile needs, shared by every tile of a frame.
pub(crate) struct Shader<'a> {
    pub transformed: &'a Transformed,
    /// The objects and the lighting the vertex stage had, for faces it left unlit.
    pub objects: &'a [DrawObject<'a>],
    pub lighting: &'a Illumination,
    pub triangles: &'a [[u32; 3]],
    pub setups: &'a Setups,
    pub shading: ShadingModel,
    pub background: [u8; 3],
    pub encoding: Encoding,
}

/// Phong pixels waiting to be lit [`BATCH`] at a time: eye-space positions and normals in
/// lanes, where they go in the tile, and their material. Runs append eight interpolated
/// lanes at once at `len` (fewer at a run's end), so the arrays hold eight more: when
/// `BATCH` are in they are lit, and what lies past them moves down. Fixed-size arrays, so
/// gathering has no bounds checks (a tile-sized structure of arrays spent a fifth of the
/// gather on index checks).
pub(crate) struct Batch {
    p: [[f32; BATCH_ROOM]; 3],
    n: [[f32; BATCH_ROOM]; 3],
    pixel: [u32; BATCH_ROOM],
    material: u32,
    /// Pixels waiting, below `BATCH` between appends.
    len: usize,
    /// Phong's planes per slot.
    phong: SlotPlanes<PhongPlanes>,
    /// Flat shading's labels, with the faces lit late lit.
    labels: Vec<u32>,
}

impl Batch {
    pub(crate) fn new() -> Self {
        Self {
            p: [[0.0; BATCH_ROOM]; 3],
            n: [[0.0; BATCH_ROOM]; 3],
            pixel: [0; BATCH_ROOM],
            material: 0,
            len: 0,
            phong: SlotPlanes::default(),
            labels: Vec::new(),
        }
    }

    /// Appends the first `count` (1 to 8) of eight pixels whose first lies at `pixel`.
    #[inline]
    fn push(&mut self, p: Vec3x8, n: Vec3x8, pixel: u32, count: usize) {
        let at = self.len;
        for c in 0..3 {
            self.p[c][at..at + 8].copy_from_slice(&p[c].to_array());
            self.n[c][at..at + 8].copy_from_slice(&n[c].to_array());
        }
        for (k, slot) in self.pixel[at..at + 8].iter_mut().enumerate() {
            *slot = pixel + k as u32;
        }
        self.len += count;
    }

    /// Appends one pixel.
    #[inline]
    fn push_one(&mut self, p: glam::Vec3, n: glam::Vec3, pixel: u32) {
        let g = self.len;
        (self.p[0][g], self.p[1][g], self.p[2][g]) = (p.x, p.y, p.z);
        (self.n[0][g], self.n[1][g], self.n[2][g]) = (n.x, n.y, n.z);
        self.pixel[g] = pixel;
        self.len += 1;
    }

    /// After lighting the first `BATCH`: the rest moves down.
    #[inline]
    fn shift(&mut self) {
        for c in 0..3 {
            self.p[c].copy_within(BATCH..BATCH_ROOM, 0);
            self.n[c].copy_within(BATCH..BATCH_ROOM, 0);
        }
        self.pixel.copy_within(BATCH..BATCH_ROOM, 0);
        self.len -= BATCH;
    }
}

/// A shading's planes per slot of a tile, made on the slot's first run and kept for its
/// other runs (a triangle's runs are its rows). Each carries the number of the tile it was
/// made in, so that no tile clears them (the 100k torus's tiles have a thousand slots, most
/// of one run).
#[derive(Default)]
struct SlotPlanes<T> {
    planes: Vec<(u32, T)>,
    /// This tile's number, never 0 once a tile has started.
    tile: u32,
}

impl<T: Copy + Default> SlotPlanes<T> {
    /// Starts a tile of `slots` slots.
    fn start(&mut self, slots: usize) {
        self.tile = self.tile.wrapping_add(1);
        if self.tile == 0 {
            self.planes.clear();
            self.tile = 1;
        }
        if self.planes.len() < slots {
            self.planes.resize(slots, (0, T::default()));
        }
    }

    /// The planes of `slot`, made by `make` on its first call in this tile.
    #[inline]
    fn get(&mut self, slot: u32, make: impl FnOnce() -> T) -> &T {
        let (made, planes) = &mut self.planes[slot as usize];
        if *made != self.tile {
            (*made, *planes) = (self.tile, make());
        }
        planes
    }
}

/// Where the run that starts at the tile's `(x, y)` lies from its triangle's `origin`, the
/// top-left pixel of its bounds: `(fx, fy)` of the run's first pixel.
#[inline]
fn from_origin(origin: [i32; 2], x0: i32, y0: i32, x: usize, y: usize) -> (f32, f32) {
    ((x0 + x as i32 - origin[0]) as f32, (y0 + y as i32 - origin[1]) as f32)
}

/// A run's perspective-correct barycentric planes along x: `b_k = (n_k + dx_k fx) / (den +
/// dx_0 fx)` at `fx = fx0 + i` for the run's pixel `i`.
struct RunPlanes {
    fx0: f32,
    den: f32,
    n1: f32,
    n2: f32,
    dx: [f32; 3],
}

impl RunPlanes {
    /// `(b1, b2)` at the run's pixel `i`.
    #[inline]
    fn at(&self, i: usize) -> (f32, f32) {
        let fx = self.fx0 + i as f32;
        let inv = 1.0 / (self.den + self.dx[0] * fx);
        ((self.n1 + self.dx[1] * fx) * inv, (self.n2 + self.dx[2] * fx) * inv)
    }
}

/// A Phong triangle's eye-space position and normal as planes, like Gouraud's colour ([`Shader::paint`]): the
/// position is `N_p / den` for `N_p = p0 den + p1 n1 + p2 n2`, and the normal is `N_q`, the
/// same for the normal's corners, not divided by `den`: lighting normalises it, and `den`
/// is positive. Lanes (p.x, p.y, p.z, n.x, n.y, n.z, den, unused); a pixel costs one division
/// and nine multiply-adds, not the two barycentrics and two weighted sums of three corners
/// (1080p sphere: 160 -> 143 M instructions per frame). Its material too.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PhongPlanes {
    planes: Planes<8>,
    material: u32,
}

/// The runs of tile row `y` (`w` pixels): `(x, end, slot)` for the pixels `x .. end` that
/// show the same slot (`EMPTY`, with no label: no triangle, the background).
#[inline]
fn runs(vis: &Visibility, y: usize, w: usize) -> impl Iterator<Item = (usize, usize, u32)> + '_ {
    // Runs of pixels showing the same triangle: its data is fetched once per run, and along
    // the run only the planes' x terms change. (Per pixel, fetching and mapping the
    // triangle's vertices cost more than the interpolation itself.)
    let slots = &vis.slot[y * TILE..y * TILE + TILE + 8];
    let mut x = 0;
    std::iter::from_fn(move || {
        (x < w).then(|| {
            let slot = slots[x];
            let end = run_end(slots, x, w, slot);
            let run = (x, end, slot);
            x = end;
            run
        })
    })
}

/// The end of the run of `slot` that starts at `start`: the first `x` in `start + 1 ..= w`
/// with `slots[x] != slot` (or `w`), comparing eight at a time. `slots` reaches at least 8
/// past `w`.
/// (Scanning one id at a time cost as much as shading the 1080p flat sphere.)
#[inline]
fn run_end(slots: &[u32], start: usize, w: usize, slot: u32) -> usize {
    let want = i32x8::splat(slot as i32);
    let mut end = start + 1;
    while end < w {
        let lanes: [u32; 8] = slots[end..end + 8].try_into().unwrap();
        let same = i32x8::from(lanes.map(|v| v as i32)).cmp_eq(want).move_mask() as u32;
        let n = (!same).trailing_zeros() as usize;
        end += n;
        if n < 8 {
            break;
        }
    }
    end.min(w)
}

/// Phong pixels lit at once: four groups of eight, whose chains of square roots, divisions
/// and powers the CPU overlaps ([`illuminate_groups`]: one test for the power, then
/// straight-line code). Two groups lit one after the other took 0.91 of one group's time
/// on the 1080p sphere (0.94 at 512x512 and on the 1080p torus). Against that, on the 1080p
/// sphere with the half vector, groups lit together take: two 0.97 (the median of four
/// runs of `scripts/ab-versions.sh`), three 0.92 to 0.93, four 0.90 to 0.91 (0.98 to 1.00
/// of three: within the noise, but never worse on the sphere). Each run: 200 to 300 frame
/// pairs, 2 threads.
const BATCH: usize = 32;

/// A batch's room: a run appends eight lanes at a time, at most `BATCH - 1` in.
const BATCH_ROOM: usize = BATCH + 8;

/// Phong runs this short or shorter are interpolated pixel by pixel.
const SHORT_RUN: usize = 2;

/// A batch pixel's place in the tile: row in the high bits, column (below `TILE`) in the low.
const ROW_SHIFT: u32 = 8;

/// Eight packed colours (see [`pack`]) as 24 bytes of RGB, then 8 of zeros.
#[inline]
fn rgb8_x8(c: [u32; 8]) -> [u8; 32] {
    let mut bytes = [0u8; 32];
    for (k, c) in c.iter().enumerate() {
        bytes[3 * k..3 * k + 3].copy_from_slice(&c.to_le_bytes()[..3]);
    }
    bytes
}

/// An RGB colour as the rasteriser's label of a flat-shaded triangle: `0x00bbggrr`, never
/// `EMPTY`.
#[inline]
fn pack([r, g, b]: [u8; 3]) -> u32 {
    u32::from_le_bytes([r, g, b, 0])
}

/// Flat shading's pixels: the tile rows `rows` (RGB), from the tile's `slots` (row stride
/// `TILE`) and each slot's `labels` (packed colours); an [`EMPTY`] slot shows `background`.
fn write_flat(slots: &[u32], labels: &[u32], background: [u8; 3], rows: &mut [&mut [u8]]) {
    let Some(&first) = labels.first() else {
        for row in rows.iter_mut() {
            for rgb in row.chunks_exact_mut(3) {
                rgb.copy_from_slice(&background);
            }
        }
        return;
    };
    let background = pack(background);
    // Without branches: an [`EMPTY`] slot reads the first label and then keeps the
    // background (a bounds check's branch mispredicted along every silhouette).
    let color = |slot: u32| {
        let known = (slot as usize) < labels.len();
        let label = *labels.get(slot as usize).unwrap_or(&first);
        if known {
            label
        } else {
            background
        }
    };
    for (y, row) in rows.iter_mut().enumerate() {
        let w = row.len() / 3;
        let slots = &slots[y * TILE..y * TILE + w];
        // Eight pixels, 24 bytes, as three 64-bit words (pixel by pixel, with a 4-byte
        // store each, this was 12% of the 512x512 flat sphere's samples on one thread).
        let mut groups = row.chunks_exact_mut(24);
        for (out, slots) in groups.by_ref().zip(slots.chunks_exact(8)) {
            let c: [u64; 8] = std::array::from_fn(|k| u64::from(color(slots[k])));
            let words = [
                c[0] | c[1] << 24 | c[2] << 48,
                c[2] >> 16 | c[3] << 8 | c[4] << 32 | c[5] << 56,
                c[5] >> 8 | c[6] << 16 | c[7] << 40,
            ];
            for (out, word) in out.chunks_exact_mut(8).zip(words) {
                out.copy_from_slice(&word.to_le_bytes());
            }
        }
        let done = w / 8 * 8;
        for (out, &slot) in groups.into_remainder().chunks_exact_mut(3).zip(&slots[done..]) {
            out.copy_from_slice(&color(slot).to_le_bytes()[..3]);
        }
    }
}

impl Shader<'_> {
    /// What the rasteriser keeps per pixel for this shading (see `rasterize_tile`): the
    /// setup's id, or for flat shading the face's colour, packed. Flat shading then needs
    /// no runs or lookups, only a store per pixel. (1080p flat sphere, one thread, best of 5
    /// alternating medians: 14.5 -> 12.6 ms, for only 86 -> 82 M instructions: the run ends
    /// were mispredicted branches.) A face the vertex stage left unlit is labelled to be lit
    /// with the tile's others ([`Transformed::flat_label`]).
    pub(crate) fn label(&self) -> impl Fn(u32, &Setup) -> u32 + '_ {
        let flat = self.shading == ShadingModel::Flat;
        let two_sided = self.lighting.two_sided;
        move |id, s| if flat { self.transformed.flat_label(s.prim, two_sided && self.shows_back(s)) } else { id }
    }

    /// Whether the setup `s` shows the back of its triangle (clockwise in NDC): what
    /// two-sided lighting lights with the normal reversed.
    #[inline]
    fn shows_back(&self, s: &Setup) -> bool {
        s.front == self.setups.clockwise_first()
    }

    /// Shades the tile at `(x0, y0)` whose rows are `rows` (each `w` RGB pixels, straight in
    /// the image), from its visibility `vis`, labelled by [`Shader::label`].
    pub(crate) fn shade_tile(&self, vis: &Visibility, batch: &mut Batch, x0: i32, y0: i32, rows: &mut [&mut [u8]]) {
        match self.shading {
            ShadingModel::Flat => self.shade_flat(vis, batch, rows),
            ShadingModel::Gouraud => self.shade_gouraud(vis, x0, y0, rows),
            ShadingModel::Phong => self.shade_phong(vis, batch, x0, y0, rows),
        }
    }

    /// The planes of the run that starts at the tile's `(x, y)` in the piece `s`.
    #[inline]
    fn run_planes(s: &Setup, b: &Barycentrics, x0: i32, y0: i32, x: usize, y: usize) -> RunPlanes {
        let (fx0, fy) = from_origin([s.bounds[0], s.bounds[1]], x0, y0, x, y);
        let row_of = |p: &Plane| p.at + p.dy * fy;
        let (den, n1, n2) = (row_of(&b.den), row_of(&b.num[0]), row_of(&b.num[1]));
        // b1 and b2 of the run's pixels, in the (possibly clipped) piece.
        let dx = [b.den.dx, b.num[0].dx, b.num[1].dx];
        RunPlanes { fx0, den, n1, n2, dx }
    }

    /// Gouraud's tile. In linear encoding the rasteriser painted it ([`Shader::paint`]), and
    /// each pixel is its colour or the background. Otherwise, run by run, each pixel is its
    /// interpolated colour, encoded.
    fn shade_gouraud(&self, vis: &Visibility, x0: i32, y0: i32, rows: &mut [&mut [u8]]) {
        if self.encoding == Encoding::Linear {
            self.shade_painted(vis, rows);
            return;
        }
        let background = self.background_row();
        for (y, row) in rows.iter_mut().enumerate() {
            let w = row.len() / 3;
            for (x, end, slot) in runs(vis, y, w) {
                let Some(&id) = vis.labels.get(slot as usize) else {
                    row[3 * x..3 * end].copy_from_slice(&background[3 * x..3 * end]);
                    continue;
                };
                let (s, b) = self.setup_of(vis, slot, id);
                let tri = self.triangles[s.prim as usize].map(|v| v as usize);
                let colors = self.vertex_colors(s);
                let [c0, d1, d2] = self.setups.corners(id, s, tri.map(|v| colors[v]));
                let planes = Self::run_planes(s, b, x0, y0, x, y);
                for (i, rgb) in row[3 * x..3 * end].chunks_exact_mut(3).enumerate() {
                    let (b1, b2) = planes.at(i);
                    rgb.copy_from_slice(&self.encoding.encode(c0 + d1 * b1 + d2 * b2));
                }
            }
        }
    }

    /// What the rasteriser paints, if anything: for Gouraud shading in linear encoding, each
    /// triangle's colour as [`ColorPlanes`]. Colour is `c0 + d1 b1 + d2 b2` with `b_k = n_k /
    /// den`, so `255 c + 1/2` is `N / den` for `N = (255 c0 + 1/2) den + 255 d1 n1 + 255 d2
    /// n2`, per channel a plane like `den`. A pixel costs one division for all three channels
    /// and a multiply-add per channel (the barycentrics and then `255 (c0 + d1 b1 + d2 b2) +
    /// 1/2` took twice the operations: 1080p sphere, 92 -> 80 M instructions per frame). The
    /// rounding differs from the per-pixel formula's in the last bits, so a channel can differ
    /// by one where `255 c + 1/2` lies that close to a whole number (12 pixels of the 1080p
    /// sphere, 3 of the 1080p torus); the value depends only on the triangle and the pixel,
    /// never on the tile.
    pub(crate) fn paint(&self) -> Option<impl Fn(u32, &Setup, &Barycentrics) -> ColorPlanes + '_> {
        let paints = self.shading == ShadingModel::Gouraud && self.encoding == Encoding::Linear;
        paints.then_some(move |id, s: &Setup, b: &Barycentrics| {
            let tri = self.triangles[s.prim as usize];
            let colors = self.vertex_colors(s);
            let v = |k: usize| colors[tri[k] as usize];
            let [c0, d1, d2] = self.setups.corners(id, s, [v(0), v(1), v(2)]);
            let (e, f, g) = (c0 * 255.0 + glam::Vec3::splat(0.5), d1 * 255.0, d2 * 255.0);
            Planes::new(s, b, |den, n1, n2| {
                let v = e * den + f * n1 + g * n2;
                [v.x, v.y, v.z, den]
            })
        })
    }

    /// Gouraud's vertex colours for the setup `s`: those lit with the normals reversed where
    /// two-sided lighting shows its back.
    #[inline]
    fn vertex_colors(&self, s: &Setup) -> &[glam::Vec3] {
        let t = self.transformed;
        if self.lighting.two_sided && self.shows_back(s) {
            &t.vertex_back
        } else {
            &t.vertex_color
        }
    }

    /// Phong's tile: runs are interpolated into the batch, which lights them as it fills. A
    /// slot's planes are made on its first run in the tile and kept ([`SlotPlanes`]: the 1080p
    /// sphere's triangles span about seven rows).
    fn shade_phong(&self, vis: &Visibility, batch: &mut Batch, x0: i32, y0: i32, rows: &mut [&mut [u8]]) {
        let background = self.background_row();
        batch.phong.start(vis.labels.len());
        batch.len = 0;
        for y in 0..rows.len() {
            let w = rows[y].len() / 3;
            for (x, end, slot) in runs(vis, y, w) {
                let Some(&id) = vis.labels.get(slot as usize) else {
                    rows[y][3 * x..3 * end].copy_from_slice(&background[3 * x..3 * end]);
                    continue;
                };
                let PhongPlanes { planes: g, material } = *batch.phong.get(slot, || self.phong_planes(vis, slot, id));
                if material != batch.material {
                    self.light_batch(batch, rows);
                    batch.material = material;
                }
                let (fx0, fy) = from_origin(g.origin, x0, y0, x, y);
                let row = (f32x8::from(g.at) + f32x8::from(g.dy) * f32x8::splat(fy)).to_array();
                let pixel = ((y as u32) << ROW_SHIFT) | x as u32;
                if end - x <= SHORT_RUN {
                    // Pixel by pixel: eight lanes for one or two pixels cost more. The same
                    // operations as `phong_run`'s lanes, so the same values.
                    let d = &g.dx;
                    for i in 0..end - x {
                        let fx = fx0 + i as f32;
                        let inv = 1.0 / (row[6] + d[6] * fx);
                        let at = |k: usize| row[k] + d[k] * fx;
                        let p = glam::Vec3::new(at(0) * inv, at(1) * inv, at(2) * inv);
                        batch.push_one(p, glam::Vec3::new(at(3), at(4), at(5)), pixel + i as u32);
                        if batch.len == BATCH {
                            self.light_batch(batch, rows);
                        }
                    }
                } else {
                    self.phong_run(batch, rows, &row, &g.dx, fx0, end - x, pixel);
                }
            }
        }
        self.light_batch(batch, rows);
    }

    /// The setup `id` in the tile's `slot` and its barycentrics: resolved by the tile if it
    /// was deferred.
    #[inline]
    fn setup_of<'v>(&'v self, vis: &'v Visibility, slot: u32, id: u32) -> (&'v Setup, &'v Barycentrics) {
        if Setups::is_back(id) {
            vis.resolved(slot).expect("a back face that shows was resolved")
        } else {
            (self.setups.get(id), self.setups.bary(id))
        }
    }

    /// [`PhongPlanes`] of the setup `id` in the tile's `slot`. Always inlined: called also
    /// by the probe, LLVM kept it out of line, a call per slot, and the 100k torus's Phong
    /// frames at 512x512 took 4-5% longer.
    #[inline(always)]
    fn phong_planes(&self, vis: &Visibility, slot: u32, id: u32) -> PhongPlanes {
        let t = self.transformed;
        let (s, b) = self.setup_of(vis, slot, id);
        let prim = s.prim as usize;
        let tri = self.triangles[prim];
        let v = |a: &[glam::Vec3], k: usize| a[tri[k] as usize];
        let [p0, p1, p2] = self.setups.corners(id, s, [v(&t.eye_pos, 0), v(&t.eye_pos, 1), v(&t.eye_pos, 2)]);
        let [q0, q1, q2] = self.setups.corners(id, s, [v(&t.eye_normal, 0), v(&t.eye_normal, 1), v(&t.eye_normal, 2)]);
        // Two-sided lighting lights a back with the normal reversed: negated planes.
        let [q0, q1, q2] = if self.lighting.two_sided && self.shows_back(s) { [-q0, -q1, -q2] } else { [q0, q1, q2] };
        let planes = Planes::new(s, b, |den, n1, n2| {
            let (p, q) = (p0 * den + p1 * n1 + p2 * n2, q0 * den + q1 * n1 + q2 * n2);
            [p.x, p.y, p.z, q.x, q.y, q.z, den, 0.0]
        });
        PhongPlanes { planes, material: t.object_of(s.prim) as u32 }
    }

    /// Appends a run of `n` Phong pixels, the first at `pixel` and `fx0` from its triangle's
    /// origin, to the batch eight at a time, from its planes' values on this row `row` and
    /// their steps `dx` (see [`PhongPlanes`]), lighting as batches fill.
    #[expect(clippy::too_many_arguments, reason = "a run's planes, place and extent")]
    #[inline]
    fn phong_run(
        &self,
        batch: &mut Batch,
        rows: &mut [&mut [u8]],
        row: &[f32; 8],
        dx: &[f32; 8],
        fx0: f32,
        n: usize,
        pixel: u32,
    ) {
        let splat = f32x8::splat;
        let (r, d) = (|k: usize| splat(row[k]), |k: usize| splat(dx[k]));
        let (rp, dp) = ([r(0), r(1), r(2)], [d(0), d(1), d(2)]);
        let (rq, dq) = ([r(3), r(4), r(5)], [d(3), d(4), d(5)]);
        let (den, dden) = (r(6), d(6));
        // fx0, k and i are whole numbers below 2^24, so (fx0 + k) + i is exactly fx0 + i + k.
        let fx0 = splat(fx0) + LANE;
        let mut i = 0;
        while i < n {
            let fx = fx0 + splat(i as f32);
            let inv = f32x8::ONE / (den + dden * fx);
            let p = [(rp[0] + dp[0] * fx) * inv, (rp[1] + dp[1] * fx) * inv, (rp[2] + dp[2] * fx) * inv];
            let q = [rq[0] + dq[0] * fx, rq[1] + dq[1] * fx, rq[2] + dq[2] * fx];
            batch.push(p, q, pixel + i as u32, (n - i).min(8));
            if batch.len >= BATCH {
                self.light_batch(batch, rows);
            }
            i += 8;
        }
    }

    /// A tile the rasteriser painted: each pixel is its colour, or where no triangle covers
    /// it, the background. Eight pixels at a time, stored as 32 bytes (the last 8 written
    /// again by the next group) where the row has room, else pixel by pixel.
    fn shade_painted(&self, vis: &Visibility, rows: &mut [&mut [u8]]) {
        let background = pack(self.background);
        let (empty, fill) = (i32x8::splat(EMPTY as i32), i32x8::splat(background as i32));
        for (y, row) in rows.iter_mut().enumerate() {
            let (w, at) = (row.len() / 3, y * TILE);
            let mut x = 0;
            while 3 * x + 32 <= row.len() {
                let lanes =
                    |v: &[u32]| i32x8::from(<[u32; 8]>::try_from(&v[at + x..at + x + 8]).unwrap().map(|v| v as i32));
                let color = lanes(&vis.slot).cmp_eq(empty).blend(fill, lanes(&vis.color));
                row[3 * x..3 * x + 32].copy_from_slice(&rgb8_x8(color.to_array().map(|c| c as u32)));
                x += 8;
            }
            for x in x..w {
                let c = if vis.slot[at + x] == EMPTY { background } else { vis.color[at + x] };
                row[3 * x..3 * x + 3].copy_from_slice(&c.to_le_bytes()[..3]);
            }
        }
    }

    /// Flat shading's tile: each slot's label is its triangle's colour, packed, or says the
    /// face is still to light (those are lit first, together); an `EMPTY` slot has none, and
    /// shows the background.
    fn shade_flat(&self, vis: &Visibility, batch: &mut Batch, rows: &mut [&mut [u8]]) {
        if !vis.labels.iter().any(|&l| l & LATE != 0) {
            write_flat(&vis.slot, &vis.labels, self.background, rows);
            return;
        }
        // Faces to light first: in a copy of the labels (the visibility is shared).
        batch.labels.clear();
        batch.labels.extend_from_slice(&vis.labels);
        let frame = LateLight { objects: self.objects, lighting: self.lighting, encoding: self.encoding };
        self.transformed.light_late(&frame, &mut batch.labels);
        write_flat(&vis.slot, &batch.labels, self.background, rows);
    }

    /// A tile row of background pixels.
    fn background_row(&self) -> [u8; 3 * TILE] {
        std::array::from_fn(|i| self.background[i % 3])
    }

    /// An image row of `w` pixels of the background.
    pub(crate) fn background_image_row(&self, w: usize) -> Vec<u8> {
        self.background.repeat(w)
    }

    /// Lights the batch's first `BATCH` pixels, or as many as it has, and writes them; the
    /// rest of the batch moves down.
    fn light_batch(&self, b: &mut Batch, rows: &mut [&mut [u8]]) {
        if b.len == 0 {
            return;
        }
        let lit = &self.transformed.lit[b.material as usize];
        let lane = |v: &[f32; BATCH_ROOM], k: usize| f32x8::from(<[f32; 8]>::try_from(&v[8 * k..8 * k + 8]).unwrap());
        let p = |k: usize| [lane(&b.p[0], k), lane(&b.p[1], k), lane(&b.p[2], k)];
        let n = |k: usize| [lane(&b.n[0], k), lane(&b.n[1], k), lane(&b.n[2], k)];
        let encode = |c: Vec3x8| {
            let c = if self.encoding == Encoding::Srgb {
                c.map(|c| f32x8::from(c.to_array().map(srgb_from_linear)))
            } else {
                c
            };
            to_rgb8_x8(c)
        };
        // Only the groups that hold pixels. (Lighting all four whatever the batch holds, or
        // a generic function of the group count, measured 2 to 4% slower on the 1080p
        // sphere, although batches are seldom short: at a tile's end, a change of material.)
        const { assert!(BATCH == 32, "four groups of eight") };
        let z = [[0; 8]; 3];
        let q = if b.len > 24 {
            illuminate_groups([p(0), p(1), p(2), p(3)], [n(0), n(1), n(2), n(3)], lit, self.lighting.specular)
                .map(encode)
        } else if b.len > 16 {
            let [a, c, d] =
                illuminate_groups([p(0), p(1), p(2)], [n(0), n(1), n(2)], lit, self.lighting.specular).map(encode);
            [a, c, d, z]
        } else if b.len > 8 {
            let [a, c] = illuminate_groups([p(0), p(1)], [n(0), n(1)], lit, self.lighting.specular).map(encode);
            [a, c, z, z]
        } else {
            [encode(illuminate_x8(p(0), n(0), lit, self.lighting.specular)), z, z, z]
        };
        for (i, &pixel) in b.pixel[..b.len.min(BATCH)].iter().enumerate() {
            let (y, x) = ((pixel >> ROW_SHIFT) as usize, (pixel & ((1 << ROW_SHIFT) - 1)) as usize);
            let (g, k) = (&q[i / 8], i % 8);
            rows[y][3 * x..3 * x + 3].copy_from_slice(&[g[0][k] as u8, g[1][k] as u8, g[2][k] as u8]);
        }
        if b.len > BATCH {
            b.shift();
        } else {
            b.len = 0;
        }
    }
}

/// What the fragment stage made of one pixel (for `phong probe`): its triangle, its depth,
/// the point lit, and the value written.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PixelProbe {
    /// The source triangle, in the frame's numbering.
    pub prim: u32,
    pub depth: f32,
    /// Whether the triangle shows its back (clockwise in NDC).
    pub back: bool,
    pub rgb: [u8; 3],
    pub at: ProbedAt,
}

/// Where a probed pixel's colour was computed.
#[derive(Clone, Copy, Debug)]
pub(crate) enum ProbedAt {
    /// Flat: the triangle's centroid and face normal, in eye space (reversed if lit so).
    Flat { p: glam::Vec3, n: glam::Vec3 },
    /// Gouraud: the weights of the source triangle's three vertices at the pixel, and the
    /// interpolated colour (before encoding).
    Gouraud { weights: [f32; 3], color: glam::Vec3 },
    /// Phong: the interpolated eye-space point and normal (not renormalised).
    Phong { p: glam::Vec3, n: glam::Vec3 },
}

impl Shader<'_> {
    /// The pixel `(x, y)` of the tile at `(x0, y0)`, whose visibility `vis` was rasterised
    /// with setup ids as labels: the same operations as [`Shader::shade_tile`] (and, for
    /// Gouraud in linear encoding, the rasteriser's painting), for one pixel. `None` where
    /// no triangle covers it.
    pub(crate) fn probe(&self, vis: &Visibility, x0: i32, y0: i32, x: usize, y: usize) -> Option<PixelProbe> {
        let at = y * TILE + x;
        let slot = vis.slot[at];
        let &id = vis.labels.get(slot as usize)?;
        // Flat shading sets up no barycentrics.
        let s = match self.shading {
            ShadingModel::Flat if !Setups::is_back(id) => self.setups.get(id),
            _ => self.setup_of(vis, slot, id).0,
        };
        let back = self.shows_back(s);
        let (fx, fy) = from_origin([s.bounds[0], s.bounds[1]], x0, y0, x, y);
        let t = self.transformed;
        let (rgb, probed) = match self.shading {
            ShadingModel::Flat => {
                let mut label = [t.flat_label(s.prim, self.lighting.two_sided && back)];
                if label[0] & LATE != 0 {
                    let frame = LateLight { objects: self.objects, lighting: self.lighting, encoding: self.encoding };
                    t.light_late(&frame, &mut label);
                }
                let (p, n) = t.flat_point_of(self.objects, s.prim);
                let n = if self.lighting.two_sided && back { -n } else { n };
                let [r, g, bl, _] = label[0].to_le_bytes();
                ([r, g, bl], ProbedAt::Flat { p, n })
            }
            ShadingModel::Gouraud => {
                let tri = self.triangles[s.prim as usize].map(|v| v as usize);
                let colors = self.vertex_colors(s);
                let [c0, d1, d2] = self.setups.corners(id, s, tri.map(|v| colors[v]));
                let b = self.setup_of(vis, slot, id).1;
                let (b1, b2) = Self::run_planes(s, b, x0, y0, x, y).at(0);
                let color = c0 + d1 * b1 + d2 * b2;
                // The source vertices' weights: the same combination of unit vectors.
                let [w0, e1, e2] = self.setups.corners(id, s, [glam::Vec3::X, glam::Vec3::Y, glam::Vec3::Z]);
                let w = w0 + e1 * b1 + e2 * b2;
                let rgb = match self.paint() {
                    // As `PaintRow::color`: (row + dx fx) / den, clamped, truncated.
                    Some(paint) => {
                        let planes = paint(id, s, b);
                        let row: [f32; 4] = std::array::from_fn(|k| planes.at[k] + planes.dy[k] * fy);
                        let inv = 1.0 / (row[3] + planes.dx[3] * fx);
                        [0, 1, 2].map(|k| ((row[k] + planes.dx[k] * fx) * inv).clamp(0.5, 255.5) as u8)
                    }
                    None => self.encoding.encode(color),
                };
                (rgb, ProbedAt::Gouraud { weights: w.to_array(), color })
            }
            ShadingModel::Phong => {
                let PhongPlanes { planes: g, material } = self.phong_planes(vis, slot, id);
                let row: [f32; 8] = std::array::from_fn(|k| g.at[k] + g.dy[k] * fy);
                let inv = 1.0 / (row[6] + g.dx[6] * fx);
                let v = |k: usize| row[k] + g.dx[k] * fx;
                let (p, n) = (glam::Vec3::new(v(0) * inv, v(1) * inv, v(2) * inv), glam::Vec3::new(v(3), v(4), v(5)));
                let splat = |v: glam::Vec3| [f32x8::splat(v.x), f32x8::splat(v.y), f32x8::splat(v.z)];
                let lit = &t.lit[material as usize];
                let c = illuminate_x8(splat(p), splat(n), lit, self.lighting.specular);
                let c = if self.encoding == Encoding::Srgb {
                    c.map(|c| f32x8::from(c.to_array().map(srgb_from_linear)))
                } else {
                    c
                };
                let q = to_rgb8_x8(c);
                ([q[0][0] as u8, q[1][0] as u8, q[2][0] as u8], ProbedAt::Phong { p, n })
            }
        };
        Some(PixelProbe { prim: s.prim, depth: vis.depth[at], back, rgb, at: probed })
    }
}

#[cfg(test)]
mod tests {
    use super::{write_flat, EMPTY, TILE};

    #[test]
    fn flat_pixels_are_their_slots_colours_at_every_row_width() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let background = [7, 8, 9];
        for w in 1..=TILE {
            for labels_len in [0, 1, 5] {
                let labels: Vec<u32> = (0..labels_len).map(|_| next() as u32 & 0x00ff_ffff).collect();
                let slots: Vec<u32> = (0..TILE * 3)
                    .map(|_| if labels_len == 0 || next() % 3 == 0 { EMPTY } else { (next() % labels_len) as u32 })
                    .collect();
                let mut image = vec![0u8; 3 * w * 3];
                let mut rows: Vec<&mut [u8]> = image.chunks_exact_mut(3 * w).collect();
                write_flat(&slots, &labels, background, &mut rows);
                for y in 0..3 {
                    for px in 0..w {
                        let slot = slots[y * TILE + px] as usize;
                        let want = labels
                            .get(slot)
                            .map_or(background, |c| <[u8; 3]>::try_from(&c.to_le_bytes()[..3]).unwrap());
                        assert_eq!(image[3 * (y * w + px)..][..3], want, "width {w}, row {y}, pixel {px}");
                    }
                }
            }
        }
    }
}
