//! Wavefront OBJ files, read here: positions, and normals when every face corner names one
//! (else crease-angle normals, or the file's smoothing groups where it has them); polygons
//! fanned into triangles; all objects and groups of the file in one mesh, with each
//! triangle's `usemtl` material kept for [`crate::Mesh::load_model`] (which reads the MTL
//! files, `mtl.rs`, and cuts the mesh into one part per material).
//!
//! The file is read in chunks of lines in parallel (a 10M-triangle file is 900 MB of text):
//! a first pass counts each chunk's lines and `v`, `vt` and `vn` statements, so that the
//! second, which parses, knows what a relative index (`-1`) means in each chunk. A big file
//! is read a window at a time in each pass ([`Source::File`]), so its text is never all in
//! memory: it would be most of the peak. Every error names its line and what was expected
//! there.

use super::{LoadOptions, Mesh};
use crate::error::{Error, Result};
use glam::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Where OBJ text comes from.
pub(crate) enum Source<'a> {
    /// All of it, in memory.
    Bytes(&'a [u8]),
    /// A file, read a window of this many bytes at a time (whole lines; [`WINDOW_BYTES`]
    /// but in tests), once for each pass.
    File(crate::input::InputFile, usize),
    /// For tests: a file whose text is the first in the first pass and the second after,
    /// as one written to while it is read.
    #[cfg(test)]
    Changing([&'a [u8]; 2], usize),
}

/// Bytes of a file a window holds (it is cut at the end of a line, and grows for a line
/// longer than that). Files of no more than this are read whole.
pub(crate) const WINDOW_BYTES: usize = 64 << 20;

impl Source<'_> {
    /// Calls `each` on the text window by window, in order: whole lines, continued lines
    /// joined ([`continued_lines_joined`]). `buf` keeps a file's window between calls.
    fn for_windows(&mut self, buf: &mut Vec<u8>, mut each: impl FnMut(&[u8]) -> Result<()>) -> Result<()> {
        let (input, window) = match self {
            Self::Bytes(bytes) => {
                let joined = continued_lines_joined(bytes);
                return each(joined.as_deref().unwrap_or(bytes));
            }
            Self::File(input, window) => (input, *window),
            #[cfg(test)]
            Self::Changing(texts, pass) => {
                *pass += 1;
                return each(texts[(*pass - 1).min(1)]);
            }
        };
        let len = input.len();
        let (mut offset, mut kept) = (0u64, 0usize);
        buf.clear();
        // The last window (at the end of the file) takes all that is left, so none is kept.
        while offset < len {
            let want = ((len - offset) as usize).min(window.max(buf.len()));
            buf.resize(kept + want, 0);
            input.read_at(offset, &mut buf[kept..])?;
            offset += want as u64;
            let at_end = offset == len;
            // The window ends after the last newline that no `\` continues; a window with
            // none grows, up to the file (whose size the budget bounds).
            let cut = if at_end { Some(buf.len()) } else { window_end(buf) };
            let Some(cut) = cut else {
                kept = buf.len();
                continue;
            };
            let text = &buf[..cut];
            let joined = continued_lines_joined(text);
            each(joined.as_deref().unwrap_or(text))?;
            buf.copy_within(cut.., 0);
            kept = buf.len() - cut;
            buf.truncate(kept);
        }
        Ok(())
    }
}

/// Where a window of text may end: after its last newline whose line does not end with a
/// continuing `\` (before an optional `\r`); `None` if no such newline.
fn window_end(text: &[u8]) -> Option<usize> {
    let mut end = text.len();
    while let Some(nl) = memchr::memrchr(b'\n', &text[..end]) {
        let line = &text[..nl];
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if !line.ends_with(b"\\") {
            return Some(nl + 1);
        }
        end = nl;
    }
    None
}

/// Parses OBJ text (`path` is for messages), with the normals `options` asks for where the
/// file has none.
pub(crate) fn parse_obj_with(source: Source<'_>, path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let (mut mesh, materials) = parse_obj_parts(source, path, options, false)?;
    if materials.is_some() {
        mesh.warnings.push(format!(
            "{}: materials (mtllib) are not read here; phong uses its own",
            crate::error::shown_path(path)
        ));
    }
    Ok(mesh)
}

/// What `usemtl` and `mtllib` said: each triangle's material (an index into `names`, or
/// [`NO_MATERIAL`]) and the material files to look in.
#[derive(Debug)]
pub(crate) struct ObjMaterials {
    pub per_triangle: Vec<u32>,
    pub names: Vec<String>,
    pub mtllibs: Vec<String>,
    /// The file's `vt` (flipped to row 0 at `v = 0`) and each triangle's corners' indices
    /// into them, when every corner names one: for the parts with a texture.
    pub uvs: Vec<glam::Vec2>,
    pub corner_uvs: Option<Vec<[u32; 3]>>,
}

/// [`parse_obj_with`], keeping what the file says of materials, where it says something,
/// and, if `textures`, the texture coordinates their textures would need.
pub(crate) fn parse_obj_parts(
    source: Source<'_>,
    path: &Path,
    options: &LoadOptions,
    textures: bool,
) -> Result<(Mesh, Option<ObjMaterials>)> {
    let parsed = read(source, path, options.max_triangles(), textures)?;
    let name = super::name_from_path(path);
    let mut warnings = Vec::new();
    if parsed.short_faces > 0 {
        warnings.push(format!(
            "{}: dropped {} faces with fewer than 3 corners",
            crate::error::shown_path(path),
            parsed.short_faces
        ));
    }
    if parsed.triangles.is_empty() {
        let why = match parsed.short_faces {
            0 => String::new(),
            n => format!(" (its {n} faces all have fewer than 3 corners)"),
        };
        return Err(Error::EmptyMesh { what: format!("{}{why}", crate::error::shown_path(path)) });
    }
    let parsed_has_mtl = parsed.has_mtl;
    if parsed.partly_colored {
        warnings.push(format!(
            "{}: only some vertices have colours (v x y z r g b); the colours are ignored",
            crate::error::shown_path(path)
        ));
    }
    let Parsed {
        positions,
        normals,
        colors,
        triangles,
        corner_normals,
        groups,
        materials,
        material_names,
        mtllibs,
        uvs,
        corner_uvs,
        ..
    } = parsed;
    let colors = if options.ignore_file_materials { Vec::new() } else { colors };
    // Each output vertex's colour: that of the file's vertex it came from.
    let follow = |sources: &[u32]| -> Vec<Vec3> {
        if colors.is_empty() {
            Vec::new()
        } else {
            sources.iter().map(|&v| colors[v as usize]).collect()
        }
    };
    let materials =
        materials.map(|per_triangle| ObjMaterials { per_triangle, names: material_names, mtllibs, uvs, corner_uvs });
    if parsed_has_mtl && materials.is_none() {
        warnings.push(format!("{}: mtllib but no usemtl: no face names a material", crate::error::shown_path(path)));
    }
    let mut mesh = match (corner_normals, groups) {
        (Some(corner_normals), _) => {
            let (sources, normals, triangles) = with_file_normals(&positions, &normals, triangles, &corner_normals);
            let colors =
                if colors.is_empty() { Vec::new() } else { colors.iter().copied().chain(follow(&sources)).collect() };
            let mut positions = positions;
            positions.extend(sources.iter().map(|&v| positions[v as usize]).collect::<Vec<_>>());
            Mesh { name, positions, normals, triangles, colors, warnings, ..Mesh::blank() }
        }
        (None, Some(groups)) => {
            let (sources, triangles) = split_by_group(&positions, &triangles, &groups);
            let positions: Vec<Vec3> = sources.iter().map(|&v| positions[v as usize]).collect();
            let colors = follow(&sources);
            let normals = super::area_weighted_normals(&positions, &triangles);
            Mesh { name, positions, normals, triangles, colors, warnings, ..Mesh::blank() }
        }
        (None, None) => {
            let crease = options.crease_deg();
            let (positions, normals, triangles, sources) = super::normals::crease_normals_from(
                &positions,
                &triangles,
                crease,
                options.weighting,
                !colors.is_empty(),
            );
            let colors = follow(&sources);
            Mesh { name, positions, normals, triangles, colors, warnings, ..Mesh::blank() }
        }
    };
    mesh.positions.shrink_to_fit();
    mesh.validate().map_err(|e| mesh_error(path, None, e.to_string()))?;
    // The normals keep the triangles and their order, so each keeps its material.
    debug_assert!(materials.as_ref().is_none_or(|m| m.per_triangle.len() == mesh.triangles.len()));
    Ok((mesh, materials))
}

/// Parses OBJ text as [`parse_obj_with`] with the default options.
#[cfg(test)]
pub(crate) fn parse_obj(bytes: &[u8], path: &Path) -> Result<Mesh> {
    parse_obj_with(Source::Bytes(bytes), path, &LoadOptions::default())
}

/// A `\` at the end of a line continues it (the specification allows it). Line numbers stay
/// those of the file: a joined line's newlines follow it. `None` (no copy) for the files
/// without one, which is nearly all.
fn continued_lines_joined(bytes: &[u8]) -> Option<Vec<u8>> {
    if !bytes.contains(&b'\\') {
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
    Some(joined)
}

fn mesh_error(path: &Path, line: Option<usize>, message: impl Into<String>) -> Error {
    Error::Mesh { path: path.to_owned(), line, message: message.into() }
}

/// What a file holds, its indices resolved.
struct Parsed {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    /// A colour per vertex, when every `v` statement gives one; else empty.
    colors: Vec<Vec3>,
    /// Whether some `v` statements give colours and others not (the colours are dropped).
    partly_colored: bool,
    triangles: Vec<[u32; 3]>,
    /// Each triangle's corners' normal indices, when every corner of the file names one.
    corner_normals: Option<Vec<[u32; 3]>>,
    /// The `vt` coordinates, `v` flipped (row 0 of an image at `v = 0`).
    uvs: Vec<glam::Vec2>,
    /// Each triangle's corners' `vt` indices, when every corner of the file names one.
    corner_uvs: Option<Vec<[u32; 3]>>,
    /// Each triangle's smoothing group (0: none), when the file has `s` statements.
    groups: Option<Vec<u32>>,
    short_faces: usize,
    has_mtl: bool,
    /// Each triangle's material (an index into `material_names`, or [`NO_MATERIAL`]), when
    /// the file has `usemtl` statements.
    materials: Option<Vec<u32>>,
    /// The names `usemtl` gave, in the order the file first uses them.
    material_names: Vec<String>,
    /// The files `mtllib` names, in order.
    mtllibs: Vec<String>,
}

/// A triangle before any `usemtl`: the default material.
pub(crate) const NO_MATERIAL: u32 = u32::MAX - 1;

/// Bytes of text a parallel chunk takes (it ends at a line's end).
const CHUNK_BYTES: usize = 4 << 20;

/// A smoothing group not yet known: the chunk has not seen an `s` statement, so its faces
/// are in the group of the chunks before it.
const INHERITED: u32 = u32::MAX;

/// What the first pass counts in a chunk.
#[derive(Clone, Copy, Default)]
struct Counts {
    lines: usize,
    v: u64,
    vt: u64,
    vn: u64,
    s: u64,
    usemtl: u64,
}

impl Counts {
    /// Counts a statement of keyword `key`.
    fn add(&mut self, key: &[u8]) {
        match key {
            b"v" => self.v += 1,
            b"vt" => self.vt += 1,
            b"vn" => self.vn += 1,
            b"s" => self.s += 1,
            b"usemtl" => self.usemtl += 1,
            _ => {}
        }
    }
}

/// What the second pass makes of a chunk.
#[derive(Default)]
struct Chunk {
    triangles: Vec<[u32; 3]>,
    corner_normals: Vec<[u32; 3]>,
    /// Whether every corner so far named a normal.
    all_normals: bool,
    corner_uvs: Vec<[u32; 3]>,
    /// Whether every corner so far named a texture coordinate.
    all_uvs: bool,
    groups: Vec<u32>,
    /// The group in force at the chunk's end.
    last_group: u32,
    short_faces: usize,
    has_mtl: bool,
    /// Each triangle's material, an index into `names` (or [`INHERITED`]: the one in force
    /// where the chunk starts), when the file has `usemtl` statements.
    materials: Vec<u32>,
    /// The material names this chunk's `usemtl` statements gave, in order of first use.
    names: Vec<String>,
    /// The material in force at the chunk's end.
    last_material: u32,
    mtllibs: Vec<String>,
    /// The colours of its vertices written `v x y z r g b`, in order (complete only if all
    /// of its vertices were written so).
    colors: Vec<Vec3>,
    /// The largest index that referred ahead of its statement, per kind (v, vt, vn), with
    /// its line (in the chunk) and corner: valid only if the whole file has that many.
    ahead: [Option<(u64, usize, String)>; 3],
}

/// The file's chunks: ranges of whole lines.
fn chunks(bytes: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut from = 0;
    while from < bytes.len() {
        let mut to = (from + CHUNK_BYTES).min(bytes.len());
        if to < bytes.len() {
            to = bytes[to..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| to + i + 1);
        }
        out.push(from..to);
        from = to;
    }
    out
}

/// The lines of a chunk, `\r` and comments cut, with their numbers in the chunk (from 0).
fn lines(text: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut from = 0;
    // The next `#` at or after `from`, found again only once a line passes it: most lines
    // have none, and the chunk is not searched twice.
    let mut hash = None;
    let ends = memchr::memchr_iter(b'\n', text).chain(std::iter::once(text.len()));
    ends.enumerate().filter_map(move |(n, end)| {
        if from > text.len() {
            return None;
        }
        if hash.is_none_or(|h| h < from) {
            hash = Some(memchr::memchr(b'#', &text[from..]).map_or(text.len(), |i| from + i));
        }
        let line = &text[from..end.min(hash.unwrap_or(end))];
        from = end + 1;
        Some((n, line.trim_ascii()))
    })
}

/// The keyword of a line and the rest.
fn keyword(line: &[u8]) -> (&[u8], &[u8]) {
    match line.iter().position(u8::is_ascii_whitespace) {
        Some(i) => (&line[..i], line[i..].trim_ascii_start()),
        None => (line, &[]),
    }
}

fn words(rest: &[u8]) -> Words<'_> {
    Words(rest)
}

/// The words of a statement, split at ASCII whitespace (a plain loop: the faces' corners
/// are most of a big file).
struct Words<'a>(&'a [u8]);

impl<'a> Iterator for Words<'a> {
    type Item = &'a [u8];

    fn next(&mut self) -> Option<&'a [u8]> {
        let start = self.0.iter().position(|b| !b.is_ascii_whitespace())?;
        let rest = &self.0[start..];
        let end = rest.iter().position(u8::is_ascii_whitespace).unwrap_or(rest.len());
        self.0 = &rest[end..];
        Some(&rest[..end])
    }
}

/// The first pass over a chunk. It classifies lines with the same functions as the second,
/// which writes a vertex in the slot this pass counted for it.
fn count(text: &[u8]) -> Counts {
    let mut c = Counts::default();
    let mut from = 0;
    for end in memchr::memchr_iter(b'\n', text).chain(std::iter::once(text.len())) {
        let raw = &text[from..end];
        from = end + 1;
        c.lines += 1;
        // Nearly every line of a big file is told by its first bytes, with no search for a
        // comment and no trim: what `lines` would cut cannot change its keyword.
        let key: &[u8] = match raw {
            [b'v', b' ', ..] => b"v",
            [b'f', b' ', ..] => b"f",
            [b'v', b'n', b' ', ..] => b"vn",
            [b'v', b't', b' ', ..] => b"vt",
            _ => keyword(cut(raw)).0,
        };
        c.add(key);
    }
    // A chunk ends with its last line's newline: the empty "line" after it is not one.
    if text.last() == Some(&b'\n') {
        c.lines -= 1;
    }
    c
}

/// A line as [`lines`] gives it: its comment cut, its ends trimmed.
fn cut(line: &[u8]) -> &[u8] {
    memchr::memchr(b'#', line).map_or(line, |i| &line[..i]).trim_ascii()
}

/// Reads the statements phong draws; on the first line it cannot take, its number and
/// what was expected there.
fn read(mut source: Source<'_>, path: &Path, max_triangles: u64, textures: bool) -> Result<Parsed> {
    // The first pass: each window's chunks counted.
    let mut buf = Vec::new();
    let (mut counts, mut per_window) = (Vec::new(), Vec::new());
    source.for_windows(&mut buf, |text| {
        let ranges = chunks(text);
        counts.par_extend(ranges.par_iter().map(|r| count(&text[r.clone()])));
        per_window.push(ranges.len());
        Ok(())
    })?;
    // Each chunk's counts before it.
    let mut before = Vec::with_capacity(counts.len());
    let mut sum = Counts::default();
    for c in &counts {
        before.push(sum);
        sum = Counts {
            lines: sum.lines + c.lines,
            v: sum.v + c.v,
            vt: sum.vt + c.vt,
            vn: sum.vn + c.vn,
            s: sum.s + c.s,
            usemtl: sum.usemtl + c.usemtl,
        };
    }
    let total = sum;
    if total.v > u64::from(u32::MAX) || total.vn > u64::from(u32::MAX) || total.vt > u64::from(u32::MAX) {
        return Err(mesh_error(path, None, format!("{} vertices: more than phong can index", total.v)));
    }
    let mut positions = vec![Vec3::ZERO; total.v as usize];
    let mut normals = vec![Vec3::ZERO; total.vn as usize];
    // Texture coordinates only where a material could have a texture (a `usemtl`): a
    // 10M-triangle file would otherwise keep 12 bytes a triangle for nothing.
    let keep_uvs = textures && total.usemtl > 0;
    let mut uvs = vec![glam::Vec2::ZERO; if keep_uvs { total.vt as usize } else { 0 }];
    // Each chunk writes its own vertices, normals and texture coordinates.
    let mut slices = Vec::with_capacity(counts.len());
    let (mut rest_p, mut rest_n, mut rest_t) = (positions.as_mut_slice(), normals.as_mut_slice(), uvs.as_mut_slice());
    for c in &counts {
        let (p, tail_p) = rest_p.split_at_mut(c.v as usize);
        let (n, tail_n) = rest_n.split_at_mut(c.vn as usize);
        let (t, tail_t) = rest_t.split_at_mut(if keep_uvs { c.vt as usize } else { 0 });
        slices.push((p, n, keep_uvs.then_some(t)));
        (rest_p, rest_n, rest_t) = (tail_p, tail_n, tail_t);
    }
    let triangles_so_far = AtomicU64::new(0);
    // The second pass: each window's chunks parsed into their slices, in parallel.
    let mut parts = Vec::with_capacity(counts.len());
    let (mut slices, mut window) = (slices.into_iter(), 0usize);
    source.for_windows(&mut buf, |text| {
        let ranges = chunks(text);
        if per_window.get(window) != Some(&ranges.len()) {
            return Err(changed(path));
        }
        window += 1;
        let first = parts.len();
        let chunks: Vec<std::result::Result<Chunk, (usize, String)>> = ranges
            .par_iter()
            .zip(slices.by_ref().take(ranges.len()).collect::<Vec<_>>())
            .zip(&before[first..first + ranges.len()])
            .map(|((range, (p, n, t)), at)| {
                parse_chunk(&text[range.clone()], (p, n, t), at, &total, &triangles_so_far, max_triangles)
                    .map_err(|(line, m)| (at.lines + line + 1, m))
            })
            .collect();
        for chunk in chunks {
            match chunk {
                Ok(c) => parts.push(c),
                Err((_, m)) if m.starts_with(BUDGET) => {
                    let n = triangles_so_far.load(Ordering::Relaxed);
                    return Err(mesh_error(
                        path,
                        None,
                        format!("over {n} triangles, over the triangle budget of {max_triangles} (raise it with --max-triangles)"),
                    ));
                }
                Err((_, m)) if m == CHANGED => return Err(changed(path)),
                Err((line, m)) => return Err(mesh_error(path, Some(line), m)),
            }
        }
        Ok(())
    })?;
    if parts.len() != counts.len() {
        return Err(changed(path));
    }
    drop(buf);
    // An index that referred ahead is an error only if the file never defined it.
    for (c, at) in parts.iter().zip(&before) {
        for (k, (defined, what)) in
            [(total.v, "vertex"), (total.vt, "texture coordinate"), (total.vn, "normal")].into_iter().enumerate()
        {
            if let Some((i, line, corner)) = &c.ahead[k] {
                if *i > defined {
                    return Err(mesh_error(
                        path,
                        Some(at.lines + line + 1),
                        format!("'{corner}': {what} {i} does not exist; the file defines {defined}"),
                    ));
                }
            }
        }
    }
    let all_normals = total.vn > 0 && parts.iter().all(|c| c.all_normals);
    let all_uvs = total.vt > 0 && parts.iter().all(|c| c.all_uvs);
    // Colours only if every vertex of the file has one.
    let colored: usize = parts.iter().map(|c| c.colors.len()).sum();
    let colors: Vec<Vec3> = if colored as u64 == total.v && colored > 0 {
        parts.iter_mut().flat_map(|c| std::mem::take(&mut c.colors)).collect()
    } else {
        Vec::new()
    };
    let has_groups = total.s > 0;
    let n: usize = parts.iter().map(|c| c.triangles.len()).sum();
    let mut triangles = Vec::with_capacity(n);
    let mut corner_normals = Vec::with_capacity(if all_normals { n } else { 0 });
    let mut corner_uvs = Vec::with_capacity(if all_uvs { n } else { 0 });
    let mut groups = Vec::with_capacity(if has_groups { n } else { 0 });
    let (mut short_faces, mut has_mtl, mut group) = (0, false, 0);
    let has_materials = total.usemtl > 0;
    let mut materials = Vec::with_capacity(if has_materials { n } else { 0 });
    let (mut material_names, mut mtllibs): (Vec<String>, Vec<String>) = (Vec::new(), Vec::new());
    let mut known: HashMap<String, u32> = HashMap::new();
    let mut material = NO_MATERIAL;
    for c in parts {
        if has_materials {
            // The chunk's names to the file's, first use first.
            let global: Vec<u32> = c
                .names
                .iter()
                .map(|name| {
                    *known.entry(name.clone()).or_insert_with(|| {
                        material_names.push(name.clone());
                        (material_names.len() - 1) as u32
                    })
                })
                .collect();
            let resolve = |m: u32| if m == INHERITED { material } else { global[m as usize] };
            materials.extend(c.materials.iter().map(|&m| resolve(m)));
            material = resolve(c.last_material);
        }
        mtllibs.extend(c.mtllibs.iter().cloned());
        triangles.extend_from_slice(&c.triangles);
        if all_normals {
            corner_normals.extend_from_slice(&c.corner_normals);
        }
        if all_uvs {
            corner_uvs.extend_from_slice(&c.corner_uvs);
        }
        if has_groups {
            groups.extend(c.groups.iter().map(|&g| if g == INHERITED { group } else { g }));
            if c.last_group != INHERITED {
                group = c.last_group;
            }
        }
        short_faces += c.short_faces;
        has_mtl |= c.has_mtl;
    }
    Ok(Parsed {
        positions,
        normals,
        colors,
        partly_colored: colored > 0 && (colored as u64) < total.v,
        triangles,
        corner_normals: all_normals.then_some(corner_normals),
        uvs: if all_uvs { uvs } else { Vec::new() },
        corner_uvs: all_uvs.then_some(corner_uvs),
        groups: has_groups.then_some(groups),
        short_faces,
        has_mtl,
        materials: has_materials.then_some(materials),
        material_names,
        mtllibs,
    })
}

/// How a chunk says the file went over the triangle budget (the count is the file's).
const BUDGET: &str = "over the triangle budget";

/// How a chunk says its text is not what the first pass counted (the file changed between
/// the passes).
const CHANGED: &str = "changed while it was read";

/// The error for a file whose text changed between the two passes.
fn changed(path: &Path) -> Error {
    mesh_error(path, None, "the file changed while it was read; read it again once it is written")
}

/// Parses one chunk: its vertices and normals into `positions` and `normals`, its faces
/// fanned into triangles with indices resolved (`at` counts what came before it).
fn parse_chunk(
    text: &[u8],
    (positions, normals, mut uvs): (&mut [Vec3], &mut [Vec3], Option<&mut [glam::Vec2]>),
    at: &Counts,
    total: &Counts,
    triangles_so_far: &AtomicU64,
    max_triangles: u64,
) -> std::result::Result<Chunk, (usize, String)> {
    let all_uvs = uvs.is_some();
    let mut c =
        Chunk { all_normals: true, all_uvs, last_group: INHERITED, last_material: INHERITED, ..Chunk::default() };
    let (mut v, mut vt, mut vn) = (0usize, 0u64, 0usize);
    let mut corners: Vec<(u32, u32, u32)> = Vec::new();
    let mut counted = 0usize;
    let mut names: HashMap<String, u32> = HashMap::new();
    for (line, text) in lines(text) {
        let (key, rest) = keyword(text);
        match key {
            b"" => {}
            b"v" => {
                // A slot the first pass counted; none if the file changed since.
                let slot = positions.get_mut(v).ok_or_else(|| (line, CHANGED.to_owned()))?;
                let (p, more) = xyz(key, rest, "a vertex position").map_err(|m| (line, m))?;
                *slot = p;
                if let Some(color) = more.and_then(vertex_color) {
                    c.colors.push(color);
                }
                v += 1;
            }
            b"vn" => {
                let slot = normals.get_mut(vn).ok_or_else(|| (line, CHANGED.to_owned()))?;
                *slot = xyz(key, rest, "a normal").map_err(|m| (line, m))?.0;
                vn += 1;
            }
            b"vt" => {
                // `vt u [v [w]]`; a coordinate that is not a number reads as 0 (textures are
                // a tint: a bad one should not refuse the mesh).
                if let Some(uvs) = uvs.as_deref_mut() {
                    let mut w = words(rest).map(|w| decimal(w).filter(|x| x.is_finite()).unwrap_or(0.0));
                    let (u, t) = (w.next().unwrap_or(0.0), w.next().unwrap_or(0.0));
                    let slot = uvs.get_mut(vt as usize).ok_or_else(|| (line, CHANGED.to_owned()))?;
                    *slot = glam::Vec2::new(u, 1.0 - t);
                }
                vt += 1;
            }
            b"f" => {
                corners.clear();
                let known = [at.v + v as u64, at.vt + vt, at.vn + vn as u64];
                if !(plain_face(rest, known, &mut corners) && corners.len() as u64 <= max_triangles + 2) {
                    corners.clear();
                    for corner in words(rest) {
                        if corners.len() as u64 > max_triangles + 2 {
                            return Err((line, BUDGET.into()));
                        }
                        corners.push(self::corner(corner, known, total, line, &mut c.ahead).map_err(|m| (line, m))?);
                    }
                }
                if corners.len() < 3 {
                    c.short_faces += 1;
                    continue;
                }
                if c.all_normals && corners.iter().any(|&(_, n, _)| n == NONE) {
                    // Normals are the file's only if every corner has one: stop keeping them.
                    c.all_normals = false;
                    c.corner_normals = Vec::new();
                }
                if c.all_uvs && corners.iter().any(|&(_, _, t)| t == NONE) {
                    c.all_uvs = false;
                    c.corner_uvs = Vec::new();
                }
                for k in 1..corners.len() - 1 {
                    let (a, b, d) = (corners[0], corners[k], corners[k + 1]);
                    c.triangles.push([a.0, b.0, d.0]);
                    if c.all_normals {
                        c.corner_normals.push([a.1, b.1, d.1]);
                    }
                    if c.all_uvs {
                        c.corner_uvs.push([a.2, b.2, d.2]);
                    }
                    if total.s > 0 {
                        c.groups.push(c.last_group);
                    }
                    if total.usemtl > 0 {
                        c.materials.push(c.last_material);
                    }
                }
                // The budget is the file's: chunks add what they made every so often.
                if c.triangles.len() - counted >= 1 << 12 {
                    let all = triangles_so_far.fetch_add((c.triangles.len() - counted) as u64, Ordering::Relaxed);
                    counted = c.triangles.len();
                    if all + counted as u64 > max_triangles {
                        return Err((line, BUDGET.into()));
                    }
                }
            }
            b"s" => {
                let w = words(rest).next().unwrap_or(b"off");
                c.last_group =
                    std::str::from_utf8(w).ok().and_then(|w| w.parse::<u32>().ok()).unwrap_or(0).min(INHERITED - 1);
            }
            b"mtllib" => {
                c.has_mtl = true;
                let text =
                    std::str::from_utf8(rest).map_err(|_| (line, "mtllib: the file name is not UTF-8".to_owned()))?;
                c.mtllibs.extend(text.split_whitespace().map(str::to_owned));
            }
            b"usemtl" => {
                let name =
                    std::str::from_utf8(rest).map_err(|_| (line, "usemtl: the name is not UTF-8".to_owned()))?.trim();
                c.last_material = *names.entry(name.to_owned()).or_insert_with(|| {
                    c.names.push(name.to_owned());
                    (c.names.len() - 1) as u32
                });
            }
            _ if std::str::from_utf8(key).is_err() => {
                return Err((line, "is not UTF-8 text; expected an OBJ statement".into()));
            }
            _ => {}
        }
    }
    let all = triangles_so_far.fetch_add((c.triangles.len() - counted) as u64, Ordering::Relaxed);
    if all + (c.triangles.len() - counted) as u64 > max_triangles {
        return Err((0, BUDGET.into()));
    }
    if v != positions.len() || vn != normals.len() || uvs.is_some_and(|t| vt as usize != t.len()) {
        return Err((0, CHANGED.into()));
    }
    Ok(c)
}

/// A corner without a normal.
const NONE: u32 = u32::MAX;

/// The colour of a vertex written `v x y z r g b` (the extension MeshLab and scanners
/// write), each channel clamped to [0, 1], from the words after `x y z`; none for `v x y z`
/// and `v x y z w`.
fn vertex_color(after_xyz: &[u8]) -> Option<Vec3> {
    let mut words = words(after_xyz);
    let mut rgb = [0.0f32; 3];
    for slot in &mut rgb {
        let w = words.next()?;
        let x = decimal(w).or_else(|| std::str::from_utf8(w).ok().and_then(|w| w.parse::<f32>().ok()))?;
        *slot = if x.is_finite() { x.clamp(0.0, 1.0) } else { 0.0 };
    }
    words.next().is_none().then_some(Vec3::from_array(rgb))
}

/// The three numbers of a `v` or `vn` statement, and what follows them if anything does (a
/// `v` may add a weight or a colour).
fn xyz<'a>(key: &[u8], rest: &'a [u8], what: &str) -> std::result::Result<(Vec3, Option<&'a [u8]>), String> {
    let mut out = [0.0f32; 3];
    let mut rest = rest;
    for (k, slot) in out.iter_mut().enumerate() {
        let w = match rest.iter().position(u8::is_ascii_whitespace) {
            Some(end) => {
                let w = &rest[..end];
                rest = rest[end..].trim_ascii_start();
                w
            }
            None => std::mem::take(&mut rest),
        };
        if w.is_empty() {
            let key = String::from_utf8_lossy(key);
            return Err(format!("'{key}' has {k} numbers; expected {what} x y z"));
        }
        let shown = || crate::error::quoted(&String::from_utf8_lossy(w));
        match decimal(w).or_else(|| std::str::from_utf8(w).ok().and_then(|w| w.parse::<f32>().ok())) {
            Some(x) if x.is_finite() => *slot = x,
            Some(_) => return Err(format!("{} is not a finite number; expected {what} x y z", shown())),
            None => return Err(format!("{} is not a number; expected {what} x y z", shown())),
        }
    }
    Ok((Vec3::from_array(out), (!rest.is_empty()).then_some(rest)))
}

/// A plain decimal (`-0.25`, `1e-3`) as the nearest `f32`, by the exact fast path:
/// `m * 10^e` is one correctly rounded `f64` operation when `m < 2^53` and `|e| <= 22`,
/// and rounding that `f64` to `f32` is the correct rounding of the decimal unless the `f64`
/// lies exactly halfway between two `f32`s. `None` for anything else (the standard parser
/// takes those: more digits, `inf`, `nan`, halfway cases), and for numbers it would refuse.
fn decimal(w: &[u8]) -> Option<f32> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19,
        1e20, 1e21, 1e22,
    ];
    let (negative, mut rest) = match w {
        [b'-', r @ ..] => (true, r),
        [b'+', r @ ..] => (false, r),
        _ => (false, w),
    };
    let (mut m, mut digits, mut scale) = (0u64, 0u32, 0i32);
    let mut any = false;
    while let [d @ b'0'..=b'9', r @ ..] = rest {
        if m != 0 || *d != b'0' {
            digits = digits.saturating_add(1);
        }
        m = m.wrapping_mul(10).wrapping_add(u64::from(d - b'0'));
        (rest, any) = (r, true);
    }
    if let [b'.', r @ ..] = rest {
        rest = r;
        while let [d @ b'0'..=b'9', r @ ..] = rest {
            if m != 0 || *d != b'0' {
                digits = digits.saturating_add(1);
            }
            m = m.wrapping_mul(10).wrapping_add(u64::from(d - b'0'));
            (rest, any, scale) = (r, true, scale.saturating_sub(1));
        }
    }
    if !any || digits > 15 {
        return None;
    }
    if let [b'e' | b'E', r @ ..] = rest {
        let (sign, mut r) = match r {
            [b'-', t @ ..] => (-1, t),
            [b'+', t @ ..] => (1, t),
            _ => (1, r),
        };
        let mut e = 0i32;
        let mut any = false;
        while let [d @ b'0'..=b'9', t @ ..] = r {
            e = (e * 10 + i32::from(d - b'0')).min(1000);
            (r, any) = (t, true);
        }
        if !any {
            return None;
        }
        (rest, scale) = (r, scale.saturating_add(sign * e));
    }
    if !rest.is_empty() || scale.unsigned_abs() > 22 {
        return None;
    }
    let x = if scale >= 0 { m as f64 * POW10[scale as usize] } else { m as f64 / POW10[(-scale) as usize] };
    if x.to_bits() & 0x1FFF_FFFF == 0x1000_0000 {
        return None;
    }
    let x = x as f32;
    Some(if negative { -x } else { x })
}

/// The corners of a face whose corners are all plain `v`, `v/vt`, `v//vn` or `v/vt/vn`,
/// unsigned and already defined (`known` counts what came before), as [`corner`] reads them,
/// in one pass over the bytes: nearly every face of a big file, and most of its time. `false`
/// for anything else, which [`corner`] reads (and names, if it is wrong).
fn plain_face(rest: &[u8], known: [u64; 3], corners: &mut Vec<(u32, u32, u32)>) -> bool {
    let (n, mut i) = (rest.len(), 0);
    loop {
        while i < n && rest[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == n {
            return true;
        }
        let mut resolved = [NONE; 3];
        for (k, slot) in resolved.iter_mut().enumerate() {
            if k > 0 {
                if i < n && rest[i] == b'/' {
                    i += 1;
                } else {
                    break;
                }
            }
            let (start, mut value) = (i, 0u64);
            while i < n && rest[i].is_ascii_digit() {
                value = value.wrapping_mul(10).wrapping_add(u64::from(rest[i] - b'0'));
                i += 1;
            }
            match i - start {
                // An empty texture coordinate or normal field: none.
                0 if k > 0 => continue,
                1..=18 if value >= 1 && value <= known[k] => *slot = (value - 1) as u32,
                _ => return false,
            }
        }
        if i < n && !rest[i].is_ascii_whitespace() {
            return false;
        }
        corners.push((resolved[0], resolved[2], resolved[1]));
    }
}

/// One face corner, `v`, `v/vt`, `v//vn` or `v/vt/vn`: its position, normal and texture
/// coordinate (or [`NONE`]) as indices from 0 into the file's. `known` counts what came
/// before it.
fn corner(
    corner: &[u8],
    known: [u64; 3],
    total: &Counts,
    line: usize,
    ahead: &mut [Option<(u64, usize, String)>; 3],
) -> std::result::Result<(u32, u32, u32), String> {
    let shown = || String::from_utf8_lossy(corner).chars().take(40).collect::<String>();
    let not_a_corner = || format!("'{}' is not a face corner; expected v, v/vt, v//vn or v/vt/vn", shown());
    let mut fields = corner.split(|&b| b == b'/');
    let mut resolved = [NONE; 3];
    let defined = [total.v, total.vt, total.vn];
    for (k, what) in ["vertex", "texture coordinate", "normal"].into_iter().enumerate() {
        let field = match fields.next() {
            Some(f) if !f.is_empty() => f,
            Some(_) if k > 0 => continue,
            None if k > 0 => break,
            _ => return Err(not_a_corner()),
        };
        let i = integer(field).ok_or_else(not_a_corner)?;
        let index = match i {
            0 => return Err(format!("'{}': {what} index 0; OBJ indices start at 1 (or -1 from the end)", shown())),
            i if i < 0 => {
                let back = i.unsigned_abs();
                if back > known[k] {
                    return Err(format!("'{}': {what} {i} does not exist; {} defined so far", shown(), known[k]));
                }
                known[k] - back
            }
            i => {
                let i = i as u64;
                if i > known[k] {
                    if i > defined[k] {
                        return Err(format!("'{}': {what} {i} does not exist; {} defined so far", shown(), known[k]));
                    }
                    if ahead[k].as_ref().is_none_or(|(j, _, _)| i > *j) {
                        ahead[k] = Some((i, line, shown()));
                    }
                }
                i - 1
            }
        };
        resolved[k] = index as u32;
    }
    if fields.next().is_some() {
        return Err(not_a_corner());
    }
    Ok((resolved[0], resolved[2], resolved[1]))
}

/// A decimal integer with an optional sign; `None` for anything else or one past `i64`.
fn integer(field: &[u8]) -> Option<i64> {
    let (negative, digits) = match field {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, field),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut n = 0i64;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        n = n * 10 + i64::from(d - b'0');
    }
    Some(if negative { -n } else { n })
}

/// One output vertex per distinct (position, normal) pair of the corners. Most files pair
/// each position with one normal: those keep their positions as they are, and only the
/// corners that pair a position with a second normal make new vertices, after them: returned
/// as the positions they copy (indices), with every vertex's normal and the triangles.
fn with_file_normals(
    positions: &[Vec3],
    normals: &[Vec3],
    mut triangles: Vec<[u32; 3]>,
    corner_normals: &[[u32; 3]],
) -> (Vec<u32>, Vec<Vec3>, Vec<[u32; 3]>) {
    let mut normal_of = vec![NONE; positions.len()];
    let mut out_pos: Vec<u32> = Vec::new();
    let mut extra: HashMap<(u32, u32), u32> = HashMap::new();
    let mut out_nrm_index: Vec<u32> = Vec::new();
    for (t, n) in triangles.iter_mut().zip(corner_normals) {
        for (p, &n) in t.iter_mut().zip(n) {
            let first = &mut normal_of[*p as usize];
            if *first == NONE {
                *first = n;
            } else if *first != n {
                let next = (positions.len() + out_pos.len()) as u32;
                let v = *extra.entry((*p, n)).or_insert_with(|| {
                    out_pos.push(*p);
                    out_nrm_index.push(n);
                    next
                });
                *p = v;
            }
        }
    }
    // A position no corner uses keeps a normal of its own (it is never drawn).
    let normal = |n: u32| if n == NONE { Vec3::Z } else { normals[n as usize] };
    let out_nrm = normal_of.iter().chain(&out_nrm_index).map(|&n| normal(n)).collect();
    (out_pos, out_nrm, triangles)
}

/// A vertex per (position, smoothing group) for the faces of a group, and one per corner
/// for faces in none (group 0: faceted), so that area-weighted normals smooth exactly
/// within each group: returned as the positions each vertex copies (indices), and the
/// triangles.
fn split_by_group(positions: &[Vec3], triangles: &[[u32; 3]], groups: &[u32]) -> (Vec<u32>, Vec<[u32; 3]>) {
    let mut out_pos = Vec::with_capacity(positions.len());
    let mut index: HashMap<(u32, u32), u32> = HashMap::new();
    let out_tri = triangles
        .iter()
        .zip(groups)
        .map(|(t, &g)| {
            t.map(|p| {
                let mut make = || {
                    out_pos.push(p);
                    (out_pos.len() - 1) as u32
                };
                if g == 0 {
                    make()
                } else {
                    *index.entry((p, g)).or_insert_with(make)
                }
            })
        })
        .collect();
    (out_pos, out_tri)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh> {
        parse_obj(text.as_bytes(), Path::new("t.obj"))
    }

    fn parse_wild(text: &str) -> Result<Mesh> {
        parse_obj_with(Source::Bytes(text.as_bytes()), Path::new("t.obj"), &LoadOptions::default())
    }

    /// The one-pass face reader reads what the corner-by-corner reader reads, and hands it
    /// everything else: random faces of plain and odd corners (signs, zeros, indices ahead,
    /// extra fields, letters, overlong numbers, tabs).
    #[test]
    fn plain_faces_read_as_corner_by_corner() {
        let tokens = [
            "1",
            "2",
            "3",
            "4",
            "5",
            "12",
            "0",
            "-1",
            "+2",
            "/",
            "//",
            " ",
            " ",
            "\t",
            "9",
            "a",
            "1234567890123456789012",
            "007",
            "3/",
        ];
        let known = [5u64, 3, 4];
        let total = Counts { v: 10, vt: 10, vn: 10, ..Counts::default() };
        let mut next = crate::xorshift(0x9e37_79b9_7f4a_7c15);
        let (mut plain, mut handed) = (0, 0);
        for _ in 0..20_000 {
            let mut face = String::new();
            for _ in 0..1 + next() % 12 {
                face += tokens[(next() % tokens.len() as u64) as usize];
            }
            let face = face.replace("\\t", "\t");
            let mut fast = Vec::new();
            let mut ahead = [None, None, None];
            let slow: std::result::Result<Vec<_>, String> =
                words(face.as_bytes()).map(|w| corner(w, known, &total, 0, &mut ahead)).collect();
            if plain_face(face.as_bytes(), known, &mut fast) {
                plain += 1;
                assert_eq!(Ok(fast), slow, "{face:?}");
                assert!(ahead.iter().all(Option::is_none), "{face:?}");
            } else {
                handed += 1;
                // Handed on: something the full reader refuses, or reads with a sign, a zero,
                // an index ahead or an overlong number.
                let odd = ["-", "+", "a", "123456789012345678901"].iter().any(|t| face.contains(t));
                assert!(slow.is_err() || odd || ahead.iter().any(Option::is_some), "{face:?}");
            }
        }
        assert!(plain > 1000 && handed > 1000, "{plain} plain, {handed} handed on");
        let mut c = Vec::new();
        assert!(plain_face(b"1//4 2//4\t3//1 ", known, &mut c));
        assert_eq!(c, vec![(0, 3, NONE), (1, 3, NONE), (2, 0, NONE)]);
    }

    /// The counting pass counts what the parse reads: random lines of statements, comments,
    /// blanks, tabs and carriage returns, counted both ways.
    #[test]
    fn the_first_pass_counts_as_the_parse_classifies() {
        let tokens =
            ["v", "vn", "vt", "f", "s", "usemtl", "#", " ", " ", "\t", "\r", "1", "x", "\n", "\n", "vp", "mtllib"];
        let mut next = crate::xorshift(0x5851_f42d_4c95_7f2d);
        for round in 0..5000 {
            let text: String = (0..next() % 40).map(|_| tokens[(next() % tokens.len() as u64) as usize]).collect();
            let text = text.as_bytes();
            let mut want = Counts::default();
            for (_, line) in lines(text) {
                want.lines += 1;
                want.add(keyword(line).0);
            }
            want.lines -= usize::from(text.last() == Some(&b'\n'));
            let got = count(text);
            let fields = |c: &Counts| (c.lines, c.v, c.vt, c.vn, c.s, c.usemtl);
            assert_eq!(fields(&got), fields(&want), "round {round}: {:?}", String::from_utf8_lossy(text));
        }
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
    fn only_short_faces_is_an_empty_mesh_that_says_so() {
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").unwrap_err().to_string();
        assert!(e.contains("1 faces all have fewer than 3 corners"), "{e}");
    }

    #[test]
    fn no_faces_is_an_empty_mesh() {
        assert!(matches!(parse("v 0 0 0\n"), Err(Error::EmptyMesh { .. })));
        assert!(matches!(parse(""), Err(Error::EmptyMesh { .. })));
    }

    /// The unit cube's corners and faces (counter-clockwise from outside), with a
    /// statement before each face.
    fn cube(before_face: impl Fn(usize) -> &'static str) -> String {
        let mut t = String::new();
        for i in 0..8 {
            t += &format!("v {} {} {}\n", i & 1, (i >> 1) & 1, (i >> 2) & 1);
        }
        let faces = [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]];
        for (k, f) in faces.iter().enumerate() {
            t += before_face(k);
            t += &format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]);
        }
        t
    }

    /// Smoothing groups decide where the normals are shared: `s off` facets every face,
    /// one group smooths the whole cube, and a face in a group of its own keeps its edges.
    #[test]
    fn smoothing_groups_are_honoured() {
        let flat = parse(&cube(|k| if k == 0 { "s off\n" } else { "" })).unwrap();
        assert_eq!(flat.positions.len(), 36, "a vertex per corner");
        let smooth = parse(&cube(|k| if k == 0 { "s 1\n" } else { "" })).unwrap();
        assert_eq!(smooth.positions.len(), 8);
        for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
            // Each corner's normal points away from the cube's centre, near the diagonal
            // (area weighting counts a face once or twice, as its quad was split).
            let d = (*p - Vec3::splat(0.5)).normalize();
            assert!(n.dot(d) > 0.9 && (*n * d).cmpgt(Vec3::ZERO).all(), "{p} {n}");
        }
        let mixed = parse(&cube(|k| match k {
            0 => "s 1\n",
            5 => "s 2\n",
            _ => "",
        }))
        .unwrap();
        // The last face (x = 1) has its own four vertices, with the face's normal.
        assert_eq!(mixed.positions.len(), 12);
        let last = mixed.triangles.last().unwrap();
        assert!(last.iter().all(|&i| mixed.normals[i as usize] == Vec3::X), "{:?}", mixed.normals);
    }

    /// Without smoothing groups or normals, the crease angle keeps the cube's edges.
    #[test]
    fn a_cube_without_normals_keeps_its_edges() {
        let m = parse(&cube(|_| "")).unwrap();
        assert_eq!(m.positions.len(), 24, "each corner splits into its three faces' normals");
        let smooth = parse_obj_with(
            Source::Bytes(cube(|_| "").as_bytes()),
            Path::new("t.obj"),
            &LoadOptions { crease_deg: Some(180.0), ..LoadOptions::default() },
        )
        .unwrap();
        assert_eq!(smooth.positions.len(), 8, "--crease 180 is the plain area weighting");
    }

    /// A file of many chunks: relative indices and line numbers mean what they mean in the
    /// whole file, whichever chunk they fall in.
    #[test]
    fn usemtl_holds_across_chunks_and_names_are_shared() {
        // Chunks of 4 MB: "a" for the first third, "b" after, "a" again near the end; a
        // chunk with no usemtl of its own inherits the one in force.
        let mut t = String::from("mtllib x.mtl\nf 1 2 3\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
        let n = 3 * CHUNK_BYTES / 12;
        let mut want = vec![NO_MATERIAL];
        for i in 0..n {
            if i == n / 3 {
                t += "usemtl b\n";
            }
            if i == n - 10 {
                t += "usemtl a\n";
            }
            t += "f 1 2 3\n";
            want.push(if i >= n - 10 || i < n / 3 { 0 } else { 1 });
        }
        let (_, m) =
            parse_obj_parts(Source::Bytes(t.as_bytes()), Path::new("t.obj"), &LoadOptions::default(), false).unwrap();
        let m = m.unwrap();
        assert_eq!(
            (m.names.as_slice(), m.mtllibs.as_slice()),
            (&["a".to_owned(), "b".to_owned()][..], &["x.mtl".to_owned()][..])
        );
        assert!(m.per_triangle == want, "materials differ from the file's");
    }

    #[test]
    fn chunks_agree_with_the_whole_file() {
        let mut t = String::from("v 0 0 0\n");
        let n = 3 * CHUNK_BYTES / 40;
        for i in 0..n {
            t += &format!("v {i} 1 0\nv {i} 0 1\nf -3 -2 -1\n");
        }
        let m = parse(&t).unwrap();
        assert_eq!(m.triangles.len(), n);
        // Triangle i is the first vertex with the two before it (the first vertex, then
        // two per triangle).
        for (i, tr) in m.triangles.iter().enumerate().step_by(997) {
            let p = tr.map(|k| m.positions[k as usize]);
            assert_eq!(p[1], Vec3::new(i as f32, 1.0, 0.0), "{i}");
            assert!(p[0] == Vec3::ZERO || i > 0);
        }
        let lines = t.lines().count();
        t += "f 1 2 999999999\n";
        match parse(&t) {
            Err(Error::Mesh { line: Some(l), message, .. }) => {
                assert_eq!(l, lines + 1, "{message}");
                assert!(message.contains("does not exist"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }

    /// A file read a window at a time is the file read whole, whatever the window: windows
    /// of one byte upwards cut every line, a continued line (`\\`, also before CRLF), a
    /// line far longer than the window, and chunks several to a window; and an error names
    /// the same line.
    #[test]
    fn a_file_read_by_windows_is_the_file_read_whole() {
        let mut t = format!("# {}\nmtllib a.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\r\nv 0 1 0 0 0 1\n", "x".repeat(300));
        t += "vn 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl red\ns 1\nf 1/1/1 2/2/1 \\\r\n 3/3/1\n";
        for i in 0..200 {
            t += &format!(
                "v {i} 2 0 0.5 0.5 0.5\nv {i} 3 1 1 1 1\nusemtl m{}\ns {}\nf -2/1/1 -1/2/1 1/3/1\n",
                i % 3,
                i % 2
            );
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("w.obj");
        let options = LoadOptions::default();
        let read = |source: Source<'_>| {
            let (m, materials) = parse_obj_parts(source, &path, &options, true).unwrap();
            let materials = materials.map(|m| (m.per_triangle, m.names, m.mtllibs, m.uvs, m.corner_uvs));
            (m, materials)
        };
        let whole = read(Source::Bytes(t.as_bytes()));
        assert_eq!(whole.0.triangles().len(), 201);
        std::fs::write(&path, &t).unwrap();
        for window in [1, 2, 3, 7, 64, 1000, 1 << 20] {
            let input = crate::input::InputFile::open(&path, u64::MAX).unwrap();
            assert!(read(Source::File(input, window)) == whole, "window {window}");
        }
        // A bad line, after the long one and the continued one: the same message.
        t += "f 1 2 x\n";
        let want = parse_obj_parts(Source::Bytes(t.as_bytes()), &path, &options, true).unwrap_err().to_string();
        assert!(want.contains(&format!(":{}:", t.lines().count())), "{want}");
        std::fs::write(&path, &t).unwrap();
        for window in [1, 5, 100] {
            let input = crate::input::InputFile::open(&path, u64::MAX).unwrap();
            let e = parse_obj_parts(Source::File(input, window), &path, &options, true).unwrap_err().to_string();
            assert_eq!(e, want, "window {window}");
        }
    }

    /// A file whose statements change between the two passes (written to while it is read)
    /// is an error that says so, never a write past what the first pass counted.
    #[test]
    fn a_file_that_changes_while_read_is_an_error() {
        let first = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        for second in
            [&b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n"[..], b"v 0 0 0\nv 1 0 0\nf 1 2 2\n", b"vn 0 0 1\n"]
        {
            let source = Source::Changing([first, second], 0);
            let e = parse_obj_parts(source, Path::new("c.obj"), &LoadOptions::default(), false).unwrap_err();
            assert!(e.to_string().contains("changed while it was read"), "{e}");
        }
        let same = Source::Changing([first, first], 0);
        assert!(parse_obj_parts(same, Path::new("c.obj"), &LoadOptions::default(), false).is_ok());
    }

    /// An index that refers ahead is read when the file defines it later, and an error that
    /// names its line when it never does.
    #[test]
    fn indices_may_refer_ahead_but_not_past_the_end() {
        let m = parse("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(m.triangles.len(), 1);
        match parse("v 0 0 0\nv 1 0 0\nf 1 2 3\nf 1 2 4\nv 0 1 0\n") {
            Err(Error::Mesh { line: Some(4), message, .. }) => assert!(message.contains("vertex 4"), "{message}"),
            other => panic!("{other:?}"),
        }
    }

    /// The fast decimal path gives the standard parser's `f32` for the numbers files have.
    #[test]
    fn decimals_read_as_the_standard_parser_reads_them() {
        let mut x = 0x1234_5678u32;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let f = f32::from_bits(x);
            if !f.is_finite() {
                continue;
            }
            for text in [format!("{f}"), format!("{f:e}"), format!("{:.6}", f), format!("{:.3}", f64::from(f) * 1e-3)] {
                assert_eq!(
                    decimal(text.as_bytes()).map(f32::to_bits).unwrap_or(text.parse::<f32>().unwrap().to_bits()),
                    text.parse::<f32>().unwrap().to_bits(),
                    "{text}"
                );
            }
        }
        for bad in ["", "-", ".", "1e", "1.2.3", "0x10", "1,5", "--1"] {
            assert_eq!(decimal(bad.as_bytes()), None, "{bad}");
        }
    }
}
