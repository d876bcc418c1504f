//! Vertex normals for meshes whose files carry none (or none usable: an STL file's facet
//! normals are per face): smooth across edges whose faces meet at less than the crease angle,
//! sharp across the others, so a cube keeps its edges while a scan is smooth.
//!
//! Each face corner gets the weighted sum of the normals of the faces around its vertex that
//! lie within the crease angle of its own face; corners of one vertex with equal sums share
//! an output vertex. Weights: face area (the default, as MODEL.md's area-weighted normals) or
//! the corner's angle (less sensitive to how a surface happens to be triangulated).

use glam::{DVec3, Vec3};
use std::collections::HashMap; // for weld

/// How face normals are weighted when summed at a vertex.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalWeighting {
    /// By the face's area.
    #[default]
    Area,
    /// By the face's angle at the vertex.
    Angle,
}

/// Positions and triangles with vertices split where the crease angle requires, and their
/// normals. `crease_deg >= 180` smooths everything (plain area- or angle-weighted normals).
#[must_use]
pub fn crease_normals(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    crease_deg: f32,
    weighting: NormalWeighting,
) -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    let p = |i: u32| positions[i as usize].as_dvec3();
    // Unit face normals, and each corner's weight.
    let faces: Vec<(DVec3, [f64; 3])> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(p);
            let n = (b - a).cross(c - a);
            let w = match weighting {
                NormalWeighting::Area => [n.length(); 3],
                NormalWeighting::Angle => {
                    let angle = |o: DVec3, u: DVec3, v: DVec3| (u - o).angle_between(v - o);
                    [angle(a, b, c), angle(b, c, a), angle(c, a, b)].map(|x| if x.is_finite() { x } else { 0.0 })
                }
            };
            (n.normalize_or_zero(), w)
        })
        .collect();
    // The corners around each vertex, as one flat array with offsets (a vector per vertex
    // cost more memory than the mesh itself).
    let mut offset = vec![0u32; positions.len() + 1];
    for t in triangles {
        for &v in t {
            offset[v as usize + 1] += 1;
        }
    }
    for i in 0..positions.len() {
        offset[i + 1] += offset[i];
    }
    let mut fill = offset.clone();
    let mut corners = vec![0u32; 3 * triangles.len()]; // face * 3 + k
    for (f, t) in triangles.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            corners[fill[v as usize] as usize] = (3 * f + k) as u32;
            fill[v as usize] += 1;
        }
    }
    let cos_crease = f64::from(crease_deg.clamp(0.0, 180.0)).to_radians().cos();
    let mut out_pos = Vec::with_capacity(positions.len());
    let mut out_nrm: Vec<Vec3> = Vec::with_capacity(positions.len());
    let mut out_tri = vec![[0u32; 3]; triangles.len()];
    for v in 0..positions.len() {
        let around = &corners[offset[v] as usize..offset[v + 1] as usize];
        let first = out_nrm.len();
        for &c in around {
            let (f, k) = (c as usize / 3, c as usize % 3);
            let nf = faces[f].0;
            let mut sum = DVec3::ZERO;
            for &d in around {
                let (g, kg) = (d as usize / 3, d as usize % 3);
                let (ng, wg) = faces[g];
                if crease_deg >= 180.0 || ng.dot(nf) >= cos_crease {
                    sum += ng * wg[kg];
                }
            }
            let n = sum.normalize_or_zero().as_vec3();
            // Corners of this vertex with the same normal share one output vertex.
            let index = match out_nrm[first..].iter().position(|&m| m == n) {
                Some(i) => first + i,
                None => {
                    out_pos.push(positions[v]);
                    out_nrm.push(n);
                    out_nrm.len() - 1
                }
            };
            out_tri[f][k] = index as u32;
        }
    }
    (out_pos, out_nrm, out_tri)
}

/// Merges vertices at bit-identical positions (files such as STL repeat every vertex once
/// per triangle), keeping the first occurrence's index order.
#[must_use]
pub fn weld(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let mut out = Vec::new();
    let remap: Vec<u32> = positions
        .iter()
        .map(|p| {
            *index.entry(p.to_array().map(f32::to_bits)).or_insert_with(|| {
                out.push(*p);
                (out.len() - 1) as u32
            })
        })
        .collect();
    (out, triangles.iter().map(|t| t.map(|i| remap[i as usize])).collect())
}

/// Drops triangles with a repeated vertex or no area; returns how many were dropped.
pub fn drop_degenerate(positions: &[Vec3], triangles: &mut Vec<[u32; 3]>) -> usize {
    let before = triangles.len();
    triangles.retain(|t| {
        let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
        t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && (b - a).cross(c - a).length_squared() > 0.0
    });
    before - triangles.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::builtin;

    /// The cube's 12 triangles as an STL file has them: every vertex repeated per triangle.
    fn soup(spec: &str) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let m = builtin(spec).unwrap();
        let p: Vec<Vec3> = m.triangles.iter().flatten().map(|&i| m.positions[i as usize]).collect();
        let t = (0..m.triangles.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        (p, t)
    }

    #[test]
    fn a_welded_cube_keeps_its_edges_under_the_default_crease() {
        let (p, t) = soup("cube");
        let (p, t) = weld(&p, &t);
        assert_eq!(p.len(), 8);
        let (pos, nrm, tri) = crease_normals(&p, &t, 30.0, NormalWeighting::Area);
        // Each corner of the cube splits into its three faces' normals: 24 vertices.
        assert_eq!(pos.len(), 24);
        for (f, tr) in tri.iter().enumerate() {
            let [a, b, c] = tr.map(|i| pos[i as usize]);
            let face = (b - a).cross(c - a).normalize();
            assert!(tr.iter().all(|&i| (nrm[i as usize] - face).length() < 1e-6), "face {f}");
        }
        // With no crease, corners are smooth: the normals point along the diagonals.
        let (pos, nrm, _) = crease_normals(&p, &t, 180.0, NormalWeighting::Angle);
        assert_eq!(pos.len(), 8);
        assert!(nrm.iter().zip(&pos).all(|(n, p)| (*n - p.normalize()).length() < 1e-6));
    }

    #[test]
    fn a_fine_sphere_stays_smooth() {
        let (p, t) = soup("sphere:32x16");
        let (p, t) = weld(&p, &t);
        let (pos, nrm, _) = crease_normals(&p, &t, 30.0, NormalWeighting::Area);
        assert_eq!(pos.len(), p.len(), "no vertex split");
        assert!(nrm.iter().zip(&pos).all(|(n, p)| n.dot(p.normalize()) > 0.99));
    }

    #[test]
    fn degenerate_triangles_are_counted_and_dropped() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
        let mut t = vec![[0, 1, 2], [0, 0, 1], [0, 1, 3]];
        assert_eq!(drop_degenerate(&p, &mut t), 2);
        assert_eq!(t, vec![[0, 1, 2]]);
    }
}
