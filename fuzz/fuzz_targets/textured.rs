//! Fuzzes a textured glTF file through `Mesh::load_model` and a small frame in each shading
//! model and encoding: the texture reading (images in data URIs, buffer views or a file
//! beside it, samplers, `KHR_texture_transform`, `TEXCOORD_n`), PNG and JPEG decoding and the
//! sampler. The input is the glTF JSON; a valid 4 x 4 PNG, `t.png`, lies beside it. Any bytes
//! must give drawable parts and a frame, or an error: never a panic, a hang or an allocation
//! the input cannot justify. `cargo fuzz run textured`
#![no_main]

use libfuzzer_sys::fuzz_target;
use phong::mesh::LoadOptions;
use phong::{Encoding, RenderOptions, Scene, ShadingModel};

/// A 4 x 4 RGB PNG of a gradient.
fn png() -> Vec<u8> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, 4, 4);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().expect("header");
    let pixels: Vec<u8> = (0..48).map(|i| (i * 5) as u8).collect();
    w.write_image_data(&pixels).expect("pixels");
    drop(w);
    out
}

fuzz_target!(|data: &[u8]| {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("t.png"), png()).expect("written");
    let path = dir.path().join("m.gltf");
    std::fs::write(&path, data).expect("written");
    let options = LoadOptions { max_triangles: Some(1 << 16), max_instances: Some(1 << 10), ..LoadOptions::default() };
    let Ok(model) = phong::Mesh::load_model(&path, &options) else { return };
    for (mesh, _) in &model.parts {
        mesh.validate().expect("a part is drawable");
    }
    let scene = Scene::from_model(model, phong::Material::default());
    for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        for encoding in [Encoding::Linear, Encoding::Srgb] {
            let o = RenderOptions { width: 24, height: 24, shading, encoding, ..RenderOptions::default() };
            let _ = phong::render(&scene, &o);
        }
    }
});
