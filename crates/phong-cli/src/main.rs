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

fn run(cli: args::Cli) -> Result<()> {
    match cli.command {
        args::Command::Render(render) => {
            if let Some(n) = render.threads {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(usize::from(n))
                    .build_global()
                    .context("starting threads")?;
            }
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
