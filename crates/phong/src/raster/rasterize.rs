//! Rasterisation of one tile: for every pixel centre, the nearest covering triangle (depth
//! test LESS, the first drawn wins ties). No lighting here: shading runs once per visible
//! pixel afterwards, however much overdraw the mesh has. Only colours that are ratios of
//! planes (Gouraud's) may be painted as the depth test passes (`ColorPlanes`).
//!
//! Front faces are drawn first, then back faces, each in draw order. The result is the same
//! as drawing them all in draw order, because a pixel keeps the least (depth, draw order) and
//! the second pass breaks depth ties by draw order. Between the passes each 8 x 8 block
//! records its farthest depth, and a back face nearer nowhere in its blocks is skipped: on a
//! closed mesh seen from outside, nearly all of them. Setup made most back faces only in part
//! (`setup::Back`: bounds and a lower bound of their depth); those the bound does not
//! skip are set up whole here, judged again on their plane, and kept for shading if they
//! write a pixel.
//!
//! Each row of a triangle is one span: the three edge functions are solved for the first and
//! last covered pixel centre with exact integer division, so the per-pixel loop is only the
//! depth test. (Measured on the 20k-triangle sphere at 1920x1080: per-pixel edge tests over
//! the bounding box spent 27% of the frame here; spans cost about a third of that.)

use super::setup::{Barycentrics, Planes, Setup, Setups};
use super::{NO_WALK, ONE, TILE};
use wide::{f32x8, i32x8, CmpEq, CmpGt, CmpLt};

/// Marks a pixel no triangle covers.
pub(crate) const EMPTY: u32 = u32::MAX;

/// A tile's visibility buffer, row-major with a stride of `TILE`: per pixel, the window
/// depth of the nearest fragment so far and its triangle's slot, the place of the triangle
/// among those that touch the tile, in draw order. Per slot, `labels` keeps what the
/// shading wants of the triangle (its setup's id, or for flat shading its colour: see
/// [`rasterize_tile`]). The depth test is `z < depth` (LESS), and at equal depth the smaller
/// slot, drawn earlier, stays.
/// Two arrays of 32-bit lanes, so a span tests eight pixels with one compare: SSE2 has no
/// 64-bit integer minimum, which a packed `depth << 32 | slot` word would need. (Alone, this
/// gained little, 24.6 -> 23.9 ms of tiles for the 1080p Gouraud sphere on one thread: rows,
/// not pixels, were the cost; see `two_edges`.)
pub(crate) struct Visibility {
    pub depth: Vec<f32>,
    pub slot: Vec<u32>,
    pub labels: Vec<u32>,
    /// Where the rasteriser paints (see [`ColorPlanes`]): per pixel, the colour of its slot's
    /// triangle there, `0x00bbggrr`; meaningless where the slot is [`EMPTY`], never cleared,
    /// and allocated by the first tile that paints.
    pub color: Vec<u32>,
    /// Back faces held for the second pass: their slot, setup id and pixel candidates.
    backs: Vec<(u32, u32, [i32; 4])>,
    /// The [`Back`](super::setup::Back)s this tile resolved and that wrote a pixel, by slot (in slot order), for
    /// the shading.
    resolved: Vec<(u32, Setup, Barycentrics)>,
    /// How many front faces this tile drew, and how many back faces wrote a pixel (see
    /// [`Setup::leads`]: many of the second, and the other side should lead).
    pub drawn: [u32; 2],
}

/// Lanes of slack after the last row: a span's last group of eight may reach past its row's
/// end (lanes past the span are masked, and read and written back unchanged).
const SLACK: usize = 8;

impl Visibility {
    pub(crate) fn new() -> Self {
        Self {
            depth: vec![1.0; TILE * TILE + SLACK],
            slot: vec![EMPTY; TILE * TILE + SLACK],
            labels: Vec::new(),
            color: Vec::new(),
            backs: Vec::new(),
            resolved: Vec::new(),
            drawn: [0; 2],
        }
    }

    fn clear(&mut self) {
        self.depth.fill(1.0); // the far plane
        self.slot.fill(EMPTY);
        self.labels.clear();
        self.backs.clear();
        self.resolved.clear();
        self.drawn = [0; 2];
    }

    /// The whole setup and barycentrics of the [`Back`](super::setup::Back) in `slot`, if this tile resolved it.
    pub(crate) fn resolved(&self, slot: u32) -> Option<(&Setup, &Barycentrics)> {
        let i = self.resolved.binary_search_by_key(&slot, |r| r.0).ok()?;
        let (_, s, b) = &self.resolved[i];
        Some((s, b))
    }

    /// The label of the triangle visible at `at`, or [`EMPTY`].
    #[cfg(test)]
    pub(crate) fn label(&self, at: usize) -> u32 {
        self.labels.get(self.slot[at] as usize).copied().unwrap_or(EMPTY)
    }
}

/// `LANES_BELOW[n]`: a mask of the first `n` of eight lanes.
const LANES_BELOW: [f32x8; 9] = {
    let mut masks = [f32x8::ZERO; 9];
    let mut n = 0;
    while n <= 8 {
        let mut bits = [0.0f32; 8];
        let mut k = 0;
        while k < n {
            bits[k] = f32::from_bits(u32::MAX);
            k += 1;
        }
        masks[n] = f32x8::new(bits);
        n += 1;
    }
    masks
};

/// Each lane's offset from the group's first pixel.
pub(crate) const LANE: f32x8 = f32x8::new([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);

/// A triangle's colour as planes over its pixels, to paint while rasterising (Gouraud's: see
/// `Shader::paint`). Lanes (r, g, b, den): channel k's `255 c + 1/2` at a pixel is lane k's
/// plane over lane 3's, clamped to `1/2 ..= 255 + 1/2` and truncated, `round(255 c)`.
///
/// Painting in the depth test, with the same mask as the slot, leaves each pixel the colour
/// of the triangle that wins it, as shading its slot afterwards would, with the same
/// operations, so the same bits. It costs a division and some multiply-adds per group of
/// eight that a triangle covers, also where a nearer one later overwrites it (front faces go
/// first, so on a closed mesh that is rare), and saves the shading pass's walk over runs of
/// pixels, whose ends were mispredicted branches.
pub(crate) type ColorPlanes = Planes<4>;

/// [`ColorPlanes`] along one pixel row of its triangle: values at the triangle's left bound
/// and steps per pixel to the right, in lanes.
#[derive(Clone, Copy)]
struct PaintRow {
    at: [f32x8; 4],
    dx: [f32x8; 4],
}

impl PaintRow {
    /// The row `fy` below the triangle's top bound.
    #[inline]
    fn new(p: &ColorPlanes, fy: f32) -> Self {
        let splat = f32x8::splat;
        Self { at: std::array::from_fn(|k| splat(p.at[k] + p.dy[k] * fy)), dx: p.dx.map(splat) }
    }

    /// The packed colours `0x00bbggrr` of the pixels `fx` right of the left bound, as float
    /// lanes' bits.
    #[inline]
    fn color(&self, fx: f32x8) -> f32x8 {
        let inv = f32x8::ONE / (self.at[3] + self.dx[3] * fx);
        let (lo, hi) = (f32x8::splat(0.5), f32x8::splat(255.5));
        let channel = |k: usize| ((self.at[k] + self.dx[k] * fx) * inv).fast_max(lo).fast_min(hi).fast_trunc_int();
        let packed: i32x8 = channel(0) | (channel(1) << 8_i32) | (channel(2) << 16_i32);
        f32x8::from(packed.to_array().map(|c| f32::from_bits(c as u32)))
    }
}

/// The depth test of eight pixels from `at`, the lanes of `covered` only: where `z` is
/// nearer, it and `slot` replace what the buffer held. Lanes outside `covered` are read and
/// written back unchanged. With `TIE` (the back faces' pass, drawn after front faces that may
/// come later in draw order), `z` also wins at equal depth where `slot` is smaller. With
/// `PAINT`, the colours of `paint` at `fx` replace the buffer's where `slot` does. Returns
/// whether any lane may have been written (with `TIE`, exactly whether one was). Without
/// `WRITE`, only says so (with `TIE`), writing nothing.
#[inline]
fn test8<const TIE: bool, const PAINT: bool, const WRITE: bool>(
    vis: &mut Visibility,
    at: usize,
    z: f32x8,
    covered: f32x8,
    slot: u32,
    paint: &PaintRow,
    fx: f32x8,
) -> bool {
    let depth: &mut [f32; 8] = (&mut vis.depth[at..at + 8]).try_into().unwrap();
    let slots: &mut [u32; 8] = (&mut vis.slot[at..at + 8]).try_into().unwrap();
    let old = f32x8::from(*depth);
    let mut nearer = z.cmp_lt(old);
    if TIE {
        // Unsigned order through signed compares: flip the sign bits. A pixel at depth 1
        // (the far plane) is still empty: an [`EMPTY`] slot is no triangle to beat.
        let flip = |v: u32| (v ^ 0x8000_0000) as i32;
        let earlier = i32x8::splat(flip(slot)).cmp_lt(i32x8::from(slots.map(flip)));
        let earlier = f32x8::from(earlier.to_array().map(|m| f32::from_bits(m as u32)));
        nearer |= z.cmp_eq(old) & old.cmp_lt(f32x8::ONE) & earlier;
    }
    let nearer = nearer & covered;
    if TIE && nearer.none() {
        return false;
    }
    if !WRITE {
        return true;
    }
    *depth = nearer.blend(z, old).to_array();
    // Slots as float lanes' bits: blends move bits, they do no arithmetic.
    let old_slots = f32x8::from(slots.map(f32::from_bits));
    *slots = nearer.blend(f32x8::splat(f32::from_bits(slot)), old_slots).to_array().map(f32::to_bits);
    if PAINT {
        let colors: &mut [u32; 8] = (&mut vis.color[at..at + 8]).try_into().unwrap();
        let old = f32x8::from(colors.map(f32::from_bits));
        *colors = nearer.blend(paint.color(fx), old).to_array().map(f32::to_bits);
    }
    true
}

/// Depth-tests the pixels `start .. start + len` of `vis` against the plane `z_row + dz fx`,
/// `fx = fx0, fx0 + 1, ...` (clamped at 0: depth never goes below the near plane), writing
/// `slot` where it is nearer (and with `PAINT`, the colours of `paint` at `fx`): eight lanes
/// at a time, the last group masked. Returns whether it may have written a pixel (see
/// [`test8`]).
#[expect(clippy::too_many_arguments, reason = "a span's place, its depth plane, and what it writes")]
#[inline]
fn span<const TIE: bool, const PAINT: bool, const WRITE: bool>(
    vis: &mut Visibility,
    start: usize,
    len: usize,
    z_row: f32,
    dz: f32,
    fx0: f32,
    slot: u32,
    paint: &PaintRow,
) -> bool {
    let (z_row, dz) = (f32x8::splat(z_row), f32x8::splat(dz));
    let mut wrote = false;
    let mut i = 0;
    while i < len {
        let fx = f32x8::splat(fx0 + i as f32) + LANE;
        let z = (z_row + dz * fx).fast_max(f32x8::ZERO);
        wrote |= test8::<TIE, PAINT, WRITE>(vis, start + i, z, LANES_BELOW[(len - i).min(8)], slot, paint, fx);
        i += 8;
    }
    wrote
}

/// `floor(n / d)` for `d > 0`, exactly. A 64-bit integer division costs 40 to 90 cycles on
/// the Xeons here and spans need three per row; an f64 division is a quarter of that, and its
/// truncated result is at most one off (n and d are below 2^53), which one exact step corrects.
#[inline]
fn floor_div(n: i64, d: i64) -> i64 {
    // `as` truncates towards zero (one instruction; `floor` is a libm call on baseline x86-64).
    let q = (n as f64 / d as f64) as i64;
    if q * d > n {
        q - 1
    } else if (q + 1) * d <= n {
        q + 1
    } else {
        q
    }
}

/// One edge walked down the rows of a triangle: pixel `x` of the current row is inside the
/// edge when `A x + B >= 0`, with `B` growing by a fixed step per row. Kept as the exact
/// quotient and remainder `B = q d + r` (`d = |A|`, `0 <= r < d`), so moving to the next row
/// is two additions and a compare, and the span ends are exact with no division per row
/// (three 64-bit divisions per row took half of this stage's instructions). Only 64-bit
/// fields: with an `i8` among them, LLVM copied the struct's padding in overlapping 4-byte
/// moves that failed to forward (2.7% of the raster's `perf` samples on one `mov`).
#[derive(Clone, Copy)]
struct EdgeWalk {
    d: i64,
    q: i64,
    r: i64,
    step_q: i64,
    step_r: i64,
}

impl EdgeWalk {
    /// Edge `k` of `s`, starting at row `y`.
    #[inline]
    fn new(s: &Setup, k: usize, y: i32) -> Self {
        let a = i64::from(s.a[k]);
        let big_a = a * ONE;
        let fy = i64::from(y) * ONE + ONE / 2;
        let big_b = a * (ONE / 2) + i64::from(s.b[k]) * fy + s.c[k];
        let step = i64::from(s.b[k]) * ONE;
        let d = big_a.abs().max(1);
        let (q, step_q) = (floor_div(big_b, d), floor_div(step, d));
        Self { d, q, r: big_b - q * d, step_q, step_r: step - step_q * d }
    }

    #[inline]
    fn next_row(&mut self) {
        // Branch-free: the carry is taken on about half the rows, unpredictably.
        let r = self.r + self.step_r;
        let carry = i64::from(r >= self.d);
        self.r = r - carry * self.d;
        self.q += self.step_q + carry;
    }
}

/// Writes `s` over the pixel candidates `[x0, y0, x1, y1]`, at most `8 G` columns, testing
/// eight candidates of a row at once: the three edge values in `i32` lanes, one addition
/// each per row, no divisions and no branches (`G`, fixed, unrolls a row's groups). Returns
/// `None`, having written nothing, when an edge value over the block might not fit in an
/// `i32` (a long edge far from the block); the caller then walks the edges. Otherwise,
/// whether it may have written a pixel (see [`test8`]). It runs more instructions than the
/// edge walk but mispredicts no branch, which is why small triangles go this way (one or
/// two groups of eight columns: docs/perf-notes.md, "Narrow triangles").
#[inline]
fn narrow<const G: usize, const TIE: bool, const PAINT: bool, const WRITE: bool>(
    vis: &mut Visibility,
    (s, slot, paint): (&Setup, u32, &ColorPlanes),
    [bx0, by0, bx1, by1]: [i32; 4],
    x0: i32,
    y0: i32,
) -> Option<bool> {
    let (fx, fy) = (i64::from(bx0) * ONE + ONE / 2, i64::from(by0) * ONE + ONE / 2);
    let rows = i64::from(by1 - by0);
    let mut e = [0i32; 3];
    let mut lanes = [[i32x8::ZERO; 3]; G];
    let mut down = [0i32; 3];
    for k in 0..3 {
        let first = i64::from(s.a[k]) * fx + i64::from(s.b[k]) * fy + s.c[k];
        // One pixel right, one row down.
        let (a, b) = (i64::from(s.a[k]) * ONE, i64::from(s.b[k]) * ONE);
        // The largest value over the block, with room for the last row's step.
        if first.abs() + (8 * G as i64 - 1) * a.abs() + (rows + 1) * b.abs() >= i64::from(i32::MAX) {
            return None;
        }
        e[k] = first as i32;
        let a = a as i32;
        for (g, lanes) in lanes.iter_mut().enumerate() {
            let a0 = 8 * g as i32 * a;
            lanes[k] = i32x8::from([0, a, 2 * a, 3 * a, 4 * a, 5 * a, 6 * a, 7 * a]) + i32x8::splat(a0);
        }
        down[k] = b as i32;
    }
    let cols = (bx1 - bx0 + 1) as usize;
    let columns: [f32x8; G] = std::array::from_fn(|g| LANES_BELOW[cols.saturating_sub(8 * g).min(8)]);
    let fx = f32x8::splat((bx0 - s.bounds[0]) as f32) + LANE;
    let fx: [f32x8; G] = std::array::from_fn(|g| fx + f32x8::splat(8.0 * g as f32));
    let dz_fx: [f32x8; G] = std::array::from_fn(|g| f32x8::splat(s.z.dx) * fx[g]);
    let mut wrote = false;
    for py in by0..=by1 {
        let row = ((py - y0) as usize) * TILE + (bx0 - x0) as usize;
        let fy = (py - s.bounds[1]) as f32;
        let z_row = f32x8::splat(s.z.at + s.z.dy * fy);
        let paint = PaintRow::new(paint, fy);
        for g in 0..G {
            let at = row + 8 * g;
            let [e0, e1, e2] = [0, 1, 2].map(|k| i32x8::splat(e[k]) + lanes[g][k]);
            // All three non-negative: the sign bit of their OR is clear.
            let inside = (e0 | e1 | e2).cmp_gt(i32x8::splat(-1)).to_array().map(|m| f32::from_bits(m as u32));
            let z = (z_row + dz_fx[g]).fast_max(f32x8::ZERO);
            wrote |= test8::<TIE, PAINT, WRITE>(vis, at, z, f32x8::from(inside) & columns[g], slot, &paint, fx[g]);
        }
        for k in 0..3 {
            e[k] += down[k];
        }
    }
    Some(wrote)
}

/// Writes `s` (a triangle with no horizontal edge) over the rows `by0 ..= by1` and columns
/// `bx0 ..= bx1`, walking only the two edges that bound each row: the long edge, and the
/// upper short edge above the split row, the lower one from it on. (The three-edge walk chose
/// the bounding edges row by row. 1080p flat sphere, one thread, with the 8-wide spans: tiles
/// 16.4 -> 13.7 ms, median of 5 alternating runs.) Returns whether it may have written a
/// pixel (see [`test8`]).
#[inline]
fn two_edges<const TIE: bool, const PAINT: bool, const WRITE: bool>(
    vis: &mut Visibility,
    (s, slot, paint): (&Setup, u32, &ColorPlanes),
    [bx0, by0, bx1, by1]: [i32; 4],
    x0: i32,
    y0: i32,
) -> bool {
    let mut wrote = false;
    let mut long = EdgeWalk::new(s, usize::from(s.long), by0);
    let halves = [(s.short[0], by0, by1.min(s.split - 1)), (s.short[1], by0.max(s.split), by1)];
    for (short, first, last) in halves {
        if first > last {
            continue;
        }
        // The long walk is at row `first` already: it starts at by0, and the upper half ends
        // just before the split.
        let short = EdgeWalk::new(s, usize::from(short), first);
        let (mut left, mut right) = if s.long_left { (long, short) } else { (short, long) };
        let (lo_x, hi_x) = (i64::from(bx0), i64::from(bx1));
        for py in first..=last {
            let lo = lo_x.max(-left.q);
            let hi = hi_x.min(right.q);
            left.next_row();
            right.next_row();
            if lo > hi {
                continue;
            }
            let row = ((py - y0) as usize) * TILE;
            let fy = (py - s.bounds[1]) as f32;
            let z_row = s.z.at + s.z.dy * fy;
            let len = (hi - lo + 1) as usize;
            wrote |= span::<TIE, PAINT, WRITE>(
                vis,
                row + (lo as i32 - x0) as usize,
                len,
                z_row,
                s.z.dx,
                (lo as i32 - s.bounds[0]) as f32,
                slot,
                &PaintRow::new(paint, fy),
            );
        }
        long = if s.long_left { left } else { right };
    }
    wrote
}

/// Rasterises the setups in `lists` (ids into `setups`, in draw order, list after list) over
/// the tile whose top-left pixel is `(x0, y0)` and whose size is `w x h` (at most `TILE`).
/// Each pixel keeps the slot of its nearest setup, and each slot that a pixel keeps
/// `label(id, setup)`: the id itself, or whatever else the shading needs of the triangle
/// (never [`EMPTY`]). A back face is labelled only once it has written a pixel: flat
/// shading's label may light the face then. With
/// `paint`, each pixel also gets its colour from the [`ColorPlanes`] `paint(id, setup,
/// barycentrics)` of the setup that wins it, in [`Visibility::color`]. `triangles` are the
/// frame's, as set up: deferred back faces are resolved from them.
#[expect(clippy::too_many_arguments, reason = "a tile's place and size, its lists, and what pixels keep")]
pub(crate) fn rasterize_tile<'a, P: Fn(u32, &Setup, &Barycentrics) -> ColorPlanes>(
    vis: &mut Visibility,
    (setups, triangles): (&Setups, &[[u32; 3]]),
    lists: impl IntoIterator<Item = &'a [u32]>,
    x0: i32,
    y0: i32,
    w: i32,
    h: i32,
    label: impl Fn(u32, &Setup) -> u32,
    paint: Option<P>,
) {
    let tile = [x0, y0, x0 + w - 1, y0 + h - 1];
    match paint {
        Some(paint) => rasterize::<true>(vis, (setups, triangles), lists, tile, label, paint),
        None => rasterize::<false>(vis, (setups, triangles), lists, tile, label, |_, _, _| ColorPlanes::default()),
    }
}

/// No colours to paint, for [`rasterize_tile`].
pub(crate) const NO_PAINT: Option<fn(u32, &Setup, &Barycentrics) -> ColorPlanes> = None;

/// [`rasterize_tile`] over the pixels `tile` (`[x0, y0, x1, y1]`, inclusive), painting with
/// `PAINT`.
fn rasterize<'a, const PAINT: bool>(
    vis: &mut Visibility,
    (setups, triangles): (&Setups, &[[u32; 3]]),
    lists: impl IntoIterator<Item = &'a [u32]>,
    tile: [i32; 4],
    label: impl Fn(u32, &Setup) -> u32,
    paint: impl Fn(u32, &Setup, &Barycentrics) -> ColorPlanes,
) {
    // Only painting reads the barycentrics (flat shading has none).
    let planes = |id: u32, s: &Setup, b: Option<&Barycentrics>| {
        if PAINT {
            paint(id, s, b.unwrap_or_else(|| setups.bary(id)))
        } else {
            ColorPlanes::default()
        }
    };
    vis.clear();
    if PAINT && vis.color.len() < TILE * TILE + SLACK {
        vis.color.resize(TILE * TILE + SLACK, 0);
    }
    let [x0, y0, ..] = tile;
    for &id in lists.into_iter().flatten() {
        let slot = vis.labels.len() as u32;
        if let Some(b) = setups.back(id) {
            let Some(block) = candidates(b.bounds, tile) else { continue };
            // Labelled only if drawn: flat shading may light the face for its label.
            vis.labels.push(0);
            vis.backs.push((slot, id, block));
            continue;
        }
        let s = setups.get(id);
        let Some(block) = candidates(s.bounds, tile) else { continue };
        if !s.leads {
            vis.labels.push(0);
            vis.backs.push((slot, id, block));
        } else {
            vis.labels.push(label(id, s));
            vis.drawn[0] += 1;
            draw::<false, PAINT, true>(vis, (s, slot, &planes(id, s, None)), block, x0, y0);
        }
    }
    let backs = std::mem::take(&mut vis.backs);
    // With nothing drawn yet, the back faces in draw order are the whole tile: no blocks to
    // check, no ties to break.
    let farthest = (vis.drawn[0] > 0 && !backs.is_empty()).then(|| block_max(&vis.depth));
    // Behind everything drawn wherever it could be: the least depth it could write, against
    // the farthest of the blocks it touches.
    let farthest = farthest.as_ref();
    for &(slot, id, block) in &backs {
        // A back set up in part is first judged on its depth's lower bound; then set up
        // whole but for its barycentrics and judged on its plane and on its pixels (a draw
        // that writes nothing): on a closed mesh none of them writes a pixel, and none needs
        // its barycentrics or colours (the 512x512 sphere resolves 2590 per frame). Only one
        // that will write is set up with them.
        let resolved = match setups.back(id) {
            None if hidden_behind(farthest, nearest(setups.get(id), block), block, x0, y0) => continue,
            None => None,
            Some(b) if hidden_behind(farthest, b.z.max(0.0), block, x0, y0) => continue,
            Some(b) => {
                if farthest.is_some() {
                    let Some((edges, _)) = setups.resolve(b, triangles, false) else { continue };
                    let nowhere = |vis: &mut Visibility| {
                        !draw::<true, false, false>(vis, (&edges, slot, &ColorPlanes::default()), block, x0, y0)
                    };
                    if hidden_behind(farthest, nearest(&edges, block), block, x0, y0) || nowhere(vis) {
                        continue;
                    }
                }
                let Some(whole) = setups.resolve(b, triangles, true) else { continue };
                Some(whole)
            }
        };
        // (A resolved back was judged on its plane above, or there is nothing to judge it by.)
        let s = resolved.as_ref().map_or_else(|| setups.get(id), |r| &r.0);
        let planes = planes(id, s, resolved.as_ref().map(|r| &r.1));
        let wrote = if farthest.is_some() {
            draw::<true, PAINT, true>(vis, (s, slot, &planes), block, x0, y0)
        } else {
            draw::<false, PAINT, true>(vis, (s, slot, &planes), block, x0, y0)
        };
        // A slot no pixel shows is never asked for its label, or its setup.
        if wrote {
            vis.drawn[1] += 1;
            vis.labels[slot as usize] = label(id, s);
            if let Some((whole, b)) = resolved {
                vis.resolved.push((slot, whole, b));
            }
        }
    }
    vis.backs = backs;
}

/// The pixel candidates of a triangle whose bounds are `bounds` in `tile` (both `[x0, y0,
/// x1, y1]`, inclusive), if any.
#[inline]
fn candidates(bounds: [i32; 4], tile: [i32; 4]) -> Option<[i32; 4]> {
    let (bx0, by0) = (bounds[0].max(tile[0]), bounds[1].max(tile[1]));
    let (bx1, by1) = (bounds[2].min(tile[2]), bounds[3].min(tile[3]));
    (bx0 <= bx1 && by0 <= by1).then_some([bx0, by0, bx1, by1])
}

/// Writes the setup `s` as `slot` over its pixel candidates `block` (see [`test8`] for `TIE`
/// and `PAINT`, and its colours `paint`). Returns whether it may have written a pixel (with
/// `TIE`, exactly whether it did).
#[inline]
fn draw<const TIE: bool, const PAINT: bool, const WRITE: bool>(
    vis: &mut Visibility,
    (s, slot, paint): (&Setup, u32, &ColorPlanes),
    block: [i32; 4],
    x0: i32,
    y0: i32,
) -> bool {
    let [bx0, by0, bx1, by1] = block;
    let done = match bx1 - bx0 {
        0..8 => narrow::<1, TIE, PAINT, WRITE>(vis, (s, slot, paint), block, x0, y0),
        8..16 => narrow::<2, TIE, PAINT, WRITE>(vis, (s, slot, paint), block, x0, y0),
        _ => None,
    };
    if let Some(wrote) = done {
        return wrote;
    }
    if s.long != NO_WALK {
        return two_edges::<TIE, PAINT, WRITE>(vis, (s, slot, paint), block, x0, y0);
    }
    let mut wrote = false;
    let mut edges = [EdgeWalk::new(s, 0, by0), EdgeWalk::new(s, 1, by0), EdgeWalk::new(s, 2, by0)];
    // Which edges bound the span on the left (`x >= -q`), which on the right (`x <= q`),
    // and which are horizontal (`q >= 0` keeps the whole row), decided once.
    let (left, right, flat) = (s.a.map(|a| a > 0), s.a.map(|a| a < 0), s.a.map(|a| a == 0));
    for py in by0..=by1 {
        let (mut lo, mut hi) = (i64::from(bx0), i64::from(bx1));
        let mut empty = false;
        for k in 0..3 {
            let q = edges[k].q;
            lo = if left[k] { lo.max(-q) } else { lo };
            hi = if right[k] { hi.min(q) } else { hi };
            empty |= flat[k] && q < 0;
            edges[k].next_row();
        }
        if empty || lo > hi {
            continue;
        }
        let (sx0, sx1) = (lo as i32, hi as i32);
        let row = ((py - y0) as usize) * TILE;
        let fy = (py - s.bounds[1]) as f32;
        let z_row = s.z.at + s.z.dy * fy;
        let start = row + (sx0 - x0) as usize;
        let (len, fx0) = ((sx1 - sx0 + 1) as usize, (sx0 - s.bounds[0]) as f32);
        wrote |= span::<TIE, PAINT, WRITE>(vis, start, len, z_row, s.z.dx, fx0, slot, &PaintRow::new(paint, fy));
    }
    wrote
}

/// Blocks of `HIZ x HIZ` pixels keep their farthest depth between the two passes.
const HIZ: usize = 8;
const HIZ_BLOCKS: usize = TILE / HIZ;

/// The farthest depth in each `HIZ x HIZ` block of a tile's depths (row-major blocks). Pixels
/// past the image's edge keep the cleared 1.
fn block_max(depth: &[f32]) -> [f32; HIZ_BLOCKS * HIZ_BLOCKS] {
    let mut out = [0.0; HIZ_BLOCKS * HIZ_BLOCKS];
    for (by, out) in out.chunks_exact_mut(HIZ_BLOCKS).enumerate() {
        let mut m = [f32x8::ZERO; HIZ_BLOCKS];
        for y in by * HIZ..(by + 1) * HIZ {
            for (bx, m) in m.iter_mut().enumerate() {
                let at = y * TILE + bx * HIZ;
                let lanes: [f32; 8] = depth[at..at + 8].try_into().unwrap();
                *m = m.fast_max(f32x8::from(lanes));
            }
        }
        for (o, m) in out.iter_mut().zip(m) {
            *o = m.to_array().into_iter().fold(0.0, f32::max);
        }
    }
    out
}

/// The farthest depth over the blocks that `block` (pixels, in the tile at `(x0, y0)`)
/// touches.
#[inline(always)]
fn farthest_over(farthest: &[f32; HIZ_BLOCKS * HIZ_BLOCKS], [bx0, by0, bx1, by1]: [i32; 4], x0: i32, y0: i32) -> f32 {
    let cols = (bx0 - x0) as usize / HIZ..=(bx1 - x0) as usize / HIZ;
    let mut m = 0.0f32;
    for by in (by0 - y0) as usize / HIZ..=(by1 - y0) as usize / HIZ {
        for &f in &farthest[by * HIZ_BLOCKS..][cols.clone()] {
            m = m.max(f);
        }
    }
    m
}

/// Whether a back face whose least depth over its candidates `block` (in the tile at `(x0,
/// y0)`) is `least` lies beyond the `farthest` depth of every block it touches (none: the
/// tile drew no front face, and hides nothing). (A closure called at its two uses, it was
/// not inlined: 4% of the 100k torus's flat frame, 6% of the 512x512 Gouraud sphere's.)
#[inline(always)]
fn hidden_behind(
    farthest: Option<&[f32; HIZ_BLOCKS * HIZ_BLOCKS]>,
    least: f32,
    block: [i32; 4],
    x0: i32,
    y0: i32,
) -> bool {
    match farthest {
        Some(f) => least > farthest_over(f, block, x0, y0),
        None => false,
    }
}

/// A lower bound of the depths `s` writes over `block`, exact: the rasteriser's
/// `max(at + dy fy + dx fx, 0)` with the same float operations, at the block's corner where
/// it is least. (Rounding is monotonic, so each operation keeps its operands' order: the
/// least over whole numbers fx, fy of a rectangle is at the corner the signs of dx, dy pick.)
#[inline]
fn nearest(s: &Setup, [bx0, by0, bx1, by1]: [i32; 4]) -> f32 {
    let fx = (if s.z.dx >= 0.0 { bx0 } else { bx1 } - s.bounds[0]) as f32;
    let fy = (if s.z.dy >= 0.0 { by0 } else { by1 } - s.bounds[1]) as f32;
    let z_row = s.z.at + s.z.dy * fy;
    (z_row + s.z.dx * fx).max(0.0)
}

/// The label that keeps the setup's id (for tests; the renderer's is `Shader::label`).
#[cfg(test)]
pub(crate) fn by_id(id: u32, _: &Setup) -> u32 {
    id
}

#[cfg(test)]
mod tests {
    use super::floor_div;

    #[test]
    fn floor_div_is_exact() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let n = (x as i64) >> 12; // up to 2^51 in magnitude
            let d = ((x >> 20) as i64 & ((1 << 40) - 1)) + 1;
            assert_eq!(floor_div(n, d), n.div_euclid(d), "{n} / {d}");
        }
        assert_eq!(floor_div(-1, 3), -1);
        assert_eq!(floor_div(6, 3), 2);
        assert_eq!(floor_div(-6, 3), -2);
    }
}
