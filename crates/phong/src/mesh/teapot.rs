//! The Utah teapot, tessellated from Newell's 32 bicubic Bézier patches (`teapot_data.rs`):
//! each patch becomes an N x N grid of quads with analytic normals.
//!
//! Two things need care. The lid's knob and the bottom close in poles, where a whole row of
//! control points collapses to one point: there `dP/dv` vanishes, so the normal is taken a hair
//! inside the patch, and the triangles that collapse to a line are dropped. And neighbouring
//! patches evaluate their shared edge separately: positions are computed in f64 and welded by
//! position, so shared edges are bit-identical and the rasteriser's fill rule leaves no cracks.

use super::teapot_data::{PATCHES, POINTS};
use super::Mesh;
use glam::{DVec3, Vec3};
use std::collections::HashMap;

/// Bernstein basis of degree 3 at `t`, and its derivative.
fn bernstein(t: f64) -> ([f64; 4], [f64; 4]) {
    let s = 1.0 - t;
    (
        [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t],
        [-3.0 * s * s, 3.0 * s * s - 6.0 * t * s, 6.0 * t * s - 3.0 * t * t, 3.0 * t * t],
    )
}

/// Point and partial derivatives of patch `cp` (row-major 4x4: row index = u) at `(u, v)`.
fn eval(cp: &[DVec3; 16], u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
    let ((bu, du), (bv, dv)) = (bernstein(u), bernstein(v));
    let (mut p, mut pu, mut pv) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for i in 0..4 {
        for j in 0..4 {
            let c = cp[i * 4 + j];
            p += bu[i] * bv[j] * c;
            pu += du[i] * bv[j] * c;
            pv += bu[i] * dv[j] * c;
        }
    }
    (p, pu, pv)
}

/// The unit normal at `(u, v)`, stepping inside the patch where the surface has a pole.
fn normal(cp: &[DVec3; 16], u: f64, v: f64) -> DVec3 {
    let (_, pu, pv) = eval(cp, u, v);
    let n = pv.cross(pu);
    if n.length() > 1e-9 {
        return n.normalize();
    }
    let step = |t: f64| if t < 0.5 { t + 1e-4 } else { t - 1e-4 };
    let (_, pu, pv) = eval(cp, step(u), step(v));
    pv.cross(pu).normalize_or_zero()
}

/// The teapot at tessellation level `n` (quads per patch edge), Y up, spout towards +X.
pub(super) fn teapot(n: u32) -> Mesh {
    // The data is Z up; turn it to docs/model.md's Y up: (x, y, z) -> (x, z, -y).
    let y_up = |p: [f32; 3]| DVec3::new(f64::from(p[0]), f64::from(p[2]), -f64::from(p[1]));
    let mut positions: Vec<Vec3> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    let mut triangles = Vec::new();
    let mut welded: HashMap<[i64; 3], Vec3> = HashMap::new();
    let weld = |p: DVec3, welded: &mut HashMap<[i64; 3], Vec3>| {
        let key = (p * 1e6).round().as_i64vec3().to_array();
        *welded.entry(key).or_insert(p.as_vec3())
    };
    let k = n + 1;
    for patch in &PATCHES {
        let cp: [DVec3; 16] = std::array::from_fn(|i| y_up(POINTS[patch[i] as usize]));
        let base = positions.len() as u32;
        for i in 0..=n {
            for j in 0..=n {
                let (u, v) = (f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
                let (p, _, _) = eval(&cp, u, v);
                positions.push(weld(p, &mut welded));
                normals.push(normal(&cp, u, v).as_vec3());
            }
        }
        let at = |i: u32, j: u32| base + i * k + j;
        for i in 0..n {
            for j in 0..n {
                // Corners counter-clockwise about the normal pv x pu.
                let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
                for tri in [[a, b, c], [a, c, d]] {
                    let [p0, p1, p2] = tri.map(|x| positions[x as usize]);
                    if p0 != p1 && p1 != p2 && p2 != p0 {
                        triangles.push(tri);
                    }
                }
            }
        }
    }
    Mesh { name: String::new(), positions, normals, triangles, ..Mesh::blank() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_the_closed_form_with_the_pole_triangles_dropped() {
        // 32 patches x 2 n^2 triangles, less n at each of the 8 pole patches (4 lid, 4 bottom).
        for n in [1, 4, 10] {
            let t = teapot(n);
            assert_eq!(t.triangles.len() as u32, 32 * 2 * n * n - 8 * n, "n = {n}");
        }
    }

    #[test]
    fn normals_are_unit_and_agree_with_the_winding() {
        let t = teapot(8);
        assert!(t.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
        let agree = t
            .triangles
            .iter()
            .filter(|tri| {
                let [a, b, c] = tri.map(|i| t.positions[i as usize]);
                let f = (b - a).cross(c - a);
                tri.iter().all(|&i| t.normals[i as usize].dot(f) > 0.0)
            })
            .count();
        // All but a few sliver triangles next to the poles and the handle's sharp joins.
        assert!(agree as f64 / t.triangles.len() as f64 > 0.99, "{agree} of {}", t.triangles.len());
    }

    #[test]
    fn the_body_faces_outwards() {
        let t = teapot(8);
        let axis = |p: Vec3| Vec3::new(p.x, 0.0, p.z);
        // Triangles of the body (well away from the axis, spout and handle): outward = away from the Y axis.
        let body: Vec<_> = t
            .triangles
            .iter()
            .filter(|tri| {
                tri.iter().all(|&i| {
                    let p = t.positions[i as usize];
                    axis(p).length() > 1.6 && p.x.abs() < 1.2
                })
            })
            .collect();
        assert!(body.len() > 50);
        assert!(body.iter().all(|tri| {
            let [a, b, c] = tri.map(|i| t.positions[i as usize]);
            (b - a).cross(c - a).dot(axis(a)) > 0.0
        }));
    }

    #[test]
    fn shared_edges_are_welded() {
        // Patches 0 and 1 share an edge: the vertices there must be bit-identical.
        let t = teapot(4);
        let per = 25;
        let first: Vec<Vec3> = (0..5).map(|i| t.positions[i * 5 + 4]).collect(); // v = 1 of patch 0
        let second: Vec<Vec3> = (0..5).map(|i| t.positions[per + i * 5]).collect(); // v = 0 of patch 1
        assert_eq!(first, second);
    }
}
