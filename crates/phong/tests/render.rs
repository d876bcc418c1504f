//! The library end to end: closed-form images, independence from the thread count, sizes,
//! and scene files.

use glam::{DMat4, Vec3};
use phong::{render, Image, Light, Material, Mesh, RenderOptions, Scene, ShadingModel, SpecularModel};
use std::sync::Arc;

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(f)
}

fn options(width: u32, height: u32, shading: ShadingModel) -> RenderOptions {
    RenderOptions { width, height, shading, ..RenderOptions::default() }
}

/// A plane facing the camera under a head-on light: N.L = 1, so flat shading gives
/// Ka La + Kd Ld + Ks Ls = 0.1 + 0.3 + 0.2 = 0.6 -> 153 on every covered pixel (exponent 0
/// makes the highlight Ks Ls wherever N.L > 0), and the background elsewhere.
#[test]
fn a_plane_under_a_head_on_light_is_ka_plus_kd_plus_ks() {
    let m =
        Material { ka: Vec3::splat(0.1), kd: Vec3::splat(0.3), ks: Vec3::splat(0.2), shininess: 0.0, ke: Vec3::ZERO };
    let mut scene = Scene::single(Mesh::load("plane").unwrap(), m);
    scene.lights = vec![Light::point(Vec3::new(0.0, 0.0, 1e6))];
    scene.background = Vec3::new(0.0, 0.0, 1.0);
    let img = render(&scene, &options(64, 64, ShadingModel::Flat)).unwrap();
    assert_eq!(img.pixel(32, 32), [153; 3]);
    assert_eq!(img.pixel(0, 0), [0, 0, 255]);
    // The fitted plane spans [-1/sqrt 2, 1/sqrt 2] at distance 3 with fovy 45: the square's
    // half size in pixels is 32 * (0.7071 / 3) / tan(22.5 deg) = 18.2.
    let covered = img.data.chunks_exact(3).filter(|p| p == &[153, 153, 153]).count();
    assert!((36 * 36..=37 * 37).contains(&covered), "{covered}");
    // Per pixel, with the light at the eye and a real exponent, the pixel at the centre has
    // R.V = 1 to within 1e-4, so it still gets 0.6 (up to rounding of the normalised vectors).
    scene.objects[0].material.shininess = 30.0;
    scene.lights[0] = Light::point(Vec3::ZERO);
    let img = render(&scene, &options(64, 64, ShadingModel::Phong)).unwrap();
    assert!(img.pixel(32, 32).iter().all(|&c| c.abs_diff(153) <= 1), "{:?}", img.pixel(32, 32));
}

#[test]
fn the_image_does_not_depend_on_the_thread_count() {
    for (mesh, shading) in
        [("teapot", ShadingModel::Phong), ("torus:64x48", ShadingModel::Gouraud), ("sphere:24x12", ShadingModel::Flat)]
    {
        let mut scene = Scene::single(Mesh::load(mesh).unwrap(), Material::named("jade").unwrap());
        scene.camera.eye = Vec3::new(0.4, 0.9, 1.6); // close: some clipping, lots of overlap
        let opts = RenderOptions { specular: SpecularModel::Blinn, ..options(333, 187, shading) };
        let one = in_pool(1, || render(&scene, &opts).unwrap());
        for threads in [2, 3, 8] {
            assert!(one == in_pool(threads, || render(&scene, &opts).unwrap()), "{mesh}: {threads} threads differ");
        }
    }
}

/// A frame keeps the pool's other threads awake while it runs (`keep_awake`). Frames drawn
/// at once, nested in the pool's own parallel loops and from several threads outside it,
/// must all still finish (none may hold a thread another waits on), with the same image.
#[test]
fn frames_drawn_at_once_all_finish_with_the_same_image() {
    let scene = Arc::new(Scene::single(Mesh::load("torus:48x32").unwrap(), Material::default()));
    let opts = options(96, 80, ShadingModel::Phong);
    let alone = render(&scene, &opts).unwrap();
    let (sent, finished) = std::sync::mpsc::channel();
    let work = {
        let scene = Arc::clone(&scene);
        move || {
            use rayon::prelude::*;
            let nested = |threads| {
                in_pool(threads, || (0..24).into_par_iter().map(|_| render(&scene, &opts).unwrap()).collect::<Vec<_>>())
            };
            let outside: Vec<_> = (0..4)
                .map(|_| {
                    let scene = Arc::clone(&scene);
                    std::thread::spawn(move || (0..6).map(|_| render(&scene, &opts).unwrap()).collect::<Vec<_>>())
                })
                .collect();
            let mut images = nested(2);
            images.extend(nested(3));
            for t in outside {
                images.extend(t.join().unwrap());
            }
            sent.send(images).unwrap();
        }
    };
    std::thread::spawn(work);
    let images = finished.recv_timeout(std::time::Duration::from_secs(120)).expect("the frames finish");
    assert_eq!(images.len(), 24 + 24 + 24);
    assert!(images.iter().all(|i| *i == alone), "a frame drawn at once with others differs");
}

#[test]
fn any_size_from_one_pixel_and_any_aspect() {
    let scene = Scene::single(Mesh::load("sphere:16x8").unwrap(), Material::default());
    let img = render(&scene, &options(1, 1, ShadingModel::Phong)).unwrap();
    assert_ne!(img.pixel(0, 0), [0, 0, 0], "the sphere covers the only pixel centre");
    for (w, h) in [(1, 700), (700, 1), (65, 64), (129, 3)] {
        let img = render(&scene, &options(w, h, ShadingModel::Gouraud)).unwrap();
        assert_eq!(img.data.len(), (w * h * 3) as usize);
    }
    for (w, h) in [(0, 10), (10, 0), (phong::MAX_SIZE + 1, 1)] {
        let e = render(&scene, &options(w, h, ShadingModel::Phong)).unwrap_err();
        assert!(e.to_string().contains("not from 1 to 16384"), "{e}");
    }
}

#[test]
fn the_teapot_is_drawn_whole() {
    // No cracks: along the body's middle row every pixel between the silhouette's ends is lit.
    let scene = Scene::single(Mesh::load("teapot:4").unwrap(), Material::default());
    let img = render(&scene, &options(256, 256, ShadingModel::Phong)).unwrap();
    let row: Vec<bool> = (0..256).map(|x| img.pixel(x, 150) != [0, 0, 0]).collect();
    let (first, last) = (row.iter().position(|&b| b).unwrap(), row.iter().rposition(|&b| b).unwrap());
    assert!(last - first > 100);
    assert!(row[first..=last].iter().all(|&b| b), "a gap in the teapot's row 150");
}

/// A small sphere, the transform that fits it in the unit sphere, and two ambient-only
/// materials (Ka La exactly: 255 in one channel under every shading), red and green.
fn sphere_in_red_and_green() -> (Arc<Mesh>, DMat4, Material, Material) {
    let mesh = Arc::new(Mesh::load("sphere:32x16").unwrap());
    let red = Material { ka: Vec3::new(1.0, 0.0, 0.0), kd: Vec3::ZERO, ks: Vec3::ZERO, shininess: 1.0, ke: Vec3::ZERO };
    let green = Material { ka: Vec3::new(0.0, 1.0, 0.0), ..red };
    let fit = mesh.unit_sphere_fit();
    (mesh, fit, red, green)
}

#[test]
fn several_objects_occlude_each_other_by_depth() {
    let (mesh, fit, red, green) = sphere_in_red_and_green();
    let at = |z: f64| DMat4::from_translation(glam::DVec3::new(0.0, 0.0, z)) * fit;
    let scene = Scene {
        // The far (red) sphere is drawn second: depth, not order, decides.
        objects: vec![
            phong::Object { mesh: mesh.clone(), world_from_object: at(0.5), material: green },
            phong::Object { mesh, world_from_object: at(-1.0), material: red },
        ],
        ..Scene::new(Vec::new())
    };
    let img: Image = render(&scene, &options(64, 64, ShadingModel::Flat)).unwrap();
    assert_eq!(img.pixel(32, 32), [0, 255, 0]);
}

/// Two small spheres side by side, each in its own ambient-only material (Ka La exactly, so
/// 255 in its channel under every shading): each pixel must take its own object's material,
/// in every shading model, and more objects than one must not disturb the triangles' indices.
#[test]
fn each_object_keeps_its_material_in_every_shading() {
    let (mesh, fit, red, green) = sphere_in_red_and_green();
    // Radius 0.5 at x = -0.6 and 0.6, 3 from the eye: centres at pixels 16.5 and 47.5 of 64
    // (0.2 / tan 22.5 deg = 0.483 of the half width), 12.9 pixels across.
    let at = |x: f64| {
        DMat4::from_translation(glam::DVec3::new(x, 0.0, 0.0)) * DMat4::from_scale(glam::DVec3::splat(0.5)) * fit
    };
    let scene = Scene {
        objects: vec![
            phong::Object { mesh: mesh.clone(), world_from_object: at(-0.6), material: green },
            phong::Object { mesh, world_from_object: at(0.6), material: red },
        ],
        ..Scene::new(Vec::new())
    };
    for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let img = render(&scene, &options(64, 64, shading)).unwrap();
        assert_eq!(img.pixel(16, 32), [0, 255, 0], "{shading:?}");
        assert_eq!(img.pixel(47, 32), [255, 0, 0], "{shading:?}");
        assert_eq!(img.pixel(32, 32), [0, 0, 0], "{shading:?}");
    }
}

#[test]
fn scene_files_describe_objects_camera_and_light() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.toml");
    std::fs::write(
        &path,
        r#"
size = [96, 64]
shading = "gouraud"
[camera]
eye = [0, 0, 4]
[light]
position = [0, 0, 10]
space = "world"
[[object]]
mesh = "cube"
material = "Rubí"
translate = [-1, 0, 0]
scale = 0.5
[[object]]
mesh = "sphere:16x8"
material = "jade"
kd = [0, 0, 1]
translate = [1, 0, 0]
"#,
    )
    .unwrap();
    let (scene, opts) = Scene::load_toml(&path).unwrap();
    assert_eq!((opts.width, opts.height, opts.shading), (96, 64, ShadingModel::Gouraud));
    assert_eq!(scene.objects.len(), 2);
    assert_eq!(scene.objects[1].material.kd, Vec3::new(0.0, 0.0, 1.0));
    assert_eq!(scene.objects[1].material.ka, Material::named("jade").unwrap().ka);
    let img = render(&scene, &opts).unwrap();
    let (left, right) = (img.pixel(24, 32), img.pixel(72, 32));
    assert!(left[0] > left[2] && right[2] > right[0], "{left:?} {right:?}");

    std::fs::write(&path, "size = [96, 64]\n[camera]\neye = [0, 0]\n").unwrap();
    let e = Scene::load_toml(&path).unwrap_err().to_string();
    assert!(e.contains("two.toml") && e.contains("line 3"), "{e}");
    std::fs::write(&path, "[[object]]\nmesh = \"cube\"\nmaterial = \"unobtainium\"\n").unwrap();
    assert!(Scene::load_toml(&path).unwrap_err().to_string().contains("unknown material"));
    std::fs::write(&path, "[[object]]\nmesh = \"cube\"\ncolour = 3\n").unwrap();
    assert!(Scene::load_toml(&path).unwrap_err().to_string().contains("unknown field"));
}

#[test]
fn a_camera_inside_the_mesh_sees_its_inside() {
    // From the centre of a sphere every pixel sees the (back-facing) inside: ambient only.
    let mut scene = Scene::single(Mesh::load("sphere:32x16").unwrap(), Material::named("gold").unwrap());
    scene.camera.eye = Vec3::new(0.0, 0.0, 0.01);
    let img = render(&scene, &options(32, 32, ShadingModel::Phong)).unwrap();
    assert!(img.data.chunks_exact(3).all(|p| p != [0, 0, 0]), "a hole in the inside view");
}

#[test]
fn a_renderer_reused_across_scenes_gives_the_same_images_as_fresh_ones() {
    let mut renderer = phong::Renderer::new();
    let big = Scene::single(Mesh::load("torus:64x48").unwrap(), Material::named("ruby").unwrap());
    let small = Scene::single(Mesh::load("cube").unwrap(), Material::named("jade").unwrap());
    for (scene, shading, w, h) in [
        (&big, ShadingModel::Phong, 200, 120),
        (&small, ShadingModel::Flat, 64, 64),
        (&big, ShadingModel::Gouraud, 90, 300),
    ] {
        let opts = options(w, h, shading);
        assert!(renderer.render(scene, &opts).unwrap() == render(scene, &opts).unwrap());
    }
}

/// `render_into` reuses the image it is given: the same pixels as a fresh render when the
/// size stays, when it changes, with anti-aliasing, and after a frame of other content (no
/// stale bytes survive); a failed render leaves the image as it was.
#[test]
fn rendering_into_a_reused_image_gives_the_same_pixels() {
    let mut renderer = phong::Renderer::new();
    let torus = Scene::single(Mesh::load("torus:64x48").unwrap(), Material::named("ruby").unwrap());
    let mut cube = Scene::single(Mesh::load("cube").unwrap(), Material::named("jade").unwrap());
    cube.background = Vec3::new(0.0, 0.0, 1.0);
    let mut image = phong::Image::default();
    let aa = RenderOptions { aa: 4, ..options(40, 30, ShadingModel::Phong) };
    // 400 x 300 has whole tiles of background in its corners.
    for (scene, opts) in [
        (&torus, options(400, 300, ShadingModel::Phong)),
        (&cube, options(400, 300, ShadingModel::Flat)),
        (&torus, options(64, 200, ShadingModel::Gouraud)),
        (&cube, aa),
        (&torus, aa),
    ] {
        renderer.render_into(scene, &opts, &mut image).unwrap();
        assert!(image == render(scene, &opts).unwrap(), "{opts:?}");
        let corner = scene.background.to_array().map(|c| (c * 255.0).round() as u8);
        assert_eq!(image.pixel(0, 0), corner, "{opts:?}");
        assert_eq!(image.pixel(opts.width - 1, opts.height - 1), corner, "{opts:?}");
    }
    let before = image.clone();
    let bad = options(0, 10, ShadingModel::Phong);
    assert!(renderer.render_into(&torus, &bad, &mut image).is_err());
    assert!(image == before, "a failed render changed the image");
}

/// Each term alone, by hand: with only the ambient term every covered pixel is
/// round(255 La Ka); and where nothing clamps, the three single-term images add up to the
/// full one (within the three roundings).
#[test]
fn terms_alone_and_their_sum() {
    use phong::Terms;
    let gold = Material::named("gold").unwrap();
    let scene = Scene::single(Mesh::load("sphere:32x16").unwrap(), gold);
    let opts = options(96, 96, ShadingModel::Phong);
    let only = |ambient, diffuse, specular| {
        let mut s = scene.clone();
        s = s.with_terms(Terms { ambient, diffuse, specular });
        render(&s, &opts).unwrap()
    };
    let ambient = only(true, false, false);
    let expect = [gold.ka.x, gold.ka.y, gold.ka.z].map(|k| (k * 255.0).round() as u8);
    assert_eq!(expect, [64, 51, 18]); // the lecture's gold: Ka = (0.25, 0.20, 0.07), La = 1

    assert_eq!(ambient.pixel(48, 48), expect);
    assert!(ambient.data.chunks_exact(3).all(|p| p == [0, 0, 0] || p == expect));
    let (diffuse, specular, full) =
        (only(false, true, false), only(false, false, true), render(&scene, &opts).unwrap());
    let mut compared = 0;
    for i in 0..full.data.len() {
        let sum = u32::from(ambient.data[i]) + u32::from(diffuse.data[i]) + u32::from(specular.data[i]);
        if sum < 250 {
            assert!(sum.abs_diff(u32::from(full.data[i])) <= 2, "byte {i}: {sum} vs {}", full.data[i]);
            compared += 1;
        }
    }
    assert!(compared > 10_000, "{compared}");
    assert!(Terms::parse("ambient,especular").unwrap() == Terms { ambient: true, diffuse: false, specular: true });
    assert!(Terms::parse("ambient,glow").unwrap_err().contains("glow"));
}

/// Supersampling moves edge pixels towards the true coverage: against a 16-sample render of
/// the same scene, 4 samples have less than half the error of 1, and 1 sample is the plain
/// render. Interior pixels of a flat face do not change.
#[test]
fn anti_aliasing_reduces_edge_error() {
    let mut scene = Scene::single(Mesh::load("cube").unwrap(), Material::named("ruby").unwrap());
    scene.camera.eye = Vec3::new(1.7, 1.3, 2.2);
    let at = |aa| render(&scene, &RenderOptions { aa, ..options(80, 64, ShadingModel::Flat) }).unwrap();
    let (one, four, sixteen) = (at(1), at(4), at(16));
    assert_eq!(one, render(&scene, &options(80, 64, ShadingModel::Flat)).unwrap());
    let error =
        |img: &Image| -> u64 { img.data.iter().zip(&sixteen.data).map(|(&a, &b)| u64::from(a.abs_diff(b))).sum() };
    let (e1, e4) = (error(&one), error(&four));
    assert!(e1 > 1000, "the edges should differ without AA: {e1}");
    assert!(e4 * 2 < e1, "4 samples: {e4}, 1 sample: {e1}");
    // Edge pixels take in-between values that the 1-sample image never has.
    let colours =
        |img: &Image| img.data.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect::<std::collections::HashSet<_>>();
    assert!(colours(&four).len() > colours(&one).len() * 3);
    assert_eq!(four.pixel(40, 32), one.pixel(40, 32));
    for bad in [0, 2, 5, 65, 100] {
        let err = render(&scene, &RenderOptions { aa: bad, ..options(8, 8, ShadingModel::Flat) }).unwrap_err();
        assert!(err.to_string().contains("square grid"), "{err}");
    }
    let err = render(&scene, &RenderOptions { aa: 16, ..options(8192, 8, ShadingModel::Flat) }).unwrap_err();
    assert!(err.to_string().contains("over 16384"), "{err}");
}

/// sRGB output is the linear render passed through the sRGB curve: the background and flat
/// faces by the formula exactly, per-pixel shading brighter everywhere it is not 0 or 255.
#[test]
fn srgb_output_encodes_the_linear_colours() {
    use phong::Encoding;
    let mut scene = Scene::single(Mesh::load("cube").unwrap(), Material::named("jade").unwrap());
    scene.background = Vec3::splat(0.5);
    for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let linear = render(&scene, &options(48, 48, shading)).unwrap();
        let srgb = render(&scene, &RenderOptions { encoding: Encoding::Srgb, ..options(48, 48, shading) }).unwrap();
        assert_eq!(linear.pixel(0, 0), [128; 3]);
        assert_eq!(srgb.pixel(0, 0), [188; 3]);
        for (&l, &s) in linear.data.iter().zip(&srgb.data) {
            assert!(s >= l, "{shading:?}: sRGB {s} below linear {l}");
            // Decoding the sRGB byte gives the linear byte back, within the rounding.
            let back = {
                let v = f32::from(s) / 255.0;
                if v <= 0.04045 {
                    v / 12.92
                } else {
                    ((v + 0.055) / 1.055).powf(2.4)
                }
            };
            assert!((back * 255.0 - f32::from(l)).abs() <= 0.5 + 255.0 * 0.003, "{shading:?}: {s} vs {l}");
        }
    }
}
