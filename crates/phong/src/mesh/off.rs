//! OFF, the academic mesh format (Princeton's ModelNet, many geometry papers): a header
//! keyword, the counts, then a vertex a line and a polygon a line. Read here, with its
//! variants: `COFF` (vertex colours, ignored), `NOFF` (vertex normals, used), `CNOFF`,
//! `STOFF` (texture coordinates, ignored), `4OFF` (homogeneous positions), `nOFF` (a
//! dimension that must be 3), and the counts on the header's own line (`OFF 8 6 12`, and
//! ModelNet's `OFF490 518 0`, keyword and count run together). Polygons are fanned;
//! polygons of fewer than 3 corners are dropped and counted. Binary OFF is refused by name.

use super::{LoadOptions, Mesh};
use crate::error::{Error, Result};
use glam::Vec3;
use std::path::Path;

/// The header keyword's parts: `[ST][C][N][4][n]OFF`, then what follows it on its line.
struct Header<'a> {
    normals: bool,
    homogeneous: bool,
    dimension: bool,
    rest: &'a str,
}

fn header(line: &str) -> Option<Header<'_>> {
    let word_end = line.find("OFF")? + 3;
    let (keyword, rest) = line.split_at(word_end);
    let mut k = &keyword[..keyword.len() - 3];
    let mut take = |p: &str| {
        k.strip_prefix(p)
            .map(|r| {
                k = r;
            })
            .is_some()
    };
    let _texture = take("ST");
    let _colour = take("C");
    let normals = take("N");
    let homogeneous = take("4");
    let dimension = take("n");
    k.is_empty().then_some(Header { normals, homogeneous, dimension, rest })
}

/// Whether `bytes` begin (after blank and `#` lines) with an OFF header keyword.
pub(crate) fn is_off(bytes: &[u8]) -> bool {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(256)]);
    head.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .find(|l| !l.is_empty())
        .and_then(|l| l.split_ascii_whitespace().next().map(|w| w.to_owned()))
        .is_some_and(|w| {
            let digits = w.trim_end_matches(|c: char| c.is_ascii_digit());
            digits.ends_with("OFF") && header(digits).is_some()
        })
}

pub(crate) fn parse_off(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let bad = |line: usize, message: String| Error::Mesh { path: path.to_owned(), line: Some(line), message };
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        bad(line, "is not UTF-8 text (binary OFF is not read)".into())
    })?;
    // Lines with their numbers, comments and blank lines gone.
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(n, l)| (n + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (at, first) = lines.next().ok_or_else(|| bad(1, "an empty file; expected OFF".into()))?;
    let h = header(first).ok_or_else(|| bad(at, format!("{} is not an OFF header", crate::error::quoted(first))))?;
    let mut numbers: Vec<(usize, &str)> = h.rest.split_ascii_whitespace().map(|w| (at, w)).collect();
    if numbers.first().is_some_and(|(_, w)| w.eq_ignore_ascii_case("binary")) {
        return Err(bad(at, "binary OFF, which phong does not read; write it as text".into()));
    }
    // The counts (and the dimension of nOFF) may follow on the header's line or the next.
    let need = if h.dimension { 4 } else { 3 };
    while numbers.len() < need {
        let Some((n, l)) = lines.next() else {
            return Err(bad(at, "the counts are missing; expected vertices faces edges".into()));
        };
        numbers.extend(l.split_ascii_whitespace().map(|w| (n, w)));
    }
    let count = |(n, w): (usize, &str)| -> Result<u64> {
        w.parse::<u64>()
            .map_err(|_| bad(n, format!("{} is not a count; expected vertices faces edges", crate::error::quoted(w))))
    };
    let mut numbers = numbers.into_iter();
    let mut next_count = || count(numbers.next().unwrap_or((at, "")));
    if h.dimension && next_count()? != 3 {
        return Err(bad(at, "a dimension other than 3; phong reads 3D meshes".into()));
    }
    let (vertices, faces) = (next_count()?, next_count()?);
    // Each vertex takes a line of at least 6 bytes, each face 8: a header that claims more
    // than the file can hold is refused before anything is allocated.
    if vertices.saturating_mul(6).saturating_add(faces.saturating_mul(8)) > bytes.len() as u64 + 16 {
        return Err(bad(
            at,
            format!(
                "the header claims {vertices} vertices and {faces} faces; the file of {} bytes cannot hold them",
                bytes.len()
            ),
        ));
    }
    options.check_triangles(path, faces)?;
    let width = 3 + usize::from(h.homogeneous) + if h.normals { 3 } else { 0 };
    let mut positions = Vec::with_capacity(vertices as usize);
    let mut normals = Vec::with_capacity(if h.normals { vertices as usize } else { 0 });
    for _ in 0..vertices {
        let (n, l) = lines.next().ok_or_else(|| bad(at, format!("the file ends before its {vertices} vertices")))?;
        let v: Vec<f32> = l
            .split_ascii_whitespace()
            .take(width)
            .map(|w| w.parse::<f32>().ok().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f32>>>()
            .filter(|v| v.len() == width)
            .ok_or_else(|| {
                bad(n, format!("{} is not a vertex; expected {width} finite numbers", crate::error::quoted(l)))
            })?;
        let w = if h.homogeneous { v[3] } else { 1.0 };
        positions.push(Vec3::new(v[0], v[1], v[2]) / w);
        if h.normals {
            let k = 3 + usize::from(h.homogeneous);
            normals.push(Vec3::new(v[k], v[k + 1], v[k + 2]));
        }
    }
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(faces as usize);
    let mut short = 0usize;
    for _ in 0..faces {
        let (n, l) = lines.next().ok_or_else(|| bad(at, format!("the file ends before its {faces} faces")))?;
        let mut words = l.split_ascii_whitespace();
        let corners: usize = words.next().and_then(|w| w.parse().ok()).ok_or_else(|| {
            bad(n, format!("{} is not a face; expected its corner count, then the corners", crate::error::quoted(l)))
        })?;
        let mut index = Vec::with_capacity(corners.min(64));
        for _ in 0..corners {
            let i = words.next().and_then(|w| w.parse::<u64>().ok()).filter(|&i| i < vertices).ok_or_else(|| {
                bad(
                    n,
                    format!(
                        "{} has a corner that is not one of the {vertices} vertices (0 to {})",
                        crate::error::quoted(l),
                        vertices.saturating_sub(1)
                    ),
                )
            })?;
            index.push(i as u32);
        }
        if corners < 3 {
            short += 1;
            continue;
        }
        triangles.extend((1..corners - 1).map(|k| [index[0], index[k], index[k + 1]]));
        if triangles.len() as u64 > options.max_triangles() {
            options.check_triangles(path, triangles.len() as u64)?;
        }
    }
    let mut mesh = if h.normals {
        let m = Mesh { name: super::name_from_path(path), positions, normals, triangles, ..Mesh::blank() };
        if m.triangles.is_empty() {
            return Err(Error::EmptyMesh { what: path.display().to_string() });
        }
        m.validate()?;
        m
    } else {
        Mesh::from_soup(path, positions, triangles, options)?
    };
    if short > 0 {
        mesh.warnings
            .push(format!("{}: dropped {short} faces with fewer than 3 corners", crate::error::shown_path(path)));
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh> {
        parse_off(text.as_bytes(), Path::new("t.off"), &LoadOptions::default())
    }

    const SQUARE: &str = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

    /// Every header form reads the same square: two triangles, counted against the header.
    #[test]
    fn every_header_variant_reads_the_square() {
        for text in [
            format!("OFF\n4 1 0\n{SQUARE}"),
            format!("# a comment\n\nOFF 4 1 0\n{SQUARE}"),
            format!("OFF4 1 0\n{SQUARE}"),
            format!("COFF\n4 1 0\n{}", SQUARE.replace(" 0\n", " 0 255 0 0 255\n")),
            format!("nOFF\n3\n4 1 0\n{SQUARE}"),
            format!("4OFF\n4 1 0\n{}", "0 0 0 2\n2 0 0 2\n2 2 0 2\n0 2 0 2\n4 0 1 2 3\n"),
        ] {
            assert!(is_off(text.as_bytes()), "{text}");
            let m = parse(&text).unwrap_or_else(|e| panic!("{text}: {e}"));
            assert_eq!(m.triangles.len(), 2, "{text}");
            assert!(m.positions.contains(&Vec3::new(1.0, 1.0, 0.0)), "{text}");
        }
        // NOFF: the file's normals are used.
        let m = parse("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n").unwrap();
        assert_eq!(m.normals, vec![Vec3::Z; 3]);
    }

    #[test]
    fn bad_files_name_the_line_and_short_faces_are_dropped() {
        let e = parse("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap_err().to_string();
        assert!(e.contains("t.off:6") && e.contains("not one of the 3 vertices"), "{e}");
        let e = parse("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n").unwrap_err().to_string();
        assert!(e.contains("t.off:4"), "{e}");
        let e = parse("OFF\n3000000 1 0\n0 0 0\n").unwrap_err().to_string();
        assert!(e.contains("cannot hold them"), "{e}");
        // Found by the fuzzer: a count whose bytes overflow a u64 (the sum wrapped, and the
        // allocation panicked).
        let e = parse("OFF 4000000000000000000 1 2\n0 0 0\n").unwrap_err().to_string();
        assert!(e.contains("cannot hold them"), "{e}");
        assert!(parse("OFF BINARY\n").unwrap_err().to_string().contains("binary OFF"));
        let m = parse("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n3 0 1 2\n").unwrap();
        assert_eq!(m.triangles.len(), 1);
        assert!(m.warnings.iter().any(|w| w.contains("dropped 1 faces")), "{:?}", m.warnings);
    }
}
