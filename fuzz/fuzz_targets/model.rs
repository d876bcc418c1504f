//! Fuzzes an OBJ file with its MTL file (`Mesh::load_model`): the input is the OBJ text, a
//! NUL byte, then the MTL text, written beside each other. Any bytes must give parts with
//! drawable meshes and valid materials, or an error: never a panic, a hang or an
//! allocation the input cannot justify. `cargo fuzz run model`
#![no_main]

use libfuzzer_sys::fuzz_target;
use phong::mesh::LoadOptions;

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let (obj, mtl) = (&data[..split], data.get(split + 1..).unwrap_or(&[]));
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut text = b"mtllib m.mtl\n".to_vec();
    text.extend_from_slice(obj);
    std::fs::write(dir.path().join("m.obj"), &text).expect("written");
    std::fs::write(dir.path().join("m.mtl"), mtl).expect("written");
    let options = LoadOptions { max_triangles: Some(1 << 20), max_instances: Some(1 << 12), ..LoadOptions::default() };
    if let Ok(model) = phong::Mesh::load_model(&dir.path().join("m.obj"), &options) {
        assert!(!model.parts.is_empty());
        for (mesh, material) in &model.parts {
            mesh.validate().expect("a part is drawable");
            if let Some(m) = material {
                m.validate().expect("a file's material is valid");
            }
        }
    }
});
