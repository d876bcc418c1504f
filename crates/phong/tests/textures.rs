//! Colour textures from glTF files (`baseColorTexture`, `TEXCOORD_0`, samplers,
//! `KHR_texture_transform`) and OBJ's `map_Kd`: they tint `Ka` and `Kd` per pixel in every
//! shading model (docs/model.md, "Textures"). Against the tinted material for a constant
//! texture, analytic texels on a checkerboard, mipmaps against moiré, wrap modes, the
//! transform, unreadable and hostile files, and the probe.
#![cfg(feature = "formats")]

use base64::Engine;
use glam::{Vec2, Vec3};
use phong::mesh::LoadOptions;
use phong::{render, Encoding, Light, Material, Mesh, RenderOptions, Scene, ShadingModel};
use std::path::Path;

const SHADINGS: [ShadingModel; 3] = [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong];

/// An `n x n` grid of quads over `[-1, 1]^2` at `z = 0`, facing +Z, with texture coordinates
/// `((x + 1) / 2, (1 - y) / 2) * repeat` (row 0 of the image at the top).
fn grid(n: u32, repeat: f32) -> (Vec<Vec3>, Vec<Vec2>, Vec<[u32; 3]>) {
    let (mut p, mut uv, mut t) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (-1.0 + 2.0 * i as f32 / n as f32, -1.0 + 2.0 * j as f32 / n as f32);
            p.push(Vec3::new(x, y, 0.0));
            uv.push(Vec2::new((x + 1.0) / 2.0, (1.0 - y) / 2.0) * repeat);
        }
    }
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            t.push([a, a + 1, a + n + 2]);
            t.push([a, a + n + 2, a + n + 1]);
        }
    }
    (p, uv, t)
}

/// A PNG of `w x h` RGB pixels `f(x, y)`.
fn png(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().unwrap();
    let pixels: Vec<u8> = (0..h).flat_map(|y| (0..w).flat_map(|x| f(x, y)).collect::<Vec<u8>>()).collect();
    writer.write_image_data(&pixels).unwrap();
    drop(writer);
    out
}

/// A glTF file at `path`: the grid with normals and `TEXCOORD_0`, one material whose base
/// colour texture is `image` (PNG bytes) under `sampler` (JSON) and `texture_info_extra`
/// (JSON fields of the textureInfo, such as its extensions).
fn write_gltf(path: &Path, mesh: &(Vec<Vec3>, Vec<Vec2>, Vec<[u32; 3]>), image: &[u8], sampler: &str, extra: &str) {
    let (p, uv, t) = mesh;
    let mut bin = Vec::new();
    bin.extend(p.iter().flat_map(|v| v.to_array()).flat_map(f32::to_le_bytes));
    let normals = bin.len();
    bin.extend(p.iter().flat_map(|_| [0.0f32, 0.0, 1.0]).flat_map(f32::to_le_bytes));
    let uvs = bin.len();
    bin.extend(uv.iter().flat_map(|v| v.to_array()).flat_map(f32::to_le_bytes));
    let indices = bin.len();
    bin.extend(t.iter().flatten().flat_map(|i| i.to_le_bytes()));
    let b64 = |b: &[u8]| base64::engine::general_purpose::STANDARD.encode(b);
    let n = p.len();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_texture_transform"],
  "buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{buf}"}}],
  "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{normals}}},{{"buffer":0,"byteOffset":{normals},"byteLength":{nl}}},
    {{"buffer":0,"byteOffset":{uvs},"byteLength":{ul}}},{{"buffer":0,"byteOffset":{indices},"byteLength":{il}}}],
  "accessors":[{{"bufferView":0,"componentType":5126,"count":{n},"type":"VEC3"}},{{"bufferView":1,"componentType":5126,"count":{n},"type":"VEC3"}},
    {{"bufferView":2,"componentType":5126,"count":{n},"type":"VEC2"}},{{"bufferView":3,"componentType":5125,"count":{ni},"type":"SCALAR"}}],
  "images":[{{"uri":"data:image/png;base64,{img}"}}],
  "samplers":[{sampler}],
  "textures":[{{"source":0,"sampler":0}}],
  "materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0{extra}}},"metallicFactor":0,"roughnessFactor":0.5}}}}],
  "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3,"material":0}}]}}],
  "nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#,
        len = bin.len(),
        buf = b64(&bin),
        nl = uvs - normals,
        ul = indices - uvs,
        il = bin.len() - indices,
        ni = 3 * t.len(),
        img = b64(image),
    );
    std::fs::write(path, json).unwrap();
}

/// The file's scene, seen straight on from (0, 0, 3) without the fit (so the grid's corners
/// land where [`screen_uv`] says).
fn scene(path: &Path) -> Scene {
    let model = Mesh::load_model(path, &LoadOptions::default()).unwrap();
    let mut scene = Scene::from_model(model, Material::default());
    scene.objects[0].world_from_object = glam::DMat4::IDENTITY;
    scene
}

/// A material that shows the texel itself: `Ka = 1` under `La = 1`, nothing else.
fn showing_texels(scene: &mut Scene) {
    scene.objects[0].material =
        Material { ka: Vec3::ONE, kd: Vec3::ZERO, ks: Vec3::ZERO, shininess: 1.0, ke: Vec3::ZERO };
    scene.lights = vec![Light { la: Vec3::ONE, ld: Vec3::ZERO, ls: Vec3::ZERO, ..Light::default() }];
}

/// Where pixel `(x, y)`'s centre lies on the grid of [`grid`] (repeat 1), seen as [`scene`]
/// shows it: a plane parallel to the image maps to it affinely.
fn screen_uv(scene: &Scene, size: u32, x: u32, y: u32) -> Vec2 {
    let m = scene.camera.clip_from_view(1.0) * scene.camera.view_from_world();
    let to_pixel = |p: glam::DVec3| {
        let c = m * p.extend(1.0);
        let ndc = c.truncate() / c.w;
        Vec2::new(((ndc.x + 1.0) / 2.0 * f64::from(size)) as f32, ((1.0 - ndc.y) / 2.0 * f64::from(size)) as f32)
    };
    let (a, b) = (to_pixel(glam::DVec3::new(-1.0, 1.0, 0.0)), to_pixel(glam::DVec3::new(1.0, -1.0, 0.0)));
    (Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - a) / (b - a)
}

/// A constant-colour texture renders as the untextured mesh with `Kd` and `Ka` scaled by
/// that colour, in both encodings, under the lecture's light and under two lights with
/// global ambient: byte-identically in Phong; in Gouraud and flat within 1/255 on a few
/// pixels, as `texel x (ambient + diffuse) + specular` is summed apart from the material's
/// one sum (and where no vertex's or face's ambient and diffuse part passes 1).
#[test]
fn a_constant_texture_is_the_tinted_material() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("constant.gltf");
    let rgb = [200u8, 117, 33];
    write_gltf(&path, &grid(6, 3.0), &png(5, 3, |_, _| rgb), "{}", "");
    let textured = scene(&path);
    let part = &textured.objects[0];
    assert!(part.mesh.texture().is_some() && part.mesh.uvs().len() == part.mesh.positions().len());
    let mut plain = textured.clone();
    let untextured = (*plain.objects[0].mesh).clone().without_texture();
    plain.objects[0].mesh = std::sync::Arc::new(untextured);
    for encoding in [Encoding::Linear, Encoding::Srgb] {
        let c = Vec3::from(rgb.map(|v| f32::from(v) / 255.0));
        let c = if encoding == Encoding::Srgb { c.map(phong::color::linear_from_srgb) } else { c };
        plain.objects[0].material = part.material.tinted(c);
        let mut many = [textured.clone(), plain.clone()];
        for s in &mut many {
            // At 0.3 of full intensity, so that no vertex's ambient and diffuse part passes 1:
            // Gouraud clamps it there before the texel multiplies it, as OpenGL does.
            let dim = |l: Light| Light { la: l.la * 0.3, ld: l.ld * 0.3, ls: l.ls * 0.3, ..l };
            s.lights =
                vec![dim(Light::point(Vec3::new(-2.0, 1.0, 3.0))), dim(Light::directional(Vec3::new(1.0, -0.5, 1.0)))];
            s.global_ambient = Vec3::splat(0.1);
        }
        for (a, b) in [(&textured, &plain), (&many[0], &many[1])] {
            for shading in SHADINGS {
                let options = RenderOptions { width: 64, height: 48, shading, encoding, ..RenderOptions::default() };
                let (x, y) = (render(a, &options).unwrap(), render(b, &options).unwrap());
                let what = format!("{shading:?}, {encoding:?}, {} lights", a.lights.len());
                if shading != ShadingModel::Phong {
                    let off: Vec<i32> =
                        x.data.iter().zip(&y.data).map(|(p, q)| (i32::from(*p) - i32::from(*q)).abs()).collect();
                    assert!(
                        off.iter().all(|&d| d <= 1),
                        "{what}: max {:?} at {:?}",
                        off.iter().max(),
                        off.iter().position(|&d| d > 1).map(|i| (
                            i / 3 % 64,
                            i / 3 / 64,
                            &x.data[i / 3 * 3..i / 3 * 3 + 3],
                            &y.data[i / 3 * 3..i / 3 * 3 + 3]
                        ))
                    );
                    assert!(off.iter().filter(|&&d| d > 0).count() * 100 <= off.len(), "{what}: over 1% differ");
                } else {
                    assert!(x == y, "{what}");
                }
                assert!(x.data.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count() > 1000);
            }
        }
    }
}

/// An 8 x 8 checkerboard on the grid, sampled nearest: every pixel whose centre is more than
/// a hundredth of a square from a square's edge shows exactly its analytic texel, black or
/// white, and both appear, in each shading model (each textures every pixel).
#[test]
fn a_checkerboard_shows_the_analytic_texel_at_each_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("checker.gltf");
    let white = |x: u32, y: u32| (x + y) % 2 == 0;
    let image = png(8, 8, |x, y| if white(x, y) { [255; 3] } else { [0; 3] });
    // magFilter NEAREST, minFilter NEAREST: each pixel reads the texel under it.
    write_gltf(&path, &grid(4, 1.0), &image, r#"{"magFilter":9728,"minFilter":9728}"#, "");
    let mut scene = scene(&path);
    showing_texels(&mut scene);
    let size = 256;
    for shading in SHADINGS {
        let options = RenderOptions { width: size, height: size, shading, ..RenderOptions::default() };
        let img = render(&scene, &options).unwrap();
        let (mut checked, mut whites) = (0, 0);
        for y in 0..size {
            for x in 0..size {
                let uv = screen_uv(&scene, size, x, y) * 8.0;
                let near_edge = (uv - uv.round()).abs().min_element() < 0.01;
                if uv.min_element() < 0.0 || uv.max_element() >= 8.0 || near_edge {
                    continue;
                }
                let want = if white(uv.x as u32, uv.y as u32) { [255; 3] } else { [0; 3] };
                assert_eq!(img.pixel(x, y), want, "{shading:?}: pixel ({x}, {y}) at uv {uv}");
                checked += 1;
                whites += usize::from(want[0] == 255);
            }
        }
        assert!(checked > 10_000 && whites > 4000 && checked - whites > 4000, "{checked} checked, {whites} white");
    }
}

/// The image's variance of the red channel over the pixels the plane covers.
fn variance(img: &phong::Image) -> f64 {
    let v: Vec<f64> = img.data.chunks_exact(3).filter(|p| p != &[0, 0, 0]).map(|p| f64::from(p[0])).collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64
}

/// A far, tilted plane with a fine checkerboard (64 squares of one texel each way, repeated
/// 16 times): with mipmaps it averages to an even grey; without them it is moiré, single
/// texels aliased into black and white.
#[test]
fn mipmaps_average_a_far_checkerboard_to_grey() {
    let dir = tempfile::tempdir().unwrap();
    let image = png(64, 64, |x, y| if (x + y) % 2 == 0 { [255; 3] } else { [0; 3] });
    let mut results = Vec::new();
    for (name, sampler) in [("trilinear", "{}"), ("none", r#"{"magFilter":9729,"minFilter":9729}"#)] {
        let path = dir.path().join(format!("{name}.gltf"));
        write_gltf(&path, &grid(8, 16.0), &image, sampler, "");
        let mut scene = scene(&path);
        showing_texels(&mut scene);
        scene.camera.eye = Vec3::new(0.0, -2.2, 1.1);
        let options =
            RenderOptions { width: 160, height: 120, shading: ShadingModel::Phong, ..RenderOptions::default() };
        let img = render(&scene, &options).unwrap();
        assert!(img.data.chunks_exact(3).filter(|p| p != &[0, 0, 0]).count() > 5000, "{name}: the plane shows");
        results.push(variance(&img));
    }
    let (mipmapped, plain) = (results[0], results[1]);
    eprintln!("variance: mipmapped {mipmapped:.1}, unfiltered {plain:.1}");
    assert!(mipmapped < 150.0, "mipmapped variance {mipmapped}");
    assert!(plain > 1500.0, "unfiltered variance {plain}");
}

/// Wrap modes on coordinates 0 to 2 of a texture whose left half is red and right half blue:
/// repeat shows it twice, clamp stretches its edge texel (blue) over the second copy, and
/// mirrored repeat shows the second copy reversed.
#[test]
fn wrap_modes_repeat_clamp_and_mirror() {
    let dir = tempfile::tempdir().unwrap();
    let image = png(4, 4, |x, _| if x < 2 { [255, 0, 0] } else { [0, 0, 255] });
    let size = 128;
    let mut rows = Vec::new();
    for (name, wrap) in [("repeat", 10497), ("clamp", 33071), ("mirror", 33648)] {
        let path = dir.path().join(format!("{name}.gltf"));
        let sampler = format!(r#"{{"magFilter":9728,"minFilter":9728,"wrapS":{wrap},"wrapT":{wrap}}}"#);
        write_gltf(&path, &grid(2, 2.0), &image, &sampler, "");
        let mut scene = scene(&path);
        showing_texels(&mut scene);
        let options =
            RenderOptions { width: size, height: size, shading: ShadingModel::Phong, ..RenderOptions::default() };
        let img = render(&scene, &options).unwrap();
        // The colour at u = 0.125, 0.375, ... 1.875 along the middle row (in texture units).
        let row: Vec<char> = (0..8)
            .map(|k| {
                let u = (0.125 + 0.25 * k as f32) / 2.0;
                let x = (0..size).find(|&x| screen_uv(&scene, size, x, size / 2).x >= u).unwrap();
                match img.pixel(x, size / 2) {
                    [255, 0, 0] => 'r',
                    [0, 0, 255] => 'b',
                    _ => '?',
                }
            })
            .collect();
        rows.push((name, row.into_iter().collect::<String>()));
    }
    assert_eq!(rows, [("repeat", "rrbbrrbb".into()), ("clamp", "rrbbbbbb".into()), ("mirror", "rrbbbbrr".into())]);
}

/// `KHR_texture_transform` on the textureInfo: an offset of half the texture swaps the red
/// and blue halves, the same image as coordinates shifted by hand.
#[test]
fn texture_transform_moves_the_coordinates() {
    let dir = tempfile::tempdir().unwrap();
    let image = png(4, 4, |x, _| if x < 2 { [255, 0, 0] } else { [0, 0, 255] });
    let sampler = r#"{"magFilter":9728,"minFilter":9728}"#;
    let (a, b) = (dir.path().join("transformed.gltf"), dir.path().join("shifted.gltf"));
    let extra = r#","extensions":{"KHR_texture_transform":{"offset":[0.5,0],"scale":[1,1],"rotation":0}}"#;
    write_gltf(&a, &grid(2, 1.0), &image, sampler, extra);
    let (p, uv, t) = grid(2, 1.0);
    let shifted: Vec<Vec2> = uv.iter().map(|c| *c + Vec2::new(0.5, 0.0)).collect();
    write_gltf(&b, &(p, shifted, t), &image, sampler, "");
    let options = RenderOptions { width: 96, height: 96, shading: ShadingModel::Phong, ..RenderOptions::default() };
    let (mut x, mut y) = (scene(&a), scene(&b));
    showing_texels(&mut x);
    showing_texels(&mut y);
    let (x, y) = (render(&x, &options).unwrap(), render(&y, &options).unwrap());
    assert!(x == y);
    // Left of the middle, the offset shows blue where the plain file shows red.
    let c = dir.path().join("plain.gltf");
    write_gltf(&c, &grid(2, 1.0), &image, sampler, "");
    let mut plain = scene(&c);
    showing_texels(&mut plain);
    let p = render(&plain, &options).unwrap();
    assert_eq!(p.pixel(40, 48), [255, 0, 0]);
    assert_eq!(x.pixel(40, 48), [0, 0, 255]);
}

/// Textures that cannot be read (not an image, missing, outside the model's folder) are a
/// warning each, and the part is drawn untextured.
#[test]
fn unreadable_textures_are_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.gltf");
    write_gltf(&path, &grid(1, 1.0), b"not an image", "{}", "");
    let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
    let mesh = &model.parts[0].0;
    assert!(mesh.texture().is_none());
    assert!(mesh.warnings.iter().any(|w| w.contains("image 0") && w.contains("untextured")), "{:?}", mesh.warnings);
    let text = std::fs::read_to_string(&path).unwrap();
    for (uri, what) in [("missing.png", "missing"), ("../outside.png", "outside")] {
        let start = text.find("data:image/png").unwrap();
        let end = start + text[start..].find('"').unwrap();
        let p = dir.path().join(format!("{what}.gltf"));
        std::fs::write(&p, format!("{}{uri}{}", &text[..start], &text[end..])).unwrap();
        let model = Mesh::load_model(&p, &LoadOptions::default()).unwrap();
        assert!(model.parts[0].0.texture().is_none(), "{what}");
        assert!(
            model.parts[0].0.warnings.iter().any(|w| w.contains("untextured")),
            "{what}: {:?}",
            model.parts[0].0.warnings
        );
    }
}

/// An OBJ quad (`v`, `vt`, `f v/vt`, with `usemtl`) and its MTL naming `map_Kd` with
/// `options`, the image beside them.
fn write_obj(dir: &Path, name: &str, map: &str, image: &[u8]) -> std::path::PathBuf {
    std::fs::write(dir.join("tex.png"), image).unwrap();
    std::fs::write(dir.join(format!("{name}.mtl")), format!("newmtl m\nKa 1 1 1\nKd 0 0 0\nKs 0 0 0\n{map}\n"))
        .unwrap();
    let obj = format!(
        "mtllib {name}.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"
    );
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, obj).unwrap();
    path
}

/// OBJ's `map_Kd`: the image's top row at the top of the quad (OBJ's `v` points up), `-o`
/// moving it, and a constant image equal to the tinted material.
#[test]
fn obj_map_kd_is_read_with_its_options() {
    let dir = tempfile::tempdir().unwrap();
    let image = png(4, 4, |_, y| if y < 2 { [255, 0, 0] } else { [0, 0, 255] });
    let size = 96;
    let options = RenderOptions { width: size, height: size, shading: ShadingModel::Phong, ..RenderOptions::default() };
    let show = |path: &Path| {
        let mut s = scene(path);
        s.lights = vec![Light { la: Vec3::ONE, ld: Vec3::ZERO, ls: Vec3::ZERO, ..Light::default() }];
        render(&s, &options).unwrap()
    };
    let plain = show(&write_obj(dir.path(), "plain", "map_Kd tex.png", &image));
    assert_eq!(plain.pixel(48, 30), [255, 0, 0], "the image's top row is at the top");
    assert_eq!(plain.pixel(48, 66), [0, 0, 255]);
    // Half the texture up: the halves swap (clamped, so no wrap blends the edges).
    let moved = show(&write_obj(dir.path(), "moved", "map_Kd -o 0 0.5 0 -clamp on tex.png", &image));
    assert_eq!(moved.pixel(48, 66), [255, 0, 0]);
    // A constant texture is the tinted material: bit for bit in Phong, within 1/255 in
    // Gouraud and flat (the two parts are summed apart).
    let rgb = [90u8, 160, 250];
    let constant = write_obj(dir.path(), "constant", "map_Kd tex.png", &png(3, 3, |_, _| rgb));
    let textured = scene(&constant);
    let mut tinted = textured.clone();
    let mesh = (*tinted.objects[0].mesh).clone().without_texture();
    tinted.objects[0].mesh = std::sync::Arc::new(mesh);
    tinted.objects[0].material = textured.objects[0].material.tinted(Vec3::from(rgb.map(|v| f32::from(v) / 255.0)));
    for shading in SHADINGS {
        let o = RenderOptions { shading, ..options };
        let (a, b) = (render(&textured, &o).unwrap(), render(&tinted, &o).unwrap());
        let worst = a.data.iter().zip(&b.data).map(|(p, q)| p.abs_diff(*q)).max().unwrap();
        assert!(if shading == ShadingModel::Phong { a == b } else { worst <= 1 }, "{shading:?}: off by {worst}");
    }
}

/// A texture that is missing, outside the model's folder, or that the faces give no
/// coordinates for, is a warning, and the part is drawn untextured in its material.
#[test]
fn obj_textures_that_cannot_be_used_are_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let image = png(2, 2, |_, _| [9, 9, 9]);
    for (map, want) in [("map_Kd missing.png", "missing.png"), ("map_Kd ../tex.png", "outside")] {
        let path = write_obj(dir.path(), "bad", map, &image);
        let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
        let part = &model.parts[0].0;
        assert!(part.texture().is_none(), "{map}");
        assert!(
            part.warnings.iter().any(|w| w.contains(want) && w.contains("untextured")),
            "{map}: {:?}",
            part.warnings
        );
    }
    let path = write_obj(dir.path(), "novt", "map_Kd tex.png", &image);
    let text = std::fs::read_to_string(&path).unwrap().replace("f 1/1/1 2/2/1 3/3/1 4/4/1", "f 1//1 2//1 3//1 4//1");
    std::fs::write(&path, text).unwrap();
    let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
    assert!(model.parts[0].0.texture().is_none());
    assert!(
        model.parts[0].0.warnings.iter().any(|w| w.contains("texture coordinate")),
        "{:?}",
        model.parts[0].0.warnings
    );
    let off = Mesh::load_model(
        &write_obj(dir.path(), "off", "map_Kd tex.png", &image),
        &LoadOptions { ignore_file_materials: true, ..LoadOptions::default() },
    )
    .unwrap();
    assert!(off.parts[0].0.texture().is_none() && off.parts[0].0.uvs().is_empty(), "--file-materials off");
}

/// OBJ texture seams: a vertex whose corners have two coordinates becomes two vertices, with
/// one normal (a seam is no crease), and each face reads its own.
#[test]
fn obj_texture_seams_split_vertices_not_normals() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tex.png"), png(2, 1, |x, _| if x == 0 { [255, 0, 0] } else { [0, 255, 0] }))
        .unwrap();
    std::fs::write(dir.path().join("s.mtl"), "newmtl m\nmap_Kd tex.png\n").unwrap();
    // Two triangles sharing the edge 2-3; the second reads the other half of the image there.
    let obj = "mtllib s.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0.5\nvt 0.4 0.5\nvt 0.6 0.5\nvt 1 0.5\nusemtl m\nf 1/1 2/2 3/2\nf 1/3 3/4 4/4\n";
    let path = dir.path().join("s.obj");
    std::fs::write(&path, obj).unwrap();
    let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
    let m = &model.parts[0].0;
    assert!(m.texture().is_some());
    assert_eq!(m.positions().len(), 6, "vertices 1 and 3 split in two");
    assert_eq!(m.uvs().len(), 6);
    for t in m.triangles() {
        let us: Vec<f32> = t.iter().map(|&v| m.uvs()[v as usize].x).collect();
        assert!(us.iter().all(|&u| u < 0.5) || us.iter().all(|&u| u > 0.5), "{us:?}");
    }
    let n =
        |p: Vec3| m.positions().iter().zip(m.normals()).filter(|(q, _)| **q == p).map(|(_, n)| *n).collect::<Vec<_>>();
    let at1 = n(Vec3::ZERO);
    assert!(at1.len() == 2 && at1[0] == at1[1], "one normal at a seam: {at1:?}");
}

/// Hostile numbers in a file's texture parts (an overflowing transform, coordinates of
/// 1e30 and NaN) load and render: black or some texel, never an error or a panic.
#[test]
fn hostile_coordinates_and_transforms_still_render() {
    let dir = tempfile::tempdir().unwrap();
    let image = png(4, 4, |x, y| [60 * x as u8, 60 * y as u8, 9]);
    let (p, mut uv, t) = grid(2, 1.0);
    uv[0] = Vec2::new(1e30, -1e30);
    uv[1] = Vec2::new(f32::NAN, 0.5);
    uv[2] = Vec2::new(f32::INFINITY, 0.0);
    for (k, extra) in
        ["", r#","extensions":{"KHR_texture_transform":{"scale":[3e38,3e38],"rotation":1e30}}"#].iter().enumerate()
    {
        let path = dir.path().join(format!("hostile{k}.gltf"));
        write_gltf(&path, &(p.clone(), uv.clone(), t.clone()), &image, "{}", extra);
        let s = scene(&path);
        for shading in SHADINGS {
            for encoding in [Encoding::Linear, Encoding::Srgb] {
                let options = RenderOptions { width: 40, height: 40, shading, encoding, ..RenderOptions::default() };
                render(&s, &options).unwrap();
            }
        }
    }
}

/// The probe reports what the image has at every pixel of a textured, tilted plane, in each
/// shading model and both encodings, seen from the front, from behind with two-sided
/// lighting, and cut by the near plane (it forms the texel the frame forms).
#[test]
fn the_probe_explains_textured_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("probe.gltf");
    let image = png(16, 16, |x, y| [(16 * x) as u8, (16 * y) as u8, ((x * y) % 256) as u8]);
    write_gltf(&path, &grid(3, 2.0), &image, "{}", "");
    let mut front = scene(&path);
    front.camera.eye = Vec3::new(0.8, -1.9, 1.6);
    // Its back, lit two-sided; and cut by the near plane (the camera an inch above it).
    let mut back = front.clone();
    (back.camera.eye, back.two_sided) = (Vec3::new(-0.6, 0.9, -1.7), true);
    let mut near = front.clone();
    (near.camera.eye, near.camera.target, near.camera.near) =
        (Vec3::new(0.1, -0.3, 0.05), Vec3::new(0.3, 0.6, 0.0), 0.1);
    for (scene, shading) in [&front, &back, &near].into_iter().flat_map(|s| SHADINGS.map(|m| (s, m))) {
        for encoding in [Encoding::Linear, Encoding::Srgb] {
            let options = RenderOptions { width: 47, height: 35, shading, encoding, ..RenderOptions::default() };
            let image = render(scene, &options).unwrap();
            let prober = phong::probe::Prober::new(scene, &options).unwrap();
            let mut hits = 0;
            for y in 0..35 {
                for x in 0..47 {
                    let p = prober.at(x, y).unwrap();
                    assert_eq!(p.rgb, image.pixel(x, y), "{shading:?} {encoding:?}, pixel {x},{y}");
                    hits += usize::from(p.hit.is_some());
                }
            }
            assert!(hits > 300, "{shading:?}: {hits}");
        }
    }
}

/// A GLB whose image is a JPEG in a buffer view of its BIN chunk: the grid of [`grid`],
/// `TEXCOORD_0`, the image `jpeg`.
fn write_glb(path: &Path, jpeg: &[u8]) {
    let (p, uv, t) = grid(1, 1.0);
    let mut bin = Vec::new();
    bin.extend(p.iter().flat_map(|v| v.to_array()).flat_map(f32::to_le_bytes));
    let uvs = bin.len();
    bin.extend(uv.iter().flat_map(|v| v.to_array()).flat_map(f32::to_le_bytes));
    let indices = bin.len();
    bin.extend(t.iter().flatten().flat_map(|i| i.to_le_bytes()));
    let image = bin.len();
    bin.extend_from_slice(jpeg);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let n = p.len();
    let mut json = format!(
        r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":{len}}}],
  "bufferViews":[{{"buffer":0,"byteLength":{uvs}}},{{"buffer":0,"byteOffset":{uvs},"byteLength":{ul}}},
    {{"buffer":0,"byteOffset":{indices},"byteLength":{il}}},{{"buffer":0,"byteOffset":{image},"byteLength":{jl}}}],
  "accessors":[{{"bufferView":0,"componentType":5126,"count":{n},"type":"VEC3"}},{{"bufferView":1,"componentType":5126,"count":{n},"type":"VEC2"}},
    {{"bufferView":2,"componentType":5125,"count":{ni},"type":"SCALAR"}}],
  "images":[{{"bufferView":3,"mimeType":"image/jpeg"}}],"textures":[{{"source":0}}],
  "materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}],
  "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":1}},"indices":2,"material":0}}]}}],
  "nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#,
        len = bin.len(),
        ul = indices - uvs,
        il = image - indices,
        jl = jpeg.len(),
        ni = 3 * t.len(),
    );
    while json.len() % 4 != 0 {
        json.push(' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(json.as_bytes());
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&bin);
    std::fs::write(path, out).unwrap();
}

/// A JPEG texture inside a GLB's BIN chunk (a buffer view) is read and drawn: the quad shows
/// its colour, (200, 120, 40) as Pillow wrote it, within JPEG's error.
#[test]
fn a_jpeg_in_a_glb_buffer_view_is_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("jpeg.glb");
    write_glb(&path, include_bytes!("data/solid.jpg"));
    let model = Mesh::load_model(&path, &LoadOptions::default()).unwrap();
    assert!(model.parts[0].0.texture().is_some(), "{:?}", model.parts[0].0.warnings);
    let mut s = scene(&path);
    showing_texels(&mut s);
    let options = RenderOptions { width: 64, height: 64, shading: ShadingModel::Phong, ..RenderOptions::default() };
    let c = render(&s, &options).unwrap().pixel(32, 32);
    let want = [200, 120, 40];
    assert!((0..3).all(|k| c[k].abs_diff(want[k]) <= 3), "{c:?}");
}
