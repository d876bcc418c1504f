//! What a texture costs: a mesh file's scene rendered with its textures and without them
//! (the same parts, materials and coordinates, the texture taken away), frames alternating
//! in one process, so the ratio holds on a shared machine whose speed swings.
//!
//! `cargo run --release --example texture_cost -- FILE [WxH] [phong|gouraud|flat] [PAIRS]`
//! (defaults 1920x1080, phong, 100 pairs) prints the median per-pair ratio textured /
//! untextured, with each side's median frame time.

use phong::mesh::LoadOptions;
use phong::{Mesh, RenderOptions, Renderer, Scene, ShadingModel};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args.first().ok_or("usage: texture_cost FILE [WxH] [phong|gouraud|flat] [PAIRS]")?;
    let (width, height) = match args.get(1) {
        Some(s) => {
            let (w, h) = s.split_once('x').ok_or("size is WxH")?;
            (w.parse()?, h.parse()?)
        }
        None => (1920, 1080),
    };
    let shading = match args.get(2).map(String::as_str) {
        Some("gouraud") => ShadingModel::Gouraud,
        Some("flat") => ShadingModel::Flat,
        _ => ShadingModel::Phong,
    };
    let pairs: usize = args.get(3).map_or(Ok(100), |s| s.parse())?;
    let model = Mesh::load_model(std::path::Path::new(file), &LoadOptions::default())?;
    let textured = Scene::from_model(model, phong::Material::default());
    if !textured.objects.iter().any(|o| o.mesh.textured()) {
        return Err(format!("{file} has no textured part").into());
    }
    let mut plain = textured.clone();
    for o in &mut plain.objects {
        let mesh = (*o.mesh).clone().without_texture();
        o.mesh = std::sync::Arc::new(mesh);
    }
    let options = RenderOptions { width, height, shading, ..RenderOptions::default() };
    let mut renderer = Renderer::new();
    let mut time = |scene: &Scene| -> Result<f64, phong::Error> {
        let start = Instant::now();
        renderer.render(scene, &options)?;
        Ok(start.elapsed().as_secs_f64() * 1e3)
    };
    for _ in 0..10 {
        time(&textured)?;
        time(&plain)?;
    }
    let (mut a, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..pairs {
        let (x, y) = (time(&textured)?, time(&plain)?);
        a.push(x);
        b.push(y);
        r.push(x / y);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "{file} {width}x{height} {shading:?}: textured {:.2} ms, untextured {:.2} ms, textured/untextured {:.3} (median of {pairs} pairs)",
        median(&mut a),
        median(&mut b),
        median(&mut r)
    );
    Ok(())
}
