//! Where a command's results go: standard output, PNG files, progress on a terminal, and
//! the thread pool they are made with.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Writes `text` to standard output. A reader that has gone (`phong bench | head -1`) is no
/// error: it wanted no more (`println!` panicked there).
pub fn print_out(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        done => done.context("writing to standard output"),
    }
}

pub fn secs(since: Instant) -> f64 {
    since.elapsed().as_secs_f64()
}

/// Writes a PNG to a file, atomically, or to standard output for `-`.
pub fn write_image(image: &phong::Image, path: &Path) -> Result<()> {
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
pub fn show_progress(quiet: bool) -> bool {
    use std::io::IsTerminal;
    !quiet && std::io::stderr().is_terminal()
}

pub fn set_threads(threads: Option<u16>) -> Result<()> {
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new().num_threads(usize::from(n)).build_global().context("starting threads")?;
    }
    Ok(())
}
