//! `phong render`: one job (a mesh or a scene to a PNG), or a batch of files.

use crate::args;
use crate::job;
use crate::output::{show_progress, write_image};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Renders `job`, with a warning beside the image when nothing of the scene can show (a
/// degenerate mesh, or one outside the view), which a blank image would not say.
pub fn render_job(job: &job::Job) -> Result<(phong::Image, Option<String>)> {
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
pub fn render_seen(scene: &phong::Scene, options: &phong::RenderOptions) -> Result<(phong::Image, bool)> {
    let mut renderer = phong::Renderer::new();
    let image = renderer.render(scene, options)?;
    Ok((image, renderer.last_frame().drawn > 0))
}

/// Renders one job and says what it wrote.
pub fn run_job(job: &job::Job) -> Result<()> {
    let start = Instant::now();
    let (image, blank) = render_job(job)?;
    let elapsed = start.elapsed();
    match &job.output {
        job::Output::Stdout => write_image(&image, Path::new("-"))?,
        job::Output::File(path) => write_image(&image, path)?,
    }
    if !job.quiet {
        for w in job.warnings.iter().chain(&blank) {
            eprintln!("phong: warning: {}", phong::error::one_line(w));
        }
        let triangles: usize = job.scene.objects.iter().map(|o| o.mesh.triangles().len()).sum();
        let dest = match &job.output {
            job::Output::Stdout => "standard output".to_owned(),
            job::Output::File(p) => phong::error::shown_path(p),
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
pub fn run_batch(render: &args::RenderArgs, batch: &job::Batch) -> Result<()> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let files = &batch.files;
    let progress = show_progress(render.quiet);
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    // Outputs are unique by name (`job::Batch`); a name that reaches a file this run already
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
        let result = crate::panics::caught(|| {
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
