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

/// A tile's visibility buffer, row-major with a stride of `TILE`.
pub(crate) struct Visibility {
    /// Window depth, cleared to 1 (the far plane).
    pub depth: Vec<f32>,
    /// Index of the visible setup, or [`EMPTY`].
    pub id: Vec<u32>,
}

impl Visibility {
    pub(crate) fn new() -> Self {
        Self { depth: vec![1.0; TILE * TILE], id: vec![EMPTY; TILE * TILE] }
    }

    fn clear(&mut self) {
        self.depth.fill(1.0);
        self.id.fill(EMPTY);
    }
}

/// `floor(n / d)` for `d > 0`.
#[inline]
fn floor_div(n: i64, d: i64) -> i64 {
    n.div_euclid(d)
}

/// The covered pixels of row `y` of `s`, as an inclusive range clipped to `[lo, hi]`.
#[inline]
fn span(s: &Setup, y: i32, lo: i32, hi: i32) -> Option<(i32, i32)> {
    let fy = i64::from(y) * ONE + ONE / 2;
    let (mut x0, mut x1) = (i64::from(lo), i64::from(hi));
    for k in 0..3 {
        // Pixel x is inside edge k when A x + B >= 0, with the centre at x ONE + ONE / 2.
        let a = i64::from(s.a[k]);
        let big_a = a * ONE;
        let big_b = a * (ONE / 2) + i64::from(s.b[k]) * fy + s.c[k];
        if big_a > 0 {
            x0 = x0.max(-floor_div(big_b, big_a)); // x >= ceil(-B / A)
        } else if big_a < 0 {
            x1 = x1.min(floor_div(big_b, -big_a)); // x <= floor(B / -A)
        } else if big_b < 0 {
            return None;
        }
    }
    (x0 <= x1).then_some((x0 as i32, x1 as i32))
}

/// Rasterises the setups `list` (indices into `setups`, in draw order) over the tile whose
/// top-left pixel is `(x0, y0)` and whose size is `w x h` (at most `TILE`).
pub(crate) fn rasterize_tile(vis: &mut Visibility, setups: &Setups, list: &[u32], x0: i32, y0: i32, w: i32, h: i32) {
    vis.clear();
    for &index in list {
        let s = &setups.tris[index as usize];
        let by0 = s.bounds[1].max(y0);
        let by1 = s.bounds[3].min(y0 + h - 1);
        let (bx0, bx1) = (s.bounds[0].max(x0), s.bounds[2].min(x0 + w - 1));
        for py in by0..=by1 {
            let Some((sx0, sx1)) = span(s, py, bx0, bx1) else { continue };
            let row = ((py - y0) as usize) * TILE;
            let fy = (py - s.bounds[1]) as f32;
            let z_row = s.z.at + s.z.dy * fy;
            let depth = &mut vis.depth[row + (sx0 - x0) as usize..=row + (sx1 - x0) as usize];
            let id = &mut vis.id[row + (sx0 - x0) as usize..=row + (sx1 - x0) as usize];
            let fx0 = (sx0 - s.bounds[0]) as f32;
            for (i, (d, id)) in depth.iter_mut().zip(id.iter_mut()).enumerate() {
                let z = z_row + s.z.dx * (fx0 + i as f32);
                if z < *d {
                    *d = z;
                    *id = index;
                }
            }
        }
    }
}
