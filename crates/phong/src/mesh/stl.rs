//! STL files, ASCII or binary, read here (both are a list of triangles). STL has no shared
//! vertices and only facet normals, so vertices are welded by position and get crease-angle
//! normals (`normals.rs`). An ASCII file may hold several `solid ... endsolid` blocks (the
//! bodies of a multi-body part): all of them are read.
//!
//! A binary file's header says how many triangles follow; it is checked against the file's
//! size before anything is read, so a lying count is an error, not a huge allocation.

use super::{LoadOptions, Mesh};
use crate::error::{Error, Result};
use glam::Vec3;
use std::borrow::Cow;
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

/// Reads an STL file. Given the file's bytes to own, a binary file lets them go once welded
/// (they are most of the peak memory of a big file).
pub(crate) fn parse_stl(bytes: Cow<'_, [u8]>, path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let owned = bytes;
    let bytes: &[u8] = &owned;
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
    let not_finite = |i: usize, p: Vec3| bad(format!("vertex {} is {p}, not finite", i + 1));
    if binary {
        // Welded straight from the file's bytes: a soup of every corner would be as big as
        // the file again.
        let corners = 3 * triangles as usize;
        let (positions, remap) = super::normals::weld_by(corners, |i| binary_corner(bytes, i));
        if !super::all_finite(&positions) {
            let i = (0..corners).find(|&i| !binary_corner(bytes, i).is_finite()).expect("one is not finite");
            return Err(not_finite(i, binary_corner(bytes, i)));
        }
        drop(owned);
        let tris = remap.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        drop(remap);
        return Mesh::from_welded(path, positions, tris, options);
    }
    let positions = ascii_soup(bytes, path)?;
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(not_finite(i, positions[i]));
    }
    let tris: Vec<[u32; 3]> = (0..positions.len() as u32 / 3).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    Mesh::from_soup(path, positions, tris, options)
}

/// Corner `i` of a binary file (three per triangle; its size already checked against its
/// count).
fn binary_corner(bytes: &[u8], i: usize) -> Vec3 {
    let at = 84 + 50 * (i / 3) + 12 + 12 * (i % 3);
    let b: &[u8; 12] = bytes[at..at + 12].try_into().expect("twelve bytes");
    let f = |k: usize| f32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
    Vec3::new(f(0), f(4), f(8))
}

/// An ASCII file's corners, three per facet, from every `solid` block in it; on a line that
/// is not STL, its number and what was expected there.
fn ascii_soup(bytes: &[u8], path: &Path) -> Result<Vec<Vec3>> {
    let bad = |line: usize, message: String| Error::Mesh { path: path.to_owned(), line: Some(line), message };
    let mut corners = Vec::new();
    let mut in_facet: Option<(usize, usize)> = None; // (its line, corners so far)
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = n + 1;
        let text = String::from_utf8_lossy(raw);
        let mut words = text.split_ascii_whitespace();
        let Some(keyword) = words.next() else { continue };
        match keyword.to_ascii_lowercase().as_str() {
            "solid" | "endsolid" | "outer" | "endloop" => {}
            "facet" => {
                if let Some((at, _)) = in_facet {
                    return Err(bad(line, format!("a facet inside the facet of line {at}; expected endfacet first")));
                }
                in_facet = Some((line, 0));
            }
            "vertex" => {
                let Some((_, count)) = in_facet.as_mut() else {
                    return Err(bad(line, "a vertex outside a facet".into()));
                };
                let xyz: Vec<&str> = words.collect();
                let parsed: Option<Vec<f32>> = xyz.iter().map(|w| w.parse::<f32>().ok()).collect();
                match parsed {
                    Some(v) if v.len() == 3 => corners.push(Vec3::new(v[0], v[1], v[2])),
                    _ => {
                        return Err(bad(
                            line,
                            format!("{} is not three numbers; expected vertex x y z", crate::error::quoted(&xyz.join(" "))),
                        ))
                    }
                }
                *count += 1;
            }
            "endfacet" => match in_facet.take() {
                Some((_, 3)) => {}
                Some((at, k)) => {
                    return Err(bad(line, format!("the facet of line {at} has {k} vertices; expected 3")));
                }
                None => return Err(bad(line, "endfacet without its facet".into())),
            },
            other => {
                return Err(bad(
                    line,
                    format!("{} is not an STL keyword; expected solid, facet, outer loop, vertex, endloop, endfacet or endsolid", crate::error::quoted(other)),
                ))
            }
        }
    }
    if let Some((at, _)) = in_facet {
        return Err(bad(at, "a facet with no endfacet: the file is cut short".into()));
    }
    Ok(corners)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reader on borrowed bytes, as the fuzzers and `Mesh::from_bytes` call it.
    fn parse_stl(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Mesh> {
        super::parse_stl(Cow::Borrowed(bytes), path, options)
    }

    /// Two `solid` blocks (a part of two bodies): both read, and a facet's count checked.
    #[test]
    fn every_solid_of_an_ascii_file_is_read() {
        let facet = |z: f32| {
            format!(
                "facet normal 0 0 1\nouter loop\nvertex 0 0 {z}\nvertex 1 0 {z}\nvertex 0 1 {z}\nendloop\nendfacet\n"
            )
        };
        let text = format!("solid a\n{}{}endsolid a\nsolid b\n{}endsolid b\n", facet(0.0), facet(1.0), facet(2.0));
        let m = parse_stl(text.as_bytes(), Path::new("two.stl"), &LoadOptions::default()).unwrap();
        assert_eq!(m.triangles.len(), 3);
        assert!(m.positions.iter().any(|p| p.z == 2.0));
        let short = text.replacen("vertex 0 1 1\n", "", 1);
        let e = parse_stl(short.as_bytes(), Path::new("s.stl"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("s.stl:14: the facet of line 9 has 2 vertices; expected 3"), "{e}");
    }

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
