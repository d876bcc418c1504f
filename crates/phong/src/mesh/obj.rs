//! Wavefront OBJ files, read by `tobj`: positions, and normals when every face corner has
//! one (else area-weighted vertex normals); polygons fanned into triangles; all objects and
//! groups of the file in one mesh; materials (`mtllib`) ignored.
//!
//! `tobj` says what went wrong but not where, so on any failure (and for numbers it accepts
//! but the renderer cannot draw, such as `nan`) this module scans the text itself to name
//! the line and what it expected there.

use super::{area_weighted_normals, LoadOptions, Mesh};
use crate::error::{Error, Result};
use glam::Vec3;
use std::collections::HashMap;
use std::path::Path;

/// [`parse_obj_flagged`], then crease-angle normals where the file had none and a crease is asked for.
pub(crate) fn parse_obj_with(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let wild = as_written_in_the_wild(bytes);
    let (bytes, short) = match &wild {
        Some((text, short)) => (text.as_slice(), *short),
        None => (bytes, 0),
    };
    let (mut mesh, had_normals) = parse_obj_flagged(bytes, path)?;
    if short > 0 {
        mesh.warnings
            .push(format!("{}: dropped {short} faces with fewer than 3 corners", crate::error::shown_path(path)));
    }
    let has_mtl = bytes.windows(7).any(|w| w == b"mtllib ");
    if has_mtl {
        mesh.warnings.push(format!("{}: materials (mtllib) are not read; phong uses its own", path.display()));
    }
    if let (Some(crease), false) = (options.crease_deg, had_normals) {
        let (p, n, t) = super::crease_normals(&mesh.positions, &mesh.triangles, crease, options.weighting);
        (mesh.positions, mesh.normals, mesh.triangles) = (p, n, t);
    }
    options.check_triangles(path, mesh.triangles.len() as u64)?;
    Ok(mesh)
}

/// OBJ as files have it, made plain for `tobj`: a `\\` at the end of a line continues it
/// (the specification allows it; `tobj` refused such files), and a face of fewer than three
/// corners is dropped (commented out) and counted, as degenerate triangles are elsewhere.
/// Line numbers stay those of the file: a joined line's newlines follow it. `None` (no copy)
/// for the files that need neither, which is nearly all.
fn as_written_in_the_wild(bytes: &[u8]) -> Option<(Vec<u8>, usize)> {
    let continued = bytes.contains(&b'\\');
    let short_face = |line: &[u8]| {
        let line = line.trim_ascii_start();
        (line.starts_with(b"f ") || line.starts_with(b"f\t") || line == b"f")
            && line[1..]
                .split(|&b| b == b'#')
                .next()
                .unwrap_or(&[])
                .split(|b| b.is_ascii_whitespace())
                .filter(|c| !c.is_empty())
                .count()
                < 3
    };
    if !continued && !bytes.split(|&b| b == b'\n').any(short_face) {
        return None;
    }
    let mut joined = Vec::with_capacity(bytes.len());
    let mut owed = 0usize;
    let mut lines = bytes.split(|&b| b == b'\n').peekable();
    while let Some(line) = lines.next() {
        let body = line.strip_suffix(b"\r").unwrap_or(line);
        match body.strip_suffix(b"\\") {
            Some(head) if lines.peek().is_some() => {
                joined.extend_from_slice(head);
                joined.push(b' ');
                owed += 1;
            }
            _ => {
                joined.extend_from_slice(line);
                joined.extend(std::iter::repeat_n(b'\n', owed + 1));
                owed = 0;
            }
        }
    }
    joined.pop();
    let mut short = 0;
    let mut out = Vec::with_capacity(joined.len());
    for (i, line) in joined.split(|&b| b == b'\n').enumerate() {
        if i > 0 {
            out.push(b'\n');
        }
        if short_face(line) {
            short += 1;
            out.push(b'#');
        }
        out.extend_from_slice(line);
    }
    Some((out, short))
}

/// A byte-level look at the `f` lines: whether every corner names a normal (`v//vn` or
/// `v/vt/vn`), and whether some face is odd in a way `tobj` lets through (fewer than three
/// corners, an index 0), for the full scan to explain.
fn faces_at_a_glance(bytes: &[u8]) -> (bool, bool) {
    let (mut normals, mut odd) = (true, false);
    for line in bytes.split(|&b| b == b'\n') {
        let line = line.trim_ascii_start();
        if !(line.starts_with(b"f ") || line.starts_with(b"f\t")) {
            continue;
        }
        let body = line[2..].split(|&b| b == b'#').next().unwrap_or(&[]);
        let mut corners = 0;
        for corner in body.split(|b| b.is_ascii_whitespace()).filter(|c| !c.is_empty()) {
            corners += 1;
            let mut fields = corner.split(|&b| b == b'/');
            let first = fields.next().unwrap_or(&[]);
            odd |= first.is_empty() || first == b"0" || first == b"-0";
            normals &= fields.nth(1).is_some_and(|n| !n.is_empty());
        }
        odd |= corners < 3;
    }
    (normals, odd)
}

fn mesh_error(path: &Path, line: Option<usize>, message: impl Into<String>) -> Error {
    Error::Mesh { path: path.to_owned(), line, message: message.into() }
}

/// Parses OBJ text; `path` is only for messages.
#[cfg(test)]
pub(crate) fn parse_obj(bytes: &[u8], path: &Path) -> Result<Mesh> {
    parse_obj_flagged(bytes, path).map(|(mesh, _)| mesh)
}

/// Parses OBJ text (`path` is only for messages), and tells whether every face corner named a normal.
fn parse_obj_flagged(bytes: &[u8], path: &Path) -> Result<(Mesh, bool)> {
    // tobj first; the line-by-line scan (as slow again as tobj: a 1M-triangle file took 3.5 s
    // with both) runs only to say where a file tobj refuses, or whose numbers are not finite,
    // is wrong. Whether every corner names a normal needs only a byte scan of the faces.
    let diagnose = |fallback: String| match scan(bytes) {
        Err((line, message)) => mesh_error(path, Some(line), message),
        Ok(_) => mesh_error(path, None, fallback),
    };
    let options = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    let (models, _materials) = tobj::load_obj_buf(&mut std::io::Cursor::new(bytes), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed) // MTL files are not read: phong's materials are its own
    })
    .map_err(|e| diagnose(format!("not a readable OBJ file: {e}")))?;
    let (every_corner_has_a_normal, odd_face) = faces_at_a_glance(bytes);
    if odd_face {
        return Err(diagnose("a face phong cannot draw".into()));
    }
    if models.iter().any(|m| m.mesh.positions.iter().chain(&m.mesh.normals).any(|v| !v.is_finite())) {
        return Err(diagnose("a number that is not finite".into()));
    }

    let mut positions: Vec<Vec3> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let pos = |i: u32| -> Result<Vec3> {
            let i = i as usize * 3;
            m.positions.get(i..i + 3).map(|p| Vec3::new(p[0], p[1], p[2])).ok_or_else(|| {
                mesh_error(path, None, format!("a face indexes vertex {} of {}", i / 3 + 1, m.positions.len() / 3))
            })
        };
        if every_corner_has_a_normal {
            // One output vertex per distinct (position, normal) pair.
            let mut corners: HashMap<(u32, u32), u32> = HashMap::new();
            let mut index = Vec::with_capacity(m.indices.len());
            for (&p, &n) in m.indices.iter().zip(&m.normal_indices) {
                let next = positions.len() as u32;
                let v = match corners.get(&(p, n)) {
                    Some(&v) => v,
                    None => {
                        positions.push(pos(p)?);
                        let k = n as usize * 3;
                        let nv = m.normals.get(k..k + 3).ok_or_else(|| {
                            mesh_error(
                                path,
                                None,
                                format!("a face indexes normal {} of {}", n + 1, m.normals.len() / 3),
                            )
                        })?;
                        normals.push(Vec3::new(nv[0], nv[1], nv[2]));
                        corners.insert((p, n), next);
                        next
                    }
                };
                index.push(v);
            }
            triangles.extend(index.chunks_exact(3).map(|t| [t[0], t[1], t[2]]));
        } else {
            let base = positions.len() as u32;
            for i in 0..(m.positions.len() / 3) as u32 {
                positions.push(pos(i)?);
            }
            triangles.extend(m.indices.chunks_exact(3).map(|t| [t[0] + base, t[1] + base, t[2] + base]));
        }
    }
    if !every_corner_has_a_normal {
        normals = area_weighted_normals(&positions, &triangles);
    }
    let name = super::name_from_path(path);
    // Nothing to draw, or a normal index tobj let through: the scan says where, if anywhere.
    if triangles.is_empty() || normals.len() != positions.len() {
        if let Err((line, message)) = scan(bytes) {
            return Err(mesh_error(path, Some(line), message));
        }
    }
    if triangles.is_empty() {
        return Err(Error::EmptyMesh { what: path.display().to_string() });
    }
    let mesh = Mesh { name, positions, normals, triangles, warnings: Vec::new() };
    mesh.validate().map_err(|e| mesh_error(path, None, e.to_string()))?;
    Ok((mesh, every_corner_has_a_normal))
}

/// Checks every line the renderer reads, and tells whether every face corner names a normal
/// (`tobj` makes one up for corners without). On the first line that a renderer cannot take:
/// its number and what was expected there.
fn scan(bytes: &[u8]) -> std::result::Result<bool, (usize, String)> {
    let found = |line: usize, m: String| Err((line, m));
    let (mut vertices, mut normals, mut texcoords) = (0i64, 0i64, 0i64);
    let mut every_corner_has_a_normal = true;
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = n + 1;
        let Ok(text) = std::str::from_utf8(raw) else {
            return found(line, "is not UTF-8 text; expected an OBJ statement".into());
        };
        let text = text.split('#').next().unwrap_or("").trim();
        let mut words = text.split_whitespace();
        let Some(keyword) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        let numbers = |what: &str| -> Option<String> {
            if rest.len() < 3 {
                return Some(format!("'{keyword}' has {} numbers; expected {what} x y z", rest.len()));
            }
            for w in &rest[..3] {
                match w.parse::<f32>() {
                    Ok(v) if v.is_finite() => {}
                    Ok(_) => return Some(format!("'{w}' is not a finite number; expected {what} x y z")),
                    Err(_) => return Some(format!("'{w}' is not a number; expected {what} x y z")),
                }
            }
            None
        };
        match keyword {
            "v" => {
                if let Some(m) = numbers("a vertex position") {
                    return found(line, m);
                }
                vertices += 1;
            }
            "vn" => {
                if let Some(m) = numbers("a normal") {
                    return found(line, m);
                }
                normals += 1;
            }
            "vt" => texcoords += 1,
            "f" => {
                if rest.len() < 3 {
                    return found(line, format!("a face with {} corners; expected at least 3", rest.len()));
                }
                for corner in &rest {
                    let fields: Vec<&str> = corner.split('/').collect();
                    let check = |field: &str, count: i64, what: &str| -> Option<String> {
                        match field.parse::<i64>() {
                            Err(_) => {
                                Some(format!("'{corner}' is not a face corner; expected v, v/vt, v//vn or v/vt/vn"))
                            }
                            Ok(0) => {
                                Some(format!("'{corner}': {what} index 0; OBJ indices start at 1 (or -1 from the end)"))
                            }
                            Ok(i) if i > count || -i > count => {
                                Some(format!("'{corner}': {what} {i} does not exist; {count} defined so far"))
                            }
                            Ok(_) => None,
                        }
                    };
                    if fields.len() > 3 {
                        return found(
                            line,
                            format!("'{corner}' is not a face corner; expected v, v/vt, v//vn or v/vt/vn"),
                        );
                    }
                    if let Some(m) = check(fields[0], vertices, "vertex") {
                        return found(line, m);
                    }
                    if let Some(t) = fields.get(1).filter(|t| !t.is_empty()) {
                        if let Some(m) = check(t, texcoords, "texture coordinate") {
                            return found(line, m);
                        }
                    }
                    match fields.get(2).filter(|n| !n.is_empty()) {
                        Some(n) => {
                            if let Some(m) = check(n, normals, "normal") {
                                return found(line, m);
                            }
                        }
                        None => every_corner_has_a_normal = false,
                    }
                }
            }
            _ => {}
        }
    }
    Ok(every_corner_has_a_normal)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh> {
        parse_obj(text.as_bytes(), Path::new("t.obj"))
    }

    fn parse_wild(text: &str) -> Result<Mesh> {
        parse_obj_with(text.as_bytes(), Path::new("t.obj"), &LoadOptions::default())
    }

    /// A `\\` continues a line; faces of fewer than 3 corners are dropped and counted;
    /// an error after a continued line still names the file's own line.
    #[test]
    fn continued_lines_and_short_faces_are_read() {
        let m = parse_wild("v 0 0 0\nv 1 \\\n 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 \\\r\n 3\nf 2 4\nf 3\nf 2 4 3\n").unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert!(m.positions.contains(&Vec3::X));
        assert!(m.warnings.iter().any(|w| w.contains("dropped 2 faces with fewer than 3 corners")), "{:?}", m.warnings);
        let e = parse_wild("v 0 0 \\\n0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap_err().to_string();
        assert!(e.contains("t.obj:5"), "{e}");
        // A malformed number stays an error.
        assert!(parse_wild("v 0 0 x\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1\n").unwrap_err().to_string().contains("t.obj:1"));
    }

    #[test]
    fn normals_are_used_when_every_corner_has_one() {
        let m = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n").unwrap();
        assert_eq!(m.normals, vec![Vec3::new(0.0, 0.0, 2.0); 3]);
    }

    #[test]
    fn otherwise_area_weighted_normals_and_polygons_fanned() {
        let m = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 1 0 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    }

    #[test]
    fn negative_indices_and_several_objects() {
        let m = parse("o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n").unwrap();
        assert_eq!(m.triangles.len(), 2);
        let z: Vec<f32> = m.triangles.iter().map(|t| m.positions[t[0] as usize].z).collect();
        assert_eq!(z, [0.0, 1.0]);
    }

    #[test]
    fn malformed_files_name_the_line() {
        for (text, line, needle) in [
            ("v 0 0 0\nv 1 0\n", 2, "expected a vertex position"),
            ("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", 2, "not a finite number"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "does not exist"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "start at 1"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "at least 3"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", 4, "not a face corner"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//2 2//1 3//1\n", 4, "normal 2 does not exist"),
            ("v 0 0 0\nv \u{fffd} 1 2\n", 2, "not a number"),
        ] {
            match parse(text) {
                Err(Error::Mesh { line: Some(l), message, .. }) => {
                    assert_eq!(l, line, "{text:?}: {message}");
                    assert!(message.contains(needle), "{text:?}: {message}");
                }
                other => panic!("{text:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn bytes_that_are_not_utf8_name_the_line() {
        match parse_obj(b"v 0 0 0\n\xff\xfe 1 2\n", Path::new("t.obj")) {
            Err(Error::Mesh { line: Some(2), message, .. }) => assert!(message.contains("UTF-8"), "{message}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn no_faces_is_an_empty_mesh() {
        assert!(matches!(parse("v 0 0 0\n"), Err(Error::EmptyMesh { .. })));
        assert!(matches!(parse(""), Err(Error::EmptyMesh { .. })));
    }
}
