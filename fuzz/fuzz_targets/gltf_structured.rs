//! A structure-aware glTF fuzzer: `arbitrary` builds files that parse as JSON and look
//! valid (accessors of real component types and shapes, buffer views with strides and
//! offsets near their bounds, sparse accessors, strips and fans, node graphs with reuse and
//! cycles), which random bytes almost never reach; each is loaded, then rendered at 16x16.
//! `cargo fuzz run gltf_structured`
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use phong::mesh::{Format, LoadOptions};
use serde_json::{json, Value};
use std::path::Path;

#[derive(Arbitrary, Debug)]
struct File {
    buffer: Vec<u8>,
    glb: bool,
    views: Vec<View>,
    accessors: Vec<Accessor>,
    primitives: Vec<Primitive>,
    nodes: Vec<Node>,
    roots: Vec<u8>,
    declared_extra: i8,
}

#[derive(Arbitrary, Debug)]
struct View {
    offset: u8,
    length: u8,
    stride: Option<u8>,
    buffer: u8,
}

#[derive(Arbitrary, Debug)]
struct Accessor {
    view: Option<u8>,
    offset: u8,
    component: u8,
    kind: u8,
    count: u16,
    normalized: bool,
    sparse: Option<(u8, u8, u8, u8, u8)>,
}

#[derive(Arbitrary, Debug)]
struct Primitive {
    position: u8,
    normal: Option<u8>,
    indices: Option<u8>,
    mode: Option<u8>,
}

#[derive(Arbitrary, Debug)]
struct Node {
    mesh: Option<u8>,
    children: Vec<u8>,
    matrix: Option<[i8; 16]>,
    scale: Option<[i8; 3]>,
}

const COMPONENTS: [u32; 7] = [5120, 5121, 5122, 5123, 5125, 5126, 5124];
const KINDS: [&str; 5] = ["SCALAR", "VEC2", "VEC3", "VEC4", "MAT4"];

fn build(f: &File) -> Vec<u8> {
    let n = |i: u8, len: usize| (i as usize) % len.max(1);
    let views: Vec<Value> = f
        .views
        .iter()
        .map(|v| {
            let mut j = json!({"buffer": v.buffer % 2, "byteOffset": v.offset, "byteLength": v.length});
            if let Some(s) = v.stride {
                j["byteStride"] = json!(s);
            }
            j
        })
        .collect();
    let accessors: Vec<Value> = f
        .accessors
        .iter()
        .map(|a| {
            let mut j = json!({
                "componentType": COMPONENTS[n(a.component, COMPONENTS.len())],
                "type": KINDS[n(a.kind, KINDS.len())],
                "count": a.count % 300,
                "byteOffset": a.offset,
                "normalized": a.normalized,
            });
            if let Some(v) = a.view {
                j["bufferView"] = json!(n(v, views.len() + 1));
            }
            if let Some((count, iv, io, vv, vo)) = a.sparse {
                j["sparse"] = json!({"count": count % 16,
                    "indices": {"bufferView": n(iv, views.len() + 1), "byteOffset": io, "componentType": COMPONENTS[n(io, 5)]},
                    "values": {"bufferView": n(vv, views.len() + 1), "byteOffset": vo}});
            }
            j
        })
        .collect();
    let primitives: Vec<Value> = f
        .primitives
        .iter()
        .map(|p| {
            let mut attributes = json!({"POSITION": n(p.position, accessors.len() + 1)});
            if let Some(nm) = p.normal {
                attributes["NORMAL"] = json!(n(nm, accessors.len() + 1));
            }
            let mut j = json!({"attributes": attributes});
            if let Some(i) = p.indices {
                j["indices"] = json!(n(i, accessors.len() + 1));
            }
            if let Some(m) = p.mode {
                j["mode"] = json!(m % 8);
            }
            j
        })
        .collect();
    let nodes: Vec<Value> = f
        .nodes
        .iter()
        .map(|nd| {
            let mut j = json!({"children": nd.children.iter().map(|&c| n(c, f.nodes.len() + 1)).collect::<Vec<_>>()});
            if let Some(m) = nd.mesh {
                j["mesh"] = json!(n(m, 2));
            }
            if let Some(m) = nd.matrix {
                j["matrix"] = json!(m.iter().map(|&x| f32::from(x) / 16.0).collect::<Vec<_>>());
            }
            if let Some(s) = nd.scale {
                j["scale"] = json!(s.iter().map(|&x| f32::from(x) / 16.0).collect::<Vec<_>>());
            }
            j
        })
        .collect();
    let declared = (f.buffer.len() as i64 + i64::from(f.declared_extra)).max(0);
    let mut buffer = json!({"byteLength": declared});
    if !f.glb {
        use base64::Engine;
        let b64 = base64::engine::general_purpose::STANDARD.encode(&f.buffer);
        buffer["uri"] = json!(format!("data:application/octet-stream;base64,{b64}"));
    }
    let root = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": if f.buffer.first().is_some_and(|b| b & 1 == 1) { json!(["KHR_mesh_quantization"]) } else { json!([]) },
        "scenes": [{"nodes": f.roots.iter().map(|&r| n(r, f.nodes.len() + 1)).collect::<Vec<_>>()}],
        "scene": 0,
        "nodes": nodes,
        "meshes": [{"primitives": primitives.clone()}, {"primitives": primitives.iter().rev().cloned().collect::<Vec<_>>()}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [buffer.clone(), buffer],
    });
    let json = serde_json::to_vec(&root).unwrap();
    if f.glb {
        phong::mesh::glb(&json, &f.buffer)
    } else {
        json
    }
}

fuzz_target!(|f: File| {
    let bytes = build(&f);
    let options = LoadOptions { max_triangles: Some(1 << 16), max_instances: Some(1 << 12), ..LoadOptions::default() };
    let Ok(mesh) = phong::Mesh::from_bytes_as(Format::Gltf, &bytes, Path::new("fuzz.gltf"), &options) else { return };
    mesh.validate().expect("a loaded mesh is drawable");
    let scene = phong::Scene::single(mesh, phong::Material::default());
    let o = phong::RenderOptions { width: 16, height: 16, ..phong::RenderOptions::default() };
    phong::render(&scene, &o).expect("a valid scene renders");
});
