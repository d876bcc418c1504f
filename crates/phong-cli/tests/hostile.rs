//! A hostile corpus, made here by code: one or more files for each class of attack in the
//! README's "Untrusted files" (panics, lost data, reads outside the model, memory and time,
//! batches, silently wrong output, messages, signals, scene files). Each case runs the
//! binary under an address-space cap (`prlimit --as`) and a wall-clock cap, and asserts the
//! exit code, one bounded line on stderr with the right words, and that no output is left.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The address space a case may take: a render at these sizes needs tens of MB; the attacks
/// asked for gigabytes.
const MEMORY_CAP: u64 = 1 << 30;

/// A hang guard, not a speed test: debug builds on a loaded CI machine are slow, and the
/// attacks this catches (a FIFO, 2^40 node visits, a quadratic fan) take minutes or forever.
const TIME_CAP: Duration = Duration::from_secs(120);

/// `phong args` in `dir` under the caps; the output, or a panic on a hang.
fn capped(dir: &Path, args: &[&str]) -> Output {
    capped_env(dir, args, &[])
}

fn capped_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    capped_at(dir, args, env, MEMORY_CAP)
}

fn capped_at(dir: &Path, args: &[&str], env: &[(&str, &str)], memory: u64) -> Output {
    let bin = env!("CARGO_BIN_EXE_phong");
    let mut cmd = if Path::new("/usr/bin/prlimit").exists() {
        let mut c = Command::new("/usr/bin/prlimit");
        c.arg(format!("--as={memory}")).arg("--").arg(bin);
        c
    } else {
        Command::new(bin)
    };
    cmd.args(args).current_dir(dir).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > TIME_CAP {
            let _ = child.kill();
            panic!("{args:?} ran over {TIME_CAP:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The files in `dir` and below, as sorted relative paths.
fn listing(dir: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            let t = e.file_type().unwrap();
            if t.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().to_owned());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// A refusal: exit code 1, exactly one line on stderr that starts `phong: error:`, names
/// `says` (any case), is bounded and has no control character, and no file appeared.
#[track_caller]
fn refused(dir: &Path, args: &[&str], says: &str) {
    let before = listing(dir);
    let o = capped(dir, args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {err}");
    let line = lines[0];
    assert!(line.starts_with("phong: error: "), "{args:?}: {line}");
    assert!(line.to_lowercase().contains(&says.to_lowercase()), "{args:?}: '{line}' lacks '{says}'");
    assert!(line.chars().count() <= 700, "{args:?}: a line of {} characters", line.chars().count());
    assert!(!line.chars().any(char::is_control), "{args:?}: control characters in {line:?}");
    assert_eq!(listing(dir), before, "{args:?}: files changed");
}

/// A glTF file with one triangle (float VEC3 positions, u16 indices) in a buffer at `uri`
/// (a data URI of the right bytes when `None`), `edit` applied to its JSON.
fn gltf(uri: Option<&str>, edit: impl Fn(String) -> String) -> String {
    let mut bin = Vec::new();
    for v in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
        bin.extend(v.iter().flat_map(|c| c.to_le_bytes()));
    }
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    let data = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"buffers":[{{"byteLength":44,"uri":"{}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":8}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}},{{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}]}}"#,
        uri.unwrap_or(&data)
    );
    edit(json)
}

/// The triangle's 44 bytes, as a file a glTF's buffer can name.
fn triangle_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
        bin.extend(v.iter().flat_map(|c| c.to_le_bytes()));
    }
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    bin
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n =
            (u32::from(c[0]) << 16) | (u32::from(*c.get(1).unwrap_or(&0)) << 8) | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A binary STL of `triangles`.
fn stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend([0u8; 12]);
        for v in t {
            out.extend(v.iter().flat_map(|c| c.to_le_bytes()));
        }
        out.extend([0, 0]);
    }
    out
}

fn cube_stl(dir: &Path, name: &str) -> PathBuf {
    let o = capped(dir, &["export", "cube", "-o", name]);
    assert!(o.status.success(), "{}", stderr(&o));
    dir.join(name)
}

/// Class 1: A dependency's panic, and what was one: the gltf crate asserted on a byteStride
/// shorter than its element. Now an error; and a panic anywhere in one file of a batch fails
/// only that file (the debug build panics on request for files named in PHONG_TEST_PANIC).
#[test]
fn panics_are_errors_and_fail_only_their_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let short_stride = gltf(None, |j| j.replacen(r#""byteLength":36}"#, r#""byteLength":36,"byteStride":4}"#, 1));
    std::fs::write(d.join("stride.gltf"), short_stride).unwrap();
    refused(d, &["render", "stride.gltf", "-o", "x.png"], "byteStride of 4");
    // A batch: the good files are rendered, the two bad ones listed, exit code 1 (not 101).
    std::fs::create_dir(d.join("in")).unwrap();
    std::fs::rename(d.join("stride.gltf"), d.join("in/stride.gltf")).unwrap();
    cube_stl(&d.join("in"), "good.stl");
    cube_stl(&d.join("in"), "boom.stl");
    let o = capped_env(d, &["render", "in", "-o", "out", "--size", "32x32"], &[("PHONG_TEST_PANIC", "boom")]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(d.join("out/good.png").exists(), "{err}");
    assert!(!d.join("out/boom.png").exists() && !d.join("out/stride.png").exists());
    assert!(err.contains("failed: in/boom.stl: internal error"), "{err}");
    assert!(err.contains("failed: in/stride.gltf"), "{err}");
    assert!(err.contains("2 of 3 files failed"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// Class 2: No output replaces an input of the same run, by identity (a hard link is the same
/// file); a device or a FIFO is written in place, never renamed over.
#[test]
fn no_output_replaces_an_input_or_a_device() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = cube_stl(d, "m.stl");
    let bytes = std::fs::read(&m).unwrap();
    std::fs::hard_link(&m, d.join("same.stl")).unwrap();
    std::fs::hard_link(&m, d.join("same.gif")).unwrap();
    for args in [
        &["render", "m.stl", "-o", "m.stl"][..],
        &["render", "m.stl", "-o", "same.stl"],
        &["thumbnail", "m.stl", "m.stl"],
        &["export", "m.stl", "-o", "m.stl"],
        &["turntable", "m.stl", "-o", "same.gif", "--frames", "2"],
    ] {
        refused(d, args, "input");
        assert_eq!(std::fs::read(&m).unwrap(), bytes, "{args:?} changed the input");
    }
    // A sequence whose first frame is the input (a hard link): refused, and the input stays.
    std::fs::create_dir(d.join("frames")).unwrap();
    std::fs::hard_link(&m, d.join("frames/000.png")).unwrap();
    refused(d, &["turntable", "m.stl", "-o", "frames/%03d.png", "--frames", "2"], "input");
    assert_eq!(std::fs::read(&m).unwrap(), bytes);
    assert_eq!(std::fs::read(d.join("frames/000.png")).unwrap(), bytes);
    // A batch whose output folder holds an input under the output's name (an STL called
    // x.png): refused before anything is written.
    std::fs::copy(&m, d.join("x.png")).unwrap();
    refused(d, &["render", "x.png", "m.stl", "-o", "."], "another input");
    // A symlink to /dev/null, and a FIFO with a reader: written in place; both stay what they were.
    std::os::unix::fs::symlink("/dev/null", d.join("null.png")).unwrap();
    let o = capped(d, &["render", "cube", "-o", "null.png", "--size", "16x16", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(d.join("null.png")).unwrap().file_type().is_symlink());
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    let fifo = d.join("pipe.png");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let o = capped(d, &["render", "cube", "-o", "pipe.png", "--size", "16x16", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(reader.join().unwrap().starts_with(b"\x89PNG"));
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // A folder as output names itself as one.
    refused(d, &["export", "cube", "-o", "."], "is a folder");
}

/// Class 3: A model's references stay in its folder: absolute paths, `..` (also %-escaped), a
/// symlink out, URIs with a scheme are refused, and only regular files are read: a FIFO or
/// /dev/zero beside the model is refused, not waited on or read forever.
#[test]
fn references_never_leave_the_models_folder() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    std::fs::write(root.join("secret.bin"), triangle_bin()).unwrap();
    let d = root.join("model");
    std::fs::create_dir(&d).unwrap();
    std::fs::write(d.join("tri.bin"), triangle_bin()).unwrap();
    std::os::unix::fs::symlink(root.join("secret.bin"), d.join("link.bin")).unwrap();
    assert!(Command::new("mkfifo").arg(d.join("fifo.bin")).status().unwrap().success());
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.bin")).unwrap();
    let cases = [
        ("/etc/passwd", "absolute path"),
        ("../secret.bin", "outside the model's folder"),
        ("..%2Fsecret.bin", "outside the model's folder"),
        ("sub/../../secret.bin", "outside the model's folder"),
        ("link.bin", "symlink"),
        ("file:///etc/passwd", "scheme"),
        ("https://example.com/tri.bin", "scheme"),
        ("fifo.bin", "not a regular file"),
        ("zero.bin", "symlink"),
    ];
    for (i, (uri, says)) in cases.iter().enumerate() {
        let name = format!("m{i}.gltf");
        std::fs::write(d.join(&name), gltf(Some(uri), |j| j)).unwrap();
        refused(&d, &["render", &name, "-o", "x.png"], says);
    }
    // The flag widens it, and a file beside the model is read.
    std::fs::write(d.join("ok.gltf"), gltf(Some("tri.bin"), |j| j)).unwrap();
    let o = capped(&d, &["render", "ok.gltf", "-o", "ok.png", "--size", "16x16", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(d.join("up.gltf"), gltf(Some("../secret.bin"), |j| j)).unwrap();
    let o = capped(&d, &["render", "up.gltf", "-o", "up.png", "--size", "16x16", "-q", "--allow-outside"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // ... but /dev/zero is still no regular file.
    std::fs::write(d.join("z.gltf"), gltf(Some("/dev/zero"), |j| j)).unwrap();
    refused(&d, &["render", "z.gltf", "-o", "z.png", "--allow-outside"], "not a regular file");
    // A scene file's meshes follow the same rule.
    std::fs::write(d.join("s.toml"), "[[object]]\nmesh = \"../secret.stl\"\n").unwrap();
    refused(&d, &["render", "s.toml", "-o", "s.png"], "outside the model's folder");
    // The mesh file itself: a FIFO or a device is refused at once.
    refused(&d, &["render", "fifo.bin", "-o", "f.png"], "not a regular file");
    refused(&d, &["render", "/dev/zero", "-o", "f.png"], "not a regular file");
}

/// Class 4: A small file cannot demand much memory or time: instancing within budgets counted
/// before allocating, the sheet's size checked before its cells are drawn, file size, and a
/// vertex shared by 100k triangles smoothed in linear time.
#[test]
fn budgets_bound_what_a_small_file_can_demand() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 40 levels of 2 children: 2^40 node visits from an 11 KB file.
    let mut nodes = Vec::new();
    for level in 0..40 {
        for _ in 0..2 {
            let next = 2 * (level + 1);
            nodes.push(if level == 39 {
                r#"{"mesh":0}"#.to_owned()
            } else {
                format!(r#"{{"children":[{next},{}]}}"#, next + 1)
            });
        }
    }
    let dag = gltf(None, |j| {
        j.replace(r#""nodes":[{"mesh":0}]"#, &format!(r#""nodes":[{}]"#, nodes.join(",")))
            .replace(r#""scenes":[{"nodes":[0]}]"#, r#""scenes":[{"nodes":[0,1]}]"#)
    });
    std::fs::write(d.join("dag.gltf"), dag).unwrap();
    refused(d, &["render", "dag.gltf", "-o", "x.png"], "--max-instances");
    // 3000 teapots: 19 million triangles after instancing.
    let mut scene = String::new();
    for i in 0..3000 {
        scene += &format!("[[object]]\nmesh = \"teapot\"\ntranslate = [{}, 0, 0]\n", i % 10);
    }
    std::fs::write(d.join("teapots.toml"), scene).unwrap();
    refused(d, &["render", "teapots.toml", "-o", "x.png"], "--max-triangles");
    refused(d, &["render", "teapots.toml", "-o", "x.png", "--max-instances", "100"], "--max-instances");
    // A built-in shape of 50M triangles named by a 40-byte scene file, and an accessor of
    // 30M zeros with no buffer view behind it: refused before either is made.
    std::fs::write(d.join("sphere.toml"), "[[object]]\nmesh = \"sphere:5000x5000\"\n").unwrap();
    refused(d, &["render", "sphere.toml", "-o", "x.png"], "--max-triangles");
    let zeros = gltf(None, |j| {
        j.replacen(
            r#"{"bufferView":0,"componentType":5126,"count":3,"#,
            r#"{"componentType":5126,"count":30000000,"#,
            1,
        )
    });
    std::fs::write(d.join("zeros.gltf"), zeros).unwrap();
    refused(d, &["render", "zeros.gltf", "-o", "x.png"], "no buffer view");
    // Found by the PLY fuzzer: 2.9e15 vertices of no properties in a few hundred bytes.
    let ply = "ply\nformat binary_little_endian 1.0\nelement vertex 2887777777777770\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00";
    std::fs::write(d.join("empty.ply"), ply).unwrap();
    refused(d, &["render", "empty.ply", "-o", "x.png"], "no properties");
    // The sheet's size is checked before 36 cells of 6000x6000 are drawn.
    refused(d, &["sheet", "--size", "6000x6000", "-o", "x.png"], "over 16384");
    // The file budget, from the flag.
    cube_stl(d, "c.stl");
    refused(d, &["render", "c.stl", "-o", "x.png", "--max-file-size", "100"], "--max-file-size");
    // One vertex shared by 100k triangles (a fan), and 100k copies of one triangle: quadratic
    // smoothing took over 60 s for these.
    let fan: Vec<[[f32; 3]; 3]> = (0..100_000)
        .map(|i| {
            let (a, b) = (i as f32 * 6.283e-5, (i + 1) as f32 * 6.283e-5);
            [[0.0, 0.0, 1.0], [a.cos(), a.sin(), 0.0], [b.cos(), b.sin(), 0.0]]
        })
        .collect();
    std::fs::write(d.join("fan.stl"), stl(&fan)).unwrap();
    let same = vec![[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]; 100_000];
    std::fs::write(d.join("same.stl"), stl(&same)).unwrap();
    let o = capped(d, &["render", "fan.stl", "-o", "f.png", "--size", "64x64", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_file(d.join("f.png")).unwrap();
    // The copies of one triangle are smoothed at once too, but drawing them is overdraw:
    // 100k times the same pixels, 8 s at 512x512. The fill budget refuses it before drawing.
    refused(d, &["render", "same.stl", "-o", "x.png"], "--max-fill");
    refused(d, &["thumbnail", "same.stl", "t.png"], "--max-fill");
}

/// Class 4, continued: 100k slivers across a 16384x16384 image (6.5 billion bin entries, which
/// aborted) are refused before binning, an image over its budget before it is allocated; and a batch's memory does not grow with its
/// files (30 frames of 2048x2048 kept were 270 MB).
#[test]
fn big_frames_and_long_batches_stay_within_the_cap() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let slivers = |n: usize| -> Vec<[[f32; 3]; 3]> {
        (0..n)
            .map(|i| {
                let z = i as f32 * 1e-6;
                [[-1.0, -1.0, z], [1.0, 1.0, z], [1.0, 0.999, z]]
            })
            .collect()
    };
    // (That the passes change no pixel is `render::tests::passes_change_no_pixel`.)
    std::fs::write(d.join("more.stl"), stl(&slivers(100_000))).unwrap();
    refused(d, &["render", "more.stl", "-o", "x.png", "--size", "16384x16384"], "--max-bin-entries");
    refused(
        d,
        &["render", "cube", "-o", "x.png", "--size", "16384x16384", "--max-image-size", "64M"],
        "--max-image-size",
    );
    // Under 256 MB of address space: one render at 2048x2048 fits in much less; the batch
    // that kept its frames (9 MB each) aborted here.
    std::fs::create_dir(d.join("many")).unwrap();
    for i in 0..30 {
        cube_stl(&d.join("many"), &format!("c{i:02}.stl"));
    }
    let o = capped_at(d, &["render", "many", "-o", "out", "--size", "2048x2048", "-q"], &[], 256 << 20);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(listing(&d.join("out")).len(), 30);
}

/// Class 5: Batches: each folder walked once (two symlink loops end, each file rendered once), files
/// of one name in two folders keep their folders, an unreadable folder and a FIFO are each
/// one failure among the others.
#[test]
fn batches_survive_loops_clashes_and_unreadable_folders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = d.join("tree");
    for sub in ["a", "b", "locked"] {
        std::fs::create_dir_all(t.join(sub)).unwrap();
    }
    cube_stl(&t.join("a"), "x.stl");
    cube_stl(&t.join("b"), "x.stl");
    cube_stl(&t.join("locked"), "hidden.stl");
    std::os::unix::fs::symlink(&t, t.join("a/up")).unwrap();
    std::os::unix::fs::symlink(t.join("a"), t.join("b/across")).unwrap();
    assert!(Command::new("mkfifo").arg(t.join("pipe.stl")).status().unwrap().success());
    let out = d.join("out");
    std::fs::create_dir(&out).unwrap();
    // Run as an unprivileged user where the tests run as root (root reads any folder).
    let root = effective_uid() == 0;
    use std::os::unix::fs::PermissionsExt;
    for p in [d, &t, &t.join("a"), &t.join("b"), &out] {
        std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o777)).unwrap();
    }
    std::fs::set_permissions(t.join("locked"), std::fs::Permissions::from_mode(0o000)).unwrap();
    let bin = env!("CARGO_BIN_EXE_phong");
    let mut cmd = if root && Path::new("/usr/bin/setpriv").exists() {
        // A copy the other user can reach: the build's own folder may be private.
        let copy = d.join("phong");
        std::fs::copy(bin, &copy).unwrap();
        std::fs::set_permissions(&copy, std::fs::Permissions::from_mode(0o755)).unwrap();
        let mut c = Command::new("/usr/bin/setpriv");
        c.args(["--reuid=65534", "--regid=65534", "--clear-groups", "--"]).arg(copy);
        c
    } else {
        Command::new(bin)
    };
    let o = cmd.args(["render", "tree", "-o", "out", "--size", "16x16"]).current_dir(d).output().unwrap();
    std::fs::set_permissions(t.join("locked"), std::fs::Permissions::from_mode(0o755)).unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(listing(&out), [PathBuf::from("a/x.png"), PathBuf::from("b/x.png")], "{err}");
    assert!(err.contains("symlink loop"), "{err}");
    assert!(err.contains("failed: tree/pipe.stl: is not a regular file"), "{err}");
    if !root || Path::new("/usr/bin/setpriv").exists() {
        assert!(err.contains("failed: tree/locked: cannot read the folder"), "{err}");
    }
    // Two files of one name given directly would write one output: refused before any.
    refused(d, &["render", "tree/a/x.stl", "tree/b/x.stl", "-o", "out2"], "would both write");
}

fn effective_uid() -> u32 {
    // The owner of a file this process just made is its effective user.
    use std::os::unix::fs::MetadataExt;
    let f = tempfile::NamedTempFile::new().unwrap();
    f.as_file().metadata().unwrap().uid()
}

/// Class 6: Structurally wrong files are errors; geometry that leaves nothing visible is said.
#[test]
fn wrong_files_are_errors_and_blank_images_are_said() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "count.gltf",
            gltf(None, |j| j.replacen(r#""count":3,"type":"SCALAR""#, r#""count":12,"type":"SCALAR""#, 1)),
            "run past",
        ),
        (
            "u8.gltf",
            gltf(None, |j| {
                j.replacen(
                    r#""componentType":5126,"count":3,"type":"VEC3""#,
                    r#""componentType":5121,"count":3,"type":"VEC3""#,
                    1,
                )
            }),
            "unsigned byte",
        ),
        (
            "scalar.gltf",
            gltf(None, |j| {
                j.replacen(
                    r#""componentType":5126,"count":3,"type":"VEC3""#,
                    r#""componentType":5126,"count":3,"type":"SCALAR""#,
                    1,
                )
            }),
            "not VEC3",
        ),
        ("lines.gltf", gltf(None, |j| j.replacen(r#""indices":1"#, r#""indices":1,"mode":1"#, 1)), "only points/lines"),
        ("scale0.toml", "[[object]]\nmesh = \"cube\"\nscale = 0\n".into(), "singular"),
    ];
    for (name, text, says) in &cases {
        std::fs::write(d.join(name), text).unwrap();
        refused(d, &["render", name, "-o", "x.png"], says);
    }
    // Three equal vertices, an all-zero node matrix: a warning and the image, or in a
    // thumbnail an error and none.
    std::fs::write(d.join("equal.obj"), "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n").unwrap();
    let zero = gltf(None, |j| {
        j.replace(r#""nodes":[{"mesh":0}]"#, &format!(r#""nodes":[{{"mesh":0,"matrix":[{}]}}]"#, ["0"; 16].join(",")))
    });
    std::fs::write(d.join("zero.gltf"), zero).unwrap();
    for f in ["equal.obj", "zero.gltf"] {
        let o = capped(d, &["render", f, "-o", "blank.png", "--size", "16x16"]);
        assert!(o.status.success(), "{f}: {}", stderr(&o));
        assert!(stderr(&o).contains("nothing visible"), "{f}: {}", stderr(&o));
        std::fs::remove_file(d.join("blank.png")).unwrap();
        refused(d, &["thumbnail", f, "t.png"], "nothing visible");
    }
    let o = capped(d, &["render", "cube", "-o", "far.png", "--size", "16x16", "--eye", "1e38,0,0"]);
    assert!(o.status.success() && stderr(&o).contains("nothing visible"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("parallel"), "{}", stderr(&o));
}

/// Class 7: Messages are one bounded line, control characters escaped: a 900 KB "facet" line, a
/// 1 MB name, a file name with ESC and a newline, PLY header errors, clap's errors, and
/// formats phong does not read named as what they are.
#[test]
fn messages_are_one_bounded_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("facets.stl"), format!("solid x\n{}\nendsolid\n", "facet ".repeat(100_000))).unwrap();
    refused(d, &["render", "facets.stl", "-o", "x.png"], "facets.stl");
    std::fs::write(d.join("name.obj"), format!("o {}\nv 0 0 0\nv 1 0 0\nf 1 2 9\n", "n".repeat(1 << 20))).unwrap();
    refused(d, &["render", "name.obj", "-o", "x.png"], "name.obj");
    let evil = "e\x1b[2J\nvil.obj";
    std::fs::write(d.join(evil), "v 0 0 0\nf 1 2 3\n").unwrap();
    refused(d, &["render", evil, "-o", "x.png"], "\\x1b[2J\\nvil.obj");
    std::fs::write(d.join("h.ply"), "ply\nformat ascii 1.0\nelement vertex 3\nproperty flot x\nend_header\n").unwrap();
    refused(d, &["render", "h.ply", "-o", "x.png"], "h.ply");
    let o = capped(d, &["render", "--no-such-flag"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    std::fs::write(d.join("nul.obj"), "v 0 0 0\nv 1 0 0\x00\nv 0 1 0\nf 1 2 3\n").unwrap();
    refused(d, &["render", "nul.obj", "-o", "x.png"], "nul.obj:2");
    for (name, bytes, says) in [
        ("featuretype.3MF", &b"PK\x03\x04\x14\x00\x00\x00\x08\x00"[..], "not a readable ZIP (3MF) file"),
        ("rock.obj.bz2", b"BZh91AY&SY\x00\x00\x00\x00", "bzip2-compressed: decompress it first"),
        ("duck.dae", b"<?xml version=\"1.0\"?>\n<COLLADA xmlns=\"x\">", "COLLADA XML, not supported"),
    ] {
        std::fs::write(d.join(name), bytes).unwrap();
        refused(d, &["render", name, "-o", "x.png"], says);
    }
}

/// Class 8: Signals: SIGQUIT (or SIGTERM) mid-write leaves no temporary file, and an interrupted
/// sequence of frames leaves none of them.
#[test]
fn signals_leave_no_temporary_file_or_partial_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = env!("CARGO_BIN_EXE_phong");
    for (args, signal) in [
        (&["render", "torus", "-o", "big.png", "--size", "4096x4096", "--aa", "4"][..], "QUIT"),
        (&["turntable", "torus", "-o", "f/%03d.png", "--frames", "400", "--size", "256x256"], "INT"),
    ] {
        let mut child = Command::new(bin).args(args).current_dir(d).stderr(Stdio::piped()).spawn().unwrap();
        // Long enough to be mid-work (the frames written, the PNG being encoded).
        std::thread::sleep(Duration::from_millis(2500));
        assert!(child.try_wait().unwrap().is_none(), "{args:?} ended before the signal");
        assert!(Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap()
            .success());
        let o = child.wait_with_output().unwrap();
        assert!(o.status.code().is_some_and(|c| c > 128), "{args:?}: {:?} {}", o.status, stderr(&o));
        let left: Vec<PathBuf> = listing(d);
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
}

/// Class 9: Scene files are checked as flags are.
#[test]
fn scene_files_are_checked_as_flags_are() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, text, says) in [
        ("bg.toml", "background = [2, -1, 0.5]\n[[object]]\nmesh = \"cube\"\n", "not in [0, 1]"),
        ("size.toml", "size = [0, 10]\n[[object]]\nmesh = \"cube\"\n", "not from 1 to 16384"),
        ("ka.toml", "[[object]]\nmesh = \"cube\"\nka = [3, 0, 0]\n", "not in [0, 1]"),
        ("fov.toml", "[camera]\nfov = 0\n[[object]]\nmesh = \"cube\"\n", "fov"),
    ] {
        std::fs::write(d.join(name), text).unwrap();
        refused(d, &["render", name, "-o", "x.png"], says);
    }
}
