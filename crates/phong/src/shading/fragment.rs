//! The fragment stage: one colour per visible pixel of a tile, from its visibility buffer.
//!
//! Flat shading looks up its triangle's colour; Gouraud's colours were painted by the
//! rasteriser from planes this stage made (`Shader::paint`; in sRGB they are interpolated
//! here, run by run); Phong interpolates eye-space position and normal, gathers them for the
//! whole tile, then lights them 32 at a time (`illuminate_groups`). Attributes are
//! interpolated perspective-correct, from the source triangle's three vertices even when it
//! was clipped.

use super::faces::{flat_tint, light_late, FLAT_BACK, FLAT_TEXTURED, LATE};
use super::illumination::{illuminate_groups, illuminate_tinted_groups, illuminate_tinted_x8, illuminate_x8, Vec3x8};
use crate::color::{srgb_from_linear, to_rgb8_x8, Encoding};
use crate::frame::Frame;
use crate::raster::{Barycentrics, ColorPlanes, Plane, Planes, Setup, Setups, Visibility, EMPTY, LANE, TILE};
use crate::shading::vertex::{EyeSpace, Transformed, Varyings, VertexColors};
use wide::{f32x8, i32x8, CmpEq};

/// What shading a tile needs, shared by every tile of a frame: the frame, the vertex stage's
/// output and the set-up triangles.
pub(crate) struct Shader<'a> {
    pub frame: &'a Frame<'a>,
    pub transformed: &'a Transformed,
    pub triangles: &'a [[u32; 3]],
    pub setups: &'a Setups,
    /// Whether Gouraud or flat shading has textured objects, whose pixels are formed apart
    /// ([`Shader::gouraud_textured_x8`], [`Shader::flat_textured_x8`]).
    pub textured: bool,
}

impl<'a> Shader<'a> {
    /// The fragment stage of `frame`, whose vertex stage made `transformed` and setup `setups`.
    pub(crate) fn new(frame: &'a Frame<'a>, transformed: &'a Transformed, setups: &'a Setups) -> Self {
        let phong = matches!(transformed.varyings, Varyings::Phong(_));
        Self {
            frame,
            transformed,
            triangles: transformed.triangles(&frame.objects),
            setups,
            textured: !phong && frame.objects.iter().any(|o| o.mesh.textured()),
        }
    }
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
    /// Each pixel's tint, where the material's object has vertex colours.
    t: [[f32; BATCH_ROOM]; 3],
    pixel: [u32; BATCH_ROOM],
    /// The object lit, with [`TINTED`] if it has vertex colours (and `t` holds their tints).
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
            t: [[0.0; BATCH_ROOM]; 3],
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

    /// [`Batch::push`] with the pixels' tints.
    #[inline]
    fn push_tinted(&mut self, p: Vec3x8, n: Vec3x8, t: Vec3x8, pixel: u32, count: usize) {
        let at = self.len;
        for (c, t) in t.iter().enumerate() {
            self.t[c][at..at + 8].copy_from_slice(&t.to_array());
        }
        self.push(p, n, pixel, count);
    }

    /// After lighting the first `BATCH`: the rest moves down.
    #[inline]
    fn shift(&mut self) {
        for c in 0..3 {
            self.p[c].copy_within(BATCH..BATCH_ROOM, 0);
            self.n[c].copy_within(BATCH..BATCH_ROOM, 0);
        }
        if self.material & TINTED != 0 {
            for c in 0..3 {
                self.t[c].copy_within(BATCH..BATCH_ROOM, 0);
            }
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

/// What tints a piece's pixels: its vertex colours and its texture coordinates, each as
/// `[v0, v1 - v0, v2 - v0]` ([`Setups::corners`]), with the texture's sampler.
struct Tints<'a> {
    color: Option<[glam::Vec3; 3]>,
    uv: Option<([glam::Vec2; 3], crate::texture::Sampler<'a>)>,
}

/// A Phong run's planes ([`PhongPlanes`]) on its row, splatted, for eight pixels at a time.
struct PhongLanes {
    p: (Vec3x8, Vec3x8),
    q: (Vec3x8, Vec3x8),
    den: (f32x8, f32x8),
    fx0: f32x8,
}

impl PhongLanes {
    /// The planes' values `row` on the run's row and their steps `dx`, the run's first pixel
    /// `fx0` from the triangle's origin.
    #[inline(always)]
    fn new(row: &[f32; 8], dx: &[f32; 8], fx0: f32) -> Self {
        let splat = f32x8::splat;
        let (r, d) = (|k: usize| splat(row[k]), |k: usize| splat(dx[k]));
        Self {
            p: ([r(0), r(1), r(2)], [d(0), d(1), d(2)]),
            q: ([r(3), r(4), r(5)], [d(3), d(4), d(5)]),
            den: (r(6), d(6)),
            // fx0, k and i are whole numbers below 2^24, so (fx0 + k) + i is exactly fx0 + i + k.
            fx0: splat(fx0) + LANE,
        }
    }

    /// The eye-space positions and (unnormalised) normals of the run's pixels `i .. i + 8`.
    #[inline(always)]
    fn at(&self, i: usize) -> (Vec3x8, Vec3x8) {
        let ((rp, dp), (rq, dq), (den, dden)) = (&self.p, &self.q, self.den);
        let fx = self.fx0 + f32x8::splat(i as f32);
        let inv = f32x8::ONE / (den + dden * fx);
        let p = [(rp[0] + dp[0] * fx) * inv, (rp[1] + dp[1] * fx) * inv, (rp[2] + dp[2] * fx) * inv];
        let q = [rq[0] + dq[0] * fx, rq[1] + dq[1] * fx, rq[2] + dq[2] * fx];
        (p, q)
    }
}

/// A textured flat face's colours, texture and barycentric map ([`Shader::flat_texturing`]).
struct FlatTexturing<'a> {
    tintable: glam::Vec3,
    rest: glam::Vec3,
    uv: [glam::Vec2; 3],
    sampler: crate::texture::Sampler<'a>,
    /// `lambda_k = a X + b Y + c` per corner at pixel `(X, Y)`.
    planes: [[f32; 3]; 3],
}

/// A textured Gouraud run's colours and texture ([`Shader::gouraud_texturing`]).
struct GouraudTexturing<'a> {
    tintable: [glam::Vec3; 3],
    rest: [glam::Vec3; 3],
    tints: Tints<'a>,
    run: TintRun,
}

/// A tinted run's barycentric planes along its row, and their `y` steps (`den`, `n1`,
/// `n2`), for the derivatives.
struct TintRun {
    row: RunPlanes,
    dy: [f32; 3],
}

impl TintRun {
    /// The run that starts at the tile's `(x, y)` in the piece `s`.
    #[inline]
    fn new(s: &Setup, b: &Barycentrics, x0: i32, y0: i32, x: usize, y: usize) -> Self {
        Self { row: Shader::run_planes(s, b, x0, y0, x, y), dy: [b.den.dy, b.num[0].dy, b.num[1].dy] }
    }

    /// `(1 / D, b1, b2)` at eight pixels `fx` from the piece's origin: [`RunPlanes::at`]'s
    /// operations in lanes.
    #[inline]
    fn bary_x8(&self, fx: f32x8) -> (f32x8, f32x8, f32x8) {
        let (r, splat) = (&self.row, f32x8::splat);
        let inv = f32x8::ONE / (splat(r.den) + splat(r.dx[0]) * fx);
        (inv, (splat(r.n1) + splat(r.dx[1]) * fx) * inv, (splat(r.n2) + splat(r.dx[2]) * fx) * inv)
    }
}

impl Tints<'_> {
    /// The tint of the run's pixel `i`: [`Tints::at_x8`] of one pixel.
    #[inline]
    fn at(&self, run: &TintRun, i: usize) -> glam::Vec3 {
        let c = self.at_x8(run, f32x8::splat(run.row.fx0 + i as f32));
        glam::Vec3::new(c[0].to_array()[0], c[1].to_array()[0], c[2].to_array()[0])
    }

    /// The tints of eight of the run's pixels, `fx` from the piece's origin: the vertex
    /// colour times the texel. The texture is sampled at the perspective-correct coordinate
    /// with its derivatives along x and y at the pixel's centre: `b_k = N_k / D` changes by
    /// `(dN_k - b_k dD) / D` a pixel, exactly (what OpenGL's differences over the pixel's 2x2
    /// quad approximate, without evaluating the quad's other pixels).
    #[inline]
    fn at_x8(&self, run: &TintRun, fx: f32x8) -> Vec3x8 {
        self.at_bary_x8(run, run.bary_x8(fx))
    }

    /// [`Tints::at_x8`] from the pixels' `(1 / D, b1, b2)` ([`TintRun::bary_x8`]).
    #[inline]
    fn at_bary_x8(&self, run: &TintRun, (inv, b1, b2): (f32x8, f32x8, f32x8)) -> Vec3x8 {
        let (r, splat) = (&run.row, f32x8::splat);
        let color = self.color.map(|[c0, d1, d2]| {
            let ch = |k: usize| splat(c0[k]) + splat(d1[k]) * b1 + splat(d2[k]) * b2;
            [ch(0), ch(1), ch(2)]
        });
        let Some(([u0, e1, e2], sampler)) = &self.uv else {
            return color.unwrap_or([f32x8::ONE; 3]);
        };
        let uv = |k: usize| splat(u0[k]) + splat(e1[k]) * b1 + splat(e2[k]) * b2;
        let (d1x, d2x) = ((splat(r.dx[1]) - b1 * splat(r.dx[0])) * inv, (splat(r.dx[2]) - b2 * splat(r.dx[0])) * inv);
        let (d1y, d2y) =
            ((splat(run.dy[1]) - b1 * splat(run.dy[0])) * inv, (splat(run.dy[2]) - b2 * splat(run.dy[0])) * inv);
        let step = |k: usize, d1: f32x8, d2: f32x8| splat(e1[k]) * d1 + splat(e2[k]) * d2;
        let texel = sampler.sample_x8(
            [uv(0), uv(1)],
            [step(0, d1x, d2x), step(1, d1x, d2x)],
            [step(0, d1y, d2y), step(1, d1y, d2y)],
        );
        match color {
            None => texel,
            Some(c) => [c[0] * texel[0], c[1] * texel[1], c[2] * texel[2]],
        }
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
    /// The object, with [`TINTED`] if it has vertex colours, interpolated per pixel apart
    /// from the planes ([`Shader::push_tinted_run`]).
    material: u32,
}

/// The bit of a Phong material that says its object has vertex colours (an object's index
/// fits in the others: objects count against the instance budget).
const TINTED: u32 = 1 << 31;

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
/// straight-line code; four measured fastest, docs/perf-notes.md, "Phong's batches").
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
        // The colour's three bytes only: a textured face's label has its flag above them
        // ([`FLAT_TEXTURED`]), which must not spill into the next pixel's red.
        let label = *labels.get(slot as usize).unwrap_or(&first) & 0x00FF_FFFF;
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
    /// with the tile's others ([`FaceColors::label`](super::faces::FaceColors::label)).
    pub(crate) fn label(&self) -> impl Fn(u32, &Setup) -> u32 + '_ {
        let faces = match &self.transformed.varyings {
            Varyings::Flat(faces) => Some(faces),
            _ => None,
        };
        let two_sided = self.frame.lighting.two_sided;
        move |id, s| {
            let Some(faces) = faces else { return id };
            let back = two_sided && self.shows_back(s);
            if self.textured && self.frame.objects[self.transformed.object_of(s.prim)].mesh.textured() {
                // Textured: formed per pixel after the tile's colours are written.
                return FLAT_TEXTURED | if back { FLAT_BACK } else { 0 } | s.prim;
            }
            faces.label(s.prim, back)
        }
    }

    /// Whether the setup `s` shows the back of its triangle (clockwise in NDC): what
    /// two-sided lighting lights with the normal reversed.
    #[inline]
    fn shows_back(&self, s: &Setup) -> bool {
        s.leads == self.setups.clockwise_first()
    }

    /// Shades the tile at `(x0, y0)` whose rows are `rows` (each `w` RGB pixels, straight in
    /// the image), from its visibility `vis`, labelled by [`Shader::label`].
    pub(crate) fn shade_tile(&self, vis: &Visibility, batch: &mut Batch, x0: i32, y0: i32, rows: &mut [&mut [u8]]) {
        match &self.transformed.varyings {
            Varyings::Flat(_) => self.shade_flat(vis, batch, x0, y0, rows),
            Varyings::Gouraud(colors) => self.shade_gouraud(colors, vis, x0, y0, rows),
            Varyings::Phong(eye) => self.shade_phong(eye, vis, batch, x0, y0, rows),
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
    fn shade_gouraud(&self, g: &VertexColors, vis: &Visibility, x0: i32, y0: i32, rows: &mut [&mut [u8]]) {
        if self.frame.encoding == Encoding::Linear {
            self.shade_painted(vis, rows);
            if self.textured {
                // The textured objects' pixels, painted untextured, formed again.
                for (y, row) in rows.iter_mut().enumerate() {
                    let w = row.len() / 3;
                    for (x, end, slot) in runs(vis, y, w) {
                        if let Some(&id) = vis.labels.get(slot as usize) {
                            self.gouraud_textured_run(g, vis, (slot, id), (x0, y0, x, y, end), row);
                        }
                    }
                }
            }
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
                if self.textured && self.gouraud_textured_run(g, vis, (slot, id), (x0, y0, x, y, end), row) {
                    continue;
                }
                let (s, b) = self.setup_of(vis, slot, id);
                let tri = self.triangles[s.prim as usize].map(|v| v as usize);
                let colors = self.vertex_colors(g, s);
                let [c0, d1, d2] = self.setups.corners(id, s, tri.map(|v| colors[v]));
                let planes = Self::run_planes(s, b, x0, y0, x, y);
                for (i, rgb) in row[3 * x..3 * end].chunks_exact_mut(3).enumerate() {
                    let (b1, b2) = planes.at(i);
                    rgb.copy_from_slice(&self.frame.encoding.encode(c0 + d1 * b1 + d2 * b2));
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
        let colors = match &self.transformed.varyings {
            Varyings::Gouraud(g) if self.frame.encoding == Encoding::Linear => Some(g),
            _ => None,
        };
        colors.map(move |g| {
            move |id, s: &Setup, b: &Barycentrics| {
                let tri = self.triangles[s.prim as usize];
                let colors = self.vertex_colors(g, s);
                let v = |k: usize| colors[tri[k] as usize];
                let [c0, d1, d2] = self.setups.corners(id, s, [v(0), v(1), v(2)]);
                let (e, f, g) = (c0 * 255.0 + glam::Vec3::splat(0.5), d1 * 255.0, d2 * 255.0);
                Planes::new(s, b, |den, n1, n2| {
                    let v = e * den + f * n1 + g * n2;
                    [v.x, v.y, v.z, den]
                })
            }
        })
    }

    /// Writes a Gouraud run of the tile's row `y` (pixels `x .. end`) if its object is
    /// textured, saying whether it was: eight pixels at a time, [`Shader::gouraud_textured_x8`].
    fn gouraud_textured_run(
        &self,
        g: &VertexColors,
        vis: &Visibility,
        (slot, id): (u32, u32),
        (x0, y0, x, y, end): (i32, i32, usize, usize, usize),
        row: &mut [u8],
    ) -> bool {
        let (s, b) = self.setup_of(vis, slot, id);
        let Some(g) = self.gouraud_texturing(g, id, s, b, (x0, y0, x, y)) else { return false };
        let tx0 = f32x8::splat(g.run.row.fx0) + LANE;
        let mut i = 0;
        while x + i < end {
            let q = self.encode_x8(self.gouraud_textured_x8(&g, tx0 + f32x8::splat(i as f32)));
            let n = (end - x - i).min(8);
            for (k, rgb) in row[3 * (x + i)..3 * (x + i + n)].chunks_exact_mut(3).enumerate() {
                rgb.copy_from_slice(&[q[0][k] as u8, q[1][k] as u8, q[2][k] as u8]);
            }
            i += 8;
        }
        true
    }

    /// What a textured Gouraud run needs: its tintable and other colours' corners
    /// ([`VertexColors::rest`]), its texture coordinates, its planes; `None` if the
    /// setup's object has no texture.
    #[inline]
    fn gouraud_texturing(
        &self,
        g: &VertexColors,
        id: u32,
        s: &Setup,
        b: &Barycentrics,
        (x0, y0, x, y): (i32, i32, usize, usize),
    ) -> Option<GouraudTexturing<'_>> {
        let t = self.transformed;
        let mesh = self.frame.objects[t.object_of(s.prim)].mesh;
        if !mesh.textured() {
            return None;
        }
        let tri = self.triangles[s.prim as usize].map(|v| v as usize);
        let back = self.frame.lighting.two_sided && self.shows_back(s);
        let rest = g.of_side(back, true);
        let colors = g.of_side(back, false);
        let tintable = self.setups.corners(id, s, tri.map(|v| colors[v]));
        let rest = self.setups.corners(id, s, tri.map(|v| rest[v]));
        // The vertex colours are in `tintable` already: the texture alone tints.
        let tints = Tints { color: None, uv: self.tints(id, s).uv };
        Some(GouraudTexturing { tintable, rest, tints, run: TintRun::new(s, b, x0, y0, x, y) })
    }

    /// Eight textured Gouraud pixels `fx` from the piece's origin: the texel times the
    /// interpolated tintable colour, plus the rest, clamped (as OpenGL clamps its primary and
    /// secondary colours at the vertices, then their sum).
    #[inline]
    fn gouraud_textured_x8(&self, g: &GouraudTexturing<'_>, fx: f32x8) -> Vec3x8 {
        let splat = f32x8::splat;
        let bary = g.run.bary_x8(fx);
        let (_, b1, b2) = bary;
        let texel = g.tints.at_bary_x8(&g.run, bary);
        let lerp = |[c0, d1, d2]: &[glam::Vec3; 3], k: usize| splat(c0[k]) + splat(d1[k]) * b1 + splat(d2[k]) * b2;
        let c =
            |k: usize| (texel[k] * lerp(&g.tintable, k) + lerp(&g.rest, k)).fast_max(f32x8::ZERO).fast_min(f32x8::ONE);
        [c(0), c(1), c(2)]
    }

    /// Gouraud's vertex colours for the setup `s`: those lit with the normals reversed where
    /// two-sided lighting shows its back.
    #[inline]
    fn vertex_colors<'g>(&self, g: &'g VertexColors, s: &Setup) -> &'g [glam::Vec3] {
        g.of_side(self.frame.lighting.two_sided && self.shows_back(s), false)
    }

    /// Phong's tile: runs are interpolated into the batch, which lights them as it fills. A
    /// slot's planes are made on its first run in the tile and kept ([`SlotPlanes`]: the 1080p
    /// sphere's triangles span about seven rows).
    fn shade_phong(
        &self,
        eye: &EyeSpace,
        vis: &Visibility,
        batch: &mut Batch,
        x0: i32,
        y0: i32,
        rows: &mut [&mut [u8]],
    ) {
        let background = self.background_row();
        batch.phong.start(vis.labels.len());
        // No material yet: the tile's first slot sets it, and whether it is tinted.
        (batch.len, batch.material) = (0, u32::MAX);
        for y in 0..rows.len() {
            let w = rows[y].len() / 3;
            for (x, end, slot) in runs(vis, y, w) {
                let Some(&id) = vis.labels.get(slot as usize) else {
                    rows[y][3 * x..3 * end].copy_from_slice(&background[3 * x..3 * end]);
                    continue;
                };
                let PhongPlanes { planes: g, material } =
                    *batch.phong.get(slot, || self.phong_planes(eye, vis, slot, id));
                if material != batch.material {
                    self.light_batch(batch, rows);
                    batch.material = material;
                }
                let (fx0, fy) = from_origin(g.origin, x0, y0, x, y);
                let row = (f32x8::from(g.at) + f32x8::from(g.dy) * f32x8::splat(fy)).to_array();
                let pixel = ((y as u32) << ROW_SHIFT) | x as u32;
                if material & TINTED != 0 {
                    self.push_tinted_run(vis, (slot, id), batch, rows, (&row, &g.dx, fx0), (x0, y0, x, y, end));
                } else if end - x <= SHORT_RUN {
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

    /// A run of a tinted object's Phong pixels, eight at a time: position and normal as
    /// [`Shader::phong_run`] makes them, the tint from the vertex colours and the texture at
    /// the pixels' barycentrics ([`Tints::at_x8`]).
    #[inline(never)]
    fn push_tinted_run(
        &self,
        vis: &Visibility,
        (slot, id): (u32, u32),
        batch: &mut Batch,
        rows: &mut [&mut [u8]],
        (row, dx, fx0): (&[f32; 8], &[f32; 8], f32),
        (x0, y0, x, y, end): (i32, i32, usize, usize, usize),
    ) {
        let (s, b) = self.setup_of(vis, slot, id);
        let tints = self.tints(id, s);
        let run = TintRun::new(s, b, x0, y0, x, y);
        let pixel = ((y as u32) << ROW_SHIFT) | x as u32;
        let lanes = PhongLanes::new(row, dx, fx0);
        let tx0 = f32x8::splat(run.row.fx0) + LANE;
        let n = end - x;
        let mut i = 0;
        while i < n {
            let (p, q) = lanes.at(i);
            let t = tints.at_x8(&run, tx0 + f32x8::splat(i as f32));
            batch.push_tinted(p, q, t, pixel + i as u32, (n - i).min(8));
            if batch.len >= BATCH {
                self.light_batch(batch, rows);
            }
            i += 8;
        }
    }

    /// What tints the setup `s`'s pixels (its object has vertex colours or a texture, or
    /// both), as [`Setups::corners`].
    #[inline]
    fn tints(&self, id: u32, s: &Setup) -> Tints<'_> {
        let t = self.transformed;
        let o = t.object_of(s.prim);
        let mesh = self.frame.objects[o].mesh;
        let tri = mesh.triangles[(s.prim - t.first_triangle[o]) as usize];
        let color = (!mesh.colors.is_empty()).then(|| self.setups.corners(id, s, tri.map(|v| mesh.colors[v as usize])));
        let uv = mesh.texture.as_deref().filter(|_| !mesh.uvs.is_empty()).map(|tex| {
            (self.setups.corners(id, s, tri.map(|v| mesh.uvs[v as usize])), tex.sampler(self.frame.encoding))
        });
        Tints { color, uv }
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
    fn phong_planes(&self, eye: &EyeSpace, vis: &Visibility, slot: u32, id: u32) -> PhongPlanes {
        let t = self.transformed;
        let (s, b) = self.setup_of(vis, slot, id);
        let prim = s.prim as usize;
        let tri = self.triangles[prim];
        let v = |a: &[glam::Vec3], k: usize| a[tri[k] as usize];
        let (p, q) = (&eye.position, &eye.normal);
        let [p0, p1, p2] = self.setups.corners(id, s, [v(p, 0), v(p, 1), v(p, 2)]);
        let [q0, q1, q2] = self.setups.corners(id, s, [v(q, 0), v(q, 1), v(q, 2)]);
        // Two-sided lighting lights a back with the normal reversed: negated planes.
        let [q0, q1, q2] =
            if self.frame.lighting.two_sided && self.shows_back(s) { [-q0, -q1, -q2] } else { [q0, q1, q2] };
        let planes = Planes::new(s, b, |den, n1, n2| {
            let (p, q) = (p0 * den + p1 * n1 + p2 * n2, q0 * den + q1 * n1 + q2 * n2);
            [p.x, p.y, p.z, q.x, q.y, q.z, den, 0.0]
        });
        let object = t.object_of(s.prim);
        let tinted = if self.frame.objects[object].mesh.tinted_per_pixel() { TINTED } else { 0 };
        PhongPlanes { planes, material: object as u32 | tinted }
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
        let lanes = PhongLanes::new(row, dx, fx0);
        let mut i = 0;
        while i < n {
            let (p, q) = lanes.at(i);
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
        let background = pack(self.frame.background);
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
    fn shade_flat(&self, vis: &Visibility, batch: &mut Batch, x0: i32, y0: i32, rows: &mut [&mut [u8]]) {
        if !vis.labels.iter().any(|&l| l & LATE != 0) {
            write_flat(&vis.slot, &vis.labels, self.frame.background, rows);
        } else {
            // Faces to light first: in a copy of the labels (the visibility is shared).
            batch.labels.clear();
            batch.labels.extend_from_slice(&vis.labels);
            light_late(self.frame, self.transformed, &mut batch.labels);
            write_flat(&vis.slot, &batch.labels, self.frame.background, rows);
        }
        if !self.textured {
            return;
        }
        // The textured faces' pixels, written above with their labels' low bytes. Each face
        // is lit once per tile, on its first run (a face spans many rows).
        let mut faces: Vec<Option<FlatTexturing<'_>>> = Vec::new();
        faces.resize_with(vis.labels.len(), || None);
        for (y, row) in rows.iter_mut().enumerate() {
            let w = row.len() / 3;
            for (x, end, slot) in runs(vis, y, w) {
                let Some(&label) = vis.labels.get(slot as usize) else { continue };
                if label & (LATE | FLAT_TEXTURED) != FLAT_TEXTURED {
                    continue;
                }
                let f = faces[slot as usize].get_or_insert_with(|| self.flat_texturing(label));
                let mut i = 0;
                while x + i < end {
                    let q = self.encode_x8(self.flat_textured_x8(f, (x0 + (x + i) as i32, y0 + y as i32)));
                    let n = (end - x - i).min(8);
                    for (k, rgb) in row[3 * (x + i)..3 * (x + i + n)].chunks_exact_mut(3).enumerate() {
                        rgb.copy_from_slice(&[q[0][k] as u8, q[1][k] as u8, q[2][k] as u8]);
                    }
                    i += 8;
                }
            }
        }
    }

    /// What a textured flat face needs, from its label ([`FLAT_TEXTURED`]): its tintable
    /// part and the rest, lit once at its centroid as [`Transformed::flat_point_of`] says
    /// (with its vertices' mean colour, `flat_tint`), each clamped; its texture coordinates;
    /// and the map from a pixel to its perspective-correct barycentrics.
    fn flat_texturing(&self, label: u32) -> FlatTexturing<'_> {
        let prim = label & !(FLAT_TEXTURED | FLAT_BACK);
        let t = self.transformed;
        let o = t.object_of(prim);
        let mesh = self.frame.objects[o].mesh;
        let local = mesh.triangles[(prim - t.first_triangle[o]) as usize];
        let (p, n) = t.flat_point_of(&self.frame.objects, prim);
        let n = if label & FLAT_BACK != 0 { -n } else { n };
        let m = self.frame.objects[o].material;
        let m = if mesh.colors.is_empty() { m } else { m.tinted(flat_tint(mesh, &local)) };
        let zero = glam::Vec3::ZERO;
        let unit = |c: glam::Vec3| c.clamp(zero, glam::Vec3::ONE);
        let tintable = unit(super::illumination::illuminate(
            p,
            n,
            &self.frame.lighting,
            &crate::Material { ks: zero, ke: zero, ..m },
        ));
        let rest = unit(super::illumination::illuminate(
            p,
            n,
            &self.frame.lighting,
            &crate::Material { ka: zero, kd: zero, ..m },
        ));
        let uv = local.map(|v| mesh.uvs[v as usize]);
        let sampler =
            mesh.texture.as_deref().expect("a textured face's mesh has a texture").sampler(self.frame.encoding);
        // lambda = M^-1 (x_ndc, y_ndc, 1) for the clip positions' (x, y, w) as M's columns, in
        // f64; barycentrics are lambda over its sum.
        let c = self.triangles[prim as usize].map(|v| t.clip[v as usize].as_dvec4());
        let m = glam::DMat3::from_cols(
            glam::DVec3::new(c[0].x, c[0].y, c[0].w),
            glam::DVec3::new(c[1].x, c[1].y, c[1].w),
            glam::DVec3::new(c[2].x, c[2].y, c[2].w),
        );
        let inv = if m.determinant().abs() > 1e-300 { m.inverse() } else { glam::DMat3::ZERO };
        let viewport = self.setups.viewport();
        let (w2, h2) = (f64::from(viewport.width) * 0.5, f64::from(viewport.height) * 0.5);
        // lambda_k = a_k X + b_k Y + c_k at pixel centre (X + 1/2, Y + 1/2): x_ndc = (X + 1/2) /
        // w2 - 1, y_ndc = 1 - (Y + 1/2) / h2.
        let row = |k: usize| glam::DVec3::new(inv.x_axis[k], inv.y_axis[k], inv.z_axis[k]);
        let planes = [0, 1, 2].map(|k| {
            let r = row(k);
            let (a, b) = (r.x / w2, -r.y / h2);
            [a as f32, b as f32, (r.z - r.x + r.y + 0.5 * (a + b)) as f32]
        });
        FlatTexturing { tintable, rest, uv, sampler, planes }
    }

    /// Eight textured flat pixels from `(x, y)` along a row of the image: the texel at each
    /// pixel's coordinate (its derivatives exact, as [`Tints::at_x8`]'s) times the face's
    /// tintable part, plus the rest, clamped.
    #[inline]
    fn flat_textured_x8(&self, f: &FlatTexturing<'_>, (x, y): (i32, i32)) -> Vec3x8 {
        let splat = f32x8::splat;
        let xs = splat(x as f32) + LANE;
        let y = splat(y as f32);
        let [l0, l1, l2] = f.planes.map(|[a, b, c]| splat(a) * xs + splat(b) * y + splat(c));
        let inv = f32x8::ONE / (l0 + l1 + l2);
        let (b1, b2) = (l1 * inv, l2 * inv);
        // d(b_k)/dX = (a_k - b_k sum(a)) / sum(lambda), and likewise in Y.
        let (sa, sb) = (f.planes.iter().map(|p| p[0]).sum::<f32>(), f.planes.iter().map(|p| p[1]).sum::<f32>());
        let step = |k: usize, coef: usize, s: f32| (splat(f.planes[k][coef]) - [b1, b1, b2][k] * splat(s)) * inv;
        let [u0, u1, u2] = f.uv;
        let (e1, e2) = (u1 - u0, u2 - u0);
        let uv = |c: usize| splat(u0[c]) + splat(e1[c]) * b1 + splat(e2[c]) * b2;
        let d = |c: usize, coef: usize, s: f32| splat(e1[c]) * step(1, coef, s) + splat(e2[c]) * step(2, coef, s);
        let texel = f.sampler.sample_x8([uv(0), uv(1)], [d(0, 0, sa), d(1, 0, sa)], [d(0, 1, sb), d(1, 1, sb)]);
        let c =
            |k: usize| (texel[k] * splat(f.tintable[k]) + splat(f.rest[k])).fast_max(f32x8::ZERO).fast_min(f32x8::ONE);
        [c(0), c(1), c(2)]
    }

    /// A tile row of background pixels.
    fn background_row(&self) -> [u8; 3 * TILE] {
        std::array::from_fn(|i| self.frame.background[i % 3])
    }

    /// An image row of `w` pixels of the background.
    pub(crate) fn background_image_row(&self, w: usize) -> Vec<u8> {
        self.frame.background.repeat(w)
    }

    /// Lights the batch's first `BATCH` pixels, or as many as it has, and writes them; the
    /// rest of the batch moves down.
    fn light_batch(&self, b: &mut Batch, rows: &mut [&mut [u8]]) {
        if b.len == 0 {
            return;
        }
        if b.material & TINTED != 0 {
            self.light_tinted_batch(b, rows);
            return;
        }
        let lit = &self.transformed.lit[b.material as usize];
        let (p, n) = (|k: usize| lanes(&b.p, k), |k: usize| lanes(&b.n, k));
        let encode = |c: Vec3x8| self.encode_x8(c);
        // Only the groups that hold pixels. (Lighting all four whatever the batch holds, or
        // a generic function of the group count, measured 2 to 4% slower on the 1080p
        // sphere, although batches are seldom short: at a tile's end, a change of material.)
        const { assert!(BATCH == 32, "four groups of eight") };
        let z = [[0; 8]; 3];
        let q = if b.len > 24 {
            illuminate_groups([p(0), p(1), p(2), p(3)], [n(0), n(1), n(2), n(3)], lit, self.frame.lighting.specular)
                .map(encode)
        } else if b.len > 16 {
            let [a, c, d] =
                illuminate_groups([p(0), p(1), p(2)], [n(0), n(1), n(2)], lit, self.frame.lighting.specular)
                    .map(encode);
            [a, c, d, z]
        } else if b.len > 8 {
            let [a, c] = illuminate_groups([p(0), p(1)], [n(0), n(1)], lit, self.frame.lighting.specular).map(encode);
            [a, c, z, z]
        } else {
            [encode(illuminate_x8(p(0), n(0), lit, self.frame.lighting.specular)), z, z, z]
        };
        Self::write_batch(b, &q, rows);
    }

    /// [`Shader::light_batch`] of a tinted object's pixels, eight at a time with each
    /// pixel's tint (out of line: the untinted batches are the frame's hot loop).
    #[inline(never)]
    fn light_tinted_batch(&self, b: &mut Batch, rows: &mut [&mut [u8]]) {
        let lit = &self.transformed.lit[(b.material & !TINTED) as usize];
        let specular = self.frame.lighting.specular;
        let (p, n, t) = (|k: usize| lanes(&b.p, k), |k: usize| lanes(&b.n, k), |k: usize| lanes(&b.t, k));
        // A full batch's four groups at once, whose chains overlap (as `light_batch`'s).
        let q = if b.len > 24 {
            illuminate_tinted_groups(
                [p(0), p(1), p(2), p(3)],
                [n(0), n(1), n(2), n(3)],
                &[t(0), t(1), t(2), t(3)],
                lit,
                specular,
            )
            .map(|c| self.encode_x8(c))
        } else {
            let group = |k: usize| {
                if 8 * k < b.len {
                    self.encode_x8(illuminate_tinted_x8(p(k), n(k), t(k), lit, specular))
                } else {
                    [[0; 8]; 3]
                }
            };
            [group(0), group(1), group(2), group(3)]
        };
        Self::write_batch(b, &q, rows);
    }

    /// Eight colours encoded for the image: sRGB's curve if the frame has it, then
    /// `round(255 c)`.
    #[inline]
    fn encode_x8(&self, c: Vec3x8) -> [[i32; 8]; 3] {
        let c = if self.frame.encoding == Encoding::Srgb {
            c.map(|c| f32x8::from(c.to_array().map(srgb_from_linear)))
        } else {
            c
        };
        to_rgb8_x8(c)
    }

    /// Writes the batch's first `BATCH` pixels (or as many as it has), lit as `q`; the rest
    /// moves down.
    #[inline]
    fn write_batch(b: &mut Batch, q: &[[[i32; 8]; 3]; 4], rows: &mut [&mut [u8]]) {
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

/// Lanes `8 k .. 8 k + 8` of a batch's three coordinate arrays.
#[inline]
fn lanes(v: &[[f32; BATCH_ROOM]; 3], k: usize) -> Vec3x8 {
    let lane = |c: &[f32; BATCH_ROOM]| f32x8::from(<[f32; 8]>::try_from(&c[8 * k..8 * k + 8]).unwrap());
    [lane(&v[0]), lane(&v[1]), lane(&v[2])]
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
    /// Phong: the interpolated eye-space point and normal (not renormalised), and the
    /// interpolated vertex colour where the object has them.
    Phong { p: glam::Vec3, n: glam::Vec3, tint: Option<glam::Vec3> },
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
        let varyings = &self.transformed.varyings;
        let s = match varyings {
            Varyings::Flat(_) if !Setups::is_back(id) => self.setups.get(id),
            _ => self.setup_of(vis, slot, id).0,
        };
        let back = self.shows_back(s);
        let (fx, fy) = from_origin([s.bounds[0], s.bounds[1]], x0, y0, x, y);
        let t = self.transformed;
        let (rgb, probed) = match varyings {
            Varyings::Flat(_) => {
                let mut label = [self.label()(id, s)];
                if label[0] & LATE != 0 {
                    light_late(self.frame, t, &mut label);
                }
                let (p, n) = t.flat_point_of(&self.frame.objects, s.prim);
                let n = if self.frame.lighting.two_sided && back { -n } else { n };
                let rgb = if label[0] & (LATE | FLAT_TEXTURED) == FLAT_TEXTURED {
                    let f = self.flat_texturing(label[0]);
                    let q = self.encode_x8(self.flat_textured_x8(&f, (x0 + x as i32, y0 + y as i32)));
                    [q[0][0] as u8, q[1][0] as u8, q[2][0] as u8]
                } else {
                    let [r, g, bl, _] = label[0].to_le_bytes();
                    [r, g, bl]
                };
                (rgb, ProbedAt::Flat { p, n })
            }
            Varyings::Gouraud(g) => {
                let tri = self.triangles[s.prim as usize].map(|v| v as usize);
                let colors = self.vertex_colors(g, s);
                let [c0, d1, d2] = self.setups.corners(id, s, tri.map(|v| colors[v]));
                let b = self.setup_of(vis, slot, id).1;
                let (b1, b2) = Self::run_planes(s, b, x0, y0, x, y).at(0);
                let color = c0 + d1 * b1 + d2 * b2;
                // The source vertices' weights: the same combination of unit vectors.
                let [w0, e1, e2] = self.setups.corners(id, s, [glam::Vec3::X, glam::Vec3::Y, glam::Vec3::Z]);
                let w = w0 + e1 * b1 + e2 * b2;
                let textured = self.gouraud_texturing(g, id, s, b, (x0, y0, x, y));
                let rgb = match (textured, self.paint()) {
                    (Some(g), _) => {
                        let q = self.encode_x8(self.gouraud_textured_x8(&g, f32x8::splat(g.run.row.fx0)));
                        [q[0][0] as u8, q[1][0] as u8, q[2][0] as u8]
                    }
                    // As `PaintRow::color`: (row + dx fx) / den, clamped, truncated.
                    (None, Some(paint)) => {
                        let planes = paint(id, s, b);
                        let row: [f32; 4] = std::array::from_fn(|k| planes.at[k] + planes.dy[k] * fy);
                        let inv = 1.0 / (row[3] + planes.dx[3] * fx);
                        [0, 1, 2].map(|k| ((row[k] + planes.dx[k] * fx) * inv).clamp(0.5, 255.5) as u8)
                    }
                    (None, None) => self.frame.encoding.encode(color),
                };
                (rgb, ProbedAt::Gouraud { weights: w.to_array(), color })
            }
            Varyings::Phong(eye) => {
                let PhongPlanes { planes: g, material } = self.phong_planes(eye, vis, slot, id);
                let tinted = material & TINTED != 0;
                let row: [f32; 8] = std::array::from_fn(|k| g.at[k] + g.dy[k] * fy);
                let inv = 1.0 / (row[6] + g.dx[6] * fx);
                let v = |k: usize| row[k] + g.dx[k] * fx;
                let (p, n) = (glam::Vec3::new(v(0) * inv, v(1) * inv, v(2) * inv), glam::Vec3::new(v(3), v(4), v(5)));
                let splat = |v: glam::Vec3| [f32x8::splat(v.x), f32x8::splat(v.y), f32x8::splat(v.z)];
                let lit = &t.lit[(material & !TINTED) as usize];
                let tint = tinted.then(|| {
                    let run = TintRun::new(s, self.setup_of(vis, slot, id).1, x0, y0, x, y);
                    self.tints(id, s).at(&run, 0)
                });
                let c = match tint {
                    None => illuminate_x8(splat(p), splat(n), lit, self.frame.lighting.specular),
                    Some(c) => illuminate_tinted_x8(splat(p), splat(n), splat(c), lit, self.frame.lighting.specular),
                };
                let c = if self.frame.encoding == Encoding::Srgb {
                    c.map(|c| f32x8::from(c.to_array().map(srgb_from_linear)))
                } else {
                    c
                };
                let q = to_rgb8_x8(c);
                ([q[0][0] as u8, q[1][0] as u8, q[2][0] as u8], ProbedAt::Phong { p, n, tint })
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
        let mut next = crate::xorshift(0x9e37_79b9_7f4a_7c15u64);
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
