//! The `phong` command line: parses flags, turns them into a validated job, hands it to the
//! library and reports the outcome. All rendering lives in the `phong` library crate.

mod args;
mod bench;
mod export;
mod job;
mod lights;
mod materials;
mod output;
mod probe;
mod render;
mod sheet;
mod thumbnail;
mod turntable;
#[cfg(feature = "viewer")]
mod view;
mod web;

use anyhow::Result;
use clap::Parser;
use std::process::ExitCode;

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

fn run(cli: args::Cli) -> Result<()> {
    match cli.command {
        args::Command::Render(r) => {
            output::set_threads(r.threads)?;
            match r.plan()? {
                job::Plan::Single(job) => render::run_job(&job),
                job::Plan::Batch(batch) => render::run_batch(&r, &batch),
            }
        }
        args::Command::Bench(b) => bench::run_bench(*b),
        args::Command::Probe(p) => probe::run(&p),
        args::Command::Web(w) => web::run(&w),
        args::Command::Thumbnail(t) => thumbnail::run(&t),
        args::Command::Export(e) => export::run(&e),
        args::Command::Materials(m) => materials::run(&m),
        args::Command::Sheet(s) => sheet::run(&s),
        args::Command::Turntable(t) => turntable::run(&t),
        args::Command::View(v) => {
            output::set_threads(v.render.threads)?;
            #[cfg(feature = "viewer")]
            return view::run(&v);
            #[cfg(not(feature = "viewer"))]
            anyhow::bail!(
                "this phong was built without its viewer (cargo feature `viewer`); `phong render` draws to a file"
            )
        }
    }
}
