//! Rasterisation of one tile: for every pixel centre, the nearest covering triangle (depth
//! test LESS, first drawn wins ties) and its screen-space barycentrics. No shading here:
//! shading runs once per visible pixel afterwards, however much overdraw the mesh has.

use super::{Setup, ONE, TILE};

/// Marks a pixel no triangle covers.
pub(crate) const EMPTY: u32 = u32::MAX;

/// A tile's visibility buffer.
pub(crate) struct Visibility {
    /// Window depth, cleared to 1 (the far plane).
    pub depth: Vec<f32>,
    /// Index of the visible setup, or [`EMPTY`].
    pub id: Vec<u32>,
    /// Screen-space barycentric weights of the three vertices.
    pub l: Vec<[f32; 3]>,
}

impl Visibility {
    pub(crate) fn new() -> Self {
        Self { depth: vec![1.0; TILE * TILE], id: vec![EMPTY; TILE * TILE], l: vec![[0.0; 3]; TILE * TILE] }
    }

    fn clear(&mut self) {
        self.depth.fill(1.0);
        self.id.fill(EMPTY);
    }
}

/// Rasterises the setups `list` (indices into `setups`, in draw order) over the tile whose
/// top-left pixel is `(x0, y0)` and whose size is `w x h` (at most `TILE`).
pub(crate) fn rasterize_tile(vis: &mut Visibility, setups: &[Setup], list: &[u32], x0: i32, y0: i32, w: i32, h: i32) {
    vis.clear();
    let half = ONE / 2;
    for &index in list {
        let s = &setups[index as usize];
        let bx0 = s.bounds[0].max(x0);
        let by0 = s.bounds[1].max(y0);
        let bx1 = s.bounds[2].min(x0 + w - 1);
        let by1 = s.bounds[3].min(y0 + h - 1);
        if bx0 > bx1 || by0 > by1 {
            continue;
        }
        let fx = i64::from(bx0) * ONE + half;
        for py in by0..=by1 {
            let fy = i64::from(py) * ONE + half;
            // Edge values at the row's first pixel centre, then one step per pixel.
            let mut e = [0, 1, 2].map(|k| s.a[k] * fx + s.b[k] * fy + s.c[k]);
            let step = s.a.map(|a| a * ONE);
            let row = ((py - y0) * TILE as i32) as usize;
            for px in bx0..=bx1 {
                if e[0] > s.threshold[0] && e[1] > s.threshold[1] && e[2] > s.threshold[2] {
                    let l1 = (e[1] as f64 * s.inv_area2) as f32;
                    let l2 = (e[2] as f64 * s.inv_area2) as f32;
                    let l0 = (e[0] as f64 * s.inv_area2) as f32;
                    let z = l0 * s.z[0] + l1 * s.z[1] + l2 * s.z[2];
                    let at = row + (px - x0) as usize;
                    if z < vis.depth[at] {
                        vis.depth[at] = z;
                        vis.id[at] = index;
                        vis.l[at] = [l0, l1, l2];
                    }
                }
                for k in 0..3 {
                    e[k] += step[k];
                }
            }
        }
    }
}
