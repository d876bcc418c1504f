//! The command line as a user meets it: defaults, standard output, the material list, and
//! bad input, which must give one clear line on stderr, a non-zero exit and no output file.

use std::path::Path;
use std::process::{Command, Output, Stdio};

fn phong(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_phong")).current_dir(dir).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn render_with_no_arguments_writes_the_gold_teapot() {
    let dir = tempfile::tempdir().unwrap();
    let o = phong(dir.path(), &["render", "--size", "64x48"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = phong::Image::load_png(&dir.path().join("teapot.png")).unwrap();
    assert_eq!((img.width, img.height), (64, 48));
    // Gold: red > green > blue wherever the teapot is.
    let lit: Vec<&[u8]> = img.data.chunks_exact(3).filter(|p| p != &[0, 0, 0]).collect();
    assert!(lit.len() > 300 && lit.iter().all(|p| p[0] >= p[1] && p[1] >= p[2]));
    assert!(stderr(&o).contains("wrote teapot.png"));
}

#[test]
fn dash_writes_the_png_to_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let o = phong(dir.path(), &["render", "cube", "-o", "-", "--size", "16x16", "-q"]);
    assert!(o.status.success());
    assert_eq!(&o.stdout[..8], b"\x89PNG\r\n\x1a\n");
    assert!(o.stderr.is_empty());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn materials_lists_the_library() {
    let o = phong(Path::new("."), &["materials"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().count(), 1 + 31);
    assert!(text.lines().any(|l| l.starts_with("emerald") && l.contains("esmeralda") && l.contains("76.8")));
    let o = phong(Path::new("."), &["materials", "--lecture"]);
    assert_eq!(String::from_utf8(o.stdout).unwrap().lines().count(), 1 + 12);
}

/// `phong bench ... | head -1`: a reader that goes away before phong writes is no panic and
/// no error (the reader's end is closed before phong has even started rendering).
#[test]
fn a_closed_standard_output_is_no_panic() {
    let dir = tempfile::tempdir().unwrap();
    for args in [&["bench", "sphere:8x4", "--size", "16x16", "--frames", "3"][..], &["materials"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_phong"))
            .args(args)
            .current_dir(dir.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
}

/// `bench --json`: one line of JSON; the warm-up is at least `--warmup` frames, and with
/// `--warmup-ms 0` exactly that many.
#[test]
fn bench_prints_one_json_line_after_its_warm_up() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["bench", "sphere:8x4", "--size", "16x16", "--frames", "4", "--json"];
    let o = phong(dir.path(), &[&args[..], &["--warmup", "5", "--warmup-ms", "0"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    assert_eq!(out.lines().count(), 1, "{out}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((json["frames"].as_u64(), json["warmup_frames"].as_u64()), (Some(4), Some(5)), "{out}");
    let o = phong(dir.path(), &[&args[..], &["--warmup", "2", "--warmup-ms", "50"]].concat());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(json["warmup_frames"].as_u64().unwrap() >= 2, "{json}");
    // A file's name is the mesh's name: quotes in it stay inside the JSON string.
    let quoted = dir.path().join("a \"quoted\" name.obj");
    std::fs::write(&quoted, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let o = phong(dir.path(), &["bench", quoted.to_str().unwrap(), "--size", "16x16", "--frames", "2", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["mesh"], "a \"quoted\" name", "{json}");
}

#[test]
fn flags_override_the_material_field_by_field() {
    let dir = tempfile::tempdir().unwrap();
    // All reflectance zero but ambient pure blue: the sphere is (0, 0, 255) wherever drawn.
    let o = phong(
        dir.path(),
        &[
            "render",
            "sphere:16x8",
            "--material",
            "silver",
            "--ka",
            "0,0,1",
            "--kd",
            "0,0,0",
            "--ks",
            "0,0,0",
            "--size",
            "32x32",
            "-o",
            "s.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let img = phong::Image::load_png(&dir.path().join("s.png")).unwrap();
    assert_eq!(img.pixel(16, 16), [0, 0, 255]);
}

#[test]
fn bad_input_is_one_clear_line_and_no_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    std::fs::write(dir.path().join("empty.obj"), "# nothing\n").unwrap();
    std::fs::write(dir.path().join("nan.obj"), "v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    std::fs::create_dir(dir.path().join("adir.obj")).unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["render", "missing.obj"], "missing.obj"),
        (&["render", "bad.obj"], "bad.obj:4"),
        (&["render", "nan.obj"], "nan.obj:2"),
        (&["render", "empty.obj"], "no triangles"),
        (&["render", "adir.obj"], "adir.obj"),
        (&["render", "dodecahedron"], "built-in shape"),
        (&["render", "cube", "--material", "goldd"], "did you mean 'gold'"),
        (&["render", "cube", "--size", "0x10"], "not from 1 to 16384"),
        (&["render", "cube", "--size", "16385x10"], "not from 1 to 16384"),
        (&["render", "cube", "--light", "1,nan,0"], "not a finite number"),
        (&["render", "cube", "--eye", "0,inf,0"], "not a finite number"),
        (&["render", "cube", "--eye", "0,3,0"], "parallel"),
        (&["render", "cube", "--ka", "2,0,0"], "not in [0, 1]"),
        (&["render", "cube", "--fov", "180"], "fov"),
        (&["render", "cube", "--near", "5", "--far", "1"], "far"),
    ];
    for (args, needle) in cases {
        let mut full = args.to_vec();
        full.extend(["-o", "out.png"]);
        let o = phong(dir.path(), &full);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.trim().lines().count() <= 3, "{args:?}: not short: {err}");
        assert!(!dir.path().join("out.png").exists(), "{args:?} left out.png");
    }
    // Nothing half-written either: only the files the test made.
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names.len(), 4, "{names:?}");
}

#[test]
fn an_existing_output_survives_a_failed_render() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("keep.png"), b"old").unwrap();
    let o = phong(dir.path(), &["render", "cube", "--material", "nope", "-o", "keep.png"]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(dir.path().join("keep.png")).unwrap(), b"old");
}

#[test]
fn export_writes_an_obj_that_renders_the_same() {
    let dir = tempfile::tempdir().unwrap();
    assert!(phong(dir.path(), &["export", "teapot:4", "-o", "t.obj"]).status.success());
    for (input, out) in [("teapot:4", "a.png"), ("t.obj", "b.png")] {
        let o = phong(dir.path(), &["render", input, "--size", "64x64", "-o", out]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(dir.path().join("a.png")).unwrap(), std::fs::read(dir.path().join("b.png")).unwrap());
}

#[test]
fn the_readme_scene_file_renders() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/two-teapots.toml");
    let o = phong(dir.path(), &["render", scene.to_str().unwrap(), "--size", "80x50", "-o", "s.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = phong::Image::load_png(&dir.path().join("s.png")).unwrap();
    // Gold on the left, jade (green above red) on the right.
    let (l, r) = (img.pixel(20, 30), img.pixel(60, 30));
    assert!(l[0] > l[2] && r[1] > r[0], "{l:?} {r:?}");
}

/// The loader flags reach the meshes a scene file names.
#[test]
fn scene_files_read_their_meshes_with_the_loader_flags() {
    let dir = tempfile::tempdir().unwrap();
    let bunny = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bunny.obj");
    std::fs::copy(bunny, dir.path().join("bunny.obj")).unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, "[[object]]\nmesh = \"bunny.obj\"\n").unwrap();
    let o = phong(dir.path(), &["render", "s.toml", "--max-triangles", "10", "-o", "s.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("over the triangle budget of 10"), "{}", stderr(&o));
    assert!(!dir.path().join("s.png").exists());
    let o = phong(dir.path(), &["render", "s.toml", "--size", "16x16", "-o", "s.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A binary STL file of `tris`.
fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        out.extend([0f32; 3].iter().flat_map(|v| v.to_le_bytes()));
        out.extend(t.iter().flatten().flat_map(|c| c.to_le_bytes()));
        out.extend([0u8; 2]);
    }
    out
}

const TETRA: [[[f32; 3]; 3]; 4] = [
    [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
];

#[test]
fn a_folder_renders_file_by_file_and_reports_the_bad_ones() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(models.join("sub")).unwrap();
    std::fs::write(models.join("tetra.stl"), binary_stl(&TETRA)).unwrap();
    // The extension lies: this "stl" is an OBJ; the content decides.
    std::fs::write(models.join("sub/tri.stl"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    std::fs::write(models.join("sub/quad.ply"), "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n").unwrap();
    let mut lying = binary_stl(&TETRA);
    lying[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
    std::fs::write(models.join("huge.stl"), lying).unwrap();
    std::fs::write(models.join("notes.txt"), "not a mesh").unwrap();
    let o = phong(dir.path(), &["render", "models", "-o", "out", "--size", "32x32"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("rendered 3 of 4 files"), "{err}");
    assert!(err.contains("huge.stl") && err.contains("4000000000 triangles"), "{err}");
    // Each output keeps its file's folder below the one given.
    let mut made: Vec<String> = ["out", "out/sub"]
        .iter()
        .flat_map(|d| std::fs::read_dir(dir.path().join(d)).unwrap())
        .map(|e| e.unwrap().path().strip_prefix(dir.path()).unwrap().to_string_lossy().into_owned())
        .filter(|p| p.ends_with(".png"))
        .collect();
    made.sort();
    assert_eq!(made, ["out/sub/quad.png", "out/sub/tri.png", "out/tetra.png"]);
    // All good files: exit 0.
    let o = phong(
        dir.path(),
        &["render", "models/tetra.stl", "models/sub/quad.ply", "-o", "out2", "-q", "--size", "16x16"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn thumbnails_are_square_and_follow_the_freedesktop_arguments() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("t.stl"), binary_stl(&TETRA)).unwrap();
    let o = phong(dir.path(), &["thumbnail", "t.stl", "t.png", "--size", "96"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = phong::Image::load_png(&dir.path().join("t.png")).unwrap();
    assert_eq!((img.width, img.height), (96, 96));
    assert_eq!(img.pixel(0, 0), [255, 255, 255], "white background");
    assert!(img.data.chunks_exact(3).any(|p| p != [255, 255, 255]), "the mesh is drawn");
    let thumbnailer =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../phong.thumbnailer")).unwrap();
    assert!(thumbnailer.contains("Exec=phong thumbnail %i %o --size %s"));
}

/// A box of `size`, centred on the origin, as 12 triangles.
fn box_triangles(size: [f32; 3]) -> Vec<[[f32; 3]; 3]> {
    let corner = |i: usize| std::array::from_fn(|k| if i >> k & 1 == 1 { size[k] / 2.0 } else { -size[k] / 2.0 });
    // Each face's four corners, by the bit fixed on it, as two triangles (facing does not
    // matter: STL files get their normals from the geometry, and nothing is culled).
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in [0, 1 << axis] {
            let free: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
            let at = |a: usize, b: usize| corner(side | a << free[0] | b << free[1]);
            tris.push([at(0, 0), at(1, 0), at(1, 1)]);
            tris.push([at(0, 0), at(1, 1), at(0, 1)]);
        }
    }
    tris
}

/// Rows and columns of `img` holding some pixel that is not white.
fn extent(img: &phong::Image) -> (u32, u32) {
    let drawn = |x: u32, y: u32| img.pixel(x, y) != [255, 255, 255];
    let rows = (0..img.height).filter(|&y| (0..img.width).any(|x| drawn(x, y))).count() as u32;
    let cols = (0..img.width).filter(|&x| (0..img.height).any(|y| drawn(x, y))).count() as u32;
    (rows, cols)
}

#[test]
fn thumbnails_stand_stl_files_up_on_z_and_others_on_y() {
    let dir = tempfile::tempdir().unwrap();
    // A column along Z as STL, and the same column as OBJ.
    let column = box_triangles([0.2, 0.2, 2.0]);
    std::fs::write(dir.path().join("c.stl"), binary_stl(&column)).unwrap();
    let mut obj = String::new();
    for t in &column {
        for v in t {
            obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
    }
    for i in 0..column.len() {
        obj += &format!("f {} {} {}\n", 3 * i + 1, 3 * i + 2, 3 * i + 3);
    }
    std::fs::write(dir.path().join("c.obj"), obj).unwrap();
    let thumb = |args: &[&str]| {
        let o = phong(dir.path(), &[&["thumbnail"], args, &["t.png", "--size", "64"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        extent(&phong::Image::load_png(&dir.path().join("t.png")).unwrap())
    };
    // STL: Z is up, so the column stands: far taller than wide.
    let (rows, cols) = thumb(&["c.stl"]);
    assert!(rows > 2 * cols, "STL, auto: {rows} rows x {cols} columns");
    assert_eq!(thumb(&["c.stl", "--up", "z"]), (rows, cols));
    assert_eq!(thumb(&["c.stl", "--z-up"]), (rows, cols));
    // OBJ, or STL with `--up y`: the column lies along the view's depth and side, no taller
    // than wide.
    for args in [&["c.obj"][..], &["c.stl", "--up", "y"]] {
        let (r, c) = thumb(args);
        assert!(r <= c, "{args:?}: {r} rows x {c} columns");
    }
    assert_eq!(thumb(&["c.obj", "--up", "z"]), (rows, cols));
    // An STL that phong itself wrote is Y-up, as phong is: auto leaves it standing on Y.
    assert!(phong(dir.path(), &["export", "c.obj", "-o", "ours.stl"]).status.success());
    let (r, c) = thumb(&["ours.stl"]);
    assert!(r <= c, "phong's own STL, auto: {r} rows x {c} columns");
    assert_eq!(thumb(&["ours.stl", "--up", "z"]), (rows, cols));
}

#[test]
fn a_cube_from_stl_keeps_sharp_edges_unless_the_crease_says_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    assert!(phong(dir.path(), &["export", "cube", "-o", "c.obj"]).status.success());
    // Its faces as a binary STL soup.
    let text = std::fs::read_to_string(dir.path().join("c.obj")).unwrap();
    let v: Vec<[f32; 3]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [c[0], c[1], c[2]]
        })
        .collect();
    let tris: Vec<[[f32; 3]; 3]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|l| {
            let i: Vec<usize> =
                l.split_whitespace().map(|c| c.split('/').next().unwrap().parse::<usize>().unwrap() - 1).collect();
            [v[i[0]], v[i[1]], v[i[2]]]
        })
        .collect();
    std::fs::write(dir.path().join("c.stl"), binary_stl(&tris)).unwrap();
    let flat = ["--size", "48x48", "--shading", "phong", "--eye", "2,2,3", "-q"];
    for (name, extra) in [("sharp.png", vec![]), ("smooth.png", vec!["--crease", "180"]), ("obj.png", vec![])] {
        let input = if name == "obj.png" { "c.obj" } else { "c.stl" };
        let mut args = vec!["render", input, "-o", name];
        args.extend(&flat);
        args.extend(extra);
        assert!(phong(dir.path(), &args).status.success());
    }
    let img = |n: &str| phong::Image::load_png(&dir.path().join(n)).unwrap();
    // The STL cube with the default crease is the cube with its own (sharp) normals.
    assert_eq!(img("sharp.png"), img("obj.png"));
    assert_ne!(img("smooth.png"), img("sharp.png"));
}

/// The same mesh as OBJ, STL, PLY and glTF renders identically under flat shading, and
/// with smooth shading too where the format carries normals (all but STL).
#[test]
fn the_same_mesh_in_every_format_renders_the_same() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["obj", "stl", "ply", "gltf", "glb"] {
        let o = phong(dir.path(), &["export", "teapot:5", "-o", &format!("t.{ext}")]);
        assert!(o.status.success(), "{ext}: {}", stderr(&o));
    }
    let render = |input: &str, shading: &str| {
        let out = format!("{input}.{shading}.png");
        let o = phong(
            dir.path(),
            &["render", input, "--shading", shading, "--size", "96x72", "-q", "-o", &out, "--crease", "180"],
        );
        assert!(o.status.success(), "{input}: {}", stderr(&o));
        std::fs::read(dir.path().join(out)).unwrap()
    };
    let flat = render("t.obj", "flat");
    let smooth = render("t.obj", "phong");
    for f in ["t.stl", "t.ply", "t.gltf", "t.glb"] {
        assert!(render(f, "flat") == flat, "{f} flat differs from OBJ");
    }
    for f in ["t.ply", "t.gltf", "t.glb"] {
        assert!(render(f, "phong") == smooth, "{f} smooth differs from OBJ");
    }
}

#[cfg(unix)]
#[test]
fn written_files_are_readable_by_others() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    assert!(phong(dir.path(), &["render", "cube", "--size", "8x8", "-q", "-o", "c.png"]).status.success());
    assert!(phong(dir.path(), &["export", "cube", "-o", "c.stl"]).status.success());
    for f in ["c.png", "c.stl"] {
        let mode = std::fs::metadata(dir.path().join(f)).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o644, "{f}");
    }
}

#[test]
fn z_up_turns_a_mesh_to_y_up() {
    // The plane faces +Z: head-on from the default camera, edge-on once turned to Y-up.
    let dir = tempfile::tempdir().unwrap();
    for (name, extra) in [("y.png", None), ("z.png", Some("--z-up"))] {
        let mut args = vec!["render", "plane", "--size", "32x32", "-q", "-o", name, "--shading", "flat"];
        args.extend(extra);
        assert!(phong(dir.path(), &args).status.success());
    }
    let lit = |n: &str| {
        phong::Image::load_png(&dir.path().join(n)).unwrap().data.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count()
    };
    assert!(lit("y.png") > 200, "{}", lit("y.png"));
    assert!(lit("z.png") < 40, "{}", lit("z.png"));
}

/// Ctrl+C mid-write (here SIGINT, as a terminal sends it, during a long animation, whose
/// frames go into the temporary file one by one) leaves neither the output nor the
/// temporary file, and exits with 130, as shells expect of an interrupted command.
#[cfg(unix)]
#[test]
fn an_interrupted_write_leaves_no_file_behind() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let temporary = || {
        std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.starts_with(".phong-") && n.ends_with(".tmp"))
            .count()
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_phong"))
        .current_dir(dir.path())
        .args(["turntable", "sphere", "-o", "spin.gif", "--frames", "10000", "--size", "64x64", "-q"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while temporary() == 0 {
        assert!(child.try_wait().unwrap().is_none(), "phong ended before writing");
        assert!(start.elapsed().as_secs() < 60, "no temporary file appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(200)); // well into the frames
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!((o.status.code(), o.status.signal()), (Some(130), None), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    assert_eq!(temporary(), 0, "the temporary file is left");
    assert!(!dir.path().join("spin.gif").exists());
}

/// A box of `size` from the origin, as a binary STL (Z-up, as CAD exports are).
fn box_stl(size: [f32; 3]) -> Vec<u8> {
    let v = |i: usize| [0, 1, 2].map(|k| if i >> k & 1 == 1 { size[k] } else { 0.0 });
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let tris: Vec<[[f32; 3]; 3]> =
        quads.iter().flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]]).collect();
    binary_stl(&tris)
}

/// The rows and columns holding a pixel other than the background: (x0, y0, x1, y1).
fn drawn_bounds(img: &phong::Image, bg: [u8; 3]) -> (u32, u32, u32, u32) {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for y in 0..img.height {
        for x in 0..img.width {
            if img.pixel(x, y) != bg {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    (x0, y0, x1, y1)
}

/// `--view` frames the scene's bounds to fill the image with a 5% margin, whatever the
/// aspect; `--up-axis auto` stands an STL on Z; without them the image is docs/model.md's.
#[test]
fn views_frame_the_bounds_and_stl_stands_on_z() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("rod.stl"), box_stl([5.0, 5.0, 61.0])).unwrap();
    let render = |extra: &[&str]| {
        let args = [&["render", "rod.stl", "-o", "r.png", "--size", "200x300", "-q"][..], extra].concat();
        let o = phong(dir.path(), &args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        phong::Image::load_png(&dir.path().join("r.png")).unwrap()
    };
    // Front, standing: the rod's 61 fill 90% of the 300 rows, 15 from each edge (perspective
    // and rounding: within 3 pixels).
    let (_, y0, _, y1) = drawn_bounds(&render(&["--view", "front", "--up-axis", "auto"]), [0, 0, 0]);
    assert!(y0.abs_diff(15) <= 3 && y1.abs_diff(284) <= 3, "rows {y0}..{y1}");
    // From the top, the 5 x 5 end fills 90% of the narrower side.
    let (x0, _, x1, _) = drawn_bounds(&render(&["--view", "top", "--up-axis", "z"]), [0, 0, 0]);
    assert!(x0.abs_diff(10) <= 3 && x1.abs_diff(189) <= 3, "columns {x0}..{x1}");
    // No view: the lecture's camera and the unit-sphere fit, as before, lying along Z (seen end-on).
    let (x0, y0, x1, y1) = drawn_bounds(&render(&[]), [0, 0, 0]);
    assert!(x1 - x0 < 60 && y1 - y0 < 60, "{x0},{y0}..{x1},{y1}");
    // --view and --eye do not go together.
    let o = phong(dir.path(), &["render", "rod.stl", "--view", "iso", "--eye", "1,2,3"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Files as users have them: OFF, a multi-body ASCII STL, and vectors with a leading minus.
#[test]
fn off_multi_solid_stl_and_negative_numbers() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sq.off"), "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n").unwrap();
    let facet = |x: f32| {
        format!(
            "facet normal 0 0 1\nouter loop\nvertex {x} 0 0\nvertex {} 0 0\nvertex {x} 1 0\nendloop\nendfacet\n",
            x + 1.0
        )
    };
    let two = format!("solid a\n{}endsolid a\nsolid b\n{}endsolid b\n", facet(0.0), facet(3.0));
    std::fs::write(dir.path().join("two.stl"), two).unwrap();
    for (file, triangles) in [("sq.off", "2 triangles"), ("two.stl", "2 triangles")] {
        let o = phong(
            dir.path(),
            &["render", file, "-o", "x.png", "--size", "32x32", "--light", "-5,2,4", "--eye", "-0.5,0.5,3"],
        );
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        assert!(stderr(&o).contains(triangles), "{file}: {}", stderr(&o));
    }
}

/// A 3MF package (a ZIP of XML), as slicers write it: found by its content, every item of
/// its build read, and stood on Z by `--up-axis auto`.
#[test]
fn a_3mf_package_renders() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    let mut zip = zip::ZipWriter::new(&mut out);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("_rels/.rels", options).unwrap();
    zip.write_all(br#"<Relationships><Relationship Target="/3D/3dmodel.model" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>"#).unwrap();
    zip.start_file("3D/3dmodel.model", options).unwrap();
    let tetra = r#"<mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="10" y="0" z="0"/><vertex x="0" y="10" z="0"/><vertex x="0" y="0" z="10"/></vertices><triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/><triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/></triangles></mesh>"#;
    let model = format!(
        r#"<?xml version="1.0"?><model unit="millimeter"><resources><object id="1">{tetra}</object></resources><build><item objectid="1"/><item objectid="1" transform="1 0 0 0 1 0 0 0 1 20 0 0"/></build></model>"#
    );
    zip.write_all(model.as_bytes()).unwrap();
    zip.finish().unwrap();
    std::fs::write(dir.path().join("part.3mf"), out.into_inner()).unwrap();
    let o = phong(
        dir.path(),
        &["render", "part.3mf", "-o", "p.png", "--size", "64x64", "--view", "iso", "--up-axis", "auto"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("8 triangles"), "{}", stderr(&o));
    let img = phong::Image::load_png(&dir.path().join("p.png")).unwrap();
    assert!(img.data.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count() > 200);
}

/// An OBJ file's MTL colours the image unless `--material` names one for the whole mesh or
/// `--file-materials off` leaves them out; a missing MTL file is a warning, not a failure.
#[test]
fn the_files_own_materials_and_what_overrides_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tri.obj"), "mtllib tri.mtl\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nusemtl red\nf 1 2 3\n").unwrap();
    std::fs::write(d.join("tri.mtl"), "newmtl red\nKa 1 0 0\nKd 0 0 0\nKs 0 0 0\n").unwrap();
    let centre = |args: &[&str]| {
        let o = phong(d, &[&["render", "tri.obj", "--size", "32x32", "-q", "-o", "t.png"][..], args].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        phong::Image::load_png(&d.join("t.png")).unwrap().pixel(16, 18)
    };
    assert_eq!(centre(&[]), [255, 0, 0], "the MTL's Ka alone");
    let gold = centre(&["--material", "gold"]);
    assert_ne!(gold, [255, 0, 0]);
    assert_eq!(centre(&["--file-materials", "off"]), gold, "off: the default, gold");
    assert_eq!(centre(&["--ka", "0,0,1"]), [0, 0, 255], "--ka over the file's material");
    std::fs::remove_file(d.join("tri.mtl")).unwrap();
    let o = phong(d, &["render", "tri.obj", "--size", "32x32", "-o", "t.png"]);
    assert!(o.status.success() && stderr(&o).contains("tri.mtl"), "{}", stderr(&o));
    assert_eq!(phong::Image::load_png(&d.join("t.png")).unwrap().pixel(16, 18), gold);
}

/// A PLY file's vertex colours tint the image unless `--material` names a material for the
/// whole mesh or `--file-materials off` leaves them out; `--ka`/`--kd` are tinted by them.
#[test]
fn vertex_colours_and_what_overrides_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    std::fs::write(d.join("tri.ply"), format!("{head}-1 -1 0 0 0 255\n1 -1 0 0 0 255\n0 1 0 0 0 255\n3 0 1 2\n"))
        .unwrap();
    let centre = |args: &[&str]| {
        let o = phong(
            d,
            &[&["render", "tri.ply", "--size", "32x32", "--eye", "0,0,3", "-q", "-o", "t.png"][..], args].concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        phong::Image::load_png(&d.join("t.png")).unwrap().pixel(16, 18)
    };
    let blue = centre(&["--ks", "0,0,0"]);
    assert!(blue[0] == 0 && blue[1] == 0 && blue[2] > 100, "the colour tints Ka and Kd: {blue:?}");
    let gold = centre(&["--material", "gold"]);
    assert!(gold[0] > gold[2], "gold, untinted: {gold:?}");
    assert_eq!(centre(&["--file-materials", "off"]), gold, "off: the default, gold");
    assert_eq!(centre(&["--ka", "1,1,1", "--kd", "0,0,0", "--ks", "0,0,0"]), [0, 0, 255], "--ka, tinted blue");
}
