//! `phong web`'s page in a real browser: Debian's Chromium, headless, drawing WebGL 2.0 with
//! SwiftShader, driven by playwright-core (`tests/web/drive.js`). Its canvas must match
//! `phong render` of the same flags within the references' tolerance (2/255 on 99.5% of
//! pixels, PSNR of at least 40 dB), and its shader panel must compile, show errors and reset.
//!
//! Needs `node`, `/usr/bin/chromium` (or `$CHROMIUM`) and playwright-core (`npm ci` in
//! `tests/web`, or `$PHONG_WEB_NODE_MODULES`). Without them these tests say so and pass,
//! unless `PHONG_WEB_TESTS=require` (as `.ci/run` sets).

use phong::Image;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;

const TOLERANCE: u8 = 2;
const MIN_FRACTION_WITHIN: f64 = 0.995;
const MIN_PSNR_DB: f64 = 40.0;

fn here() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Whether the browser and its driver are here; panics if they must be and are not.
fn tools() -> bool {
    let modules =
        std::env::var("PHONG_WEB_NODE_MODULES").map_or_else(|_| here().join("tests/web/node_modules"), PathBuf::from);
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let node = Command::new("node").arg("--version").output().is_ok_and(|o| o.status.success());
    let mut missing = Vec::new();
    if !node {
        missing.push("node");
    }
    if !Path::new(&chromium).exists() {
        missing.push("chromium");
    }
    if !modules.join("playwright-core").exists() {
        missing.push("playwright-core (npm ci in crates/phong-cli/tests/web)");
    }
    if missing.is_empty() {
        return true;
    }
    let message = format!("web tests need {}", missing.join(", "));
    assert!(std::env::var("PHONG_WEB_TESTS").as_deref() != Ok("require"), "{message}");
    eprintln!("skipped: {message}");
    false
}

fn phong(dir: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_phong")).current_dir(dir).args(args).output().unwrap();
    assert!(o.status.success(), "phong {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

/// Runs `steps` on the page `page` in the browser; returns drive.js's results.
fn drive(dir: &Path, page: &str, steps: &Value) -> Value {
    let steps_path = dir.join("steps.json");
    std::fs::write(&steps_path, steps.to_string()).unwrap();
    let o = Command::new("node")
        .arg(here().join("tests/web/drive.js"))
        .arg(dir.join(page))
        .arg(dir)
        .arg(&steps_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "drive.js: {}", String::from_utf8_lossy(&o.stderr));
    let results: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(results["errors"], json!([]), "the page threw");
    assert_eq!(results["requests"], json!([]), "the page reached for the network");
    results
}

/// (share of pixels within 2/255, PSNR) of two images of one size.
fn compare(a: &Image, b: &Image) -> (f64, f64) {
    assert_eq!((a.width, a.height), (b.width, b.height), "sizes differ");
    let (mut over, mut sq) = (0usize, 0f64);
    for (pa, pb) in a.data.chunks_exact(3).zip(b.data.chunks_exact(3)) {
        over += usize::from((0..3).any(|i| pa[i].abs_diff(pb[i]) > TOLERANCE));
        sq += (0..3).map(|i| f64::from(pa[i].abs_diff(pb[i])).powi(2)).sum::<f64>();
    }
    let mse = sq / a.data.len() as f64;
    let psnr = if mse == 0.0 { f64::INFINITY } else { 10.0 * (255.0f64 * 255.0 / mse).log10() };
    (1.0 - over as f64 / (a.data.len() / 3) as f64, psnr)
}

/// The page of each kind of mesh, in every shading and specular model, against `phong
/// render` with the same flags; and the canvas is exactly `--size` at devicePixelRatio 1.
#[test]
fn the_page_draws_what_phong_renders() {
    if !tools() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(here().join("tests/data/bunny.obj"), d.join("bunny.obj")).unwrap();
    phong(d, &["export", "cube", "-o", "cube.stl"]);
    phong(d, &["export", "torus:32x16", "-o", "torus.glb"]);
    // Vertex colours (docs/model.md): a sphere coloured by its position.
    let sphere = phong::Mesh::load("sphere:32x16").unwrap();
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        sphere.positions().len(),
        sphere.triangles().len()
    );
    for (p, n) in sphere.positions().iter().zip(sphere.normals()) {
        let c = (*p * 0.5 + glam::Vec3::splat(0.5)) * 255.0;
        ply += &format!("{} {} {} {} {} {} {} {} {}\n", p.x, p.y, p.z, n.x, n.y, n.z, c.x as u8, c.y as u8, c.z as u8);
    }
    for t in sphere.triangles() {
        ply += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    std::fs::write(d.join("colored.ply"), ply).unwrap();
    let mut failures = Vec::new();
    for (mesh, extra) in [
        ("sphere:48x24", &[][..]),
        ("teapot:6", &["--material", "jade"][..]),
        ("bunny.obj", &["--material", "emerald", "--crease", "180"][..]),
        ("cube.stl", &["--view", "iso"][..]),
        ("torus.glb", &["--material", "ruby", "--eye", "0.4,1.5,2"][..]),
        ("colored.ply", &["--eye", "1,1,2.5"][..]),
    ] {
        let base: Vec<&str> = [&[mesh, "--size", "160x120"][..], extra].concat();
        phong(d, &[&["web"][..], &base, &["-o", "page.html", "-q"]].concat());
        let mut steps = Vec::new();
        let cases: Vec<(&str, &str)> =
            ["flat", "gouraud", "phong"].iter().flat_map(|s| [(*s, "phong"), (*s, "blinn")]).collect();
        for (k, (shading, specular)) in cases.iter().enumerate() {
            steps.push(json!({"set": {"shading": shading, "specular": specular}}));
            steps.push(json!({"snapshot": format!("web{k}")}));
        }
        let results = drive(d, "page.html", &json!(steps));
        let c = &results["canvas"];
        assert_eq!(
            (&c["buffer"], &c["client"], &c["dpr"]),
            (&json!([160, 120]), &json!([160, 120]), &json!(1)),
            "{mesh}"
        );
        for (k, (shading, specular)) in cases.iter().enumerate() {
            let png = format!("phong{k}.png");
            phong(
                d,
                &[&["render"][..], &base, &["--shading", shading, "--specular", specular, "-q", "-o", &png]].concat(),
            );
            let (within, psnr) = compare(
                &Image::load_png(&d.join(format!("web{k}.png"))).unwrap(),
                &Image::load_png(&d.join(&png)).unwrap(),
            );
            println!("{mesh:<14} {shading:<8} {specular:<6} {:.4} within 2/255, PSNR {psnr:.1} dB", within);
            if within < MIN_FRACTION_WITHIN || psnr < MIN_PSNR_DB {
                failures.push(format!("{mesh} {shading} {specular}: {within:.4} within, PSNR {psnr:.1}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Several lights (a point key, a directional fill, a spot), two objects, global ambient:
/// the page's own comparison with its embedded image, in each shading model.
#[test]
fn the_page_has_the_scenes_lights() {
    if !tools() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = here().join("../../examples/lights.toml");
    for shading in ["flat", "gouraud", "phong"] {
        phong(
            d,
            &["web", scene.to_str().unwrap(), "--size", "240x150", "--shading", shading, "-o", "lights.html", "-q"],
        );
        let results = drive(d, "lights.html", &json!([{"compare": "first"}]));
        let (within, psnr) =
            (results["first"]["within2"].as_f64().unwrap(), results["first"]["psnr"].as_f64().unwrap_or(f64::INFINITY));
        println!("lights {shading}: {within:.4} within 2/255, PSNR {psnr:.1} dB");
        assert!(within >= MIN_FRACTION_WITHIN && psnr >= MIN_PSNR_DB, "{shading}: {within}, {psnr}");
    }
}

/// The shader panel: a broken edit shows the compiler's error with its line and keeps the
/// last frame; an edit of the model changes `compare()`; Reset restores it; an exercise
/// starts from the marked part left out, and phong's solution brings the image back.
#[test]
fn the_shader_panel_compiles_as_you_type() {
    if !tools() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    phong(d, &["web", "sphere:48x24", "--size", "160x120", "--lang", "es", "-o", "page.html", "-q"]);
    let html = std::fs::read_to_string(d.join("page.html")).unwrap();
    let fragment = include_str!("../web/phong.frag");
    let illumination = include_str!("../web/illumination.glsl");
    let source = format!("{illumination}\n{fragment}");
    let broken = source.replace("vec3 c = shade(vPos, n, vTint);", "vec3 c = shade(vPos, n)\n    oops;");
    let doubled = source
        .replace("vec3 diffuse = Kd * Ld[i] * max(NdotL, 0.0);", "vec3 diffuse = 2.0 * Kd * Ld[i] * max(NdotL, 0.0);");
    assert!(broken != source && doubled != source);
    let steps = json!([
        {"compare": "start"},
        {"eval": "document.getElementById('fs').value", "name": "shown"},
        {"edit": ["fs", broken]},
        {"eval": "document.getElementById('fs-error').textContent", "name": "error"},
        {"compare": "broken"},
        {"edit": ["fs", doubled]},
        {"compare": "doubled"},
        {"click": "#reset"},
        {"compare": "reset"},
        {"select": ["#exercise", "phong-shading"]},
        {"eval": "document.getElementById('fs').value", "name": "exercise_text"},
        {"compare": "exercise"},
        {"click": "#solution"},
        {"compare": "solution"},
        {"eval": "document.documentElement.lang + ' ' + document.querySelector('[data-t=shading]').textContent", "name": "lang"},
    ]);
    let r = drive(d, "page.html", &steps);
    let within = |k: &str| r[k]["within2"].as_f64().unwrap();
    assert!(within("start") >= MIN_FRACTION_WITHIN, "{}", r["start"]);
    assert_eq!(r["shown"].as_str().unwrap(), source, "the panel shows phong's shaders");
    let error = r["error"].as_str().unwrap();
    let oops = broken.lines().position(|l| l.contains("oops")).unwrap() + 1;
    assert!(
        error.contains("ERROR") && (error.contains(&format!(":{oops}:")) || error.contains(&format!(":{}:", oops - 1))),
        "line {oops}: {error}"
    );
    assert_eq!(within("broken"), within("start"), "a broken edit changed the frame");
    assert!(within("doubled") < within("start") - 0.05, "doubling the diffuse term left {}", r["doubled"]);
    assert_eq!(within("reset"), within("start"), "Reset did not restore phong's shaders");
    let exercise = r["exercise_text"].as_str().unwrap();
    assert!(
        exercise.contains("// EXERCISE: light this pixel") && !exercise.contains("vec3 c = shade(vPos, n, vTint);"),
        "{exercise}"
    );
    assert!(within("exercise") < within("start") - 0.05, "the exercise's starting point draws phong's image");
    assert_eq!(within("solution"), within("start"));
    assert_eq!(r["lang"], "es Sombreado");
    assert!(html.len() < 1_500_000);
}

/// The page of the 20k-triangle sphere is under 1.5 MB, and refers to nothing outside it.
#[test]
fn the_page_is_small_and_self_contained() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    phong(d, &["web", "sphere:128x80", "-o", "sphere.html", "-q"]);
    let html = std::fs::read_to_string(d.join("sphere.html")).unwrap();
    assert!(html.len() < 1_500_000, "{} bytes", html.len());
    for outside in ["http://", "https://", "<link", "src=\"", "@import", "url("] {
        assert!(!html.contains(outside), "the page refers outside itself: {outside}");
    }
    let e =
        Command::new(env!("CARGO_BIN_EXE_phong")).current_dir(d).args(["web", "sphere", "--aa", "4"]).output().unwrap();
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("--aa"));
    let e = Command::new(env!("CARGO_BIN_EXE_phong")).current_dir(d).args(["web", "sphere", "cube"]).output().unwrap();
    assert!(!e.status.success() && String::from_utf8_lossy(&e.stderr).contains("one mesh or scene file"));
}
