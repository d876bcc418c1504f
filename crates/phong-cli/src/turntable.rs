//! `phong turntable`: N frames of the camera (or the light) circling the scene, written as an
//! animated PNG, a GIF, or a numbered PNG sequence, with a progress bar on a terminal.

use crate::args;
use crate::job::Job;
use crate::output::{secs, set_threads, show_progress};
use anyhow::{bail, Context, Result};
use phong::figure::{orbit, AnimationFormat, AnimationWriter, Orbit};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where the frames go.
#[derive(Debug, PartialEq, Eq)]
pub enum Target {
    /// One animated file.
    Animation(PathBuf, AnimationFormat),
    /// Numbered PNGs: the pattern's `%d` / `%0Nd` replaced by the frame number (from 0).
    Sequence(String),
}

impl Target {
    /// `spin.png` / `spin.apng` / `spin.gif`: an animation; a pattern with `%d` or `%04d`, or a
    /// folder (existing, or ending in `/`): a sequence (`frame_0000.png` in the folder).
    pub fn parse(output: &Path) -> Result<Self> {
        let s = output.to_string_lossy();
        if s.contains('%') {
            pattern_width(&s)
                .with_context(|| format!("{s}: a sequence pattern has one %d or %0Nd, like frames/%04d.png"))?;
            if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the folder", dir.display()))?;
            }
            return Ok(Self::Sequence(s.into_owned()));
        }
        if output.is_dir() || s.ends_with('/') {
            std::fs::create_dir_all(output).with_context(|| format!("{s}: cannot create the folder"))?;
            return Ok(Self::Sequence(output.join("frame_%04d.png").to_string_lossy().into_owned()));
        }
        match AnimationFormat::from_path(output) {
            Some(f) => Ok(Self::Animation(output.to_owned(), f)),
            None => bail!("{s}: write .png (animated PNG), .gif, or a sequence like frames/%04d.png"),
        }
    }
}

/// The width of the pattern's one `%d` (`%04d` -> 4, `%d` -> 0).
fn pattern_width(p: &str) -> Option<usize> {
    let (_, rest) = p.split_once('%')?;
    if rest.contains('%') {
        return None;
    }
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    rest[digits.len()..].starts_with('d').then(|| digits.parse().unwrap_or(0))
}

/// The file name of frame `i` of a sequence pattern.
pub fn frame_name(pattern: &str, i: u32) -> String {
    let width = pattern_width(pattern).unwrap_or(0);
    let (head, rest) = pattern.split_once('%').unwrap_or((pattern, ""));
    let tail = rest.trim_start_matches(|c: char| c.is_ascii_digit()).strip_prefix('d').unwrap_or(rest);
    format!("{head}{i:0width$}{tail}")
}

/// The turntable's settings.
pub struct Spin {
    pub frames: u32,
    pub fps: u32,
    pub orbit: Orbit,
    pub degrees: f64,
    pub progress: bool,
}

fn bar(done: u32, total: u32, start: Instant) {
    let width = 30;
    let filled = (done as usize * width) / total.max(1) as usize;
    eprint!(
        "\r\x1b[Kphong: [{}{}] {done}/{total} frames, {:.1} s",
        "#".repeat(filled),
        "-".repeat(width - filled),
        start.elapsed().as_secs_f64()
    );
}

/// Renders and writes the turntable; returns what it wrote, for the closing line.
pub fn write_frames(job: &Job, target: &Target, spin: &Spin) -> Result<String> {
    let mut renderer = phong::Renderer::new();
    let start = Instant::now();
    let step = spin.degrees / f64::from(spin.frames);
    let frame = |renderer: &mut phong::Renderer, i: u32| -> phong::Result<phong::Image> {
        let scene = orbit(&job.scene, spin.orbit, step * f64::from(i));
        renderer.render(&scene, &job.options)
    };
    let result = match target {
        Target::Sequence(pattern) => {
            // All the frames or none: a failure or an interruption removes those written.
            let mut sequence = phong::Sequence::new();
            for i in 0..spin.frames {
                let name = frame_name(pattern, i);
                sequence.save_png(&frame(&mut renderer, i)?, Path::new(&name))?;
                if spin.progress {
                    bar(i + 1, spin.frames, start);
                }
            }
            sequence.complete();
            format!("{} .. {}", frame_name(pattern, 0), frame_name(pattern, spin.frames - 1))
        }
        Target::Animation(path, format) => {
            // Frames are rendered and encoded one at a time into a temporary file that
            // replaces `path` only when the last one is in.
            let mut failure = None;
            let written = phong::write_atomically(path, |out| {
                let o = &job.options;
                let run = || -> phong::Result<()> {
                    let mut w = AnimationWriter::new(out, *format, o.width, o.height, spin.frames, spin.fps)?;
                    for i in 0..spin.frames {
                        w.push(&frame(&mut renderer, i)?)?;
                        if spin.progress {
                            bar(i + 1, spin.frames, start);
                        }
                    }
                    w.finish()
                };
                run().map_err(|e| {
                    let io = std::io::Error::other(e.to_string());
                    failure = Some(e);
                    io
                })
            });
            if let Some(e) = failure {
                return Err(e.into());
            }
            written?;
            path.display().to_string()
        }
    };
    if spin.progress {
        eprint!("\r\x1b[K");
    }
    Ok(result)
}

/// `phong turntable`.
pub fn run(t: &args::TurntableArgs) -> Result<()> {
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
    let target = Target::parse(&out)?;
    let spin = Spin {
        frames: t.frames,
        fps: t.fps,
        orbit: match t.orbit {
            args::OrbitArg::Camera => phong::figure::Orbit::Camera,
            args::OrbitArg::Light => phong::figure::Orbit::Light,
        },
        degrees: f64::from(t.degrees),
        progress: show_progress(t.render.quiet),
    };
    let wrote = write_frames(&job, &target, &spin)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_patterns() {
        assert_eq!(frame_name("f/%04d.png", 7), "f/0007.png");
        assert_eq!(frame_name("spin_%d.png", 12), "spin_12.png");
        assert_eq!(pattern_width("a%3d"), Some(3));
        assert_eq!(pattern_width("a%s"), None);
        assert_eq!(pattern_width("%d%d"), None);
        assert!(matches!(Target::parse(Path::new("x.gif")).unwrap(), Target::Animation(_, AnimationFormat::Gif)));
        assert!(matches!(Target::parse(Path::new("x.png")).unwrap(), Target::Animation(_, AnimationFormat::Apng)));
        assert!(Target::parse(Path::new("x.mp4")).is_err());
        assert!(Target::parse(Path::new("x%q.png")).is_err());
    }
}
