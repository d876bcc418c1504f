//! Triangle meshes: the one in-memory form every loader and generator produces, and the
//! geometry helpers the default scene needs (vertex normals, the unit-sphere fit).

mod obj;
mod shapes;
mod teapot;
mod teapot_data;

pub use obj::load_obj;
pub use shapes::{builtin, BUILTIN_SHAPES};

use crate::error::{Error, Result};
use glam::{DMat4, Vec3};
use std::path::Path;

/// An indexed triangle mesh in object space, front faces counter-clockwise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// A name for messages and output files (the file stem or the built-in's name).
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// One normal per vertex (any length > 0; the renderer normalises).
    pub normals: Vec<Vec3>,
    /// Triangles as indices into `positions` and `normals`.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Loads a mesh file (OBJ) or makes a built-in shape: `spec` is a path when a file of
    /// that name exists or it looks like one (has an extension or a `/`), else a built-in
    /// name such as `teapot` or `sphere:32x16`.
    ///
    /// # Errors
    /// Unreadable or malformed files, unknown shapes, empty meshes.
    pub fn load(spec: &str) -> Result<Self> {
        let path = Path::new(spec);
        let looks_like_file =
            spec.contains('/') || spec.contains('\\') || (path.extension().is_some() && !spec.contains(':'));
        if path.exists() || looks_like_file {
            load_obj(path)
        } else {
            builtin(spec)
        }
    }

    /// Checks that the mesh can be drawn: at least one triangle, indices in range, one normal
    /// per vertex, every number finite.
    ///
    /// # Errors
    /// [`Error::EmptyMesh`] or [`Error::Invalid`].
    pub fn validate(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::EmptyMesh { what: self.name.clone() });
        }
        if self.normals.len() != self.positions.len() {
            return Err(Error::invalid(
                &self.name,
                format!("{} normals for {} vertices", self.normals.len(), self.positions.len()),
            ));
        }
        let n = self.positions.len();
        if let Some(t) = self.triangles.iter().find(|t| t.iter().any(|&i| i as usize >= n)) {
            return Err(Error::invalid(&self.name, format!("triangle {t:?} indexes past the {n} vertices")));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::invalid(&self.name, format!("vertex {} is {}, not finite", i + 1, self.positions[i])));
        }
        if let Some(i) = self.normals.iter().position(|p| !p.is_finite()) {
            return Err(Error::invalid(&self.name, format!("normal {} is {}, not finite", i + 1, self.normals[i])));
        }
        Ok(())
    }

    /// Writes the mesh as OBJ (`v`, `vn`, `f v//vn`). Numbers are printed in the shortest form
    /// that reads back to the same `f32`, so a reader sees bit-identical input.
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_obj<W: std::io::Write>(&self, mut out: W) -> std::io::Result<()> {
        writeln!(
            out,
            "# {}: {} vertices, {} triangles, written by phong",
            self.name,
            self.positions.len(),
            self.triangles.len()
        )?;
        for p in &self.positions {
            writeln!(out, "v {} {} {}", p.x, p.y, p.z)?;
        }
        for n in &self.normals {
            writeln!(out, "vn {} {} {}", n.x, n.y, n.z)?;
        }
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| i + 1);
            writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
        out.flush()
    }

    /// MODEL.md's fit: `scale(1/r) * translate(-c)`, `c` the centre of the bounding box and
    /// `r` the largest distance of a vertex from `c` (so the mesh fits in the unit sphere).
    #[must_use]
    pub fn unit_sphere_fit(&self) -> DMat4 {
        // f64 as in the reference (numpy), so both see the same matrix to the last bit or so.
        let (mut lo, mut hi) = (glam::DVec3::splat(f64::INFINITY), glam::DVec3::splat(f64::NEG_INFINITY));
        for p in &self.positions {
            lo = lo.min(p.as_dvec3());
            hi = hi.max(p.as_dvec3());
        }
        let c = (lo + hi) / 2.0;
        let r = self.positions.iter().map(|p| (p.as_dvec3() - c).length()).fold(0.0, f64::max);
        if !(r > 0.0 && r.is_finite()) {
            return DMat4::IDENTITY;
        }
        DMat4::from_scale_rotation_translation(glam::DVec3::splat(1.0 / r), glam::DQuat::IDENTITY, -c / r)
    }
}

/// Area-weighted vertex normals: each vertex gets the sum of the (unnormalised) cross products
/// of the triangles around it, so big triangles weigh more. Zero where no triangle has area.
#[must_use]
pub fn area_weighted_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut sum = vec![glam::DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
        let n = (b - a).cross(c - a);
        for &i in t {
            sum[i as usize] += n;
        }
    }
    sum.into_iter().map(|n| n.normalize_or_zero().as_vec3()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_maps_into_the_unit_sphere_with_one_vertex_on_it() {
        let mesh = builtin("cube").unwrap();
        let m = Mesh {
            positions: mesh
                .positions
                .iter()
                .map(|p| *p * Vec3::new(3.0, 1.0, 0.5) + Vec3::new(10.0, -2.0, 7.0))
                .collect(),
            ..mesh
        };
        let fit = m.unit_sphere_fit();
        let r = m.positions.iter().map(|p| fit.transform_point3(p.as_dvec3()).length()).fold(0.0, f64::max);
        assert!((r - 1.0).abs() < 1e-6, "{r}");
    }

    #[test]
    fn obj_round_trip_is_bit_exact() {
        let mesh = builtin("teapot:3").unwrap();
        let mut text = Vec::new();
        mesh.write_obj(&mut text).unwrap();
        let back = obj::parse_obj(&text, Path::new("teapot3.obj")).unwrap();
        // The reader may number vertices differently; every corner must read back bit-exact.
        let corners = |m: &Mesh| -> Vec<(Vec3, Vec3)> {
            m.triangles.iter().flatten().map(|&i| (m.positions[i as usize], m.normals[i as usize])).collect()
        };
        assert!(corners(&back) == corners(&mesh), "corners differ after the round trip");
    }

    #[test]
    fn area_weighted_normals_of_a_flat_fan_are_the_plane_normal() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(-1.0, -1.0, 0.0)];
        let n = area_weighted_normals(&positions, &[[0, 1, 2], [0, 2, 3]]);
        assert!((n[0] - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn area_weighting_favours_the_big_triangle() {
        // Vertex 0 between a large triangle facing +Z and a small one facing +X.
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let n = area_weighted_normals(&positions, &[[0, 1, 2], [0, 3, 4]]);
        // Cross products: (0,0,100) and (1,0,0) -> normalize((1, 0, 100)).
        assert!((n[0] - Vec3::new(1.0, 0.0, 100.0).normalize()).length() < 1e-6, "{}", n[0]);
    }
}
