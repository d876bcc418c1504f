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
    let smooth = crease_deg >= 180.0;
    let mut out_pos = Vec::with_capacity(positions.len());
    let mut out_nrm: Vec<Vec3> = Vec::with_capacity(positions.len());
    let mut out_tri = vec![[0u32; 3]; triangles.len()];
    let mut many = ManyFaces::default();
    for v in 0..positions.len() {
        let around = &corners[offset[v] as usize..offset[v + 1] as usize];
        let first = out_nrm.len();
        let mut emit = |n: Vec3, out_nrm: &mut Vec<Vec3>| match out_nrm[first..].iter().position(|&m| m == n) {
            // Corners of this vertex with the same normal share one output vertex.
            Some(i) => first + i,
            None => {
                out_pos.push(positions[v]);
                out_nrm.push(n);
                out_nrm.len() - 1
            }
        };
        if around.len() > FEW_FACES {
            many.corners(around, &faces, smooth, cos_crease, |c, n| {
                let index = emit(n, &mut out_nrm);
                out_tri[c as usize / 3][c as usize % 3] = index as u32;
            });
            continue;
        }
        for &c in around {
            let (f, k) = (c as usize / 3, c as usize % 3);
            let nf = faces[f].0;
            let mut sum = DVec3::ZERO;
            for &d in around {
                let (g, kg) = (d as usize / 3, d as usize % 3);
                let (ng, wg) = faces[g];
                if smooth || ng.dot(nf) >= cos_crease {
                    sum += ng * wg[kg];
                }
            }
            let index = emit(sum.normalize_or_zero().as_vec3(), &mut out_nrm);
            out_tri[f][k] = index as u32;
        }
    }
    (out_pos, out_nrm, out_tri)
}

/// Up to this many faces at a vertex, each corner sums the faces within the crease angle
/// of its own, pair by pair; beyond it, by [`ManyFaces`], so that a vertex shared by 100k
/// triangles (a fan, or a file of one triangle repeated) costs linear time, not 10^10 steps.
const FEW_FACES: usize = 64;

/// The most clusters of face directions a vertex with many faces is smoothed over.
const CLUSTERS: usize = 64;

/// Normals at a vertex with many faces. Faces of bit-identical normals are summed once;
/// up to [`CLUSTERS`] distinct normals, each corner then sums those within the crease of its
/// own, as for few faces (the same result, summed in another order). Beyond that, the
/// normals are grouped into at most [`CLUSTERS`] clusters (each joins the first cluster
/// whose leader lies within half the crease, or the nearest once there are as many as
/// allowed), and a corner sums the clusters whose leaders lie within the crease of its face.
#[derive(Default)]
struct ManyFaces {
    /// (normal's bits, corner) for each corner, sorted to group equal normals.
    keyed: Vec<([u64; 3], u32)>,
    /// Distinct normals and their summed weights.
    distinct: Vec<(DVec3, DVec3)>,
    /// Each distinct normal's cluster; each cluster's leader and sum.
    cluster_of: Vec<usize>,
    clusters: Vec<(DVec3, DVec3)>,
}

impl ManyFaces {
    fn corners(
        &mut self,
        around: &[u32],
        faces: &[(DVec3, [f64; 3])],
        smooth: bool,
        cos_crease: f64,
        mut out: impl FnMut(u32, Vec3),
    ) {
        let normal = |c: u32| faces[c as usize / 3].0;
        let weight = |c: u32| faces[c as usize / 3].1[c as usize % 3];
        if smooth {
            let sum: DVec3 = around.iter().map(|&c| normal(c) * weight(c)).sum();
            let n = sum.normalize_or_zero().as_vec3();
            around.iter().for_each(|&c| out(c, n));
            return;
        }
        self.keyed.clear();
        self.keyed.extend(around.iter().map(|&c| (normal(c).to_array().map(f64::to_bits), c)));
        self.keyed.sort_unstable();
        self.distinct.clear();
        let mut distinct_of = Vec::with_capacity(around.len());
        for (i, &(bits, c)) in self.keyed.iter().enumerate() {
            if i == 0 || self.keyed[i - 1].0 != bits {
                self.distinct.push((normal(c), DVec3::ZERO));
            }
            let last = self.distinct.len() - 1;
            self.distinct[last].1 += normal(c) * weight(c);
            distinct_of.push(last);
        }
        let sums: Vec<Vec3> = if self.distinct.len() <= CLUSTERS {
            self.distinct
                .iter()
                .map(|&(nf, _)| {
                    let sum: DVec3 =
                        self.distinct.iter().filter(|(ng, _)| ng.dot(nf) >= cos_crease).map(|&(_, w)| w).sum();
                    sum.normalize_or_zero().as_vec3()
                })
                .collect()
        } else {
            let cos_half = (cos_crease.clamp(-1.0, 1.0).acos() / 2.0).cos();
            self.clusters.clear();
            self.cluster_of.clear();
            for &(n, w) in &self.distinct {
                let near = self.clusters.iter().position(|(lead, _)| lead.dot(n) >= cos_half);
                let k = match near {
                    Some(k) => k,
                    None if self.clusters.len() < CLUSTERS => {
                        self.clusters.push((n, DVec3::ZERO));
                        self.clusters.len() - 1
                    }
                    None => (0..self.clusters.len())
                        .max_by(|&a, &b| self.clusters[a].0.dot(n).total_cmp(&self.clusters[b].0.dot(n)))
                        .unwrap_or(0),
                };
                self.clusters[k].1 += w;
                self.cluster_of.push(k);
            }
            let per_cluster: Vec<Vec3> = self
                .clusters
                .iter()
                .map(|&(lead, _)| {
                    let sum: DVec3 =
                        self.clusters.iter().filter(|(l, _)| l.dot(lead) >= cos_crease).map(|&(_, w)| w).sum();
                    sum.normalize_or_zero().as_vec3()
                })
                .collect();
            self.cluster_of.iter().map(|&k| per_cluster[k]).collect()
        };
        for (&(_, c), &d) in self.keyed.iter().zip(&distinct_of) {
            out(c, sums[d]);
        }
    }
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

    /// 100k triangles around one vertex, all alike (a file of one triangle repeated) and all
    /// different (a cone's apex): linear time, and the normals still sensible.
    #[test]
    fn a_vertex_of_many_faces_costs_linear_time() {
        let n = 100_000u32;
        let mut p = vec![Vec3::ZERO];
        let mut t = Vec::new();
        for i in 0..n {
            let a = i as f32 / n as f32 * std::f32::consts::TAU;
            let b = (i + 1) as f32 / n as f32 * std::f32::consts::TAU;
            p.push(Vec3::new(a.cos(), a.sin(), -1.0));
            p.push(Vec3::new(b.cos(), b.sin(), -1.0));
            t.push([0, 2 * i + 1, 2 * i + 2]);
        }
        let (pos, nrm, tri) = crease_normals(&p, &t, 30.0, NormalWeighting::Area);
        assert_eq!(tri.len(), t.len());
        // The apex's normals point up the cone's axis (+Z), more or less, never down.
        let apex: Vec<Vec3> = tri.iter().map(|tr| nrm[tr[0] as usize]).collect();
        assert!(apex.iter().all(|n| n.z > 0.5), "{:?}", apex.iter().find(|n| n.z <= 0.5));
        assert!(pos.len() < p.len() + 64);
        // The same triangle 100k times: one output vertex per corner position.
        let same: Vec<[u32; 3]> = (0..n).map(|_| [0, 1, 2]).collect();
        let (pos, nrm, _) = crease_normals(&p[..3], &same, 30.0, NormalWeighting::Area);
        assert_eq!(pos.len(), 3);
        assert!(nrm.iter().all(|n| n.is_finite()));
        // (Quadratic, as it was, this test took over 60 s; the CLI's hostile corpus runs the
        // same fan under a time cap.)
    }

    #[test]
    fn degenerate_triangles_are_counted_and_dropped() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)];
        let mut t = vec![[0, 1, 2], [0, 0, 1], [0, 1, 3]];
        assert_eq!(drop_degenerate(&p, &mut t), 2);
        assert_eq!(t, vec![[0, 1, 2]]);
    }
}
