//! `phong probe`: one pixel explained, as text (English or Spanish) or JSON.

use crate::args::Lang;
use crate::args::ProbeArgs;
use anyhow::Result;
use glam::Vec3;
use phong::probe::{How, Probe};
use phong::shading::{Explanation, LightTerms};
use phong::{LightKind, ShadingModel, SpecularModel};
use serde_json::{json, Value};
use std::fmt::Write as _;

/// `phong probe`.
pub fn run(p: &ProbeArgs) -> Result<()> {
    crate::output::set_threads(p.render.threads)?;
    let job = p.render.single_job()?;
    let (x, y) = p.at;
    let probe = phong::probe::probe(&job.scene, &job.options, x, y)?;
    if p.render.output.is_some() {
        crate::render::run_job(&job)?;
    }
    let text = if p.json {
        serde_json::to_string(&as_json(&probe, &job.scene))? + "\n"
    } else {
        as_text(&probe, &job.scene, p.lang)
    };
    print!("{text}");
    Ok(())
}

fn v3(v: Vec3) -> String {
    format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z)
}

/// The words of the text, in English or the lecture's Spanish.
struct Words {
    ambient: &'static str,
    diffuse: &'static str,
    specular: &'static str,
    emission: &'static str,
    global: &'static str,
    sum: &'static str,
    clamped: &'static str,
    written: &'static str,
    light: &'static str,
    background: &'static str,
}

const EN: Words = Words {
    ambient: "ambient",
    diffuse: "diffuse",
    specular: "specular",
    emission: "emission",
    global: "global ambient",
    sum: "sum",
    clamped: "clamped to [0, 1]",
    written: "written",
    light: "light",
    background: "no triangle covers it: the background",
};

const ES: Words = Words {
    ambient: "ambiente",
    diffuse: "difusa",
    specular: "especular",
    emission: "emisión",
    global: "ambiente global",
    sum: "suma",
    clamped: "recortada a [0, 1]",
    written: "escrito",
    light: "luz",
    background: "ningún triángulo lo cubre: el fondo",
};

fn light_name(l: &phong::Light) -> String {
    match l.kind {
        LightKind::Point { position } => format!("point at {} (eye space)", v3(position)),
        LightKind::Directional { direction } => format!("directional from {} (eye space)", v3(direction)),
    }
}

/// The text of one point's lighting, `indent`ed.
fn explanation_text(out: &mut String, e: &Explanation, probe: &Probe, w: &Words, indent: &str) {
    let blinn = probe.lighting.specular == SpecularModel::Blinn;
    let (vec, dot) = if blinn { ("H", "N.H") } else { ("R", "R.V") };
    let _ = writeln!(out, "{indent}N = {}  V = {}", v3(e.n), v3(e.v));
    for (i, (t, l)) in e.lights.iter().zip(&probe.lighting.lights).enumerate() {
        let _ = writeln!(out, "{indent}{} {}: {}", w.light, i + 1, light_name(l));
        light_text(out, t, (vec, dot), w, &format!("{indent}  "));
    }
    let _ =
        writeln!(out, "{indent}{} Ke = {}   {} Ka Ga = {}", w.emission, v3(e.emission), w.global, v3(e.global_ambient));
    let _ = writeln!(out, "{indent}{} = {}   {} = {}", w.sum, v3(e.sum), w.clamped, v3(e.color));
}

fn light_text(out: &mut String, t: &LightTerms, (vec, dot): (&str, &str), w: &Words, indent: &str) {
    let distance = t.distance.map(|d| format!("  d = {d:.4}")).unwrap_or_default();
    let _ = writeln!(
        out,
        "{indent}L = {}  N.L = {:.4}  {vec} = {}  {dot} = {:.4}",
        v3(t.l),
        t.n_dot_l,
        v3(t.r_or_h),
        t.cos
    );
    let _ = writeln!(out, "{indent}attenuation = {:.4}{distance}  spot = {:.4}", t.attenuation, t.spot);
    let _ = writeln!(out, "{indent}{:<9} La Ka              = {}", w.ambient, v3(t.ambient));
    let _ = writeln!(out, "{indent}{:<9} Kd Ld max(N.L, 0)  = {}", w.diffuse, v3(t.diffuse));
    let _ = writeln!(out, "{indent}{:<9} Ks Ls max({dot}, 0)^s = {}", w.specular, v3(t.specular));
    let _ = writeln!(out, "{indent}att spot (sum)             = {}", v3(t.sum()));
}

/// The text of `probe` of `scene` (also the viewer's panel).
pub fn as_text(probe: &Probe, scene: &phong::Scene, lang: Lang) -> String {
    let w = if lang == Lang::Es { &ES } else { &EN };
    let mut out = String::new();
    let _ = writeln!(out, "pixel ({}, {}), {:?} shading", probe.x, probe.y, probe.shading);
    let Some(hit) = &probe.hit else {
        let [r, g, b] = probe.rgb;
        let _ = writeln!(out, "{}\n{}: {r} {g} {b}", w.background, w.written);
        return out;
    };
    let name = &scene.objects[hit.object].mesh.name;
    let side = match (hit.back, hit.reversed) {
        (false, _) => "its front",
        (true, false) => "its back (lit with its own normal: no two-sided lighting)",
        (true, true) => "its back, lit with the normal reversed (two-sided lighting)",
    };
    let _ = writeln!(
        out,
        "triangle {} of object {} ({}), vertices {:?}; depth {:.6}; showing {side}",
        hit.triangle,
        hit.object + 1,
        phong::error::shown(name),
        hit.vertices,
        hit.depth
    );
    let m = &hit.material;
    let _ = writeln!(
        out,
        "material: Ka {}  Kd {}  Ks {}  s {}  Ke {}",
        v3(m.ka),
        v3(m.kd),
        v3(m.ks),
        m.shininess,
        v3(m.ke)
    );
    match &hit.how {
        How::Flat { p, explanation } => {
            let _ = writeln!(out, "flat: lit once, at the triangle's centroid P = {} with its face normal", v3(*p));
            explanation_text(&mut out, explanation, probe, w, "  ");
        }
        How::Phong { p, explanation } => {
            let _ = writeln!(out, "Phong: lit at the pixel, P = {} and N interpolated", v3(*p));
            explanation_text(&mut out, explanation, probe, w, "  ");
        }
        How::Gouraud { vertices, weights, color } => {
            let _ = writeln!(out, "Gouraud: lit at the three vertices, the colours interpolated");
            for (k, ((p, e), v)) in vertices.iter().zip(hit.vertices).enumerate() {
                let _ = writeln!(out, "  vertex {v} (weight {:.4}): P = {}", weights[k], v3(*p));
                explanation_text(&mut out, e, probe, w, "    ");
            }
            let _ = writeln!(out, "  interpolated colour = {}", v3(*color));
        }
    }
    let [r, g, b] = probe.rgb;
    let _ = writeln!(out, "{} round(255 c): {r} {g} {b}", w.written);
    out
}

fn json_v3(v: Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

fn explanation_json(e: &Explanation) -> Value {
    let lights: Vec<Value> = e
        .lights
        .iter()
        .map(|t| {
            json!({
                "L": json_v3(t.l), "N.L": t.n_dot_l, "R_or_H": json_v3(t.r_or_h), "cos": t.cos,
                "distance": t.distance, "attenuation": t.attenuation, "spot": t.spot,
                "ambient": json_v3(t.ambient), "diffuse": json_v3(t.diffuse), "specular": json_v3(t.specular),
                "sum": json_v3(t.sum()),
            })
        })
        .collect();
    json!({
        "N": json_v3(e.n), "V": json_v3(e.v), "lights": lights, "emission": json_v3(e.emission),
        "global_ambient": json_v3(e.global_ambient), "sum": json_v3(e.sum), "clamped": json_v3(e.color),
    })
}

fn as_json(probe: &Probe, scene: &phong::Scene) -> Value {
    let shading = match probe.shading {
        ShadingModel::Flat => "flat",
        ShadingModel::Gouraud => "gouraud",
        ShadingModel::Phong => "phong",
    };
    let hit = probe.hit.as_ref().map(|hit| {
        let how = match &hit.how {
            How::Flat { p, explanation } => json!({"at": "centroid", "P": json_v3(*p), "lighting": explanation_json(explanation)}),
            How::Phong { p, explanation } => json!({"at": "pixel", "P": json_v3(*p), "lighting": explanation_json(explanation)}),
            How::Gouraud { vertices, weights, color } => json!({
                "at": "vertices",
                "vertices": vertices.iter().zip(hit.vertices).zip(weights).map(|(((p, e), v), w)| {
                    json!({"index": v, "weight": w, "P": json_v3(*p), "lighting": explanation_json(e)})
                }).collect::<Vec<_>>(),
                "interpolated": json_v3(*color),
            }),
        };
        let m = &hit.material;
        json!({
            "object": hit.object, "mesh": scene.objects[hit.object].mesh.name, "triangle": hit.triangle,
            "vertices": hit.vertices, "depth": hit.depth, "back": hit.back, "reversed_normal": hit.reversed,
            "material": {"ka": json_v3(m.ka), "kd": json_v3(m.kd), "ks": json_v3(m.ks), "shininess": m.shininess, "ke": json_v3(m.ke)},
            "shading": how,
        })
    });
    json!({"x": probe.x, "y": probe.y, "shading": shading, "rgb": probe.rgb, "hit": hit})
}
