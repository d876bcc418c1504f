//! A file's vertex and face colours (PLY, glTF `COLOR_0`): they tint `Ka` and `Kd`
//! (docs/model.md, "Vertex colours"). Exact against the tinted material, split exactly
//! along the faces, and what the probe says.
#![cfg(feature = "formats")]

use glam::Vec3;
use phong::mesh::LoadOptions;
use phong::{render, Light, Material, Mesh, RenderOptions, Scene, ShadingModel};
use std::path::{Path, PathBuf};

const SHADINGS: [ShadingModel; 3] = [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong];

/// A binary PLY of `mesh` (with its normals if `normals`), each vertex coloured
/// `vertex_color(i)` and each face `face_color(f)` where given, as unsigned bytes.
fn write_ply(
    path: &Path,
    mesh: &Mesh,
    normals: bool,
    vertex_color: Option<&dyn Fn(usize) -> [u8; 3]>,
    face_color: Option<&dyn Fn(usize) -> [u8; 3]>,
) {
    let mut head = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        mesh.positions().len()
    );
    if normals {
        head += "property float nx\nproperty float ny\nproperty float nz\n";
    }
    if vertex_color.is_some() {
        head += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    }
    head += &format!("element face {}\nproperty list uchar int vertex_indices\n", mesh.triangles().len());
    if face_color.is_some() {
        head += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    }
    head += "end_header\n";
    let mut bytes = head.into_bytes();
    for (i, (p, n)) in mesh.positions().iter().zip(mesh.normals()).enumerate() {
        bytes.extend(p.to_array().iter().flat_map(|c| c.to_le_bytes()));
        if normals {
            bytes.extend(n.to_array().iter().flat_map(|c| c.to_le_bytes()));
        }
        if let Some(c) = vertex_color {
            bytes.extend(c(i));
        }
    }
    for (f, t) in mesh.triangles().iter().enumerate() {
        bytes.push(3);
        bytes.extend(t.iter().flat_map(|&v| (v as i32).to_le_bytes()));
        if let Some(c) = face_color {
            bytes.extend(c(f));
        }
    }
    std::fs::write(path, bytes).unwrap();
}

/// An unsigned byte as the PLY reader makes it a fraction.
fn unit(v: u8) -> f32 {
    (f64::from(v) * (1.0 / 255.0)) as f32
}

fn options(shading: ShadingModel) -> RenderOptions {
    RenderOptions { width: 72, height: 60, shading, ..RenderOptions::default() }
}

/// The lecture's light, several lights with two-sided lighting, for each case below.
fn lightings(scene: &Scene) -> Vec<Scene> {
    let mut many = scene.clone();
    many.lights = vec![
        Light::point(Vec3::new(-2.0, 1.0, 3.0)),
        Light { ld: Vec3::new(0.3, 0.6, 0.9), ..Light::directional(Vec3::new(1.0, -0.5, 1.0)) },
    ];
    many.global_ambient = Vec3::splat(0.1);
    many.two_sided = true;
    vec![scene.clone(), many]
}

/// A mesh whose vertices all have one colour renders byte-identically to the mesh without
/// colours in `Material::FOR_COLORS` tinted by that colour, in every shading model, under
/// the lecture's light and under several: with the file's normals, and with normals
/// computed (where the crease angle splits vertices and the colours follow).
#[test]
fn one_vertex_colour_everywhere_is_the_tinted_material() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = Mesh::load("sphere:24x12").unwrap();
    let rgb = [200, 117, 33];
    for normals in [true, false] {
        let path = dir.path().join(format!("one{normals}.ply"));
        write_ply(&path, &sphere, normals, Some(&|_| rgb), None);
        let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
        assert_eq!(model.parts[0].1, Some(Material::FOR_COLORS));
        let c = Vec3::new(unit(rgb[0]), unit(rgb[1]), unit(rgb[2]));
        assert!(model.parts[0].0.colors().iter().all(|&k| k == c));
        let colored = Scene::from_model(model, Material::default());
        let plain =
            Mesh::load_file(&path, &LoadOptions { ignore_file_materials: true, ..LoadOptions::default() }).unwrap();
        assert!(plain.colors().is_empty(), "file materials off drops the colours");
        let mut tinted = colored.clone();
        tinted.objects[0].mesh = std::sync::Arc::new(plain);
        tinted.objects[0].material = Material::FOR_COLORS.tinted(c);
        for (a, b) in lightings(&colored).into_iter().zip(lightings(&tinted)) {
            for shading in SHADINGS {
                let (x, y) = (render(&a, &options(shading)).unwrap(), render(&b, &options(shading)).unwrap());
                assert!(x == y, "normals {normals}, {shading:?}, {} lights", a.lights.len());
                assert!(x.data.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count() > 500);
            }
        }
    }
}

/// Faces of two colours (red and green, no specular): every covered pixel is purely one
/// of them, and the red pixels are exactly those the red faces cover when drawn alone.
#[test]
fn two_face_colours_split_exactly_along_the_faces() {
    let dir = tempfile::tempdir().unwrap();
    let plane = Mesh::load("plane:8").unwrap();
    let red = |f: usize| f < 37;
    let path = dir.path().join("faces.ply");
    write_ply(&path, &plane, false, None, Some(&|f| if red(f) { [255, 0, 0] } else { [0, 255, 0] }));
    let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
    let mut scene = Scene::from_model(model, Material::default());
    scene.objects[0].material.ks = Vec3::ZERO;
    scene.camera.eye = Vec3::new(0.4, 0.9, 2.4);
    let mut alone = scene.clone();
    let reds =
        Mesh::new("reds", plane.positions().to_vec(), plane.normals().to_vec(), plane.triangles()[..37].to_vec());
    let reds = reds.unwrap();
    alone.objects[0].mesh = std::sync::Arc::new(reds);
    alone.objects[0].material = Material::FOR_COLORS.tinted(Vec3::X);
    alone.objects[0].material.ks = Vec3::ZERO;
    for shading in SHADINGS {
        let (both, only) = (render(&scene, &options(shading)).unwrap(), render(&alone, &options(shading)).unwrap());
        let (mut r, mut g) = (0, 0);
        for (p, q) in both.data.chunks_exact(3).zip(only.data.chunks_exact(3)) {
            match p {
                [0, 0, 0] => {}
                [_, 0, 0] => {
                    r += 1;
                    assert_eq!(p, q, "{shading:?}: a red pixel the red faces alone do not draw so");
                }
                [0, _, 0] => {
                    g += 1;
                    assert_eq!(q, [0, 0, 0], "{shading:?}: a green pixel where the red faces show");
                }
                other => panic!("{shading:?}: {other:?} is neither red nor green"),
            }
        }
        assert!(r > 200 && g > 200, "{shading:?}: {r} red, {g} green");
    }
}

/// Vertex colours that vary: the probe reports what the image has in every shading model,
/// and a flat or Phong pixel's explanation is lit with the tinted material.
#[test]
fn the_probe_explains_coloured_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = Mesh::load("sphere:32x16").unwrap();
    let path = dir.path().join("rainbow.ply");
    let colour = |i: usize| {
        let p = sphere.positions()[i] * 0.5 + Vec3::splat(0.5);
        [0, 1, 2].map(|k| (p[k] * 255.0) as u8)
    };
    write_ply(&path, &sphere, true, Some(&colour), None);
    let scene = Scene::from_model(Mesh::load_model(&path, &LoadOptions::default()).unwrap(), Material::default());
    for shading in SHADINGS {
        let options = RenderOptions { width: 41, height: 33, shading, ..RenderOptions::default() };
        let image = render(&scene, &options).unwrap();
        let prober = phong::probe::Prober::new(&scene, &options).unwrap();
        let mut hits = 0;
        for y in 0..33 {
            for x in 0..41 {
                let p = prober.at(x, y).unwrap();
                assert_eq!(p.rgb, image.pixel(x, y), "{shading:?}, pixel {x},{y}");
                if let Some(hit) = &p.hit {
                    hits += 1;
                    // (Gouraud's is lit at the vertices, each tinted by its own colour.)
                    if shading != ShadingModel::Gouraud {
                        assert_ne!(hit.material, Material::FOR_COLORS, "the material at the pixel is tinted");
                    }
                }
            }
        }
        assert!(hits > 400, "{shading:?}: {hits}");
    }
}

/// A glTF file with base64 buffers: one triangle, `COLOR_0` given as `colors` (an accessor
/// kind, component type, normalized, and its bytes).
fn gltf_with_colors(dir: &Path, kind: &str, component: u32, normalized: bool, colors: &[u8]) -> PathBuf {
    use base64::Engine;
    let mut bin = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        bin.extend(p.iter().flat_map(|c| c.to_le_bytes()));
    }
    let color_at = bin.len();
    bin.extend(colors);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    let text = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"COLOR_0":1}}}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
{{"bufferView":1,"componentType":{component},"normalized":{normalized},"count":3,"type":"{kind}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":{color_at},"byteLength":{}}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#,
        colors.len(),
        bin.len()
    );
    let path = dir.join(format!("tri-{kind}-{component}.gltf"));
    std::fs::write(&path, text).unwrap();
    path
}

/// `COLOR_0` as normalized bytes (VEC4, alpha dropped) and as floats (VEC3): read as glTF
/// defines them; a part without a material gets `Material::FOR_COLORS`; a type glTF does not
/// allow is an error naming the attribute.
#[test]
fn gltf_color_0_is_read_in_its_allowed_types() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = gltf_with_colors(dir.path(), "VEC4", 5121, true, &[255, 0, 0, 255, 0, 51, 0, 128, 0, 0, 255, 0]);
    let model = Mesh::load_model(&bytes, &LoadOptions::default()).unwrap();
    let (mesh, material) = &model.parts[0];
    assert_eq!(*material, Some(Material::FOR_COLORS));
    let want = [Vec3::X, Vec3::new(0.0, 0.2, 0.0), Vec3::Z];
    // Each position kept its colour, whatever order the normals' split left them in.
    for (p, c) in mesh.positions().iter().zip(mesh.colors()) {
        let i = [Vec3::ZERO, Vec3::X, Vec3::Y].iter().position(|q| q == p).unwrap();
        assert!((*c - want[i]).abs().max_element() < 1e-6, "{c} for {p}");
    }
    let floats: Vec<u8> =
        [0.5f32, 0.25, 1.0, 0.5, 0.25, 1.0, 0.5, 0.25, 1.0].iter().flat_map(|c| c.to_le_bytes()).collect();
    let path = gltf_with_colors(dir.path(), "VEC3", 5126, false, &floats);
    let mesh = Mesh::load_file(&path, &LoadOptions::default()).unwrap();
    assert!(mesh.colors().iter().all(|&c| c == Vec3::new(0.5, 0.25, 1.0)));
    let path = gltf_with_colors(dir.path(), "VEC3", 5125, false, &[0; 36]);
    let err = Mesh::load_file(&path, &LoadOptions::default()).unwrap_err().to_string();
    assert!(err.contains("COLOR_0"), "{err}");
}

/// OBJ text of `mesh`, each vertex `v x y z r g b` with `color(i)` where it gives one, with
/// its normals (`f v//vn`) if `normals`, under one smoothing group if `smooth`.
fn write_obj(path: &Path, mesh: &Mesh, normals: bool, smooth: bool, color: &dyn Fn(usize) -> Option<Vec3>) {
    let mut text = String::new();
    for (i, p) in mesh.positions().iter().enumerate() {
        text += &match color(i) {
            Some(c) => format!("v {} {} {} {} {} {}\n", p.x, p.y, p.z, c.x, c.y, c.z),
            None => format!("v {} {} {}\n", p.x, p.y, p.z),
        };
    }
    if normals {
        for n in mesh.normals() {
            text += &format!("vn {} {} {}\n", n.x, n.y, n.z);
        }
    }
    if smooth {
        text += "s 1\n";
    }
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|v| v + 1);
        text += &if normals { format!("f {a}//{a} {b}//{b} {c}//{c}\n") } else { format!("f {a} {b} {c}\n") };
    }
    std::fs::write(path, text).unwrap();
}

/// OBJ's `v x y z r g b`: one colour everywhere is the tinted material, whichever way the
/// normals are made (the file's, a smoothing group's, the crease angle's); colours on only
/// some vertices are dropped with a warning.
#[test]
fn obj_vertex_colours_follow_every_normal_path() {
    let dir = tempfile::tempdir().unwrap();
    let sphere = Mesh::load("sphere:20x10").unwrap();
    let c = Vec3::new(0.25, 0.5, 0.75);
    for (normals, smooth) in [(true, false), (false, true), (false, false)] {
        let path = dir.path().join(format!("c{normals}{smooth}.obj"));
        write_obj(&path, &sphere, normals, smooth, &|_| Some(c));
        let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
        let mesh = &model.parts[0].0;
        assert_eq!(mesh.colors().len(), mesh.positions().len(), "normals {normals}, smooth {smooth}");
        assert!(mesh.colors().iter().all(|&k| k == c));
        let colored = Scene::from_model(model, Material::default());
        let mut tinted = colored.clone();
        let plain =
            Mesh::load_file(&path, &LoadOptions { ignore_file_materials: true, ..LoadOptions::default() }).unwrap();
        tinted.objects[0].mesh = std::sync::Arc::new(plain);
        tinted.objects[0].material = Material::FOR_COLORS.tinted(c);
        for shading in SHADINGS {
            let (x, y) = (render(&colored, &options(shading)).unwrap(), render(&tinted, &options(shading)).unwrap());
            assert!(x == y, "normals {normals}, smooth {smooth}, {shading:?}");
        }
    }
    let path = dir.path().join("partly.obj");
    write_obj(&path, &sphere, false, false, &|i| (i % 2 == 0).then_some(c));
    let mesh = Mesh::load_file(&path, &LoadOptions::default()).unwrap();
    assert!(mesh.colors().is_empty());
    assert!(mesh.warnings.iter().any(|w| w.contains("only some vertices have colours")), "{:?}", mesh.warnings);
}
