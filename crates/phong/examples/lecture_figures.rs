//! Renders the README's figures with the library: the lecture's 12 materials on the teapot
//! (`docs/materials.png`, in the lecture's order, 4 x 3) and the three shading models side by
//! side (`docs/shading.png`). Run: `cargo run --release --example lecture_figures -- docs`

use phong::material::LIBRARY;
use phong::{render, Image, Material, Mesh, RenderOptions, Scene, ShadingModel, SpecularModel};
use std::path::Path;

/// Pastes equally sized images into a grid, `columns` wide, with `gap` pixels between cells.
fn grid(cells: &[Image], columns: usize, gap: u32) -> Image {
    let (cw, ch) = (cells[0].width, cells[0].height);
    let rows = cells.len().div_ceil(columns) as u32;
    let (w, h) = (columns as u32 * (cw + gap) - gap, rows * (ch + gap) - gap);
    let mut data = vec![0u8; (w * h * 3) as usize];
    for (i, cell) in cells.iter().enumerate() {
        let (x0, y0) = ((i % columns) as u32 * (cw + gap), (i / columns) as u32 * (ch + gap));
        for y in 0..ch {
            let dst = (3 * ((y0 + y) * w + x0)) as usize;
            let src = (3 * y * cw) as usize;
            data[dst..dst + 3 * cw as usize].copy_from_slice(&cell.data[src..src + 3 * cw as usize]);
        }
    }
    Image { width: w, height: h, data }
}

fn main() -> phong::Result<()> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "docs".into());
    let teapot = Mesh::load("teapot")?;
    let cell = RenderOptions { width: 256, height: 192, ..RenderOptions::default() };
    let lecture: Vec<Image> = LIBRARY
        .iter()
        .filter(|row| row.in_lecture)
        .map(|row| {
            let mut scene = Scene::single(teapot.clone(), row.material);
            scene.camera.eye = glam::Vec3::new(0.0, 0.8, 1.9); // closer than the default, a little above
            render(&scene, &cell)
        })
        .collect::<phong::Result<_>>()?;
    grid(&lecture, 4, 4).save_png(&Path::new(&out).join("materials.png"))?;

    let sphere = Mesh::load("sphere:24x12")?;
    let scene = Scene::single(sphere, Material::named("ruby")?);
    let models = [
        (ShadingModel::Flat, SpecularModel::Phong),
        (ShadingModel::Gouraud, SpecularModel::Phong),
        (ShadingModel::Phong, SpecularModel::Phong),
        (ShadingModel::Phong, SpecularModel::Blinn),
    ];
    let shaded: Vec<Image> = models
        .iter()
        .map(|&(shading, specular)| {
            render(&scene, &RenderOptions { width: 256, height: 256, shading, specular, ..RenderOptions::default() })
        })
        .collect::<phong::Result<_>>()?;
    grid(&shaded, 4, 4).save_png(&Path::new(&out).join("shading.png"))?;
    Ok(())
}
