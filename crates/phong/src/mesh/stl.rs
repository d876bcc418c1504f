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
use rayon::prelude::*;
use std::borrow::Cow;
use std::path::Path;

/// Whether `bytes` are a binary STL file: the size matches the count in the header exactly
/// (ASCII files that happen to begin with "solid" fail this; binary files whose 80-byte header
/// begins with "solid" pass it).
pub(crate) fn is_binary_stl(bytes: &[u8]) -> bool {
    binary_count(bytes, bytes.len() as u64).is_some()
}

/// The triangle count of a binary STL file of `len` bytes that begins with `head`, when its
/// size is what the count in its header needs.
pub(crate) fn binary_count(head: &[u8], len: u64) -> Option<u64> {
    let n = u64::from(u32::from_le_bytes(head.get(80..84)?.try_into().ok()?));
    (len == 84 + RECORD as u64 * n).then_some(n)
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
    if binary {
        // Welded straight from the file's bytes: a soup of every corner would be as big as
        // the file again.
        let mut corners = Records { records: &bytes[84..] };
        let welded = weld(3 * triangles as usize, &mut corners, path)?;
        drop(owned);
        return from_welded(welded, path, options);
    }
    let positions = ascii_soup(bytes, path)?;
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(not_finite(path, i, positions[i]));
    }
    let tris: Vec<[u32; 3]> = (0..positions.len() as u32 / 3).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    Mesh::from_soup(path, positions, tris, options)
}

/// Reads a binary STL file `input` of `triangles` triangles (its size checked against the
/// count), a block of triangles at a time: its bytes are never in memory together.
pub(crate) fn read_binary_file(
    input: crate::input::InputFile,
    triangles: u64,
    path: &Path,
    options: &LoadOptions,
) -> Result<Mesh> {
    options.check_triangles(path, triangles)?;
    /// The records of the last block read, from triangle `first` on.
    struct FromFile {
        input: crate::input::InputFile,
        buffer: Vec<u8>,
        first: usize,
    }
    impl super::normals::Corners for FromFile {
        fn load(&mut self, range: std::ops::Range<usize>) -> Result<()> {
            let (from, to) = (range.start / 3, range.end.div_ceil(3));
            self.buffer.resize(RECORD * (to - from), 0);
            self.input.read_at((84 + RECORD * from) as u64, &mut self.buffer)?;
            self.first = from;
            Ok(())
        }
        fn at(&self, i: usize) -> Vec3 {
            corner(&self.buffer, i - 3 * self.first)
        }
    }
    let mut corners = FromFile { input, buffer: Vec::new(), first: 0 };
    let welded = weld(3 * triangles as usize, &mut corners, path)?;
    drop(corners);
    from_welded(welded, path, options)
}

/// Bytes of a triangle's record in a binary file: normal, three corners, attribute count.
const RECORD: usize = 50;

/// A welded file as a mesh: its corners' indices three to a triangle.
fn from_welded((positions, remap): (Vec<Vec3>, Vec<u32>), path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let tris = remap.par_chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    drop(remap);
    Mesh::from_welded(path, positions, tris, options)
}

/// A binary file's triangle records, in memory.
struct Records<'a> {
    records: &'a [u8],
}

impl super::normals::Corners for Records<'_> {
    fn load(&mut self, _: std::ops::Range<usize>) -> Result<()> {
        Ok(())
    }
    fn at(&self, i: usize) -> Vec3 {
        corner(self.records, i)
    }
}

/// A binary file's `count` corners welded; an error for the first that is not finite.
fn weld(count: usize, corners: &mut impl super::normals::Corners, path: &Path) -> Result<(Vec<Vec3>, Vec<u32>)> {
    let welded = super::normals::weld_corners(count, corners)?;
    if super::all_finite(&welded.0) {
        return Ok(welded);
    }
    // Only a bad file gets here: it is read again to name the corner.
    for block in (0..count).step_by(1 << 20) {
        let end = (block + (1 << 20)).min(count);
        corners.load(block..end)?;
        if let Some(i) = (block..end).find(|&i| !corners.at(i).is_finite()) {
            return Err(not_finite(path, i, corners.at(i)));
        }
    }
    // (A position that is not finite comes from a corner that is not: a file changed between
    // the readings.)
    Err(Error::Mesh { path: path.to_owned(), line: None, message: "a position is not finite".into() })
}

fn not_finite(path: &Path, i: usize, p: Vec3) -> Error {
    Error::Mesh { path: path.to_owned(), line: None, message: format!("vertex {} is {p}, not finite", i + 1) }
}

/// Corner `i` of triangle records (three per triangle; their size already checked).
fn corner(records: &[u8], i: usize) -> Vec3 {
    let at = RECORD * (i / 3) + 12 + 12 * (i % 3);
    let b: &[u8; 12] = records[at..at + 12].try_into().expect("twelve bytes");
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

    /// A file on disk is welded a block at a time ([`read_binary_file`]); it must give what
    /// its bytes in memory give, errors included.
    #[test]
    fn a_file_read_in_blocks_equals_its_bytes_read_whole() {
        let dir = tempfile::tempdir().unwrap();
        let sphere = crate::mesh::builtin("sphere:40x20").unwrap();
        let soup: Vec<[Vec3; 3]> = sphere.triangles.iter().map(|t| t.map(|i| sphere.positions[i as usize])).collect();
        let mut bad = soup.clone();
        bad[700][1].y = f32::INFINITY;
        for (name, tris) in [("s.stl", &soup), ("bad.stl", &bad)] {
            let bytes = binary(tris);
            assert!(bytes.len() > crate::mesh::HEAD_BYTES);
            let path = dir.path().join(name);
            std::fs::write(&path, &bytes).unwrap();
            let options = LoadOptions::default();
            let from_file = Mesh::load_file(&path, &options).map_err(|e| e.to_string());
            let from_bytes = parse_stl(&bytes, &path, &options).map_err(|e| e.to_string());
            assert_eq!(from_file, from_bytes);
        }
        let e = Mesh::load_file(&dir.path().join("bad.stl"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains(&format!("vertex {} is", 3 * 700 + 2)) && e.contains("not finite"), "{e}");
    }

    /// A file cut short after it was opened (still being downloaded, or replaced) is one
    /// error naming it, not a crash: it is read, never mapped.
    #[test]
    fn a_file_that_shrinks_while_read_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cut.stl");
        let bytes = binary(&vec![tetra()[0]; 5000]);
        std::fs::write(&path, &bytes).unwrap();
        let mut input = crate::input::InputFile::open(&path, u64::MAX).unwrap();
        let count = binary_count(&input.head(4096).unwrap(), input.len()).unwrap();
        std::fs::OpenOptions::new().write(true).open(&path).unwrap().set_len(1000).unwrap();
        let e = read_binary_file(input, count, &path, &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("cut.stl") && e.contains("changed while it was read"), "{e}");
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
