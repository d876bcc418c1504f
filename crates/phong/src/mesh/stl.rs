//! STL files, ASCII or binary (read by `stl_io`). STL has no shared vertices and only facet
//! normals, so vertices are welded by position and get crease-angle normals (`normals.rs`).
//!
//! A binary file's header says how many triangles follow; it is checked against the file's
//! size before anything is read, so a lying count is an error, not a huge allocation.

use super::{LoadOptions, Mesh};
use crate::error::{Error, Result};
use glam::Vec3;
use std::path::Path;

/// Whether `bytes` are a binary STL file: the size matches the count in the header exactly
/// (ASCII files that happen to begin with "solid" fail this; binary files whose 80-byte header
/// begins with "solid" pass it).
pub(crate) fn is_binary_stl(bytes: &[u8]) -> bool {
    bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        bytes.len() as u64 == 84 + 50 * n
    }
}

/// Whether `bytes` look like an ASCII STL file.
pub(crate) fn is_ascii_stl(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(512)];
    let text = String::from_utf8_lossy(head);
    text.trim_start().starts_with("solid") && (text.contains("facet") || bytes.len() < 512)
}

pub(crate) fn parse_stl(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    let binary = is_binary_stl(bytes);
    if !binary {
        if bytes.len() >= 84 && !is_ascii_stl(bytes) {
            let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
            return Err(bad(format!(
                "binary STL header says {n} triangles, which need {} bytes; the file has {}",
                84 + 50 * n,
                bytes.len()
            )));
        }
        if !is_ascii_stl(bytes) {
            return Err(bad(format!(
                "{} bytes: too short for a binary STL file (84 at least), and not ASCII STL",
                bytes.len()
            )));
        }
    }
    let triangles = if binary {
        u64::from(u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]))
    } else {
        bytes.windows(6).filter(|w| w == b"facet ").count() as u64
    };
    options.check_triangles(path, triangles)?;
    let mesh = stl_io::read_stl(&mut std::io::Cursor::new(bytes)).map_err(|e| {
        let kind = if binary { "binary" } else { "ASCII" };
        bad(format!("not a readable {kind} STL file: {e}"))
    })?;
    let positions: Vec<Vec3> = mesh.vertices.iter().map(|v| Vec3::new(v[0], v[1], v[2])).collect();
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(bad(format!("vertex {} is {}, not finite", i + 1, positions[i])));
    }
    let tris: Vec<[u32; 3]> = mesh.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect();
    Mesh::from_soup(path, positions, tris, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A binary STL file of the given triangles.
    pub(crate) fn binary(tris: &[[Vec3; 3]]) -> Vec<u8> {
        let mut out = vec![0u8; 80];
        out.extend((tris.len() as u32).to_le_bytes());
        for t in tris {
            out.extend([0f32; 3].iter().flat_map(|v| v.to_le_bytes()));
            for v in t {
                out.extend(v.to_array().iter().flat_map(|c| c.to_le_bytes()));
            }
            out.extend([0u8; 2]);
        }
        out
    }

    fn tetra() -> Vec<[Vec3; 3]> {
        let (a, b, c, d) = (Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z);
        vec![[a, c, b], [a, b, d], [a, d, c], [b, c, d]]
    }

    #[test]
    fn binary_and_ascii_read_the_same_tetrahedron() {
        let bin = parse_stl(&binary(&tetra()), Path::new("t.stl"), &LoadOptions::default()).unwrap();
        let mut text = String::from("solid t\n");
        for t in tetra() {
            text += "facet normal 0 0 0\nouter loop\n";
            for v in t {
                text += &format!("vertex {} {} {}\n", v.x, v.y, v.z);
            }
            text += "endloop\nendfacet\n";
        }
        text += "endsolid t\n";
        let ascii = parse_stl(text.as_bytes(), Path::new("t.stl"), &LoadOptions::default()).unwrap();
        assert_eq!(bin.triangles.len(), 4);
        assert_eq!(bin, Mesh { name: bin.name.clone(), ..ascii });
        // Every corner is sharp (the tetrahedron's dihedral angles are all > 30 degrees).
        assert_eq!(bin.positions.len(), 12);
    }

    #[test]
    fn a_lying_count_is_rejected_before_reading() {
        let mut bytes = binary(&tetra());
        bytes[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
        let e = parse_stl(&bytes, Path::new("huge.stl"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("4000000000 triangles") && e.contains("huge.stl"), "{e}");
    }

    #[test]
    fn nan_and_truncation_are_errors() {
        let mut t = tetra();
        t[1][2] = Vec3::new(f32::NAN, 0.0, 0.0);
        let e = parse_stl(&binary(&t), Path::new("n.stl"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
        let bytes = binary(&tetra());
        let e = parse_stl(&bytes[..bytes.len() - 10], Path::new("cut.stl"), &LoadOptions::default()).unwrap_err();
        assert!(e.to_string().contains("cut.stl"), "{e}");
    }
}
