//! The `phong` command line: parses flags, turns them into a validated job, hands it to the
//! library and reports the outcome. All rendering lives in the `phong` library crate.

mod args;
mod sheet;
mod turntable;
#[cfg(feature = "viewer")]
mod view;

use anyhow::{Context, Result};
use clap::Parser;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    if let Some(missing) = missing_cpu_features() {
        eprintln!(
            "phong: error: this phong was built for a CPU with {missing} (RUSTFLAGS=\"-C target-cpu=...\"), \
             which this one lacks; build it here with `cargo build --release`"
        );
        return ExitCode::FAILURE;
    }
    let cli = args::Cli::parse();
    // Ctrl+C or a termination signal mid-write would leave the write's temporary file.
    // Without a handler (one could not be set) the signal still ends phong, as before.
    let _ = ctrlc::set_handler(|| {
        phong::remove_unfinished_files();
        eprintln!("phong: interrupted");
        std::process::exit(130);
    });
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("phong: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The instruction sets this binary was compiled to use that the CPU running it lacks. A
/// build for its own machine's CPU (`-C target-cpu=native`, 18-26% faster frames; README,
/// "Speed") copied to an older one would otherwise die of an illegal instruction mid-frame.
fn missing_cpu_features() -> Option<String> {
    #[cfg(target_arch = "x86_64")]
    {
        macro_rules! missing {
            ($($feature:tt),*) => {
                [$((cfg!(target_feature = $feature) && !std::arch::is_x86_feature_detected!($feature)).then_some($feature)),*]
            };
        }
        let missing: Vec<&str> =
            missing!("sse4.1", "sse4.2", "avx", "avx2", "fma", "bmi2", "avx512f").into_iter().flatten().collect();
        if !missing.is_empty() {
            return Some(missing.join(", "));
        }
    }
    None
}

fn set_threads(threads: Option<u16>) -> Result<()> {
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new().num_threads(usize::from(n)).build_global().context("starting threads")?;
    }
    Ok(())
}

/// `phong bench`: median, min and max ms per frame of `phong::render`.
fn run_bench(b: args::BenchArgs) -> Result<()> {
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
    let triangles: usize = job.scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    let set_up = renderer.last_frame().triangles_set_up;
    let name = job.scene.objects.iter().map(|o| o.mesh.name.as_str()).collect::<Vec<_>>().join("+");
    let (o, threads) = (&job.options, rayon::current_num_threads());
    let size = format!("{}x{}", o.width, o.height);
    if b.json {
        print_out(&format!(
            "{{\"mesh\": \"{name}\", \"triangles\": {triangles}, \"size\": \"{size}\", \"shading\": \"{:?}\", \"specular\": \"{:?}\", \"threads\": {threads}, \"frames\": {}, \"ms_median\": {median:.3}, \"ms_min\": {min:.3}, \"ms_max\": {max:.3}, \"ms_vertex\": {vertex:.3}, \"ms_setup\": {setup:.3}, \"ms_bin\": {bin:.3}, \"ms_tiles\": {tiles:.3}, \"set_up\": {set_up}, \"warmup_frames\": {warmed}}}\n",
            o.shading, o.specular, b.frames
        ))?;
    } else {
        print_out(&format!(
            "{name} ({triangles} tris) {size} {:?}/{:?}, {threads} threads: {median:.2} ms/frame median over {} (min {min:.2}, max {max:.2})\n  stages (medians): vertex {vertex:.2} ms, setup {setup:.2} ms, bin {bin:.2} ms, raster+shade {tiles:.2} ms; {set_up} triangles set up; after {warmed} frames of warm-up\n",
            o.shading, o.specular, b.frames
        ))?;
    }
    Ok(())
}

/// Writes `text` to standard output. A reader that has gone (`phong bench | head -1`) is no
/// error: it wanted no more (`println!` panicked there).
fn print_out(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        done => done.context("writing to standard output"),
    }
}

fn secs(since: Instant) -> f64 {
    since.elapsed().as_secs_f64()
}

/// Writes a PNG to a file, atomically, or to standard output for `-`.
fn write_image(image: &phong::Image, path: &Path) -> Result<()> {
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        image.write_png(&mut out)?;
        out.flush().context("writing to standard output")?;
    } else {
        image.save_png(path)?;
    }
    Ok(())
}

/// Whether to draw progress: on a terminal, unless --quiet.
fn show_progress(quiet: bool) -> bool {
    use std::io::IsTerminal;
    !quiet && std::io::stderr().is_terminal()
}

/// `phong sheet`.
fn run_sheet(s: &args::SheetArgs) -> Result<()> {
    set_threads(s.render.threads)?;
    let start = Instant::now();
    let plan = sheet::SheetPlan {
        rows: sheet::Axis::parse(&s.rows, &s.render.input).context("--rows")?,
        cols: sheet::Axis::parse(&s.cols, &s.render.input).context("--cols")?,
        lang: s.lang,
        title: s.title.clone(),
        cell: s.render.size.unwrap_or((256, 256)),
        gap: s.gap,
        dark: s.dark,
    };
    let total = plan.rows.values.len() * plan.cols.values.len();
    let progress = show_progress(s.render.quiet);
    let report = |done: usize| {
        if progress {
            eprint!("\r\x1b[Kphong: [{done}/{total}] cells");
        }
    };
    let image = sheet::render_sheet(&s.render, &plan, &report)?;
    if progress {
        eprint!("\r\x1b[K");
    }
    let out = s.render.output.clone().unwrap_or_else(|| PathBuf::from("sheet.png"));
    write_image(&image, &out)?;
    if !s.render.quiet {
        eprintln!(
            "phong: wrote {} ({}x{}, {} x {} cells) in {:.2} s",
            if out.as_os_str() == "-" { "standard output".into() } else { out.display().to_string() },
            image.width,
            image.height,
            plan.rows.values.len(),
            plan.cols.values.len(),
            secs(start)
        );
    }
    Ok(())
}

/// `phong turntable`.
fn run_turntable(t: &args::TurntableArgs) -> Result<()> {
    set_threads(t.render.threads)?;
    let start = Instant::now();
    let input = t.render.input.first().map_or("teapot", String::as_str);
    if t.render.input.len() > 1 {
        anyhow::bail!("a turntable turns one mesh or scene; got {}", t.render.input.len());
    }
    let job = t.render.job_for(input, Some("-".into()))?;
    let name = job.scene.objects.iter().map(|o| o.mesh.name.as_str()).next().unwrap_or("scene").to_owned();
    let out = t.render.output.clone().unwrap_or_else(|| PathBuf::from(format!("{name}-turntable.png")));
    if out.as_os_str() == "-" {
        anyhow::bail!("a turntable cannot go to standard output; name a file");
    }
    let target = turntable::Target::parse(&out)?;
    let spin = turntable::Spin {
        frames: t.frames,
        fps: t.fps,
        orbit: match t.orbit {
            args::OrbitArg::Camera => phong::figure::Orbit::Camera,
            args::OrbitArg::Light => phong::figure::Orbit::Light,
        },
        degrees: f64::from(t.degrees),
        progress: show_progress(t.render.quiet),
    };
    let wrote = turntable::run(&job, &target, &spin)?;
    if !t.render.quiet {
        for w in &job.warnings {
            eprintln!("phong: warning: {w}");
        }
        eprintln!(
            "phong: wrote {wrote} ({} frames of {}x{} at {} fps) in {:.2} s",
            t.frames,
            job.options.width,
            job.options.height,
            t.fps,
            secs(start)
        );
    }
    Ok(())
}

/// Renders one job and says what it wrote.
fn run_job(job: &args::Job) -> Result<()> {
    let start = Instant::now();
    let image = phong::render(&job.scene, &job.options)?;
    let elapsed = start.elapsed();
    match &job.output {
        args::Output::Stdout => write_image(&image, Path::new("-"))?,
        args::Output::File(path) => write_image(&image, path)?,
    }
    if !job.quiet {
        for w in &job.warnings {
            eprintln!("phong: warning: {w}");
        }
        let triangles: usize = job.scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
        let dest = match &job.output {
            args::Output::Stdout => "standard output".to_owned(),
            args::Output::File(p) => p.display().to_string(),
        };
        eprintln!(
            "phong: wrote {dest} ({}x{}, {triangles} triangles, {:?} shading, {:.1} ms to render)",
            image.width,
            image.height,
            job.options.shading,
            elapsed.as_secs_f64() * 1e3
        );
    }
    Ok(())
}

/// Output names for `files` in `out`: `<stem>.png`, or `<stem>.<ext>.png` where two files
/// share a stem.
fn output_names(files: &[PathBuf], out: &Path) -> Vec<PathBuf> {
    let stem = |f: &PathBuf| f.file_stem().unwrap_or_default().to_os_string();
    let mut count = std::collections::HashMap::new();
    for f in files {
        *count.entry(stem(f)).or_insert(0) += 1;
    }
    files
        .iter()
        .map(|f| {
            let mut name = if count[&stem(f)] > 1 { f.file_name().unwrap_or_default().to_os_string() } else { stem(f) };
            name.push(".png");
            out.join(name)
        })
        .collect()
}

/// Renders every file to `out/<name>.png`, files in parallel; one bad file never stops the
/// others. A progress line on a terminal; the failures, with why, at the end.
fn run_batch(render: &args::RenderArgs, files: &[PathBuf], out: &Path) -> Result<()> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let names = output_names(files, out);
    let progress = show_progress(render.quiet);
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let results: Vec<Result<Vec<String>>> = files
        .par_iter()
        .zip(&names)
        .map(|(file, name)| {
            let result = render.job_for_file(file, name.clone()).and_then(|job| {
                let image = phong::render(&job.scene, &job.options)?;
                image.save_png(name)?;
                Ok(job.warnings)
            });
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if progress {
                eprint!("\r\x1b[Kphong: [{n}/{}] {}", files.len(), file.display());
            }
            result
        })
        .collect();
    if progress {
        eprint!("\r\x1b[K");
    }
    let failed: Vec<(&PathBuf, &anyhow::Error)> =
        files.iter().zip(&results).filter_map(|(f, r)| r.as_ref().err().map(|e| (f, e))).collect();
    if !render.quiet {
        for w in results.iter().flatten().flatten() {
            eprintln!("phong: warning: {w}");
        }
        eprintln!(
            "phong: rendered {} of {} files to {} in {:.1} s",
            files.len() - failed.len(),
            files.len(),
            out.display(),
            start.elapsed().as_secs_f64()
        );
    }
    for (f, e) in &failed {
        // Loader errors already name the file; others get it in front.
        let message = format!("{e:#}");
        if message.contains(&f.display().to_string()) {
            eprintln!("phong: failed: {message}");
        } else {
            eprintln!("phong: failed: {}: {message}", f.display());
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("{} of {} files failed", failed.len(), files.len())
    }
}

fn run(cli: args::Cli) -> Result<()> {
    match cli.command {
        args::Command::Render(render) => {
            set_threads(render.threads)?;
            match render.plan()? {
                args::Plan::Single(job) => run_job(&job),
                args::Plan::Batch { files, out } => run_batch(&render, &files, &out),
            }
        }
        args::Command::Bench(b) => run_bench(*b),
        args::Command::Thumbnail(t) => {
            set_threads(t.threads)?;
            let (mesh, up) = phong::Mesh::load_file_with_up(&t.input, &phong::mesh::LoadOptions::default())?;
            let mut scene = phong::Scene::single(mesh, phong::Material::named(&t.material)?);
            if t.turns_z_up(up) {
                args::z_up_to_y_up(&mut scene);
            }
            // A preview, not the lecture's scene: a three-quarter view, lit from over the
            // viewer's shoulder, on white (file managers show thumbnails on light backgrounds).
            scene.background = glam::Vec3::ONE;
            scene.camera.eye = glam::Vec3::new(1.5, 1.2, 2.3);
            scene.light.position = glam::Vec3::new(4.0, 8.0, 10.0);
            let options =
                phong::RenderOptions { width: t.size, height: t.size, aa: t.aa, ..phong::RenderOptions::default() };
            phong::render(&scene, &options)?.save_png(&t.output)?;
            Ok(())
        }
        args::Command::Export(e) => {
            let mesh = phong::Mesh::load(&e.input)?;
            let ext = e.output.extension().and_then(|x| x.to_str()).unwrap_or("obj").to_ascii_lowercase();
            let write = |out: &mut dyn std::io::Write| -> std::io::Result<()> {
                match ext.as_str() {
                    "stl" => mesh.write_stl(out),
                    "ply" => mesh.write_ply(out),
                    "gltf" => out.write_all(mesh.to_gltf().as_bytes()),
                    "glb" => out.write_all(&mesh.to_glb()),
                    _ => mesh.write_obj(out),
                }
            };
            if !["obj", "stl", "ply", "gltf", "glb"].contains(&ext.as_str()) && e.output.as_os_str() != "-" {
                anyhow::bail!("{}: cannot write .{ext}; use .obj, .stl, .ply, .gltf or .glb", e.output.display());
            }
            if e.output.as_os_str() == "-" {
                write(&mut std::io::BufWriter::new(std::io::stdout().lock())).context("writing to standard output")?;
            } else {
                phong::write_atomically(&e.output, write)?;
            }
            Ok(())
        }
        args::Command::Materials(m) => match &m.sheet {
            None => print_out(&args::materials_table(m.lecture)),
            Some(path) => {
                set_threads(m.threads)?;
                let start = Instant::now();
                let image = sheet::materials_sheet(m.lecture, m.lang, m.cell, m.aa, m.dark)?;
                write_image(&image, path)?;
                eprintln!("phong: wrote {} ({}x{}) in {:.2} s", path.display(), image.width, image.height, secs(start));
                Ok(())
            }
        },
        args::Command::Sheet(s) => run_sheet(&s),
        args::Command::Turntable(t) => run_turntable(&t),
        args::Command::View(v) => {
            set_threads(v.render.threads)?;
            #[cfg(feature = "viewer")]
            return view::run(&v);
            #[cfg(not(feature = "viewer"))]
            anyhow::bail!(
                "this phong was built without its viewer (cargo feature `viewer`); `phong render` draws to a file"
            )
        }
    }
}
