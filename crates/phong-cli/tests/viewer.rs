//! `phong view` for real, under Xvfb: start it, send keys and drags with xdotool (XTEST, as a
//! user's keyboard and mouse), capture the window with xwd, and compare the pixels with
//! `phong render` of the same settings.
//!
//! Needs `Xvfb`, `xdotool` and `xwd` (Debian: xvfb, xdotool, x11-apps). Without them these
//! tests say so and pass, unless `PHONG_VIEWER_TESTS=require` (as `.ci/run` sets), where a
//! missing tool is a failure.
#![cfg(feature = "viewer")]

use phong::Image;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

fn have(tool: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {tool}")]).output().is_ok_and(|o| o.status.success())
}

/// Whether the tools are here; panics if they must be and are not.
fn tools() -> bool {
    let missing: Vec<&str> = ["Xvfb", "xdotool", "xwd"].into_iter().filter(|t| !have(t)).collect();
    if missing.is_empty() {
        return true;
    }
    let message = format!("viewer tests need {} (apt install xvfb xdotool x11-apps)", missing.join(", "));
    assert!(std::env::var("PHONG_VIEWER_TESTS").as_deref() != Ok("require"), "{message}");
    eprintln!("skipped: {message}");
    false
}

/// An X server of our own, on a display number it picks; stopped on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Self {
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "800x600x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting Xvfb");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let display = format!(":{}", line.trim());
        assert!(line.trim().parse::<u32>().is_ok(), "Xvfb said '{line}'");
        Self { child, display }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The viewer, with its `--stats` lines arriving on a channel.
struct Viewer<'a> {
    child: Child,
    lines: Receiver<String>,
    x: &'a Xvfb,
    window: String,
    frames: usize,
    dir: &'a Path,
}

impl<'a> Viewer<'a> {
    fn start(x: &'a Xvfb, dir: &'a Path, args: &[&str]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_phong"))
            .current_dir(dir)
            .env("DISPLAY", &x.display)
            .args(["view", "--stats"])
            .args(args)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let (send, lines) = channel();
        let stderr = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if send.send(line).is_err() {
                    break;
                }
            }
        });
        let search = Command::new("xdotool")
            .env("DISPLAY", &x.display)
            .args(["search", "--sync", "--name", "^phong"])
            .output()
            .unwrap();
        let window = String::from_utf8_lossy(&search.stdout).lines().next().unwrap_or_default().to_owned();
        assert!(!window.is_empty(), "no phong window");
        let mut v = Self { child, lines, x, window, frames: 0, dir };
        v.xdotool(&["windowfocus", "--sync", &v.window.clone()]);
        v.wait_frames(1);
        v
    }

    fn xdotool(&self, args: &[&str]) {
        let o = Command::new("xdotool").env("DISPLAY", &self.x.display).args(args).output().unwrap();
        assert!(o.status.success(), "xdotool {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }

    /// Waits for `n` more frames, then for the viewer to go quiet (no frame for 300 ms).
    /// Returns the lines that were not frame reports.
    fn wait_frames(&mut self, n: usize) -> Vec<String> {
        let deadline = Instant::now() + Duration::from_secs(20);
        let (target, mut other) = (self.frames + n, Vec::new());
        loop {
            let wait = if self.frames >= target { Duration::from_millis(300) } else { Duration::from_secs(1) };
            match self.lines.recv_timeout(wait) {
                Ok(line) if line.starts_with("phong: frame ") => self.frames += 1,
                Ok(line) => other.push(line),
                Err(_) if self.frames >= target => return other,
                Err(_) => {
                    assert!(Instant::now() < deadline, "waited for frame {target}, got {}; {other:?}", self.frames)
                }
            }
        }
    }

    fn key(&mut self, key: &str) {
        self.xdotool(&["key", "--clearmodifiers", key]);
        self.wait_frames(1);
    }

    /// The window's pixels, from `xwd` (ZPixmap, 32 bits per pixel, the X server's byte order).
    fn capture(&self) -> Image {
        let o = Command::new("xwd")
            .env("DISPLAY", &self.x.display)
            .args(["-silent", "-id", &self.window])
            .output()
            .unwrap();
        assert!(o.status.success());
        parse_xwd(&o.stdout)
    }

    fn render(&self, args: &[&str]) -> Image {
        let o = Command::new(env!("CARGO_BIN_EXE_phong"))
            .current_dir(self.dir)
            .args(["render", "-q", "-o", "expected.png"])
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        Image::load_png(&self.dir.join("expected.png")).unwrap()
    }
}

impl Drop for Viewer<'_> {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn parse_xwd(d: &[u8]) -> Image {
    let field = |i: usize| u32::from_be_bytes([d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]]);
    let (header, width, height, byte_order, bpp, bpl, ncolors) =
        (field(0), field(4), field(5), field(7), field(11), field(12), field(19));
    assert_eq!(bpp, 32, "expected a 24-bit visual in 32-bit pixels");
    let masks = (field(14), field(15), field(16));
    assert_eq!(masks, (0xff0000, 0xff00, 0xff));
    let start = header as usize + ncolors as usize * 12;
    let mut data = Vec::with_capacity((width * height * 3) as usize);
    for y in 0..height as usize {
        for x in 0..width as usize {
            let b = &d[start + y * bpl as usize + 4 * x..][..4];
            let p = if byte_order == 0 {
                u32::from_le_bytes([b[0], b[1], b[2], b[3]])
            } else {
                u32::from_be_bytes([b[0], b[1], b[2], b[3]])
            };
            data.extend_from_slice(&[(p >> 16) as u8, (p >> 8) as u8, p as u8]);
        }
    }
    Image { width, height, data }
}

fn rows_that_differ(a: &Image, b: &Image) -> Vec<u32> {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let row = 3 * a.width as usize;
    (0..a.height).filter(|&y| a.data[y as usize * row..][..row] != b.data[y as usize * row..][..row]).collect()
}

/// Overlay on and off, the shading keys, a drag, Ctrl+S and its `phong render` command, quit.
#[test]
fn the_viewer_shows_what_phong_render_draws() {
    if !tools() {
        return;
    }
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut v = Viewer::start(&x, d, &["teapot", "--size", "320x240"]);
    let plain = v.render(&["teapot", "--size", "320x240"]);

    // At start the status line is drawn over the bottom of the render, and only there.
    let with_overlay = v.capture();
    let rows = rows_that_differ(&with_overlay, &plain);
    assert!(!rows.is_empty(), "no status line");
    assert!(rows.iter().all(|&y| y >= 240 - 40), "the overlay reaches row {}", rows[0]);
    // Tab hides it: the window is then exactly `phong render`.
    v.key("Tab");
    assert!(
        v.capture() == plain,
        "the window differs from phong render on rows {:?}",
        rows_that_differ(&v.capture(), &plain)
    );

    // F: flat shading, as `--shading flat`.
    v.key("f");
    let flat = v.render(&["teapot", "--size", "320x240", "--shading", "flat"]);
    assert!(v.capture() == flat, "flat differs on rows {:?}", rows_that_differ(&v.capture(), &flat));
    v.key("p");
    assert!(v.capture() == plain);

    // A drag orbits the camera; Ctrl+S saves the view and prints the command that redraws it.
    let w = v.window.clone();
    v.xdotool(&["mousemove", "--window", &w, "100", "100"]);
    v.xdotool(&["mousedown", "1"]);
    v.xdotool(&["mousemove", "--window", &w, "160", "130"]);
    v.xdotool(&["mouseup", "1"]);
    v.wait_frames(1);
    let dragged = v.capture();
    assert!(dragged != plain, "the drag changed nothing");
    v.xdotool(&["key", "--clearmodifiers", "ctrl+s"]);
    let deadline = Instant::now() + Duration::from_secs(10);
    let saved = loop {
        let line = v.lines.recv_timeout(Duration::from_secs(10)).expect("no line after Ctrl+S");
        if let Some(cmd) = line.split("the same image: ").nth(1) {
            break cmd.to_owned();
        }
        assert!(Instant::now() < deadline);
    };
    assert!(saved.contains("--eye=") && saved.starts_with("phong render teapot"), "{saved}");
    let args: Vec<&str> = saved.split(' ').skip(2).take_while(|a| *a != "-o").collect();
    let expected = v.render(&args);
    assert!(
        dragged == expected,
        "after the drag the window differs from `{saved}` on rows {:?}",
        rows_that_differ(&dragged, &expected)
    );
    assert!(Image::load_png(&d.join("phong-view-001.png")).unwrap() == expected);

    // Tab brings the overlay back.
    v.key("Tab");
    assert!(!rows_that_differ(&v.capture(), &expected).is_empty());

    v.xdotool(&["key", "q"]);
    let start = Instant::now();
    loop {
        if let Some(status) = v.child.try_wait().unwrap() {
            assert!(status.success(), "{status}");
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "Q did not quit");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A click (a press and release without a move) explains the pixel in a panel over the top
/// left of the picture; Esc closes the panel (and does not quit); a second light's drag, after
/// L, moves that light and not the first.
#[test]
fn a_click_explains_a_pixel_and_l_picks_the_light() {
    if !tools() {
        return;
    }
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let args = ["sphere:32x16", "--size", "240x180", "--sun=0,0,1:ld=0.2,0.2,0.6", "--light", "10,10,0"];
    let mut v = Viewer::start(&x, dir.path(), &args);
    v.key("Tab");
    let plain = v.render(&args);
    assert!(v.capture() == plain);
    let w = v.window.clone();
    v.xdotool(&["mousemove", "--window", &w, "120", "90"]);
    v.xdotool(&["click", "1"]);
    v.wait_frames(1);
    let rows = rows_that_differ(&v.capture(), &plain);
    assert!(rows.len() > 60 && rows[0] < 20, "no panel at the top: rows {rows:?}");
    v.key("Escape");
    assert!(v.capture() == plain, "Esc left rows {:?}", rows_that_differ(&v.capture(), &plain));
    assert!(v.child.try_wait().unwrap().is_none(), "Esc with a panel open quit");
    // L, then a right drag moves the second light (the sun: --sun lights follow --light ones)
    // only, its direction as a position would move.
    v.key("l");
    v.xdotool(&["mousedown", "3"]);
    v.xdotool(&["mousemove", "--window", &w, "60", "90"]);
    v.xdotool(&["mouseup", "3"]);
    v.wait_frames(1);
    let moved = v.capture();
    assert!(moved != plain, "the drag moved nothing");
    // 60 pixels left of a 240-pixel window is 5 units: the sun now shines from (-5, 0, 1).
    let expect = v.render(&["sphere:32x16", "--size", "240x180", "--sun=-5,0,1:ld=0.2,0.2,0.6", "--light", "10,10,0"]);
    assert!(moved == expect, "after L and the drag, rows {:?} differ", rows_that_differ(&moved, &expect));
}

/// Materials, terms and the help box: `]` from gold is silver; `A` drops the ambient term.
#[test]
fn keys_for_materials_terms_and_help() {
    if !tools() {
        return;
    }
    let x = Xvfb::start();
    let dir = tempfile::tempdir().unwrap();
    let mut v = Viewer::start(&x, dir.path(), &["sphere:32x16", "--size", "200x150"]);
    v.key("Tab");
    v.key("bracketright");
    assert!(v.capture() == v.render(&["sphere:32x16", "--size", "200x150", "--material", "silver"]));
    v.key("a");
    v.key("b");
    let expect = v.render(&[
        "sphere:32x16",
        "--size",
        "200x150",
        "--material",
        "silver",
        "--terms",
        "diffuse,specular",
        "--specular",
        "blinn",
    ]);
    assert!(v.capture() == expect);
    v.key("h");
    let rows = rows_that_differ(&v.capture(), &expect);
    assert!(rows.len() > 100, "the help box covers most rows: {}", rows.len());
    v.key("h");
    assert!(v.capture() == expect);
}

#[test]
fn without_a_display_it_says_so_and_suggests_render() {
    let o = Command::new(env!("CARGO_BIN_EXE_phong"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .args(["view"])
        .output()
        .unwrap();
    let mut err = String::new();
    o.stderr.as_slice().read_to_string(&mut err).unwrap();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("no display") && err.contains("phong render"), "{err}");
    assert_eq!(err.lines().count(), 1);
}
