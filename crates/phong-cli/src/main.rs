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
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return command_line_error(&e),
    };
    on_signals_clean_up();
    panics::quiet();
    match panics::caught(|| run(cli)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("phong: error: {}", phong::error::one_line(&format!("{e:#}")));
            ExitCode::FAILURE
        }
    }
}

/// Help and version as clap prints them; a malformed command line as one line (clap's own
/// takes 3 to 7, with its usage and a trailer), exit code 2.
fn command_line_error(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    let text = e.render().to_string();
    let first = text.lines().next().unwrap_or("a malformed command line");
    let first = first.strip_prefix("error: ").unwrap_or(first);
    let tip =
        text.lines().map(str::trim).find_map(|l| l.strip_prefix("tip: ")).map(|t| format!("; {t}")).unwrap_or_default();
    eprintln!("phong: error: {} (see phong --help)", phong::error::one_line(&format!("{first}{tip}")));
    ExitCode::from(2)
}

/// Ctrl+C, a termination signal, a hang-up or SIGQUIT mid-write would leave the write's
/// temporary file, or part of a sequence: a thread waits for them, removes those and ends
/// phong with 128 + the signal's number. (Without it, one could not be set, the signals
/// still end phong, as before.)
fn on_signals_clean_up() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP, SIGQUIT]) else { return };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            phong::remove_unfinished_files();
            eprintln!("phong: interrupted");
            std::process::exit(128 + signal);
        }
    });
}

/// Panics as failures: a bug, in phong or a dependency, must still end in one line and exit
/// code 1, and in a batch fail only its file.
mod panics {
    use std::sync::Mutex;

    /// The message of the last panic, as the hook saw it (with its place).
    static LAST: Mutex<Option<String>> = Mutex::new(None);

    /// Panics print nothing by themselves (the default hook writes several lines); their
    /// message is kept for [`caught`] to report.
    pub fn quiet() {
        std::panic::set_hook(Box::new(|info| {
            let message = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            let place = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
            *LAST.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(format!("{message}{place}"));
        }));
    }

    /// `f`'s result, or its panic as an error.
    pub fn caught<T>(f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|_| {
            let last = LAST.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take();
            anyhow::bail!(
                "internal error, a bug in phong (please report it with the file): {}",
                last.unwrap_or_else(|| "a panic".into())
            )
        })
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

/// Renders `job`, with a warning beside the image when nothing of the scene can show (a
/// degenerate mesh, or one outside the view), which a blank image would not say.
fn render_job(job: &args::Job) -> Result<(phong::Image, Option<String>)> {
    let (image, visible) = render_seen(&job.scene, &job.options)?;
    let blank = (!visible).then(|| {
        let name = job.scene.objects.iter().map(|o| o.mesh.name.as_str()).next().unwrap_or("the scene");
        format!(
            "{}: nothing visible: the mesh is degenerate (no triangle with area) or outside the view",
            phong::error::shown(name)
        )
    });
    Ok((image, blank))
}

/// Renders `scene`, and whether anything of it showed (the renderer drew some triangle).
fn render_seen(scene: &phong::Scene, options: &phong::RenderOptions) -> Result<(phong::Image, bool)> {
    let mut renderer = phong::Renderer::new();
    let image = renderer.render(scene, options)?;
    Ok((image, renderer.last_frame().drawn > 0))
}

/// Renders one job and says what it wrote.
fn run_job(job: &args::Job) -> Result<()> {
    let start = Instant::now();
    let (image, blank) = render_job(job)?;
    let elapsed = start.elapsed();
    match &job.output {
        args::Output::Stdout => write_image(&image, Path::new("-"))?,
        args::Output::File(path) => write_image(&image, path)?,
    }
    if !job.quiet {
        for w in job.warnings.iter().chain(&blank) {
            eprintln!("phong: warning: {}", phong::error::one_line(w));
        }
        let triangles: usize = job.scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
        let dest = match &job.output {
            args::Output::Stdout => "standard output".to_owned(),
            args::Output::File(p) => phong::error::shown_path(p),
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

/// Renders every file to its output, files in parallel; one bad file never stops the
/// others, nor does a panic in one. A progress line on a terminal; the failures, with why, at
/// the end. Memory stays flat in the number of files: each image is dropped once written.
fn run_batch(render: &args::RenderArgs, batch: &args::Batch) -> Result<()> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let files = &batch.files;
    let progress = show_progress(render.quiet);
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    // Outputs are unique by name (`args::Batch`); a name that reaches a file this run already
    // wrote by another way (a symlinked folder) is refused, by identity.
    let written = std::sync::Mutex::new(std::collections::HashSet::new());
    // Files go to as many plain threads as the pool has, each taking the next file when done
    // with its last. (As items of a parallel iterator, a file's render waiting inside the
    // pool stole the next file and began it there, nested: 50 files at 2048x2048 held 50
    // frames at once, 574 MB against 19 MB for one.)
    let next = AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<Result<Vec<String>>>>> =
        files.iter().map(|_| std::sync::Mutex::new(None)).collect();
    let one = |(file, name): &(PathBuf, PathBuf)| {
        let result = panics::caught(|| {
            // For the tests of this guard: a debug build panics on request.
            #[cfg(debug_assertions)]
            if let Some(v) = std::env::var_os("PHONG_TEST_PANIC") {
                assert!(!file.to_string_lossy().contains(&*v.to_string_lossy()), "PHONG_TEST_PANIC names this file");
            }
            let job = render.job_for_file(file, name.clone())?;
            let (image, blank) = render_job(&job)?;
            if let Some(parent) = name.parent() {
                std::fs::create_dir_all(parent)
                    .with_context(|| format!("{}: cannot create the folder", phong::error::shown_path(parent)))?;
            }
            if phong::input::identity_of(name)
                .is_some_and(|id| written.lock().unwrap_or_else(|e| e.into_inner()).contains(&id))
            {
                anyhow::bail!("{}: this run already wrote it, for another input", phong::error::shown_path(name));
            }
            image.save_png(name)?;
            if let Some(id) = phong::input::identity_of(name) {
                written.lock().unwrap_or_else(|e| e.into_inner()).insert(id);
            }
            Ok(job.warnings.into_iter().chain(blank).collect())
        });
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        if progress {
            eprint!("\r\x1b[Kphong: [{n}/{}] {}", files.len(), phong::error::shown_path(file));
        }
        result
    };
    std::thread::scope(|scope| {
        for _ in 0..rayon::current_num_threads().min(files.len()) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = files.get(i) else { break };
                *slots[i].lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(one(item));
            });
        }
    });
    let results: Vec<Result<Vec<String>>> = slots
        .into_iter()
        .map(|s| s.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner).unwrap_or_else(|| Ok(Vec::new())))
        .collect();
    if progress {
        eprint!("\r\x1b[K");
    }
    let mut failed: Vec<(String, String)> = batch.failures.clone();
    for ((f, _), r) in files.iter().zip(&results) {
        if let Err(e) = r {
            // Loader errors already name the file; others get it in front.
            let (file, message) = (phong::error::shown_path(f), phong::error::one_line(&format!("{e:#}")));
            failed.push((file.clone(), if message.contains(&file) { message } else { format!("{file}: {message}") }));
        }
    }
    if !render.quiet {
        for w in results.iter().flatten().flatten().chain(&batch.warnings) {
            eprintln!("phong: warning: {}", phong::error::one_line(w));
        }
        eprintln!(
            "phong: rendered {} of {} files to {} in {:.1} s",
            files.len() + batch.failures.len() - failed.len(),
            files.len() + batch.failures.len(),
            phong::error::shown_path(&batch.out),
            start.elapsed().as_secs_f64()
        );
    }
    for (_, message) in &failed {
        eprintln!("phong: failed: {message}");
    }
    if failed.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("{} of {} files failed", failed.len(), files.len() + batch.failures.len())
    }
}

fn run(cli: args::Cli) -> Result<()> {
    match cli.command {
        args::Command::Render(render) => {
            set_threads(render.threads)?;
            match render.plan()? {
                args::Plan::Single(job) => run_job(&job),
                args::Plan::Batch(batch) => run_batch(&render, &batch),
            }
        }
        args::Command::Bench(b) => run_bench(*b),
        args::Command::Thumbnail(t) => {
            set_threads(t.threads)?;
            // A file manager's budgets: a preview is not worth more than this of a desktop.
            let mut load = t.limits.load_options();
            load.max_triangles = load.max_triangles.or(Some(args::THUMBNAIL_MAX_TRIANGLES));
            load.max_file_bytes = load.max_file_bytes.or(Some(args::THUMBNAIL_MAX_FILE_BYTES));
            let (mesh, up) = phong::Mesh::load_file_with_up(&t.input, &load)?;
            let mut scene = phong::Scene::single(mesh, phong::Material::named(&t.material)?);
            if t.turns_z_up(up) {
                args::z_up_to_y_up(&mut scene);
            }
            // A preview, not the lecture's scene: a three-quarter view, lit from over the
            // viewer's shoulder, on white (file managers show thumbnails on light backgrounds).
            scene.background = glam::Vec3::ONE;
            scene.camera.eye = glam::Vec3::new(1.5, 1.2, 2.3);
            scene.light.position = glam::Vec3::new(4.0, 8.0, 10.0);
            let mut options =
                phong::RenderOptions { width: t.size, height: t.size, aa: t.aa, ..phong::RenderOptions::default() };
            options.max_bin_entries = args::THUMBNAIL_MAX_BIN_ENTRIES;
            options.max_fill = args::THUMBNAIL_MAX_FILL;
            t.limits.apply(&mut options);
            let (image, visible) = render_seen(&scene, &options)?;
            if !visible {
                anyhow::bail!(
                    "{}: nothing visible: the mesh is degenerate (no triangle with area); no thumbnail written",
                    phong::error::shown_path(&t.input)
                );
            }
            image.save_png(&t.output)?;
            Ok(())
        }
        args::Command::Export(e) => {
            let mesh = phong::Mesh::load_with(&e.input, &e.limits.load_options())?;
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
