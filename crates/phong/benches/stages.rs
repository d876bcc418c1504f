//! Per-stage benchmarks: vertex, setup, bin, raster (coverage + depth), shade, and the whole
//! frame, on the scenes. `cargo bench -p phong --bench stages [-- FILTER]`.
//! Each stage re-runs on the output the previous stage left, on rayon's global pool (all cores;
//! `RAYON_NUM_THREADS=2` to match the llvmpipe comparison).

use criterion::{criterion_group, criterion_main, Criterion};
use phong::stages::Stages;
use phong::{Material, Mesh, RenderOptions, Renderer, Scene, ShadingModel};
use std::hint::black_box;
use std::time::Duration;

fn scenes() -> Vec<(String, Scene, RenderOptions)> {
    let mut out = Vec::new();
    for mesh in ["sphere:128x80", "torus:256x196"] {
        let scene = Scene::single(Mesh::load(mesh).unwrap(), Material::named("gold").unwrap());
        for (w, h) in [(512, 512), (1920, 1080)] {
            for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
                let options = RenderOptions { width: w, height: h, shading, ..RenderOptions::default() };
                out.push((format!("{mesh} {w}x{h} {shading:?}"), scene.clone(), options));
            }
        }
    }
    out
}

fn stages(c: &mut Criterion) {
    for (name, scene, options) in scenes() {
        let mut group = c.benchmark_group(name);
        group.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
        let mut s = Stages::new(&scene, &options).unwrap();
        group.bench_function("vertex", |b| b.iter(|| s.vertex()));
        group.bench_function("setup", |b| b.iter(|| black_box(s.setup())));
        group.bench_function("bin", |b| b.iter(|| s.bin()));
        group.bench_function("raster", |b| b.iter(|| s.raster()));
        group.bench_function("shade", |b| b.iter(|| black_box(s.shade())));
        let mut renderer = Renderer::new();
        group.bench_function("frame", |b| b.iter(|| black_box(renderer.render(&scene, &options).unwrap())));
        group.finish();
    }
}

criterion_group!(benches, stages);
criterion_main!(benches);
