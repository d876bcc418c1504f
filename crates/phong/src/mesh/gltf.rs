//! glTF 2.0, `.gltf` (JSON, with buffers in data URIs or files beside it) and `.glb`
//! (binary), read by the `gltf` crate: every triangle primitive of every mesh in the default
//! scene, placed by its nodes' transforms, in one mesh. Primitives without normals get
//! crease-angle normals; lines and points are skipped with a warning; materials and textures
//! are not read (phong's materials are the lecture's).

use super::{crease_normals, LoadOptions, Mesh};
use crate::error::{Error, Result};
use base64::Engine;
use glam::{Mat3, Mat4, Vec3};
use std::path::Path;

/// Whether `bytes` are glTF: the GLB magic, or JSON with an `asset` object.
pub(crate) fn is_gltf(bytes: &[u8]) -> bool {
    bytes.starts_with(b"glTF") || {
        let head = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]);
        head.trim_start().starts_with('{') && head.contains("\"asset\"")
    }
}

pub(crate) fn parse_gltf(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    let unchecked =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| bad(format!("not a readable glTF file: {e}")))?;
    // gltf-json 1.4's validation indexes the accessors with POSITION's index before checking
    // it (a panic on a file whose POSITION names a missing accessor): check that first.
    let root = unchecked.document.as_json();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for prim in &mesh.primitives {
            if let Some(i) = prim.attributes.values().map(|a| a.value()).find(|&i| i >= root.accessors.len()) {
                return Err(bad(format!("not a readable glTF file: mesh {m} uses accessor {i}, which does not exist")));
            }
        }
    }
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| bad(format!("not a readable glTF file: {e}")))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    // Every buffer's bytes, checked against its declared length.
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for buffer in gltf.document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => {
                gltf.blob.clone().ok_or_else(|| bad("a buffer refers to a GLB chunk the file lacks".into()))?
            }
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let b64 = rest
                        .split_once(";base64,")
                        .map(|(_, d)| d)
                        .ok_or_else(|| bad("a data URI that is not base64".into()))?;
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| bad(format!("a data URI: {e}")))?
                } else {
                    let file = dir.join(uri);
                    std::fs::read(&file).map_err(|e| Error::io(file, e))?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(bad(format!(
                "buffer {} holds {} bytes, not the {} it declares",
                buffer.index(),
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }
    let scene = gltf.document.default_scene().or_else(|| gltf.document.scenes().next());
    let roots: Vec<gltf::Node<'_>> = match &scene {
        Some(s) => s.nodes().collect(),
        None => gltf.document.nodes().collect(),
    };
    let mut out = Mesh { name: super::name_from_path(path), ..Mesh::default() };
    let mut skipped = 0usize;
    let mut stack: Vec<(gltf::Node<'_>, Mat4, usize)> = roots.into_iter().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 256 {
            return Err(bad("nodes nested over 256 deep (a cycle?)".into()));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    skipped += 1;
                    continue;
                }
                let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
                let positions: Vec<Vec3> = reader
                    .read_positions()
                    .ok_or_else(|| bad(format!("mesh {}: positions missing or outside their buffer", mesh.index())))?
                    .map(|p| world.transform_point3(Vec3::from(p)))
                    .collect();
                let count = positions.len() as u32;
                let flat: Vec<u32> = match reader.read_indices() {
                    Some(ix) => ix.into_u32().collect(),
                    None => (0..count).collect(),
                };
                if let Some(&i) = flat.iter().find(|&&i| i >= count) {
                    return Err(bad(format!("mesh {}: index {i} past its {count} vertices", mesh.index())));
                }
                let tris: Vec<[u32; 3]> = flat.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
                options.check_triangles(path, (out.triangles.len() + tris.len()) as u64)?;
                let (positions, normals, tris) = match reader.read_normals() {
                    Some(n) => {
                        let n: Vec<Vec3> = n.map(|n| normal_matrix * Vec3::from(n)).collect();
                        if n.len() != positions.len() {
                            return Err(bad(format!(
                                "mesh {}: {} normals for {} vertices",
                                mesh.index(),
                                n.len(),
                                positions.len()
                            )));
                        }
                        (positions, n, tris)
                    }
                    None => crease_normals(&positions, &tris, options.soup_crease_deg(), options.weighting),
                };
                let base = out.positions.len() as u32;
                out.positions.extend(positions);
                out.normals.extend(normals);
                out.triangles.extend(tris.iter().map(|t| t.map(|i| i + base)));
            }
        }
        stack.extend(node.children().map(|c| (c, world, depth + 1)));
    }
    if skipped > 0 {
        out.warnings.push(format!("{}: skipped {skipped} primitives that are not triangles", path.display()));
    }
    if out.triangles.is_empty() {
        return Err(Error::EmptyMesh { what: path.display().to_string() });
    }
    out.validate().map_err(|e| bad(e.to_string()))?;
    Ok(out)
}

/// The buffer of `mesh` (positions, normals, u32 indices, little endian) and the glTF JSON
/// describing it, the buffer at `uri` (a `.glb`'s own chunk when `None`).
fn gltf_parts(mesh: &Mesh, uri: Option<&str>) -> (Vec<u8>, String) {
    let mut bin = Vec::new();
    for p in &mesh.positions {
        bin.extend(p.to_array().iter().flat_map(|c| c.to_le_bytes()));
    }
    for n in &mesh.normals {
        bin.extend(n.to_array().iter().flat_map(|c| c.to_le_bytes()));
    }
    for t in &mesh.triangles {
        bin.extend(t.iter().flat_map(|i| i.to_le_bytes()));
    }
    let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
    let (lo, hi) =
        mesh.positions.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(l, h), p| (l.min(*p), h.max(*p)));
    let uri = uri.map(|u| format!(",\"uri\":\"{u}\"")).unwrap_or_default();
    let json = format!(
        r#"{{"asset":{{"version":"2.0","generator":"phong"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1}},"indices":2}}]}}],
"buffers":[{{"byteLength":{len}{uri}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pv}}},{{"buffer":0,"byteOffset":{pv},"byteLength":{pv}}},{{"buffer":0,"byteOffset":{iv0},"byteLength":{iv}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{nv},"type":"VEC3","min":[{},{},{}],"max":[{},{},{}]}},
{{"bufferView":1,"componentType":5126,"count":{nv},"type":"VEC3"}},{{"bufferView":2,"componentType":5125,"count":{ni},"type":"SCALAR"}}]}}"#,
        lo.x,
        lo.y,
        lo.z,
        hi.x,
        hi.y,
        hi.z,
        len = bin.len(),
        pv = 12 * nv,
        iv0 = 24 * nv,
        iv = 12 * nt,
        ni = 3 * nt,
    );
    (bin, json)
}

/// Writes `mesh` as a `.gltf` with its buffer in a data URI: for round-trip tests and for
/// handing meshes to other tools.
pub(crate) fn write_gltf(mesh: &Mesh) -> String {
    let (bin, _) = gltf_parts(mesh, None);
    let data =
        format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bin));
    gltf_parts(mesh, Some(&data)).1
}

/// Writes `mesh` as a `.glb`: the header, the JSON chunk (padded with spaces) and the binary
/// chunk (padded with zeros), each 4-byte aligned as the specification wants.
pub(crate) fn write_glb(mesh: &Mesh) -> Vec<u8> {
    let (mut bin, json) = gltf_parts(mesh, None);
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::builtin;

    #[test]
    fn a_written_gltf_reads_back_bit_exact() {
        let m = builtin("teapot:3").unwrap();
        let text = write_gltf(&m);
        assert!(is_gltf(text.as_bytes()));
        let back = parse_gltf(text.as_bytes(), Path::new("t.gltf"), &LoadOptions::default()).unwrap();
        assert_eq!((back.positions, back.normals, back.triangles), (m.positions, m.normals, m.triangles));
    }

    #[test]
    fn a_written_glb_reads_back_bit_exact() {
        let m = builtin("cube").unwrap();
        let glb = write_glb(&m);
        assert!(glb.starts_with(b"glTF") && glb.len() % 4 == 0);
        let back = parse_gltf(&glb, Path::new("c.glb"), &LoadOptions::default()).unwrap();
        assert_eq!((back.positions, back.normals, back.triangles), (m.positions, m.normals, m.triangles));
    }

    #[test]
    fn node_transforms_place_the_meshes() {
        // The same triangle under two nodes: one as is, one moved 5 along X and scaled by 2.
        let m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let text = write_gltf(&m).replace(
            r#""scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}]"#,
            r#""scenes":[{"nodes":[0, 1]}],"nodes":[{"mesh":0},{"mesh":0,"translation":[5,0,0],"scale":[2,2,2]}]"#,
        );
        let back = parse_gltf(text.as_bytes(), Path::new("n.gltf"), &LoadOptions::default()).unwrap();
        assert_eq!(back.triangles.len(), 2);
        assert!(back.positions.contains(&Vec3::new(7.0, 0.0, 0.0)), "{:?}", back.positions);
        assert!(back.positions.contains(&Vec3::new(5.0, 2.0, 0.0)));
    }

    #[test]
    fn broken_files_are_errors() {
        let m = builtin("cube").unwrap();
        let text = write_gltf(&m);
        let short = text.replacen(&format!("\"byteLength\":{},", 24 * 24 + 12 * 12), "\"byteLength\":999999,", 1);
        assert_ne!(short, text, "the test edits the buffer's length");
        let e = parse_gltf(short.as_bytes(), Path::new("s.gltf"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("s.gltf"), "{e}");
        for junk in [&b"glTF\x02\x00\x00\x00\xff\xff\xff\xff"[..], b"{\"asset\": 3}", b"glTF"] {
            assert!(parse_gltf(junk, Path::new("j.glb"), &LoadOptions::default()).is_err());
        }
    }
}
