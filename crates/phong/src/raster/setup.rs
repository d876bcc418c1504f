//! Triangle setup: the divide by `w`, the viewport transform, snapping to fixed point, and
//! the three edge functions with the top-left fill rule.
//!
//! Edge function `k` is zero on the edge opposite vertex `k` and equals twice the triangle's
//! area at vertex `k`, so `E_k / area2` is vertex `k`'s screen-space barycentric weight. The
//! functions are exact in 64-bit integers: two triangles sharing an edge evaluate it
//! identically, and the top-left rule gives each pixel centre on it to exactly one of them.

use super::clip::{clip_triangle, ClipVertex, Clipped};
use super::{Cull, ONE};
use glam::{Vec3, Vec4};
use rayon::prelude::*;

/// A triangle ready to rasterise.
#[derive(Clone, Debug)]
pub(crate) struct Setup {
    /// Edge functions `E_k(X, Y) = a_k X + b_k Y + c_k` over fixed-point pixel coordinates,
    /// positive inside.
    pub a: [i64; 3],
    pub b: [i64; 3],
    pub c: [i64; 3],
    /// A pixel is covered when `E_k > threshold_k` for all `k`: `-1` (so `E >= 0`) on top and
    /// left edges, `0` (so `E > 0`) on the others.
    pub threshold: [i64; 3],
    /// `1 / (2 area)` in fixed-point units.
    pub inv_area2: f64,
    /// Inclusive pixel bounds `[x0, y0, x1, y1]`, within the image.
    pub bounds: [i32; 4],
    /// Window depth of each vertex.
    pub z: [f32; 3],
    /// `1 / w` of each vertex, for perspective-correct interpolation.
    pub inv_w: [f32; 3],
    /// Barycentrics of each vertex in the source triangle (identity unless clipped).
    pub bary: [Vec3; 3],
    /// Index of the source triangle.
    pub prim: u32,
}

/// Sets up every triangle of `clip` (clip-space positions) indexed by `triangles`, in order
/// (a clipped triangle gives its fan in order), dropping culled, empty and off-screen ones.
pub(crate) fn setup_triangles(
    clip: &[Vec4],
    triangles: &[[u32; 3]],
    width: u32,
    height: u32,
    cull: Cull,
) -> Vec<Setup> {
    // Chunks keep the output order independent of the thread count.
    triangles
        .par_chunks(4096)
        .enumerate()
        .flat_map_iter(|(chunk, tris)| {
            let mut out = Vec::with_capacity(tris.len());
            for (i, t) in tris.iter().enumerate() {
                let prim = (chunk * 4096 + i) as u32;
                let p = t.map(|v| clip[v as usize]);
                match clip_triangle(p) {
                    Clipped::Inside => {
                        let v = [0, 1, 2].map(|k| ClipVertex { pos: p[k], bary: Vec3::AXES[k] });
                        out.extend(setup_one(v, prim, width, height, cull));
                    }
                    Clipped::Outside => {}
                    Clipped::Polygon(poly) => {
                        for k in 1..poly.len() - 1 {
                            out.extend(setup_one([poly[0], poly[k], poly[k + 1]], prim, width, height, cull));
                        }
                    }
                }
            }
            out
        })
        .collect()
}

/// Whether an edge with inward normal `(a, b)` is a top or a left edge (y grows downwards):
/// left edges have the inside to their right (`a > 0`), top edges are horizontal with the
/// inside below (`a == 0`, `b > 0`).
#[inline]
fn is_top_left(a: i64, b: i64) -> bool {
    a > 0 || (a == 0 && b > 0)
}

fn setup_one(v: [ClipVertex; 3], prim: u32, width: u32, height: u32, cull: Cull) -> Option<Setup> {
    let (w2, h2) = (width as f32 * 0.5, height as f32 * 0.5);
    let inv_w = v.map(|v| 1.0 / v.pos.w);
    // Window coordinates: x right, y down (row 0 at the top), snapped to 1/256 pixel.
    let snap = |k: usize| {
        let (x, y) = (v[k].pos.x * inv_w[k], v[k].pos.y * inv_w[k]);
        let (xw, yw) = (x * w2 + w2, h2 - y * h2);
        ((xw * ONE as f32).round() as i64, (yw * ONE as f32).round() as i64)
    };
    let s = [snap(0), snap(1), snap(2)];
    let mut a = [0i64; 3];
    let mut b = [0i64; 3];
    let mut c = [0i64; 3];
    for k in 0..3 {
        // The edge from vertex i to vertex j, opposite vertex k.
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let (dx, dy) = (s[j].0 - s[i].0, s[j].1 - s[i].1);
        a[k] = -dy;
        b[k] = dx;
        c[k] = dy * s[i].0 - dx * s[i].1;
    }
    let area2 = a[0] * s[0].0 + b[0] * s[0].1 + c[0];
    if area2 == 0 {
        return None;
    }
    // Counter-clockwise in NDC is clockwise on screen (y flips): negative area2 here.
    let front = area2 < 0;
    match cull {
        Cull::Back if !front => return None,
        Cull::Front if front => return None,
        _ => {}
    }
    let sign = area2.signum();
    for k in 0..3 {
        a[k] *= sign;
        b[k] *= sign;
        c[k] *= sign;
    }
    let threshold = [0, 1, 2].map(|k| if is_top_left(a[k], b[k]) { -1 } else { 0 });
    // Pixel x is a candidate when its centre x * ONE + ONE / 2 lies within the snapped bounds.
    let half = ONE / 2;
    let lo = |m: i64| (m - half + ONE - 1).div_euclid(ONE);
    let hi = |m: i64| (m - half).div_euclid(ONE);
    let (xs, ys) = (s.map(|p| p.0), s.map(|p| p.1));
    let x0 = lo(*xs.iter().min().unwrap()).max(0);
    let y0 = lo(*ys.iter().min().unwrap()).max(0);
    let x1 = hi(*xs.iter().max().unwrap()).min(i64::from(width) - 1);
    let y1 = hi(*ys.iter().max().unwrap()).min(i64::from(height) - 1);
    if x0 > x1 || y0 > y1 {
        return None;
    }
    Some(Setup {
        a,
        b,
        c,
        threshold,
        inv_area2: 1.0 / (area2 * sign) as f64,
        bounds: [x0 as i32, y0 as i32, x1 as i32, y1 as i32],
        z: [0, 1, 2].map(|k| v[k].pos.z * inv_w[k] * 0.5 + 0.5),
        inv_w,
        bary: v.map(|v| v.bary),
        prim,
    })
}
