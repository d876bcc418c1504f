//! The `phong` command line: parses flags, turns them into a validated job, hands it to the
//! library and reports the outcome. All rendering lives in the `phong` library crate.

mod args;

use anyhow::{Context, Result};
use clap::Parser;
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("phong: error: {e:#}");
            ExitCode::FAILURE
        }
    }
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
    let job = b.render.into_job()?;
    for _ in 0..b.warmup {
        phong::render(&job.scene, &job.options)?;
    }
    let mut ms = Vec::with_capacity(b.frames as usize);
    for _ in 0..b.frames {
        let start = Instant::now();
        let image = phong::render(&job.scene, &job.options)?;
        ms.push(start.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(image);
    }
    ms.sort_by(f64::total_cmp);
    let mid = ms.len() / 2;
    let median = if ms.len() % 2 == 1 { ms[mid] } else { (ms[mid - 1] + ms[mid]) / 2.0 };
    let (min, max) = (ms[0], ms[ms.len() - 1]);
    let triangles: usize = job.scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    let name = job.scene.objects.iter().map(|o| o.mesh.name.as_str()).collect::<Vec<_>>().join("+");
    let (o, threads) = (&job.options, rayon::current_num_threads());
    let size = format!("{}x{}", o.width, o.height);
    if b.json {
        println!(
            "{{\"mesh\": \"{name}\", \"triangles\": {triangles}, \"size\": \"{size}\", \"shading\": \"{:?}\", \"specular\": \"{:?}\", \"threads\": {threads}, \"frames\": {}, \"ms_median\": {median:.3}, \"ms_min\": {min:.3}, \"ms_max\": {max:.3}}}",
            o.shading, o.specular, b.frames
        );
    } else {
        println!(
            "{name} ({triangles} tris) {size} {:?}/{:?}, {threads} threads: {median:.2} ms/frame median over {} (min {min:.2}, max {max:.2})",
            o.shading, o.specular, b.frames
        );
    }
    Ok(())
}

fn run(cli: args::Cli) -> Result<()> {
    match cli.command {
        args::Command::Render(render) => {
            set_threads(render.threads)?;
            let job = render.into_job()?;
            let start = Instant::now();
            let image = phong::render(&job.scene, &job.options)?;
            let elapsed = start.elapsed();
            match &job.output {
                args::Output::Stdout => {
                    let mut out = std::io::stdout().lock();
                    image.write_png(&mut out)?;
                    out.flush().context("writing to standard output")?;
                }
                args::Output::File(path) => image.save_png(path)?,
            }
            if !job.quiet {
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
        args::Command::Bench(b) => run_bench(*b),
        args::Command::Export(e) => {
            let mesh = phong::Mesh::load(&e.input)?;
            if e.output.as_os_str() == "-" {
                mesh.write_obj(std::io::BufWriter::new(std::io::stdout().lock()))
                    .context("writing to standard output")?;
            } else {
                let dir = e.output.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
                let mut tmp = tempfile::NamedTempFile::new_in(dir).with_context(|| dir.display().to_string())?;
                mesh.write_obj(std::io::BufWriter::new(tmp.as_file_mut()))
                    .with_context(|| e.output.display().to_string())?;
                tmp.persist(&e.output).with_context(|| e.output.display().to_string())?;
            }
            Ok(())
        }
        args::Command::Materials(m) => {
            print!("{}", args::materials_table(m.lecture));
            Ok(())
        }
    }
}
