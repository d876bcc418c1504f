//! Whole images against OpenGL on Mesa's llvmpipe (`shared/peers/gl_ref.py`), one per line
//! of `tests/reference/cases.txt`: the same mesh and flags, rendered by the `phong` binary.
//!
//! Tolerance (the issue's, from the spread between llvmpipe and SwiftShader in
//! shared/peers/README.md): at most 2/255 in every channel on at least 99.5% of pixels, and
//! PSNR >= 40 dB. A failing case writes `expected | diff x8 | actual` side by side to
//! `target/reference-failures/NAME.png`. Run with `--nocapture` to see the figures.

use phong::Image;
use std::path::{Path, PathBuf};
use std::process::Command;

const TOLERANCE: u8 = 2;
const MIN_FRACTION_WITHIN: f64 = 0.995;
const MIN_PSNR_DB: f64 = 40.0;

struct Diff {
    max: u8,
    over: usize,
    pixels: usize,
    psnr_db: f64,
}

fn compare(a: &Image, b: &Image) -> Diff {
    assert_eq!((a.width, a.height), (b.width, b.height), "sizes differ");
    let (mut max, mut over, mut sq) = (0u8, 0usize, 0f64);
    for (pa, pb) in a.data.chunks_exact(3).zip(b.data.chunks_exact(3)) {
        let d = (0..3).map(|i| pa[i].abs_diff(pb[i])).max().unwrap();
        max = max.max(d);
        over += usize::from(d > TOLERANCE);
        sq += (0..3).map(|i| f64::from(pa[i].abs_diff(pb[i])).powi(2)).sum::<f64>();
    }
    let mse = sq / a.data.len() as f64;
    let psnr_db = if mse == 0.0 { f64::INFINITY } else { 10.0 * (255.0f64 * 255.0 / mse).log10() };
    Diff { max, over, pixels: a.data.len() / 3, psnr_db }
}

/// `expected | |expected - actual| x 8 | actual`, for a person to look at.
fn side_by_side(expected: &Image, actual: &Image) -> Image {
    let (w, h) = (expected.width as usize, expected.height as usize);
    let mut data = Vec::with_capacity(w * h * 9);
    for y in 0..h {
        let span = 3 * y * w..3 * (y + 1) * w;
        let (e, a) = (&expected.data[span.clone()], &actual.data[span]);
        data.extend_from_slice(e);
        data.extend(e.iter().zip(a).map(|(x, y)| x.abs_diff(*y).saturating_mul(8)));
        data.extend_from_slice(a);
    }
    Image { width: 3 * expected.width, height: expected.height, data }
}

fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target")
}

/// Renders `mesh` with `flags` into `out_dir/NAME.png` and compares it with the reference
/// `tests/reference/NAME.png`; a failure is described in `failures`.
fn check(name: &str, mesh: &str, flags: &[&str], failures: &mut Vec<String>) {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (out_dir, fail_dir) = (target_dir().join("reference-out"), target_dir().join("reference-failures"));
    std::fs::create_dir_all(&out_dir).unwrap();
    let actual_path = out_dir.join(format!("{name}.png"));
    let status = Command::new(env!("CARGO_BIN_EXE_phong"))
        .current_dir(here)
        .arg("render")
        .arg(mesh)
        // The references implement docs/model.md's plain area-weighted normals for files
        // without normals (the bunny): phong's crease angle of 180 is that rule.
        .args(["--crease", "180"])
        .args(flags)
        .arg("--quiet")
        .arg("-o")
        .arg(&actual_path)
        .status()
        .unwrap();
    assert!(status.success(), "{name}: phong render failed");
    let expected = Image::load_png(&here.join(format!("tests/reference/{name}.png"))).unwrap();
    let actual = Image::load_png(&actual_path).unwrap();
    let d = compare(&expected, &actual);
    println!("{name:<28} {:>4} {:>8} {:>9.2}", d.max, d.over, d.psnr_db);
    let within = 1.0 - d.over as f64 / d.pixels as f64;
    if within < MIN_FRACTION_WITHIN || d.psnr_db < MIN_PSNR_DB {
        std::fs::create_dir_all(&fail_dir).unwrap();
        let diff_path = fail_dir.join(format!("{name}.png"));
        side_by_side(&expected, &actual).save_png(&diff_path).unwrap();
        failures.push(format!(
            "{name}: {:.3}% of pixels within {TOLERANCE}/255 (want {}%), PSNR {:.2} dB (want {MIN_PSNR_DB}); see {}",
            100.0 * within,
            100.0 * MIN_FRACTION_WITHIN,
            d.psnr_db,
            diff_path.display()
        ));
    }
}

/// The lines of a cases file that are cases.
fn cases(file: &str) -> Vec<String> {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(here.join("tests/reference").join(file)).unwrap();
    text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#')).map(str::to_owned).collect()
}

#[test]
fn images_match_opengl_on_llvmpipe() {
    let mut failures = Vec::new();
    let mut count = 0;
    println!("{:<28} {:>4} {:>8} {:>9}", "case", "max", "over 2", "PSNR dB");
    for line in cases("cases.txt") {
        let words: Vec<&str> = line.split_whitespace().collect();
        check(words[0], words[1], &words[2..], &mut failures);
        count += 1;
    }
    assert!(count >= 12, "only {count} cases");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// docs/model.md's several lights against gl_ref.py --lights: each line of lights.txt in the
/// three shading models, with the same tolerance.
#[test]
fn several_lights_match_opengl_on_llvmpipe() {
    let mut failures = Vec::new();
    let mut count = 0;
    println!("{:<28} {:>4} {:>8} {:>9}", "case", "max", "over 2", "PSNR dB");
    for line in cases("lights.txt") {
        let words: Vec<&str> = line.split_whitespace().collect();
        let split = words.iter().position(|&w| w == "--").expect("a -- before phong's light flags");
        let (name, mesh) = (words[0], words[1]);
        for shading in ["flat", "gouraud", "phong"] {
            let mut flags: Vec<&str> = words[3..split].to_vec();
            flags.extend(["--shading", shading]);
            flags.extend(&words[split + 1..]);
            check(&format!("{name}_{shading}"), mesh, &flags, &mut failures);
            count += 1;
        }
    }
    assert!(count >= 21, "only {count} cases");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The comparison itself can fail: a one-pixel change of 3/255 is seen, a black image is not
/// taken for a reference.
#[test]
fn the_comparison_notices_differences() {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let reference = Image::load_png(&here.join("tests/reference/sphere_gold_phong.png")).unwrap();
    let mut nudged = reference.clone();
    nudged.data[3 * (128 * 256 + 128)] ^= 3;
    let d = compare(&reference, &nudged);
    assert_eq!((d.max, d.over), (3, 1));
    let black = Image { data: vec![0; reference.data.len()], ..reference.clone() };
    let d = compare(&reference, &black);
    assert!(d.psnr_db < MIN_PSNR_DB && d.over > reference.data.len() / 3 / 200);
}
