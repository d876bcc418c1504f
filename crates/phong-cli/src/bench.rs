//! `phong bench`: frames timed after a warm-up, and where their time goes.

use crate::args;
use crate::output::{print_out, set_threads};
use anyhow::Result;
use std::time::Instant;

/// `phong bench`: median, min and max ms per frame of `phong::render`.
pub fn run_bench(b: args::BenchArgs) -> Result<()> {
    set_threads(b.render.threads)?;
    let job = b.render.single_job()?;
    // One renderer and one image for every frame, as a viewer keeps them (and as the
    // llvmpipe comparison keeps its framebuffer).
    let mut renderer = phong::Renderer::new();
    let mut image = phong::Image::default();
    let warm = Instant::now();
    let mut warmed = 0;
    while warmed < b.warmup || warm.elapsed().as_millis() < u128::from(b.warmup_ms) {
        renderer.render_into(&job.scene, &job.options, &mut image)?;
        warmed += 1;
    }
    let mut ms = Vec::with_capacity(b.frames as usize);
    let mut stages: [Vec<f64>; 4] = Default::default();
    for _ in 0..b.frames {
        let start = Instant::now();
        renderer.render_into(&job.scene, &job.options, &mut image)?;
        ms.push(start.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(&image);
        let f = renderer.last_frame();
        for (v, d) in stages.iter_mut().zip([f.vertex, f.setup, f.bin, f.tiles]) {
            v.push(d.as_secs_f64() * 1e3);
        }
    }
    let median_of = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let mid = v.len() / 2;
        if v.len() % 2 == 1 {
            v[mid]
        } else {
            (v[mid - 1] + v[mid]) / 2.0
        }
    };
    let median = median_of(&mut ms);
    let (min, max) = (ms[0], ms[ms.len() - 1]);
    let [vertex, setup, bin, tiles] = stages.map(|mut v| median_of(&mut v));
    let triangles: usize = job.scene.objects.iter().map(|o| o.mesh.triangles().len()).sum();
    let set_up = renderer.last_frame().triangles_set_up;
    let name = job.scene.objects.iter().map(|o| o.mesh.name.as_str()).collect::<Vec<_>>().join("+");
    let (o, threads) = (&job.options, rayon::current_num_threads());
    let size = format!("{}x{}", o.width, o.height);
    if b.json {
        // serde_json escapes what a file's name may hold (a quote broke the hand-made line).
        let ms = |x: f64| (x * 1000.0).round() / 1000.0;
        let line = serde_json::json!({
            "mesh": name, "triangles": triangles, "size": size,
            "shading": format!("{:?}", o.shading), "specular": format!("{:?}", o.specular),
            "threads": threads, "frames": b.frames,
            "ms_median": ms(median), "ms_min": ms(min), "ms_max": ms(max),
            "ms_vertex": ms(vertex), "ms_setup": ms(setup), "ms_bin": ms(bin), "ms_tiles": ms(tiles),
            "set_up": set_up, "warmup_frames": warmed,
        });
        print_out(&format!("{line}\n"))?;
    } else {
        print_out(&format!(
            "{name} ({triangles} tris) {size} {:?}/{:?}, {threads} threads: {median:.2} ms/frame median over {} (min {min:.2}, max {max:.2})\n  stages (medians): vertex {vertex:.2} ms, setup {setup:.2} ms, bin {bin:.2} ms, raster+shade {tiles:.2} ms; {set_up} triangles set up; after {warmed} frames of warm-up\n",
            o.shading, o.specular, b.frames
        ))?;
    }
    Ok(())
}
