//! `phong web`: the lecture's WebGL 2.0 page for a mesh or scene, one self-contained HTML
//! file. The page's shaders are the files of `crates/phong-cli/web/`, its renderer and
//! controls the script of `web/page.html`; this writes the scene, the meshes (base64
//! float32 and uint32, as phong holds them), the material library and phong's own image of
//! the first view into it.

use crate::args::Lang;
use crate::args::WebArgs;
use anyhow::{bail, Context, Result};
use base64::Engine as _;
use glam::Vec3;
use phong::{LightKind, LightSpace, ShadingModel, SpecularModel, Viewer};
use serde_json::{json, Value};

const PAGE: &str = include_str!("../web/page.html");
const SHADERS: [(&str, &str); 7] = [
    ("illumination", include_str!("../web/illumination.glsl")),
    ("flat.vert", include_str!("../web/flat.vert")),
    ("flat.frag", include_str!("../web/flat.frag")),
    ("gouraud.vert", include_str!("../web/gouraud.vert")),
    ("gouraud.frag", include_str!("../web/gouraud.frag")),
    ("phong.vert", include_str!("../web/phong.vert")),
    ("phong.frag", include_str!("../web/phong.frag")),
];

/// The most lights the page's shaders hold (`MAXL` in `web/illumination.glsl`).
const MAX_PAGE_LIGHTS: usize = 16;

/// `phong web`.
pub fn run(w: &WebArgs) -> Result<()> {
    crate::output::set_threads(w.render.threads)?;
    if w.render.input.len() > 1 {
        bail!(
            "phong web takes one mesh or scene file ({} given); a scene file can hold several objects",
            w.render.input.len()
        );
    }
    let mut job = w.render.single_job()?;
    if job.options.aa != 1 {
        bail!("--aa: the page draws one sample per pixel, as WebGL without multisampling; leave it off");
    }
    if job.scene.lights.len() > MAX_PAGE_LIGHTS {
        bail!("{} lights; the page's shaders take at most {MAX_PAGE_LIGHTS}", job.scene.lights.len());
    }
    let name = job.scene.objects.first().map_or("scene".to_owned(), |o| o.mesh.name.clone());
    let output = match &w.render.output {
        Some(p) => p.clone(),
        None => std::path::PathBuf::from(format!("{name}.html")),
    };
    job.options.aa = 1;
    // The page's shaders sample no textures yet: the page and phong's image beside it both
    // show the textured parts in their untextured materials, and the user hears so.
    let mut textured = 0;
    for o in &mut job.scene.objects {
        if o.mesh.textured() {
            textured += 1;
            let mesh = (*o.mesh).clone().without_texture();
            o.mesh = std::sync::Arc::new(mesh);
        }
    }
    if textured > 0 {
        eprintln!(
            "phong: warning: {}: the page draws no textures yet; its {textured} textured parts show their materials untextured",
            phong::error::shown(&name)
        );
    }
    let reference = phong::render(&job.scene, &job.options)?;
    let mut png = Vec::new();
    reference.write_png(&mut png)?;
    let data = page_data(&job.scene, &job.options, w.lang, &format!("data:image/png;base64,{}", b64(&png)));
    let shaders: serde_json::Map<String, Value> = SHADERS.iter().map(|(k, v)| ((*k).to_owned(), json!(v))).collect();
    let title = match w.lang {
        Lang::En => format!("phong · {} · the lecture's Phong model in WebGL 2.0", phong::error::shown(&name)),
        Lang::Es => format!("phong · {} · el modelo de Phong de la clase en WebGL 2.0", phong::error::shown(&name)),
    };
    let html = PAGE
        .replacen("__LANG__", if w.lang == Lang::Es { "es" } else { "en" }, 1)
        .replacen("__TITLE__", &escape_html(&title), 1)
        .replacen("__DATA__", &script_json(&data), 1)
        .replacen("__SHADERS__", &script_json(&Value::Object(shaders)), 1);
    let bytes = html.into_bytes();
    phong::write_atomically(&output, |out| out.write_all(&bytes))
        .with_context(|| format!("writing {}", output.display()))?;
    if !job.quiet {
        eprintln!("phong: wrote {} ({} KB): open it in a browser", output.display(), bytes.len().div_ceil(1024));
    }
    Ok(())
}

/// JSON as the text of a `<script type="application/json">`: `<` escaped, so no string can
/// close the element.
fn script_json(v: &Value) -> String {
    v.to_string().replace('<', "\\u003c")
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Standard base64, as the page's `atob` reads it.
fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn v3(v: Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

/// Everything the page's script reads (`DATA` there).
fn page_data(scene: &phong::Scene, options: &phong::RenderOptions, lang: Lang, reference: &str) -> Value {
    let floats = |v: &[Vec3]| b64(&v.iter().flat_map(|p| p.to_array()).flat_map(f32::to_le_bytes).collect::<Vec<u8>>());
    let objects: Vec<Value> = scene
        .objects
        .iter()
        .map(|o| {
            let m = &o.material;
            let indices: Vec<u8> = o.mesh.triangles().iter().flatten().flat_map(|i| i.to_le_bytes()).collect();
            json!({
                "name": o.mesh.name,
                "positions": floats(o.mesh.positions()),
                "normals": floats(o.mesh.normals()),
                // The file's vertex colours, which tint Ka and Kd (docs/model.md), or none.
                "colors": (!o.mesh.colors().is_empty()).then(|| floats(o.mesh.colors())),
                "indices": b64(&indices),
                "model": o.world_from_object.to_cols_array(),
                "material": {"ka": v3(m.ka), "kd": v3(m.kd), "ks": v3(m.ks), "shininess": m.shininess, "ke": v3(m.ke)},
            })
        })
        .collect();
    let es = lang == Lang::Es;
    let materials: Vec<Value> = phong::material::LIBRARY
        .iter()
        .map(|r| {
            let m = &r.material;
            let label = if es { r.aliases.first().copied().unwrap_or(r.name) } else { r.name };
            json!({
                "name": r.name, "aliases": r.aliases, "in_lecture": r.in_lecture, "label": label.replace('_', " "),
                "ka": v3(m.ka), "kd": v3(m.kd), "ks": v3(m.ks), "shininess": m.shininess, "ke": v3(m.ke),
            })
        })
        .collect();
    let lights: Vec<Value> = scene
        .lights
        .iter()
        .map(|l| {
            json!({
                "kind": match l.kind { LightKind::Point { .. } => "point", LightKind::Directional { .. } => "directional" },
                "vector": v3(l.vector()),
                "space": if l.space == LightSpace::World { "world" } else { "eye" },
                "la": v3(l.la), "ld": v3(l.ld), "ls": v3(l.ls), "attenuation": v3(l.attenuation),
                "spot": l.spot.map(|s| json!({"direction": v3(s.direction), "cutoff": s.cutoff_deg, "exponent": s.exponent})),
            })
        })
        .collect();
    let c = &scene.camera;
    json!({
        "width": options.width, "height": options.height,
        "lang": if es { "es" } else { "en" },
        "shading": match options.shading { ShadingModel::Flat => "flat", ShadingModel::Gouraud => "gouraud", ShadingModel::Phong => "phong" },
        "specular": match options.specular { SpecularModel::Phong => "phong", SpecularModel::Blinn => "blinn" },
        "cull": format!("{:?}", options.cull).to_lowercase(),
        "srgb": options.encoding == phong::Encoding::Srgb,
        "terms": {"ambient": true, "diffuse": true, "specular": true},
        "background": v3(scene.background),
        "camera": {"eye": v3(c.eye), "target": v3(c.target), "up": v3(c.up), "fov": c.fov_y_deg, "near": c.near, "far": c.far},
        "lights": lights,
        "global_ambient": v3(scene.global_ambient),
        "viewer": if scene.viewer == Viewer::Infinite { "infinite" } else { "local" },
        "two_sided": scene.two_sided,
        "objects": objects,
        "materials": materials,
        "own_material_label": if es { "(el de la escena)" } else { "(the scene's own)" },
        "reference": reference,
    })
}
