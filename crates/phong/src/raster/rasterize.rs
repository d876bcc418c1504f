//! Rasterisation of one tile: for every pixel centre, the nearest covering triangle (depth
//! test LESS, the first drawn wins ties). No shading here: shading runs once per visible
//! pixel afterwards, however much overdraw the mesh has.
//!
//! Each row of a triangle is one span: the three edge functions are solved for the first and
//! last covered pixel centre with exact integer division, so the per-pixel loop is only the
//! depth test. (Measured on the 20k-triangle sphere at 1920x1080: per-pixel edge tests over
//! the bounding box spent 27% of the frame here; spans cost about a third of that.)

use super::setup::{Setup, Setups};
use super::{ONE, TILE};

/// Marks a pixel no triangle covers.
pub(crate) const EMPTY: u32 = u32::MAX;

/// A tile's visibility buffer, row-major with a stride of `TILE`: per pixel, the depth's bits
/// in the high half and the visible setup's index in the low half. Window depths are >= 0, so
/// their bits order like the numbers, and one integer compare is the whole depth test: a
/// nearer fragment is smaller, and at equal depth the earlier triangle (smaller index) stays,
/// which is exactly LESS. (One array instead of two: a third fewer instructions per pixel
/// and half the clearing.)
pub(crate) struct Visibility {
    pub texel: Vec<u64>,
}

/// Depth 1 (the far plane), nothing drawn.
const CLEAR: u64 = (0x3f80_0000u64 << 32) | EMPTY as u64;

impl Visibility {
    pub(crate) fn new() -> Self {
        Self { texel: vec![CLEAR; TILE * TILE] }
    }

    fn clear(&mut self) {
        self.texel.fill(CLEAR);
    }

    /// The index of the setup visible at `at`, or [`EMPTY`].
    #[cfg(test)]
    pub(crate) fn id(&self, at: usize) -> u32 {
        self.texel[at] as u32
    }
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
/// (three 64-bit divisions per row took half of this stage's instructions).
#[derive(Clone, Copy)]
struct EdgeWalk {
    /// `+1`: the edge bounds the span on the left (`x >= -q`); `-1`: on the right (`x <= q`);
    /// `0`: horizontal (`q >= 0` keeps the whole row).
    side: i8,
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
        Self { side: big_a.signum() as i8, d, q, r: big_b - q * d, step_q, step_r: step - step_q * d }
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

/// Triangles covering at most this many pixel candidates in a tile are tested pixel by pixel:
/// walking edges costs six divisions per triangle up front, which dominates for the one- to
/// four-pixel triangles of a 100k-triangle mesh at 512x512 (torus: 186 -> 155 M instructions
/// per frame, with outcodes per vertex).
const SMALL: i32 = 12;

/// Writes `s` over the pixel candidates `[x0, y0, x1, y1]` testing each centre directly:
/// edge values at the first centre, then one addition per edge per step.
#[inline]
fn small_triangle(vis: &mut Visibility, s: &Setup, index: u32, [bx0, by0, bx1, by1]: [i32; 4], x0: i32, y0: i32) {
    let (fx, fy) = (i64::from(bx0) * ONE + ONE / 2, i64::from(by0) * ONE + ONE / 2);
    let a = s.a.map(|a| i64::from(a) * ONE);
    let b = s.b.map(|b| i64::from(b) * ONE);
    let mut row_e = [0, 1, 2].map(|k| i64::from(s.a[k]) * fx + i64::from(s.b[k]) * fy + s.c[k]);
    let z_x0 = (bx0 - s.bounds[0]) as f32;
    for py in by0..=by1 {
        let row = ((py - y0) as usize) * TILE + (bx0 - x0) as usize;
        let z_row = s.z.at + s.z.dy * (py - s.bounds[1]) as f32;
        let mut e = row_e;
        for (i, texel) in vis.texel[row..=row + (bx1 - bx0) as usize].iter_mut().enumerate() {
            if (e[0] | e[1] | e[2]) >= 0 {
                // All three non-negative: the sign bit of their OR is clear.
                let z = (z_row + s.z.dx * (z_x0 + i as f32)).max(0.0);
                let candidate = (u64::from(z.to_bits()) << 32) | u64::from(index);
                *texel = (*texel).min(candidate);
            }
            for k in 0..3 {
                e[k] += a[k];
            }
        }
        for k in 0..3 {
            row_e[k] += b[k];
        }
    }
}

/// Rasterises the setups `list` (indices into `setups`, in draw order) over the tile whose
/// top-left pixel is `(x0, y0)` and whose size is `w x h` (at most `TILE`).
pub(crate) fn rasterize_tile(vis: &mut Visibility, setups: &Setups, list: &[u32], x0: i32, y0: i32, w: i32, h: i32) {
    vis.clear();
    for &index in list {
        let s = setups.get(index);
        let by0 = s.bounds[1].max(y0);
        let by1 = s.bounds[3].min(y0 + h - 1);
        let (bx0, bx1) = (s.bounds[0].max(x0), s.bounds[2].min(x0 + w - 1));
        if by0 > by1 || bx0 > bx1 {
            continue;
        }
        if (by1 - by0 + 1) * (bx1 - bx0 + 1) <= SMALL {
            small_triangle(vis, s, index, [bx0, by0, bx1, by1], x0, y0);
            continue;
        }
        let mut edges = [EdgeWalk::new(s, 0, by0), EdgeWalk::new(s, 1, by0), EdgeWalk::new(s, 2, by0)];
        // Which edges bound the span on the left, which on the right, decided once.
        let (left, right, flat) = (edges.map(|e| e.side == 1), edges.map(|e| e.side == -1), edges.map(|e| e.side == 0));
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
            let texels = &mut vis.texel[row + (sx0 - x0) as usize..=row + (sx1 - x0) as usize];
            let mut fx = (sx0 - s.bounds[0]) as f32;
            for texel in texels {
                let z = (z_row + s.z.dx * fx).max(0.0); // no -0.0: its bits would sort last
                fx += 1.0;
                let candidate = (u64::from(z.to_bits()) << 32) | u64::from(index);
                *texel = (*texel).min(candidate);
            }
        }
    }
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
