//! An OBJ file's own materials (`mtllib`, `usemtl`, MTL files): exact against the library,
//! split exactly along the faces, and every failure a warning that leaves the default.

use glam::Vec3;
use phong::mesh::LoadOptions;
use phong::{render, Material, Mesh, RenderOptions, Scene, ShadingModel};
use std::path::Path;

/// A plane of 8 x 8 quads as OBJ text, `usemtl` statements before faces `at` (by index).
fn plane_obj(dir: &Path, uses: &[(usize, &str)], mtllib: &str) -> std::path::PathBuf {
    let mesh = Mesh::load("plane:8").unwrap();
    let mut text = format!("mtllib {mtllib}\n");
    for p in mesh.positions() {
        text += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for (i, t) in mesh.triangles().iter().enumerate() {
        for (_, name) in uses.iter().filter(|(at, _)| *at == i) {
            text += &format!("usemtl {name}\n");
        }
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let path = dir.join("plane.obj");
    std::fs::write(&path, text).unwrap();
    path
}

fn options(shading: ShadingModel) -> RenderOptions {
    RenderOptions { width: 80, height: 64, shading, ..RenderOptions::default() }
}

/// An MTL material with a library material's values renders byte-identically to that
/// material, in every shading model.
#[test]
fn an_mtl_material_equal_to_the_librarys_is_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    let path = plane_obj(dir.path(), &[(0, "my gold")], "gold.mtl");
    let g = Material::named("gold").unwrap();
    let v = |c: Vec3| format!("{} {} {}", c.x, c.y, c.z);
    std::fs::write(
        dir.path().join("gold.mtl"),
        format!("newmtl my gold\nKa {}\nKd {}\nKs {}\nNs {}\n", v(g.ka), v(g.kd), v(g.ks), g.shininess),
    )
    .unwrap();
    let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
    assert_eq!(model.parts.len(), 1);
    assert_eq!(model.parts[0].1, Some(g));
    let mine = Scene::from_model(model, Material::named("jade").unwrap());
    let library = Scene::single(Mesh::load_file(&path, &LoadOptions::default()).unwrap(), g);
    for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut a = mine.clone();
        a.camera.eye = Vec3::new(0.5, 0.8, 2.5);
        let mut b = library.clone();
        b.camera = a.camera;
        assert!(render(&a, &options(shading)).unwrap() == render(&b, &options(shading)).unwrap(), "{shading:?}");
    }
}

/// Two `usemtl` groups in ambient-only red and green: every pixel of the plane is exactly
/// one of the two, and the red ones are exactly those the first group's faces cover alone.
#[test]
fn two_usemtl_groups_are_two_materials_split_along_the_faces() {
    let dir = tempfile::tempdir().unwrap();
    let path = plane_obj(dir.path(), &[(0, "red"), (37, "green")], "rg.mtl");
    std::fs::write(
        dir.path().join("rg.mtl"),
        "newmtl red\nKa 1 0 0\nKd 0 0 0\nKs 0\nnewmtl green\nKa 0 1 0\nKd 0\nKs 0\n",
    )
    .unwrap();
    let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
    assert_eq!(model.parts.iter().map(|(m, _)| m.triangles().len()).collect::<Vec<_>>(), [37, 128 - 37]);
    let scene = Scene::from_model(model, Material::default());
    let mut red_alone = scene.clone();
    red_alone.objects.truncate(1);
    for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let (both, alone) =
            (render(&scene, &options(shading)).unwrap(), render(&red_alone, &options(shading)).unwrap());
        let (mut red, mut green) = (0, 0);
        for (p, q) in both.data.chunks_exact(3).zip(alone.data.chunks_exact(3)) {
            match p {
                [255, 0, 0] => red += 1,
                [0, 255, 0] => green += 1,
                [0, 0, 0] => {}
                other => panic!("{shading:?}: a pixel {other:?}"),
            }
            assert_eq!(p == [255, 0, 0], q == [255, 0, 0], "{shading:?}");
        }
        assert!(red > 200 && green > 200, "{shading:?}: {red} red, {green} green");
    }
}

/// A missing MTL file, a material no MTL defines, and an MTL outside the model's folder are
/// warnings; their faces get the caller's material. `ignore_file_materials` leaves them all.
#[test]
fn missing_and_outside_materials_are_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let inner = dir.path().join("model");
    std::fs::create_dir(&inner).unwrap();
    std::fs::write(dir.path().join("outside.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
    for (lib, want) in [("nowhere.mtl", "nowhere.mtl"), ("../outside.mtl", "outside")] {
        let path = plane_obj(&inner, &[(0, "red"), (10, "blue")], lib);
        let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
        assert!(model.parts.iter().all(|(_, m)| m.is_none()), "{lib}");
        let warnings = model.parts[0].0.warnings.join("\n");
        assert!(warnings.contains(want) && warnings.contains("material 'red' is in no MTL file read"), "{warnings}");
        assert!(!warnings.contains('\n') || warnings.lines().all(|l| l.len() < 400));
    }
    std::fs::write(inner.join("ok.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
    let path = plane_obj(&inner, &[(0, "red")], "ok.mtl");
    let off = LoadOptions { ignore_file_materials: true, ..LoadOptions::default() };
    assert_eq!(Mesh::load_model(&path, &off).unwrap().parts[0].1, None);
    assert!(Mesh::load_model(&path, &LoadOptions::default()).unwrap().parts[0].1.is_some());
    // More materials than the instance budget is refused.
    let many: Vec<(usize, String)> = (0..100).map(|i| (i, format!("m{i}"))).collect();
    let uses: Vec<(usize, &str)> = many.iter().map(|(i, n)| (*i, n.as_str())).collect();
    let path = plane_obj(&inner, &uses, "ok.mtl");
    let tight = LoadOptions { max_instances: Some(50), ..LoadOptions::default() };
    let e = Mesh::load_model(&path, &tight).unwrap_err().to_string();
    assert!(e.contains("100 materials") && e.contains("--max-instances"), "{e}");
}

/// Hostile material files stay bounded: one MTL named 10,000 times is read once, a hundred
/// MTL files are read at most 64, and an MTL of 100,000 bad lines gives a bounded warning.
#[test]
fn hostile_material_files_stay_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bad: String = (0..100_000).map(|i| format!("Kd x{i}\n")).collect();
    std::fs::write(d.join("bad.mtl"), format!("newmtl red\nKd 1 0 0\n{bad}")).unwrap();
    let mut text = "mtllib bad.mtl\n".repeat(10_000);
    text += &(0..100).map(|i| format!("mtllib missing{i}.mtl\n")).collect::<String>();
    text += "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    std::fs::write(d.join("t.obj"), text).unwrap();
    let start = std::time::Instant::now();
    let model = Mesh::load_model(&d.join("t.obj"), &LoadOptions::default()).unwrap();
    assert!(start.elapsed().as_secs() < 20, "took {:?}", start.elapsed());
    assert_eq!(model.parts[0].1.map(|m| m.kd), Some(Vec3::new(1.0, 0.0, 0.0)));
    let w = &model.parts[0].0.warnings;
    assert!(w.len() < 100, "{} warnings", w.len());
    assert!(w.iter().any(|l| l.contains("101 MTL files named; the first 64 are read")), "{w:?}");
    assert!(w.iter().any(|l| l.contains("more problems like these")), "{w:?}");
}
