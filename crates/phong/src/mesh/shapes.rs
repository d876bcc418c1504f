//! The built-in shapes, like the course's page: `plane`, `cube`, `cone`, `cylinder`,
//! `sphere[:SLICESxSTACKS]`, `torus[:MAJORxMINOR]` and `teapot[:N]`.
//!
//! `sphere` and `torus` are built exactly as `shared/peers/meshgen.py` builds them (same
//! vertices, same triangle order, float64 then rounded to float32), so a reference render of
//! the same name sees the same mesh.

use super::{teapot, Mesh};
use crate::error::{Error, Result};
use glam::DVec3;
use std::f64::consts::PI;

/// The names `builtin` knows, with their parameters, for help texts.
pub const BUILTIN_SHAPES: &[(&str, &str)] = &[
    ("plane[:N]", "square in the XY plane facing +Z, N x N quads (default 1)"),
    ("cube", "the cube [-1, 1]^3 with sharp edges"),
    ("cone[:N]", "apex up, N segments (default 64)"),
    ("cylinder[:N]", "axis Y, with caps, N segments (default 64)"),
    ("sphere[:SxT]", "UV sphere, S slices x T stacks (default 128x80)"),
    ("torus[:MxN]", "ring radius 1, tube 0.4, tilted 60 degrees (default 256x196)"),
    ("teapot[:N]", "Newell's Utah teapot, N x N quads per patch (default 10)"),
];

/// Makes the built-in shape `spec` (`name` or `name:PARAMS`).
///
/// # Errors
/// [`Error::Shape`] for an unknown name or bad parameters.
pub fn builtin(spec: &str) -> Result<Mesh> {
    builtin_within(spec, 1 << 26)
}

/// [`builtin`], refusing before it is made a shape of more than `max_triangles` (the
/// triangle budget, [`super::LoadOptions::max_triangles`]).
///
/// # Errors
/// As [`builtin`], and [`Error::Shape`] naming `--max-triangles` for a shape over it.
pub fn builtin_within(spec: &str, max_triangles: u64) -> Result<Mesh> {
    let (name, params) = match spec.split_once(':') {
        Some((n, p)) => (n, Some(p)),
        None => (spec, None),
    };
    let name = name.trim().to_ascii_lowercase();
    let one = |default: u32, lo: u32, hi: u32| -> Result<u32> {
        match params {
            None => Ok(default),
            Some(p) => parse_count(spec, p, lo, hi),
        }
    };
    let two = |default: (u32, u32), lo: (u32, u32), hi: u32| -> Result<(u32, u32)> {
        let Some(p) = params else { return Ok(default) };
        let (a, b) = p.split_once(['x', 'X']).ok_or_else(|| {
            Error::Shape(format!("{spec}: expected {name}:AxB, e.g. {name}:{}x{}", default.0, default.1))
        })?;
        Ok((parse_count(spec, a, lo.0, hi)?, parse_count(spec, b, lo.1, hi)?))
    };
    // Parameters are capped so a shape fits in memory: 64M triangles at most.
    let too_many = |tris: u64| -> Result<()> {
        if tris > 1 << 26 {
            Err(Error::Shape(format!("{spec}: {tris} triangles, over the 67108864 a built-in shape may have")))
        } else if tris > max_triangles {
            Err(Error::Shape(format!(
                "{spec}: {tris} triangles, over the triangle budget of {max_triangles} (raise it with --max-triangles)"
            )))
        } else {
            Ok(())
        }
    };
    let mut mesh = match name.as_str() {
        "plane" => plane(one(1, 1, 4096)?),
        "teapot" => {
            let n = one(10, 1, 1024)?;
            too_many(64 * u64::from(n) * u64::from(n))?;
            teapot::teapot(n)
        }
        "cube" if params.is_none() => cube(),
        "cone" => cone(one(64, 3, 1 << 16)?),
        "cylinder" => cylinder(one(64, 3, 1 << 16)?),
        "sphere" => {
            let (s, t) = two((128, 80), (3, 2), 1 << 14)?;
            too_many(2 * u64::from(s) * u64::from(t))?;
            uv_sphere(s, t)
        }
        "torus" => {
            let (m, n) = two((256, 196), (3, 3), 1 << 14)?;
            too_many(2 * u64::from(m) * u64::from(n))?;
            torus(m, n)
        }
        _ => {
            let names: Vec<&str> = BUILTIN_SHAPES.iter().map(|(n, _)| *n).collect();
            return Err(Error::Shape(format!(
                "'{spec}' is neither a file nor a built-in shape; the shapes are: {}",
                names.join(", ")
            )));
        }
    };
    mesh.name = match params {
        Some(p) => format!("{name}{p}"),
        None => name,
    };
    Ok(mesh)
}

fn parse_count(spec: &str, s: &str, lo: u32, hi: u32) -> Result<u32> {
    match s.trim().parse::<u32>() {
        Ok(n) if (lo..=hi).contains(&n) => Ok(n),
        _ => Err(Error::Shape(format!("{spec}: '{s}' is not a whole number from {lo} to {hi}"))),
    }
}

fn mesh(positions: Vec<DVec3>, normals: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh {
        name: String::new(),
        positions: positions.into_iter().map(DVec3::as_vec3).collect(),
        normals: normals.into_iter().map(DVec3::as_vec3).collect(),
        triangles,
        ..Mesh::blank()
    }
}

/// Appends the quad `a b c d` (counter-clockwise) as two triangles.
fn quad(t: &mut Vec<[u32; 3]>, a: u32, b: u32, c: u32, d: u32) {
    t.push([a, b, c]);
    t.push([a, c, d]);
}

fn plane(n: u32) -> Mesh {
    let (mut p, mut t) = (Vec::new(), Vec::new());
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
            p.push(DVec3::new(2.0 * x - 1.0, 2.0 * y - 1.0, 0.0));
        }
    }
    let at = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            quad(&mut t, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    let normals = vec![DVec3::Z; p.len()];
    mesh(p, normals, t)
}

fn cube() -> Mesh {
    let (mut p, mut nrm, mut t) = (Vec::new(), Vec::new(), Vec::new());
    // Each face: its normal and two axes (u, v) with u x v = normal, so corners go CCW.
    for n in [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z, DVec3::NEG_Z] {
        let u = if n.x != 0.0 { DVec3::Y } else { DVec3::X };
        let v = n.cross(u);
        let base = p.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            p.push(n + su * u + sv * v);
            nrm.push(n);
        }
        // n x u = v, so u -> v turns counter-clockwise seen from outside.
        quad(&mut t, base, base + 1, base + 2, base + 3);
    }
    mesh(p, nrm, t)
}

/// A point on the unit circle in XZ at angle `phi`, turning from +X towards -Z (as the sphere).
fn ring(phi: f64) -> DVec3 {
    DVec3::new(phi.cos(), 0.0, -phi.sin())
}

/// A disk of radius 1 at height `y`, facing `+Y` when `up`, else `-Y`.
fn disk(p: &mut Vec<DVec3>, nrm: &mut Vec<DVec3>, t: &mut Vec<[u32; 3]>, n: u32, y: f64, up: bool) {
    let centre = p.len() as u32;
    let normal = if up { DVec3::Y } else { DVec3::NEG_Y };
    p.push(DVec3::new(0.0, y, 0.0));
    nrm.push(normal);
    for j in 0..n {
        p.push(ring(2.0 * PI * f64::from(j) / f64::from(n)) + DVec3::new(0.0, y, 0.0));
        nrm.push(normal);
    }
    for j in 0..n {
        let (a, b) = (centre + 1 + j, centre + 1 + (j + 1) % n);
        t.push(if up { [centre, a, b] } else { [centre, b, a] });
    }
}

fn cylinder(n: u32) -> Mesh {
    let (mut p, mut nrm, mut t) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..=n {
        let r = ring(2.0 * PI * f64::from(j) / f64::from(n));
        p.extend([r - DVec3::Y, r + DVec3::Y]);
        nrm.extend([r, r]);
    }
    for j in 0..n {
        let (b0, t0, b1, t1) = (2 * j, 2 * j + 1, 2 * j + 2, 2 * j + 3);
        quad(&mut t, b0, b1, t1, t0);
    }
    disk(&mut p, &mut nrm, &mut t, n, 1.0, true);
    disk(&mut p, &mut nrm, &mut t, n, -1.0, false);
    mesh(p, nrm, t)
}

fn cone(n: u32) -> Mesh {
    // Apex (0, 1, 0), base radius 1 at y = -1: the side's normal leans up by atan(1/2).
    let (mut p, mut nrm, mut t) = (Vec::new(), Vec::new(), Vec::new());
    let side_normal = |phi: f64| (ring(phi) + DVec3::new(0.0, 0.5, 0.0)).normalize();
    for j in 0..=n {
        let phi = 2.0 * PI * f64::from(j) / f64::from(n);
        p.push(ring(phi) - DVec3::Y);
        nrm.push(side_normal(phi));
    }
    // One apex vertex per segment, with the normal of the segment's middle: a single apex
    // vertex would have no one right normal (the pole is a cusp).
    for j in 0..n {
        let phi = 2.0 * PI * (f64::from(j) + 0.5) / f64::from(n);
        p.push(DVec3::Y);
        nrm.push(side_normal(phi));
        t.push([j, j + 1, n + 1 + j]);
    }
    disk(&mut p, &mut nrm, &mut t, n, -1.0, false);
    mesh(p, nrm, t)
}

/// Unit sphere, poles on +-Y, one vertex per pole, no seam duplicates (meshgen.uv_sphere).
fn uv_sphere(slices: u32, stacks: u32) -> Mesh {
    let mut p = vec![DVec3::Y];
    for i in 1..stacks {
        let th = PI * f64::from(i) / f64::from(stacks);
        let (st, ct) = (th.sin(), th.cos());
        for j in 0..slices {
            let ph = 2.0 * PI * f64::from(j) / f64::from(slices);
            p.push(DVec3::new(st * ph.cos(), ct, -st * ph.sin()));
        }
    }
    p.push(DVec3::NEG_Y);
    let (n, s) = (p.len() as u32, slices);
    let mut t = Vec::with_capacity((2 * slices * (stacks - 1)) as usize);
    for j in 0..s {
        t.push([0, 1 + j, 1 + (j + 1) % s]); // north cap
    }
    for i in 0..stacks - 2 {
        let (mut first, mut second) = (Vec::new(), Vec::new());
        for j in 0..s {
            let (a, b) = (1 + i * s + j, 1 + i * s + (j + 1) % s);
            let (c, d) = (a + s, b + s);
            first.push([a, c, d]);
            second.push([a, d, b]);
        }
        t.extend(first); // meshgen stacks all [a c d] of a band, then all [a d b]
        t.extend(second);
    }
    let a = 1 + (stacks - 2) * s;
    for j in 0..s {
        t.push([n - 1, a + (j + 1) % s, a + j]); // south cap
    }
    let normals = p.clone();
    mesh(p, normals, t)
}

/// Torus around Z (ring radius 1, tube 0.4), then tilted 60 degrees about +X (meshgen.torus).
fn torus(major: u32, minor: u32) -> Mesh {
    let (big_r, small_r, tilt) = (1.0, 0.4, 60f64.to_radians());
    let rot = |v: DVec3| DVec3::new(v.x, tilt.cos() * v.y - tilt.sin() * v.z, tilt.sin() * v.y + tilt.cos() * v.z);
    let (mut p, mut nrm) = (Vec::new(), Vec::new());
    for i in 0..major {
        let u = 2.0 * PI * f64::from(i) / f64::from(major);
        for j in 0..minor {
            let v = 2.0 * PI * f64::from(j) / f64::from(minor);
            let n = DVec3::new(v.cos() * u.cos(), v.cos() * u.sin(), v.sin());
            let centre = DVec3::new(big_r * u.cos(), big_r * u.sin(), 0.0);
            p.push(rot(centre + small_r * n));
            nrm.push(rot(n));
        }
    }
    let at = |i: u32, j: u32| (i % major) * minor + j % minor;
    let mut t = Vec::with_capacity((2 * major * minor) as usize);
    for i in 0..major {
        for j in 0..minor {
            t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
        }
    }
    for i in 0..major {
        for j in 0..minor {
            t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    mesh(p, nrm, t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Fraction of triangles whose face normal points away from the shape's centre and
    /// agrees with its vertex normals.
    fn outward(m: &Mesh, centre: Vec3) -> f64 {
        let good = m
            .triangles
            .iter()
            .filter(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                let n = (b - a).cross(c - a);
                let away = n.dot((a + b + c) / 3.0 - centre) > 0.0;
                let agrees = t.iter().all(|&i| m.normals[i as usize].dot(n) > 0.0);
                away && agrees
            })
            .count();
        good as f64 / m.triangles.len() as f64
    }

    #[test]
    fn convex_shapes_face_outwards() {
        for spec in ["cube", "cone:16", "cylinder:16", "sphere:16x8", "plane:3"] {
            let m = builtin(spec).unwrap();
            m.validate().unwrap();
            let centre = if spec.starts_with("plane") { Vec3::new(0.0, 0.0, -1.0) } else { Vec3::ZERO };
            assert_eq!(outward(&m, centre), 1.0, "{spec}");
        }
    }

    #[test]
    fn sphere_and_torus_have_the_reference_counts() {
        let s = builtin("sphere:128x80").unwrap();
        assert_eq!((s.positions.len(), s.triangles.len()), (128 * 79 + 2, 20_224));
        let t = builtin("torus").unwrap();
        assert_eq!(t.triangles.len(), 100_352);
        assert_eq!(t.name, "torus");
        assert_eq!(builtin("torus:8x6").unwrap().name, "torus8x6");
    }

    #[test]
    fn the_torus_faces_out_of_its_tube() {
        let t = builtin("torus:32x16").unwrap();
        let ok = t.triangles.iter().all(|tri| {
            let [a, b, c] = tri.map(|i| t.positions[i as usize]);
            (b - a).cross(c - a).dot(t.normals[tri[0] as usize]) > 0.0
        });
        assert!(ok);
    }

    #[test]
    fn bad_specs_are_errors_that_say_why() {
        for (spec, needle) in [
            ("sphere:0x4", "from 3"),
            ("sphere:12", "AxB"),
            ("torus:axb", "whole number"),
            ("dodecahedron", "the shapes are"),
            ("cube:3", "the shapes are"),
        ] {
            let e = builtin(spec).unwrap_err().to_string();
            assert!(e.contains(needle), "{spec}: {e}");
        }
    }
}
