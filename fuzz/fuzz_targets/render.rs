//! Fuzzes the whole path a thumbnailer runs: any bytes, their format sniffed from the
//! content, loaded within small budgets and rendered at 24x24 in each shading: a mesh and an
//! image, or an error, never a panic, a hang or an allocation the input cannot justify.
//! `cargo fuzz run render`
#![no_main]

use libfuzzer_sys::fuzz_target;
use phong::mesh::LoadOptions;
use phong::{Material, Mesh, RenderOptions, Scene, ShadingModel};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions {
        max_triangles: Some(1 << 16),
        max_instances: Some(1 << 10),
        max_file_bytes: Some(1 << 20),
        ..LoadOptions::default()
    };
    let Ok(mesh) = Mesh::from_bytes(data, Path::new("fuzz.bin"), &options) else { return };
    mesh.validate().expect("a loaded mesh is drawable");
    let scene = Scene::single(mesh, Material::default());
    for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let o = RenderOptions { width: 24, height: 24, shading, ..RenderOptions::default() };
        let image = phong::render(&scene, &o).expect("a valid scene renders");
        assert_eq!(image.data.len(), 24 * 24 * 3);
    }
});
