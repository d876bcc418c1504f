//! PLY files, ASCII or binary of either endianness (read by `ply-rs-bw`): the `vertex`
//! element's `x y z` (and `nx ny nz` when every vertex has them), the `face` element's
//! `vertex_indices` (or `vertex_index`) lists, polygons fanned into triangles. Without normals
//! the mesh gets crease-angle normals, as STL does.
//!
//! Before the payload is read, the header's element counts are checked against the file's
//! size, so a header that lies is an error, not a huge allocation.

use super::{LoadOptions, Mesh};
use crate::error::{Error, Result};
use glam::Vec3;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Encoding, Property, PropertyAccess, PropertyType, ScalarType};
use rayon::prelude::*;
use std::path::Path;

fn scalar_bytes(t: &ScalarType) -> u64 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

fn number(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => f64::from(v),
        Property::UChar(v) => f64::from(v),
        Property::Short(v) => f64::from(v),
        Property::UShort(v) => f64::from(v),
        Property::Int(v) => f64::from(v),
        Property::UInt(v) => f64::from(v),
        Property::Float(v) => f64::from(v),
        Property::Double(v) => v,
        _ => return None,
    })
}

/// What a colour channel of type `t` is as a fraction: integers over their largest value,
/// floats as they are.
fn color_scale(t: &ScalarType) -> f64 {
    match t {
        ScalarType::Char => 1.0 / 127.0,
        ScalarType::UChar => 1.0 / 255.0,
        ScalarType::Short => 1.0 / 32767.0,
        ScalarType::UShort => 1.0 / 65535.0,
        ScalarType::Int => 1.0 / 2_147_483_647.0,
        ScalarType::UInt => 1.0 / 4_294_967_295.0,
        ScalarType::Float | ScalarType::Double => 1.0,
    }
}

/// A colour property's value as a fraction ([`color_scale`]).
fn color_value(p: &Property) -> Option<f64> {
    let t = match p {
        Property::Char(_) => ScalarType::Char,
        Property::UChar(_) => ScalarType::UChar,
        Property::Short(_) => ScalarType::Short,
        Property::UShort(_) => ScalarType::UShort,
        Property::Int(_) => ScalarType::Int,
        Property::UInt(_) => ScalarType::UInt,
        _ => ScalarType::Float,
    };
    Some(number(p)? * color_scale(&t))
}

/// The colour channel (0 red, 1 green, 2 blue) a property of that name is, by the names
/// scanners and MeshLab write.
fn color_channel(name: &str) -> Option<usize> {
    match name {
        "red" | "r" | "diffuse_red" => Some(0),
        "green" | "g" | "diffuse_green" => Some(1),
        "blue" | "b" | "diffuse_blue" => Some(2),
        _ => None,
    }
}

/// A colour read from a file, each channel clamped to [0, 1] (NaN as 0).
fn clamped(c: [f64; 3]) -> Vec3 {
    let unit = |v: f64| if v.is_finite() { v.clamp(0.0, 1.0) as f32 } else { 0.0 };
    Vec3::new(unit(c[0]), unit(c[1]), unit(c[2]))
}

fn indices(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListShort(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListInt(v) => v.iter().map(|&x| i64::from(x)).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| i64::from(x)).collect(),
        _ => return None,
    })
}

/// `ply-rs`'s multi-line message as one line, with its "Line N:" (0-based within the element,
/// whose payload starts on file line `first_line`) moved into the error's line.
fn reader_error(path: &Path, message: &str, first_line: usize) -> Error {
    let flat: String = message.split_whitespace().collect::<Vec<_>>().join(" ");
    let (line, rest) = match flat.strip_prefix("Line ").and_then(|r| r.split_once(':')) {
        Some((n, rest)) if n.parse::<usize>().is_ok() => {
            (n.parse::<usize>().ok().map(|n| n + first_line), rest.trim().to_owned())
        }
        _ => (None, flat.clone()),
    };
    let short: String = rest.chars().take(160).collect();
    Error::Mesh { path: path.to_owned(), line, message: format!("not a readable PLY file: {short}") }
}

pub(crate) fn parse_ply(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    let parser = Parser::<DefaultElement>::new();
    let mut reader = std::io::BufReader::new(bytes);
    let header = parser.read_header(&mut reader).map_err(|e| bad(format!("not a readable PLY header: {e}")))?;
    let (Some(vdef), fdef) = (header.elements.get("vertex"), header.elements.get("face")) else {
        return Err(bad("no 'vertex' element in the header".into()));
    };
    let fdef = fdef.ok_or_else(|| bad("no 'face' element: a point cloud, nothing to shade".into()))?;
    // Each element needs at least this many bytes: its scalars (binary) or a digit and a
    // separator per property (ASCII).
    let least = |def: &ply_rs_bw::ply::ElementDef| -> u64 {
        def.properties
            .values()
            .map(|p| match (&header.encoding, &p.data_type) {
                (Encoding::Ascii, _) => 2,
                (_, PropertyType::Scalar(t)) => scalar_bytes(t),
                (_, PropertyType::List(t, _)) => scalar_bytes(t),
            })
            .sum()
    };
    // Every element counts, not only the two phong reads: each is read item by item. One
    // of no properties takes no bytes, however many items it claims (2.9e15 vertices in a
    // 1.3 KB file ran the reader out of memory): refused.
    if let Some(def) = header.elements.values().find(|d| d.count > 0 && least(d) == 0) {
        return Err(bad(format!(
            "the element '{}' claims {} items with no properties; a PLY element needs at least one",
            crate::error::shown(&def.name),
            def.count
        )));
    }
    let need = header.elements.values().fold(0u64, |n, d| n.saturating_add((d.count as u64).saturating_mul(least(d))));
    if need > bytes.len() as u64 {
        return Err(bad(format!(
            "the header promises {} vertices and {} faces, at least {need} bytes; the file has {}",
            vdef.count,
            fdef.count,
            bytes.len()
        )));
    }
    options.check_triangles(path, fdef.count as u64)?;
    let order = |name: &str| header.elements.get_index_of(name);
    // (Faces before vertices, which nothing writes but the format allows, take the reader
    // that reads everything before it looks at the indices.)
    if !matches!(header.encoding, Encoding::Ascii) && order("vertex") < order("face") {
        let big = matches!(header.encoding, Encoding::BinaryBigEndian);
        let start = payload_start(bytes).ok_or_else(|| bad("no end of the header".into()))?;
        let payload = binary(&header, &bytes[start..], big, path, options.max_triangles())?;
        return finish(path, payload, options);
    }
    // Elements are read into compact structs in the header's order (the crate's generic
    // element, a map per vertex, took 35 times the mesh's size in memory).
    let (vp, fp, sp) = (Parser::<Vertex>::new(), Parser::<Face>::new(), Parser::<Skip>::new());
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut faces: Vec<Face> = Vec::new();
    // For messages about ASCII files: `line` is the last line before each element's payload.
    let mut line = payload_start(bytes).map_or(1, |start| bytes[..start].iter().filter(|&&b| b == b'\n').count());
    for def in header.elements.values() {
        let read = match def.name.as_str() {
            "vertex" => vp.read_payload_for_element(&mut reader, def, &header).map(|v| vertices = v),
            "face" => fp.read_payload_for_element(&mut reader, def, &header).map(|f| faces = f),
            _ => sp.read_payload_for_element(&mut reader, def, &header).map(drop),
        };
        let ascii = matches!(header.encoding, Encoding::Ascii);
        read.map_err(|e| reader_error(path, &e.to_string(), if ascii { line + 1 } else { 0 }))?;
        line += def.count;
    }
    let mut positions = Vec::with_capacity(vertices.len());
    let mut normals = Vec::with_capacity(vertices.len());
    let has_normals = vertices.first().is_some_and(|v| v.set & 0b111000 == 0b111000);
    let has_colors = vertices.first().is_some_and(|v| v.colored == 0b111);
    let colors: Vec<Vec3> = if has_colors { vertices.iter().map(|v| clamped(v.color)).collect() } else { Vec::new() };
    for (i, v) in vertices.iter().enumerate() {
        if v.set & 0b111 != 0b111 {
            return Err(bad(format!("vertex {}: x, y and z are not all numbers", i + 1)));
        }
        if let Some(k) = v.value.iter().position(|x| !x.is_finite()) {
            let name = ["x", "y", "z", "nx", "ny", "nz"][k];
            return Err(bad(format!("vertex {}: {name} = {}, not finite", i + 1, v.value[k])));
        }
        positions.push(Vec3::new(v.value[0] as f32, v.value[1] as f32, v.value[2] as f32));
        if has_normals {
            normals.push(Vec3::new(v.value[3] as f32, v.value[4] as f32, v.value[5] as f32));
        }
    }
    drop(vertices);
    let mut triangles = Vec::with_capacity(faces.len());
    let face_colored = faces.first().is_some_and(|f| f.colored == 0b111);
    let mut face_colors = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        let list = face.corners();
        if !face.found {
            return Err(bad(format!("face {}: no list 'vertex_indices'", f + 1)));
        }
        if list.len() < 3 {
            return Err(bad(format!("face {}: {} corners; expected at least 3", f + 1, list.len())));
        }
        if let Some(&i) = list.iter().find(|&&i| i < 0 || i as usize >= positions.len()) {
            return Err(bad(format!("face {}: vertex index {i} is not in 0..{}", f + 1, positions.len())));
        }
        for k in 1..list.len() - 1 {
            triangles.push([list[0] as u32, list[k] as u32, list[k + 1] as u32]);
            if face_colored {
                face_colors.push(clamped(face.color));
            }
        }
    }
    drop(faces);
    let payload = Payload { positions, normals: has_normals.then_some(normals), triangles, colors, face_colors };
    finish(path, payload, options)
}

/// The mesh of a file's payload: normals computed where it has none; face colours made
/// vertex colours, a vertex split where faces of different colours meet.
fn finish(path: &Path, payload: Payload, options: &LoadOptions) -> Result<Mesh> {
    let Payload { positions, normals, mut triangles, colors, face_colors } = payload;
    let mut colors = if options.ignore_file_materials { Vec::new() } else { colors };
    let (mut positions, mut normals) = (positions, normals);
    if colors.is_empty() && !face_colors.is_empty() && !options.ignore_file_materials {
        // Face colours become vertex colours, a vertex split where faces of different colours
        // meet (before normals are computed: each colour's side is smoothed on its own).
        let corners: Vec<[Vec3; 3]> = face_colors.iter().map(|&c| [c; 3]).collect();
        let (split, split_colors, split_triangles) = super::split_by_corner_colors(&positions, &triangles, &corners);
        // The file's normals follow their positions (matched by the same split).
        if let Some(n) = normals.take() {
            let (with_normals, _, _) = super::split_by_corner_colors(&n, &triangles, &corners);
            normals = Some(with_normals);
        }
        (positions, triangles, colors) = (split, split_triangles, split_colors);
    }
    let mesh = match normals {
        Some(normals) => {
            if triangles.is_empty() {
                return Err(Error::EmptyMesh { what: path.display().to_string() });
            }
            Mesh { name: super::name_from_path(path), positions, normals, triangles, colors, ..Mesh::blank() }
        }
        // Vertex colours keep the file's own vertices: welding by position alone would
        // merge vertices of different colours.
        None if !colors.is_empty() => return Mesh::from_welded_colored(path, positions, colors, triangles, options),
        None => Mesh::from_soup(path, positions, triangles, options)?,
    };
    mesh.validate()?;
    Ok(mesh)
}

/// Where the payload starts: after the line `end_header`.
fn payload_start(bytes: &[u8]) -> Option<usize> {
    let at = bytes.windows(10).take(1 << 20).position(|w| w == b"end_header")?;
    Some(at + bytes[at..].iter().position(|&b| b == b'\n')? + 1)
}

/// What phong reads of a PLY file.
struct Payload {
    positions: Vec<Vec3>,
    /// When every vertex has `nx ny nz`.
    normals: Option<Vec<Vec3>>,
    triangles: Vec<[u32; 3]>,
    /// Per vertex, when the vertices have red, green and blue; else empty.
    colors: Vec<Vec3>,
    /// Per triangle (a face's colour for each triangle fanned from it), when the faces have
    /// colours; else empty.
    face_colors: Vec<Vec3>,
}

/// A binary file's payload, read here item by item in the header's order (`ply-rs` reads
/// each item through a map of property names, several times slower). Positions, normals
/// when the vertices have `nx ny nz`, and the faces fanned into triangles.
fn binary(
    header: &ply_rs_bw::ply::Header,
    payload: &[u8],
    big: bool,
    path: &Path,
    max_triangles: u64,
) -> Result<Payload> {
    binary_by(header, payload, big, path, max_triangles, true)
}

/// [`binary`], with fixed-size records read in parallel if `fixed` (the tests compare the
/// two ways).
fn binary_by(
    header: &ply_rs_bw::ply::Header,
    payload: &[u8],
    big: bool,
    path: &Path,
    max_triangles: u64,
    fixed: bool,
) -> Result<Payload> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    let read = |t: &ScalarType, at: usize| -> Option<f64> {
        let b = payload.get(at..at + scalar_bytes(t) as usize)?;
        Some(scalar(t, b, big))
    };
    let (mut positions, mut normals, mut triangles) = (Vec::new(), None, Vec::new());
    let (mut colors, mut face_colors) = (Vec::new(), Vec::new());
    let mut at = 0usize;
    for def in header.elements.values() {
        let ends = |i: usize| {
            bad(format!("the file ends inside {} {} of {}", crate::error::shown(&def.name), i + 1, def.count))
        };
        // What each property is to phong: a coordinate (0..6 for x y z nx ny nz), the
        // corner list, or bytes to pass.
        let role = |name: &str| match (def.name.as_str(), name) {
            ("vertex", "x") => Some(0),
            ("vertex", "y") => Some(1),
            ("vertex", "z") => Some(2),
            ("vertex", "nx") => Some(3),
            ("vertex", "ny") => Some(4),
            ("vertex", "nz") => Some(5),
            ("face", "vertex_indices" | "vertex_index") => Some(6),
            ("vertex", c) => color_channel(c).map(|k| 7 + k),
            ("face", c) => color_channel(c).map(|k| 10 + k),
            _ => None,
        };
        let props: Vec<(&PropertyType, Option<usize>)> =
            def.properties.values().map(|p| (&p.data_type, role(&p.name))).collect();
        let has = |k: usize| props.iter().any(|(t, r)| *r == Some(k) && matches!(t, PropertyType::Scalar(_)));
        let vertex = def.name == "vertex";
        if vertex && !(has(0) && has(1) && has(2)) {
            return Err(bad("vertex 1: x, y and z are not all numbers".into()));
        }
        let with_normals = vertex && has(3) && has(4) && has(5);
        let face = def.name == "face";
        if face && !props.iter().any(|(t, r)| *r == Some(6) && matches!(t, PropertyType::List(..))) {
            return Err(bad("face 1: no list 'vertex_indices'".into()));
        }
        // Colours where all three channels are there, for the vertices or the faces.
        let colored = if vertex { has(7) && has(8) && has(9) } else { face && has(10) && has(11) && has(12) };
        // Records of one size (every vertex; faces when each has three corners) are read
        // in parallel; anything else, or anything wrong, is read item by item below, which
        // also names the first bad item.
        if let Some(layout) = Layout::of(&props).filter(|_| fixed && (vertex || (face && !colored))) {
            let records = layout.stride.checked_mul(def.count).and_then(|n| payload.get(at..at.checked_add(n)?));
            let read = records.and_then(|records| {
                if vertex {
                    let p = layout.vec3(records, 0, big)?;
                    let n = if with_normals { Some(layout.vec3(records, 3, big)?) } else { None };
                    let c = if colored { Some(layout.colors(records, big)) } else { None };
                    Some(Fixed::Vertices(p, n, c))
                } else {
                    let fits = def.count as u64 <= max_triangles;
                    layout.triangles(records, positions.len(), big).filter(|_| fits).map(Fixed::Triangles)
                }
            });
            if let Some(read) = read {
                match read {
                    Fixed::Vertices(p, n, c) => (positions, normals, colors) = (p, n, c.unwrap_or_default()),
                    // (The only face element: its triangles are moved, not copied.)
                    Fixed::Triangles(t) => triangles = t,
                }
                at += layout.stride * def.count;
                continue;
            }
        }
        if vertex {
            positions.reserve_exact(def.count);
            if with_normals {
                normals = Some(Vec::with_capacity(def.count));
            }
        }
        let mut corners: Vec<i64> = Vec::new();
        for i in 0..def.count {
            let mut value = [0.0f64; 6];
            let mut color = [0.0f64; 3];
            for &(t, r) in &props {
                match t {
                    PropertyType::Scalar(t) => {
                        match r {
                            Some(k) if k < 6 => value[k] = read(t, at).ok_or_else(|| ends(i))?,
                            Some(k) if k >= 7 => {
                                color[(k - 7) % 3] = read(t, at).ok_or_else(|| ends(i))? * color_scale(t)
                            }
                            _ => {}
                        }
                        at += scalar_bytes(t) as usize;
                    }
                    PropertyType::List(count_type, item) => {
                        let n = read(count_type, at).ok_or_else(|| ends(i))?;
                        at += scalar_bytes(count_type) as usize;
                        let size = scalar_bytes(item) as usize;
                        if !(n >= 0.0 && n * size as f64 <= (payload.len() - at) as f64) {
                            return Err(ends(i));
                        }
                        let n = n as usize;
                        if r == Some(6) {
                            corners.clear();
                            corners.extend((0..n).map(|k| read(item, at + k * size).unwrap_or(-1.0) as i64));
                        }
                        at += n * size;
                    }
                }
            }
            if vertex {
                if let Some(k) = value.iter().position(|x| !x.is_finite()) {
                    let name = ["x", "y", "z", "nx", "ny", "nz"][k];
                    return Err(bad(format!("vertex {}: {name} = {}, not finite", i + 1, value[k])));
                }
                let v = value.map(|x| x as f32);
                positions.push(Vec3::new(v[0], v[1], v[2]));
                if let Some(normals) = &mut normals {
                    normals.push(Vec3::new(v[3], v[4], v[5]));
                }
                if colored {
                    colors.push(clamped(color));
                }
            } else if face {
                if corners.len() < 3 {
                    return Err(bad(format!("face {}: {} corners; expected at least 3", i + 1, corners.len())));
                }
                if let Some(&k) = corners.iter().find(|&&k| k < 0 || k as usize >= positions.len()) {
                    return Err(bad(format!("face {}: vertex index {k} is not in 0..{}", i + 1, positions.len())));
                }
                if (triangles.len() + corners.len()) as u64 > max_triangles + 2 {
                    return Err(bad(format!(
                        "over {max_triangles} triangles, over the triangle budget (raise it with --max-triangles)"
                    )));
                }
                triangles
                    .extend((1..corners.len() - 1).map(|k| [corners[0], corners[k], corners[k + 1]].map(|c| c as u32)));
                if colored {
                    face_colors.resize(triangles.len(), clamped(color));
                }
            }
        }
    }
    Ok(Payload { positions, normals, triangles, colors, face_colors })
}

/// A scalar of type `t` at the start of `b` (which holds at least its bytes).
#[inline(always)]
fn scalar(t: &ScalarType, b: &[u8], big: bool) -> f64 {
    macro_rules! num {
        ($ty:ty) => {{
            let a = b[..size_of::<$ty>()].try_into().unwrap_or_default();
            f64::from(if big { <$ty>::from_be_bytes(a) } else { <$ty>::from_le_bytes(a) })
        }};
    }
    match t {
        ScalarType::Char => num!(i8),
        ScalarType::UChar => num!(u8),
        ScalarType::Short => num!(i16),
        ScalarType::UShort => num!(u16),
        ScalarType::Int => num!(i32),
        ScalarType::UInt => num!(u32),
        ScalarType::Float => num!(f32),
        ScalarType::Double => num!(f64),
    }
}

/// What an element of fixed-size records gave.
enum Fixed {
    /// Positions, normals (when the vertices have them), colours (when asked for).
    Vertices(Vec<Vec3>, Option<Vec<Vec3>>, Option<Vec<Vec3>>),
    Triangles(Vec<[u32; 3]>),
}

/// An element whose records all take the same bytes: scalars only, or scalars and one
/// corner list taken to hold three corners (each record's count is checked).
struct Layout<'a> {
    stride: usize,
    /// Where each role's value starts in a record ([`binary`]'s roles 0..13; the last
    /// property of a role wins, as item by item).
    fields: [Option<(usize, &'a ScalarType)>; 13],
    /// The corner list: where its count starts, the count's type and the corners' type.
    corners: Option<(usize, &'a ScalarType, &'a ScalarType)>,
}

impl<'a> Layout<'a> {
    fn of(props: &[(&'a PropertyType, Option<usize>)]) -> Option<Self> {
        let mut layout = Self { stride: 0, fields: [None; 13], corners: None };
        for &(t, role) in props {
            match t {
                PropertyType::Scalar(t) => {
                    if let Some(k) = role.filter(|&k| k != 6) {
                        layout.fields[k] = Some((layout.stride, t));
                    }
                    layout.stride += scalar_bytes(t) as usize;
                }
                PropertyType::List(count, item) if role == Some(6) && layout.corners.is_none() => {
                    layout.corners = Some((layout.stride, count, item));
                    layout.stride += (scalar_bytes(count) + 3 * scalar_bytes(item)) as usize;
                }
                PropertyType::List(..) => return None,
            }
        }
        (layout.stride > 0).then_some(layout)
    }

    /// Roles `first..first + 3` of every record, when all three are there and finite.
    fn vec3(&self, records: &[u8], first: usize, big: bool) -> Option<Vec<Vec3>> {
        let [Some(x), Some(y), Some(z)] = [0, 1, 2].map(|k| self.fields[first + k]) else { return None };
        let v: Vec<Vec3> = records
            .par_chunks_exact(self.stride)
            .map(|r| {
                let c = [x, y, z].map(|(at, t)| scalar(t, &r[at..], big) as f32);
                Vec3::from_array(c)
            })
            .collect();
        v.par_iter().all(|v| v.is_finite()).then_some(v)
    }

    fn colors(&self, records: &[u8], big: bool) -> Vec<Vec3> {
        let channels = [7, 8, 9].map(|k| self.fields[k]);
        records
            .par_chunks_exact(self.stride)
            .map(|r| clamped(channels.map(|c| c.map_or(0.0, |(at, t)| scalar(t, &r[at..], big) * color_scale(t)))))
            .collect()
    }

    /// Every record's three corners, when each has three, all below `vertices`.
    fn triangles(&self, records: &[u8], vertices: usize, big: bool) -> Option<Vec<[u32; 3]>> {
        let (at, count, item) = self.corners?;
        let (size, first) = (scalar_bytes(item) as usize, at + scalar_bytes(count) as usize);
        let t: Vec<[u32; 3]> = records
            .par_chunks_exact(self.stride)
            .map(|r| {
                let corner = |k: usize| scalar(item, &r[first + k * size..], big);
                let c = [corner(0), corner(1), corner(2)];
                let fine = scalar(count, &r[at..], big) == 3.0 && c.iter().all(|&i| i >= 0.0 && i < vertices as f64);
                if fine {
                    c.map(|i| i as u32)
                } else {
                    [u32::MAX; 3]
                }
            })
            .collect();
        t.par_iter().all(|t| t[0] != u32::MAX).then_some(t)
    }
}

/// A vertex: x y z nx ny nz, and which of them the file gave (bit k for value k); its
/// colour and which channels the file gave.
struct Vertex {
    value: [f64; 6],
    set: u8,
    color: [f64; 3],
    colored: u8,
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Self { value: [0.0; 6], set: 0, color: [0.0; 3], colored: 0 }
    }

    fn set_property(&mut self, key: &str, property: Property) {
        if let Some(c) = color_channel(key) {
            if let Some(v) = color_value(&property) {
                (self.color[c], self.colored) = (v, self.colored | 1 << c);
            }
            return;
        }
        let k = match key {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            "nx" => 3,
            "ny" => 4,
            "nz" => 5,
            _ => return,
        };
        if let Some(v) = number(&property) {
            self.value[k] = v;
            self.set |= 1 << k;
        }
    }
}

/// A face's corner indices: up to four inline (no allocation for triangles and quads).
struct Face {
    inline: [i64; 4],
    len: usize,
    spill: Vec<i64>,
    found: bool,
    color: [f64; 3],
    colored: u8,
}

impl Face {
    fn corners(&self) -> &[i64] {
        if self.len <= 4 {
            &self.inline[..self.len]
        } else {
            &self.spill
        }
    }
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Self { inline: [0; 4], len: 0, spill: Vec::new(), found: false, color: [0.0; 3], colored: 0 }
    }

    fn set_property(&mut self, key: &str, property: Property) {
        if let Some(c) = color_channel(key) {
            if let Some(v) = color_value(&property) {
                (self.color[c], self.colored) = (v, self.colored | 1 << c);
            }
            return;
        }
        if key == "vertex_indices" || key == "vertex_index" {
            if let Some(list) = indices(&property) {
                self.len = list.len();
                if list.len() <= 4 {
                    self.inline[..list.len()].copy_from_slice(&list);
                } else {
                    self.spill = list;
                }
                self.found = true;
            }
        }
    }
}

/// Any other element, read past.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

    fn binary_le() -> Vec<u8> {
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
        for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            b.extend(v.iter().flat_map(|c| c.to_le_bytes()));
            b.extend([0.0f32, 0.0, 1.0].iter().flat_map(|c| c.to_le_bytes()));
        }
        b.push(3);
        b.extend([0u32, 1, 2].iter().flat_map(|c| c.to_le_bytes()));
        b
    }

    #[test]
    fn ascii_quads_are_fanned_and_get_normals() {
        let m = parse_ply(ASCII.as_bytes(), Path::new("q.ply"), &LoadOptions::default()).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    }

    #[test]
    fn binary_normals_are_used() {
        let m = parse_ply(&binary_le(), Path::new("b.ply"), &LoadOptions::default()).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (3, 1));
        assert_eq!(m.normals, vec![Vec3::Z; 3]);
    }

    #[test]
    fn big_endian_reads_the_same() {
        let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
        for v in [[0.0f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            b.extend(v.iter().flat_map(|c| c.to_be_bytes()));
        }
        b.push(3);
        b.extend([0i32, 1, 2].iter().flat_map(|c| c.to_be_bytes()));
        let m = parse_ply(&b, Path::new("be.ply"), &LoadOptions::default()).unwrap();
        assert_eq!(m.triangles.len(), 1);
        assert!(m.positions.contains(&Vec3::X) && m.positions.contains(&Vec3::Y));
    }

    #[test]
    fn headers_that_lie_and_bad_indices_are_errors() {
        let lie = ASCII.replace("element vertex 4", "element vertex 400000000");
        let e = parse_ply(lie.as_bytes(), Path::new("lie.ply"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("promises 400000000 vertices"), "{e}");
        let bad = ASCII.replace("4 0 1 2 3", "4 0 1 2 9");
        let e = parse_ply(bad.as_bytes(), Path::new("i.ply"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("vertex index 9"), "{e}");
        let cut = &binary_le()[..binary_le().len() - 5];
        assert!(parse_ply(cut, Path::new("cut.ply"), &LoadOptions::default()).is_err());
        // Found by the fuzzer: an element of no properties claims items that take no bytes.
        let empty = ASCII.replace("element face", "element junk 2887777777777770\nelement face");
        let e = parse_ply(empty.as_bytes(), Path::new("e.ply"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("'junk' claims 2887777777777770 items with no properties"), "{e}");
        // Other elements count against the file's size too.
        let other = ASCII.replace("element face", "element junk 400000000\nproperty float w\nelement face");
        let e = parse_ply(other.as_bytes(), Path::new("o.ply"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("at least"), "{e}");
    }

    /// The binary reader (ours) and the ASCII reader (`ply-rs`) agree on a file with the
    /// properties and elements that real files carry around the mesh: colours, a list in
    /// the vertices, an element before and after, quads and a pentagon.
    #[test]
    fn binary_and_ascii_readers_agree_around_other_properties() {
        let header = |format: &str| {
            format!(
                "ply\nformat {format} 1.0\ncomment made here\nelement camera 1\nproperty float k\n\
element vertex 6\nproperty float x\nproperty uchar red\nproperty float y\nproperty list uchar short tags\n\
property float z\nelement face 3\nproperty uchar flags\nproperty list uchar int vertex_indices\n\
property float quality\nelement material 1\nproperty list uchar float rgb\nend_header\n"
            )
        };
        let vertices =
            [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 2.0, 0.5], [-0.5, 1.5, 0.25]];
        let faces: [&[i32]; 3] = [&[0, 1, 2], &[0, 2, 3], &[3, 2, 4, 5, 0]];
        let mut ascii = header("ascii") + "7.5\n";
        let mut binary = header("binary_little_endian").into_bytes();
        binary.extend(7.5f32.to_le_bytes());
        for (i, v) in vertices.iter().enumerate() {
            ascii += &format!("{} 200 {} 2 {i} -1 {}\n", v[0], v[1], v[2]);
            binary.extend(v[0].to_le_bytes());
            binary.push(200);
            binary.extend(v[1].to_le_bytes());
            binary.push(2);
            binary.extend((i as i16).to_le_bytes());
            binary.extend((-1i16).to_le_bytes());
            binary.extend(v[2].to_le_bytes());
        }
        for f in faces {
            ascii += &format!("9 {} {} 0.5\n", f.len(), f.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" "));
            binary.push(9);
            binary.push(f.len() as u8);
            binary.extend(f.iter().flat_map(|i| i.to_le_bytes()));
            binary.extend(0.5f32.to_le_bytes());
        }
        ascii += "3 1 0.5 0\n";
        binary.push(3);
        binary.extend([1.0f32, 0.5, 0.0].iter().flat_map(|c| c.to_le_bytes()));
        let a = parse_ply(ascii.as_bytes(), Path::new("a.ply"), &LoadOptions::default()).unwrap();
        let b = parse_ply(&binary, Path::new("b.ply"), &LoadOptions::default()).unwrap();
        // 1 + 2 + 3 triangles from the faces' corner counts.
        assert_eq!(b.triangles.len(), faces.iter().map(|f| f.len() - 2).sum::<usize>());
        assert_eq!((a.positions, a.normals, a.triangles), (b.positions, b.normals, b.triangles));
        // Cut anywhere in the payload, the binary file is an error, never a panic.
        let payload = binary.len() - (binary.windows(11).position(|w| w == b"end_header\n").unwrap() + 11);
        for cut in 1..payload {
            assert!(parse_ply(&binary[..binary.len() - cut], Path::new("c.ply"), &LoadOptions::default()).is_err());
        }
    }

    /// A PLY file of a grid's vertices and triangles (a quad where `quad` says), ASCII or
    /// binary, in the layouts scanners and exporters write.
    #[allow(clippy::too_many_arguments)]
    fn grid_file(
        format: &str,
        double: bool,
        normals: bool,
        colors: bool,
        count: &str,
        index: &str,
        quad: Option<usize>,
        bad: Option<(usize, f64)>,
    ) -> Vec<u8> {
        let (w, h) = (7usize, 5usize);
        let big = format == "binary_big_endian";
        let mut faces: Vec<Vec<u32>> = Vec::new();
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let i = (y * w + x) as u32;
                if quad == Some(faces.len()) {
                    faces.push(vec![i, i + 1, i + 1 + w as u32, i + w as u32]);
                } else {
                    faces.push(vec![i, i + 1, i + 1 + w as u32]);
                    faces.push(vec![i, i + 1 + w as u32, i + w as u32]);
                }
            }
        }
        let real = if double { "double" } else { "float" };
        let mut header = format!("ply\nformat {format} 1.0\nelement vertex {}\n", w * h);
        for p in ["x", "y", "z"] {
            header += &format!("property {real} {p}\n");
        }
        if normals {
            header += "property float nx\nproperty float ny\nproperty float nz\n";
        }
        if colors {
            header += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
        }
        header += &format!("element face {}\nproperty uchar flags\nproperty list {count} {index} vertex_indices\nproperty float quality\nend_header\n", faces.len());
        let mut ascii = header.clone();
        let mut bytes = header.into_bytes();
        macro_rules! ordered {
            ($x:expr) => {
                if big {
                    $x.to_be_bytes().to_vec()
                } else {
                    $x.to_le_bytes().to_vec()
                }
            };
        }
        let mut put = |v: f64, t: &str| {
            let b: Vec<u8> = match t {
                "float" => ordered!((v as f32)),
                "double" => ordered!(v),
                "uchar" => vec![v as u8],
                "int" => ordered!((v as i32)),
                "uint" => ordered!((v as u32)),
                "ushort" => ordered!((v as u16)),
                _ => unreachable!("{t}"),
            };
            bytes.extend(b);
        };
        for i in 0..w * h {
            let (x, y) = ((i % w) as f64 * 0.25, (i / w) as f64 * 0.5);
            let z = if double { 0.1 * (x * 7.0).sin() } else { f64::from((0.1 * (x * 7.0).sin()) as f32) };
            let mut xyz = [x, y, z];
            if let Some((v, value)) = bad.filter(|&(v, _)| v == i) {
                (xyz[1], _) = (value, v);
            }
            let row: Vec<String> = xyz.iter().map(|c| c.to_string()).collect();
            ascii += &row.join(" ");
            xyz.iter().for_each(|&c| put(c, real));
            if normals {
                ascii += " 0 0 1";
                [0.0, 0.0, 1.0].iter().for_each(|&c| put(c, "float"));
            }
            if colors {
                let c = [(i * 37 % 256) as f64, (i * 91 % 256) as f64, 255.0, 128.0];
                ascii += &format!(" {} {} {} {}", c[0], c[1], c[2], c[3]);
                c.iter().for_each(|&c| put(c, "uchar"));
            }
            ascii += "\n";
        }
        for f in &faces {
            let list: Vec<String> = f.iter().map(u32::to_string).collect();
            ascii += &format!("3 {} {} 0.5\n", f.len(), list.join(" "));
            put(3.0, "uchar");
            put(f.len() as f64, count);
            f.iter().for_each(|&i| put(f64::from(i), index));
            put(0.5, "float");
        }
        if format == "ascii" {
            ascii.into_bytes()
        } else {
            bytes
        }
    }

    /// Files of fixed-size records (read in parallel) give what the ASCII reader gives for
    /// the same mesh: either endianness, float and double coordinates, normals, colours
    /// with alpha, other scalars around the corner list, a quad among the triangles (read
    /// item by item from there).
    #[test]
    fn fixed_size_records_read_as_the_ascii_file() {
        for (double, normals, colors, count, index, quad) in [
            (false, false, false, "uchar", "int", None),
            (false, true, false, "uchar", "uint", None),
            (true, false, true, "uchar", "int", None),
            (false, true, true, "int", "ushort", None),
            (false, false, true, "uchar", "int", Some(9)),
            (true, true, false, "ushort", "uint", Some(0)),
        ] {
            let file = |format| grid_file(format, double, normals, colors, count, index, quad, None);
            let ascii = parse_ply(&file("ascii"), Path::new("a.ply"), &LoadOptions::default()).unwrap();
            for format in ["binary_little_endian", "binary_big_endian"] {
                let what = format!("{format} {double} {normals} {colors} {count} {index} {quad:?}");
                let b = parse_ply(&file(format), Path::new("b.ply"), &LoadOptions::default()).unwrap();
                assert_eq!(b.triangles.len(), 48, "{what}");
                assert_eq!(ascii.positions, b.positions, "{what}");
                assert_eq!(ascii.normals, b.normals, "{what}");
                assert_eq!(ascii.triangles, b.triangles, "{what}");
                assert_eq!(ascii.colors, b.colors, "{what}");
                assert_eq!(b.colors.is_empty(), !colors, "{what}");
            }
        }
    }

    /// The parallel reader takes the fixed records, and hands a face of four corners back.
    #[test]
    fn only_faces_of_three_corners_are_fixed_records() {
        let header = |format: &str| {
            ply_rs_bw::parser::Parser::<DefaultElement>::new().read_header(&mut std::io::Cursor::new(format)).unwrap()
        };
        let h = header("ply\nformat binary_little_endian 1.0\nelement face 2\nproperty uchar flags\nproperty list uchar uint vertex_indices\nend_header\n");
        let face = &h.elements["face"];
        let props: Vec<(&PropertyType, Option<usize>)> =
            face.properties.values().map(|p| (&p.data_type, (p.name == "vertex_indices").then_some(6))).collect();
        let layout = Layout::of(&props).unwrap();
        assert_eq!(layout.stride, 1 + 1 + 12);
        let record = |n: u8, c: [u32; 3]| [vec![0u8, n], c.iter().flat_map(|i| i.to_le_bytes()).collect()].concat();
        let fine = [record(3, [0, 1, 2]), record(3, [2, 1, 3])].concat();
        assert_eq!(layout.triangles(&fine, 4, false), Some(vec![[0, 1, 2], [2, 1, 3]]));
        assert_eq!(layout.triangles(&fine, 3, false), None, "an index past the vertices");
        let quad = [record(3, [0, 1, 2]), record(4, [2, 1, 3])].concat();
        assert_eq!(layout.triangles(&quad, 4, false), None);
    }

    /// A bad item among fixed records is named as item by item names it.
    #[test]
    fn bad_fixed_records_are_named() {
        let options = LoadOptions::default();
        for (bad, expected) in
            [(f64::NAN, "vertex 12: y = NaN, not finite"), (f64::INFINITY, "vertex 12: y = inf, not finite")]
        {
            let file = grid_file("binary_little_endian", true, false, false, "uchar", "int", None, Some((11, bad)));
            let e = parse_ply(&file, Path::new("n.ply"), &options).unwrap_err().to_string();
            assert!(e.contains(expected), "{e}");
        }
        let mut file = grid_file("binary_little_endian", false, false, false, "uchar", "int", None, None);
        // The last face's last corner (before its quality) points past the 35 vertices.
        let at = file.len() - 8;
        file[at..at + 4].copy_from_slice(&99i32.to_le_bytes());
        let e = parse_ply(&file, Path::new("i.ply"), &options).unwrap_err().to_string();
        assert!(e.contains("face 48: vertex index 99 is not in 0..35"), "{e}");
    }

    /// Random damage to files of fixed-size records (bytes changed, cut, or a header count
    /// raised or lowered) reads the same in parallel as item by item: the same mesh, or the
    /// same error.
    #[test]
    fn damaged_fixed_records_read_as_item_by_item() {
        let mut next = crate::xorshift(0x2545_f491_4f6c_dd1du64);
        let files = [
            grid_file("binary_little_endian", false, true, true, "uchar", "int", None, None),
            grid_file("binary_big_endian", true, false, false, "uchar", "uint", None, None),
            grid_file("binary_little_endian", false, false, true, "ushort", "ushort", Some(3), None),
        ];
        let (mut same_mesh, mut same_error) = (0, 0);
        for round in 0..1500 {
            let mut file = files[round % files.len()].clone();
            let start = payload_start(&file).unwrap();
            match next() % 4 {
                0 => {
                    for _ in 0..1 + next() % 4 {
                        let at = start + (next() as usize) % (file.len() - start);
                        file[at] = next() as u8;
                    }
                }
                1 => file.truncate(start + (next() as usize) % (file.len() - start)),
                2 => {
                    // A vertex index byte made large or negative (the low byte of an index).
                    let at = file.len() - 1 - (next() as usize) % 200;
                    file[at] = [0xff, 0x80, 0x7f, 0x23][next() as usize % 4];
                }
                _ => {
                    let text = String::from_utf8_lossy(&file[..start]).into_owned();
                    let (from, to) = if next() % 2 == 0 { ("vertex 35", "vertex 34") } else { ("face 48", "face 47") };
                    let header =
                        text.replacen(from, to, 1).replacen("face 47", "face 46", usize::from(next() % 3 == 0));
                    file = [header.as_bytes(), &file[start..]].concat();
                }
            }
            let mut reader = std::io::BufReader::new(file.as_slice());
            let Ok(header) = Parser::<DefaultElement>::new().read_header(&mut reader) else { continue };
            let start = payload_start(&file).unwrap();
            let big = matches!(header.encoding, Encoding::BinaryBigEndian);
            let read = |fixed| {
                binary_by(&header, &file[start..], big, Path::new("d.ply"), 1000, fixed)
                    .map(|p| (p.positions, p.normals, p.triangles, p.colors, p.face_colors))
                    .map_err(|e| e.to_string())
            };
            let (parallel, items) = (read(true), read(false));
            assert_eq!(parallel, items, "round {round}");
            if parallel.is_ok() {
                same_mesh += 1
            } else {
                same_error += 1
            }
        }
        // Both outcomes were compared many times.
        assert!(same_mesh > 200 && same_error > 200, "{same_mesh} meshes, {same_error} errors");
    }
}
