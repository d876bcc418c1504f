//! docs/model.md's several lights: closed forms computed by hand, and `probe` against the
//! rendered pixels.

use glam::{DMat4, DVec3, Vec3};
use phong::shading::{illuminate, Illumination};
use phong::{
    render, Encoding, Light, LightKind, LightSpace, Material, Mesh, RenderOptions, Scene, ShadingModel, SpecularModel,
    Spot, Viewer,
};

fn material(ka: f32, kd: f32, ks: f32, s: f32) -> Material {
    Material { ka: Vec3::splat(ka), kd: Vec3::splat(kd), ks: Vec3::splat(ks), shininess: s, ke: Vec3::ZERO }
}

fn lights(lights: Vec<Light>) -> Illumination {
    Illumination { lights, ..Illumination::one(Light::default(), SpecularModel::Phong) }
}

/// A directional light straight down the normal: N.L = 1 everywhere, so the colour is
/// `La Ka + Kd Ld` and, with the viewer at infinity on the normal too, `+ Ks Ls` (R = V).
#[test]
fn a_directional_light_head_on_gives_kd_ld() {
    let m = material(0.0, 0.6, 0.0, 10.0);
    let sun = Light { ld: Vec3::new(1.0, 0.5, 0.25), ..Light::directional(Vec3::new(0.0, 0.0, 5.0)) };
    for p in [Vec3::new(0.0, 0.0, -3.0), Vec3::new(7.0, -2.0, -40.0)] {
        assert_eq!(illuminate(p, Vec3::Z, &lights(vec![sun]), &m), Vec3::new(0.6, 0.3, 0.15), "at {p}");
    }
    let shiny = material(0.1, 0.5, 0.25, 30.0);
    let infinite = Illumination { viewer: Viewer::Infinite, ..lights(vec![Light::directional(Vec3::Z)]) };
    let c = illuminate(Vec3::new(3.0, 1.0, -9.0), Vec3::Z, &infinite, &shiny);
    assert!((c - Vec3::splat(0.85)).abs().max_element() < 1e-6, "{c}");
}

/// A point light at distance d = 2 along the normal, attenuation (kc, kl, kq) = (0.5, 0.25,
/// 0.125): every term is divided by 0.5 + 0.5 + 0.5 = 1.5.
#[test]
fn attenuation_divides_by_the_formula() {
    let m = material(0.3, 0.6, 0.0, 1.0);
    let p = Vec3::new(0.0, 0.0, -5.0);
    let near = Light { attenuation: Vec3::new(0.5, 0.25, 0.125), ..Light::point(p + 2.0 * Vec3::Z) };
    let c = illuminate(p, Vec3::Z, &lights(vec![near]), &m);
    assert!((c - Vec3::splat(0.9 / 1.5)).abs().max_element() < 1e-6, "{c}");
    // Further, d = 4: 0.5 + 1 + 2 = 3.5.
    let far = Light { kind: LightKind::Point { position: p + 4.0 * Vec3::Z }, ..near };
    let c = illuminate(p, Vec3::Z, &lights(vec![far]), &m);
    assert!((c - Vec3::splat(0.9 / 3.5)).abs().max_element() < 1e-6, "{c}");
}

/// A spot pointing straight at a point lights it fully (cos 0 = 1, to any exponent); a point
/// outside its cone gets nothing from it, not even the light's ambient.
#[test]
fn a_spot_is_exact_on_its_axis_and_zero_outside_its_cone() {
    let m = material(0.2, 0.5, 0.0, 1.0);
    let spot = Light {
        spot: Some(Spot { direction: -Vec3::Z, cutoff_deg: 20.0, exponent: 7.0 }),
        ..Light::point(Vec3::new(0.0, 0.0, 10.0))
    };
    let on_axis = illuminate(Vec3::ZERO, Vec3::Z, &lights(vec![spot]), &m);
    assert!((on_axis - Vec3::splat(0.7)).abs().max_element() < 1e-6, "{on_axis}");
    // 10 away and 4 to the side: 21.8 degrees off the axis, outside 20.
    let outside = illuminate(Vec3::new(4.0, 0.0, 0.0), Vec3::Z, &lights(vec![spot]), &m);
    assert_eq!(outside, Vec3::ZERO);
    // 3 to the side, 16.7 degrees: cos^7 of the angle times the unspotted light.
    let (side, cos) = (Vec3::new(3.0, 0.0, 0.0), 10.0 / (109.0f32).sqrt());
    let plain = illuminate(side, Vec3::Z, &lights(vec![Light { spot: None, ..spot }]), &m);
    let c = illuminate(side, Vec3::Z, &lights(vec![spot]), &m);
    assert!((c - plain * cos.powi(7)).abs().max_element() < 1e-6, "{c} against {plain}");
}

/// Emission and the global ambient add `Ke + Ka Ga` whatever the lights; with no lights at
/// all they are the colour. Lights add up.
#[test]
fn emission_global_ambient_and_lights_add_up() {
    let m = Material { ke: Vec3::new(0.1, 0.0, 0.2), ..material(0.5, 0.4, 0.0, 1.0) };
    let dark = Illumination { global_ambient: Vec3::splat(0.2), ..lights(Vec::new()) };
    assert!((illuminate(Vec3::ZERO, Vec3::Z, &dark, &m) - Vec3::new(0.2, 0.1, 0.3)).abs().max_element() < 1e-7);
    let sun = Light { la: Vec3::ZERO, ..Light::directional(Vec3::Z) };
    let one = illuminate(Vec3::ZERO, Vec3::Z, &lights(vec![sun]), &m);
    let two = illuminate(Vec3::ZERO, Vec3::Z, &lights(vec![sun, sun]), &m);
    assert!((two - (2.0 * one - m.ke)).abs().max_element() < 1e-6, "{one} {two}");
}

/// A plane seen from below with two-sided lighting is the same plane turned over (its
/// normal reversed, so seen from the front), in every shading model; without two-sided
/// lighting, seen from below it gets no diffuse light.
#[test]
fn two_sided_lighting_of_a_plane_from_below_is_the_plane_flipped() {
    let plane = Mesh::load("plane:6").unwrap();
    let flipped = Mesh::new(
        "flipped",
        plane.positions().to_vec(),
        plane.normals().iter().map(|&n| -n).collect(),
        plane.triangles().iter().map(|&[a, b, c]| [a, c, b]).collect(),
    )
    .unwrap();
    for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let options = RenderOptions { width: 48, height: 40, shading, ..RenderOptions::default() };
        let scene = |mesh: &Mesh, two_sided| {
            let mut s = Scene::single(mesh.clone(), Material::named("jade").unwrap());
            s.camera.eye = Vec3::new(0.4, 0.3, -2.5);
            s.lights = vec![Light::point(Vec3::new(-1.0, 2.0, -4.0)).in_space(LightSpace::World)];
            s.two_sided = two_sided;
            s
        };
        let two_sided = render(&scene(&plane, true), &options).unwrap();
        assert!(two_sided == render(&scene(&flipped, false), &options).unwrap(), "{shading:?}");
        let one_sided = render(&scene(&plane, false), &options).unwrap();
        let sum = |i: &phong::Image| i.data.iter().map(|&v| u64::from(v)).sum::<u64>();
        assert!(sum(&one_sided) * 2 < sum(&two_sided), "{shading:?}: the back is lit without two-sided lighting");
    }
}

/// The scenes the probe is checked on: the lecture's, several lights of every kind, a
/// clipped mesh seen from inside with two-sided lighting, two objects.
fn probe_scenes() -> Vec<(&'static str, Scene)> {
    let mut out = Vec::new();
    let sphere = Mesh::load("sphere:24x12").unwrap();
    out.push(("lecture", Scene::single(sphere.clone(), Material::named("gold").unwrap())));
    let mut many = Scene::single(Mesh::load("torus:32x16").unwrap(), Material::named("ruby").unwrap());
    many.lights = vec![
        Light {
            attenuation: Vec3::new(0.5, 0.3, 0.1),
            ..Light::point(Vec3::new(1.0, 1.5, 1.0)).in_space(LightSpace::World)
        },
        Light { ld: Vec3::new(0.2, 0.3, 0.9), ..Light::directional(Vec3::new(-1.0, 0.2, 0.4)) },
        Light {
            spot: Some(Spot { direction: Vec3::new(0.0, -1.0, -0.2), cutoff_deg: 25.0, exponent: 5.0 }),
            ..Light::point(Vec3::new(0.0, 2.5, 0.5)).in_space(LightSpace::World)
        },
    ];
    many.global_ambient = Vec3::splat(0.1);
    many.viewer = Viewer::Infinite;
    many.objects[0].material.ke = Vec3::new(0.05, 0.0, 0.1);
    out.push(("three lights", many));
    let mut inside = Scene::single(sphere.clone(), Material::named("jade").unwrap());
    inside.camera.eye = Vec3::new(0.1, 0.05, 0.2);
    inside.two_sided = true;
    out.push(("inside, two-sided", inside));
    let mut two = Scene::single(sphere.clone(), Material::named("pearl").unwrap());
    let mut second = two.objects[0].clone();
    second.world_from_object = DMat4::from_translation(DVec3::new(0.6, 0.2, -0.5)) * second.world_from_object;
    second.material = Material::named("obsidian").unwrap();
    two.objects.push(second);
    two.lights.push(Light::directional(Vec3::new(0.0, -1.0, 1.0)));
    out.push(("two objects", two));
    out
}

/// What `probe` says a pixel is, it is: every other pixel of every other row of each scene, in every shading
/// model and both encodings, both specular terms.
#[test]
fn the_probe_says_what_the_image_has() {
    for (name, scene) in probe_scenes() {
        for shading in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
            for (encoding, specular) in
                [(Encoding::Linear, SpecularModel::Phong), (Encoding::Srgb, SpecularModel::Blinn)]
            {
                let options =
                    RenderOptions { width: 61, height: 47, shading, encoding, specular, ..RenderOptions::default() };
                let image = render(&scene, &options).unwrap();
                let prober = phong::probe::Prober::new(&scene, &options).unwrap();
                let mut hits = 0;
                for y in (0..47).step_by(2) {
                    for x in (0..61).step_by(2) {
                        let p = prober.at(x, y).unwrap();
                        assert_eq!(p.rgb, image.pixel(x, y), "{name}, {shading:?}, {encoding:?}, pixel {x},{y}");
                        hits += usize::from(p.hit.is_some());
                    }
                }
                assert!(hits > 100, "{name}: only {hits} pixels show a triangle");
            }
        }
    }
}

/// The probe's explanation is the formula: for Phong shading its clamped sum is the pixel's
/// colour within a level (the image's power is the eight-wide kernel's), and a flat pixel's
/// point is its triangle's centroid.
#[test]
fn the_probes_explanation_adds_up_to_the_pixel() {
    let (_, scene) = probe_scenes().swap_remove(1);
    let options = RenderOptions { width: 61, height: 47, ..RenderOptions::default() };
    let mut checked = 0;
    for (x, y) in [(30, 23), (20, 20), (40, 30), (25, 15), (35, 28)] {
        let p = phong::probe::probe(&scene, &options, x, y).unwrap();
        let Some(hit) = p.hit else { continue };
        let phong::probe::How::Phong { explanation, .. } = hit.how else { panic!("not Phong") };
        let sum = explanation.lights.iter().fold(explanation.emission + explanation.global_ambient, |c, t| c + t.sum());
        assert!((sum - explanation.sum).abs().max_element() < 1e-6);
        let want = explanation.color.to_array().map(|c| (c * 255.0 + 0.5) as i32);
        for (a, b) in want.iter().zip(p.rgb) {
            assert!((a - i32::from(b)).abs() <= 1, "{want:?} against {:?}", p.rgb);
        }
        checked += 1;
    }
    assert!(checked >= 3);
}

/// `[[light]]` tables with every key, the top-level keys and `ke`; a single `[light]` table;
/// and the mistakes a scene file can make, each named with its line.
#[test]
fn scene_files_have_lights() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lights.toml");
    let write = |text: &str| std::fs::write(&path, text).unwrap();
    write(
        r#"global_ambient = [0.1, 0.1, 0.2]
viewer = "infinite"
two_sided = true
[[light]]
position = [1, 2, 3]
space = "world"
ld = [1, 0.5, 0]
attenuation = [1, 0.1, 0.01]
spot_direction = [0, -1, 0]
spot_cutoff = 30
spot_exponent = 4
[[light]]
direction = [0, 0, 1]
la = [0, 0, 0]
[[object]]
mesh = "cube"
ke = [0.2, 0, 0]
"#,
    );
    let (scene, _) = Scene::load_toml(&path).unwrap();
    assert_eq!(scene.lights.len(), 2);
    let (a, b) = (scene.lights[0], scene.lights[1]);
    assert_eq!(
        (a.kind, a.space, a.ld),
        (LightKind::Point { position: Vec3::new(1.0, 2.0, 3.0) }, LightSpace::World, Vec3::new(1.0, 0.5, 0.0))
    );
    assert_eq!(a.attenuation, Vec3::new(1.0, 0.1, 0.01));
    assert_eq!(a.spot, Some(Spot { direction: -Vec3::Y, cutoff_deg: 30.0, exponent: 4.0 }));
    assert_eq!((b.kind, b.la, b.spot), (LightKind::Directional { direction: Vec3::Z }, Vec3::ZERO, None));
    assert_eq!(
        (scene.global_ambient, scene.viewer, scene.two_sided),
        (Vec3::new(0.1, 0.1, 0.2), Viewer::Infinite, true)
    );
    assert_eq!(scene.objects[0].material.ke, Vec3::new(0.2, 0.0, 0.0));
    write("[light]\nposition = [4, 5, 6]\n[[object]]\nmesh = \"cube\"\n");
    let (scene, _) = Scene::load_toml(&path).unwrap();
    assert_eq!(scene.lights, [Light::point(Vec3::new(4.0, 5.0, 6.0))]);
    for (text, want) in [
        ("[[light]]\nposition = [1, 2, 3]\ndirection = [0, 0, 1]\n", "line 1: light: both position and direction"),
        ("[[light]]\n[[light]]\ncolour = [1, 0, 0]\n", "line 1: light 2: unknown field `colour`"),
        ("[[light]]\nspot_cutoff = 120\n", "spot cutoff 120 is not from 0 to 90"),
        ("[[light]]\nattenuation = [0, 0, 0]\n", "attenuation is 0,0,0"),
        ("[[light]]\ndirection = [0, 0, 0]\n", "direction is zero"),
        ("light = 3\n", "light is an integer, not a [light] table"),
        ("viewer = \"far\"\n", "unknown variant `far`"),
    ] {
        write(&format!("{text}[[object]]\nmesh = \"cube\"\n"));
        let e = Scene::load_toml(&path).unwrap_err().to_string();
        assert!(e.contains(want), "{text:?}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
}
