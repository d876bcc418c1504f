//! `phong sheet` and `phong materials --sheet`: what varies along the rows and the columns,
//! the scenes of the cells, and their labels in English or Spanish.

use crate::args::{self, parse_f32, parse_vec3, Lang, RenderArgs};
use crate::output::{secs, set_threads, show_progress, write_image};
use anyhow::{bail, Context, Result};
use phong::figure::{Labels, SheetLayout, Style};
use phong::MaterialOverrides;
use phong::{Image, RenderOptions, Scene, ShadingModel, SpecularModel, Terms};
use std::path::PathBuf;
use std::time::Instant;

/// One value along a row or column of a sheet.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Material(&'static phong::material::NamedMaterial),
    Shading(ShadingModel),
    Specular(SpecularModel),
    Terms(Terms),
    Shininess(f32),
    Light(glam::Vec3),
    Lights(Rig),
    Mesh(String),
}

/// The `lights` axis's set-ups: the lecture's one light, a key and a fill, three coloured
/// lights, a spot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rig {
    One,
    KeyFill,
    Coloured,
    Spot,
}

impl Rig {
    /// The lights, in eye space (they move with the camera, as the lecture's).
    fn lights(self) -> Vec<phong::Light> {
        use glam::Vec3;
        use phong::{Light, Spot};
        let coloured = |p: Vec3, c: Vec3| Light { la: c * 0.1, ld: c, ls: c, ..Light::point(p) };
        match self {
            Self::One => vec![Light::default()],
            Self::KeyFill => vec![
                Light {
                    la: Vec3::splat(0.15),
                    ld: Vec3::new(1.0, 0.92, 0.8),
                    ..Light::point(Vec3::new(6.0, 8.0, 4.0))
                },
                Light {
                    la: Vec3::ZERO,
                    ld: Vec3::new(0.25, 0.3, 0.45),
                    ls: Vec3::ZERO,
                    ..Light::directional(Vec3::new(-1.0, 0.2, 0.6))
                },
            ],
            Self::Coloured => vec![
                coloured(Vec3::new(-6.0, 5.0, 4.0), Vec3::new(0.9, 0.15, 0.15)),
                coloured(Vec3::new(6.0, 5.0, 4.0), Vec3::new(0.15, 0.9, 0.15)),
                coloured(Vec3::new(0.0, -6.0, 4.0), Vec3::new(0.2, 0.3, 1.0)),
            ],
            Self::Spot => vec![Light {
                spot: Some(Spot { direction: Vec3::new(-0.6, -0.6, -1.0), cutoff_deg: 14.0, exponent: 10.0 }),
                ..Light::point(Vec3::new(1.8, 1.8, 1.0))
            }],
        }
    }
}

/// What varies along one side of the grid, and its values in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub kind: AxisKind,
    pub values: Vec<Value>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisKind {
    Material,
    Shading,
    Specular,
    Term,
    Shininess,
    Light,
    Lights,
    Mesh,
}

pub const AXES: &str = "material, shading, specular, term, shininess, light, lights, mesh";

impl Axis {
    /// `KIND` or `KIND=V1,V2,...`; `meshes` are the sheet's inputs (the default values of a
    /// mesh axis when there are several).
    pub fn parse(spec: &str, meshes: &[String]) -> Result<Self> {
        let (kind, list) = match spec.split_once('=') {
            Some((k, v)) => (k.trim(), Some(v)),
            None => (spec.trim(), None),
        };
        let kind = match kind.to_lowercase().as_str() {
            "material" | "materials" | "material_" | "materiales" => AxisKind::Material,
            "shading" | "sombreado" => AxisKind::Shading,
            "specular" | "especular" => AxisKind::Specular,
            "term" | "terms" | "término" | "termino" | "términos" => AxisKind::Term,
            "shininess" | "brillo" => AxisKind::Shininess,
            "light" | "luz" => AxisKind::Light,
            "lights" | "luces" => AxisKind::Lights,
            "mesh" | "meshes" | "malla" => AxisKind::Mesh,
            other => bail!("'{other}' is not an axis: use one of {AXES}, optionally =VALUE,VALUE,..."),
        };
        let defaults: &[&str] = match kind {
            AxisKind::Material => &[],
            AxisKind::Shading => &["flat", "gouraud", "phong"],
            AxisKind::Specular => &["phong", "blinn"],
            AxisKind::Term => &["ambient", "diffuse", "specular", "all"],
            AxisKind::Shininess => &["2", "8", "32", "128"],
            AxisKind::Light => &["10:10:0", "-10:10:0", "0:10:10", "0:-10:0"],
            AxisKind::Lights => &["one", "key+fill", "coloured", "spot"],
            AxisKind::Mesh => &["teapot", "sphere", "torus", "cube"],
        };
        let words: Vec<String> = match list {
            Some(l) => l.split(',').map(|w| w.trim().to_owned()).filter(|w| !w.is_empty()).collect(),
            None if kind == AxisKind::Material => {
                phong::material::LIBRARY.iter().filter(|r| r.in_lecture).map(|r| r.name.to_owned()).collect()
            }
            None if kind == AxisKind::Mesh && meshes.len() > 1 => meshes.to_vec(),
            None => defaults.iter().map(|&w| w.to_owned()).collect(),
        };
        if words.is_empty() {
            bail!("{spec}: no values");
        }
        let values =
            words.iter().map(|w| value(kind, w).with_context(|| format!("{spec}: '{w}'"))).collect::<Result<_>>()?;
        Ok(Self { kind, values })
    }

    /// The axis's name, for the title.
    pub fn title(&self, lang: Lang) -> &'static str {
        match (self.kind, lang) {
            (AxisKind::Material, Lang::En) => "materials",
            (AxisKind::Material, Lang::Es) => "materiales",
            (AxisKind::Shading, Lang::En) => "shading models",
            (AxisKind::Shading, Lang::Es) => "modelos de sombreado",
            (AxisKind::Specular, Lang::En) => "specular models",
            (AxisKind::Specular, Lang::Es) => "modelos especulares",
            (AxisKind::Term, Lang::En) => "terms",
            (AxisKind::Term, Lang::Es) => "términos",
            (AxisKind::Shininess, Lang::En) => "shininess",
            (AxisKind::Shininess, Lang::Es) => "brillo",
            (AxisKind::Light, Lang::En) => "light positions",
            (AxisKind::Light, Lang::Es) => "posiciones de la luz",
            (AxisKind::Lights, Lang::En) => "lights",
            (AxisKind::Lights, Lang::Es) => "luces",
            (AxisKind::Mesh, Lang::En) => "meshes",
            (AxisKind::Mesh, Lang::Es) => "mallas",
        }
    }
}

fn value(kind: AxisKind, word: &str) -> Result<Value> {
    Ok(match kind {
        AxisKind::Material => Value::Material(phong::material::lookup(word)?),
        AxisKind::Shading => Value::Shading(match word.to_lowercase().as_str() {
            "flat" | "plano" => ShadingModel::Flat,
            "gouraud" => ShadingModel::Gouraud,
            "phong" => ShadingModel::Phong,
            _ => bail!("not a shading model: use flat, gouraud or phong"),
        }),
        AxisKind::Specular => Value::Specular(match word.to_lowercase().as_str() {
            "phong" | "reflect" | "r.v" => SpecularModel::Phong,
            "blinn" | "half" | "n.h" => SpecularModel::Blinn,
            _ => bail!("not a specular model: use phong or blinn"),
        }),
        AxisKind::Term => Value::Terms(Terms::parse(&word.replace('+', ",")).map_err(anyhow::Error::msg)?),
        AxisKind::Shininess => {
            let s = parse_f32(word).map_err(anyhow::Error::msg)?;
            if s < 0.0 {
                bail!("shininess must be 0 or more");
            }
            Value::Shininess(s)
        }
        AxisKind::Light => Value::Light(parse_vec3(&word.replace(':', ",")).map_err(|_| {
            anyhow::anyhow!("a light position is X:Y:Z, e.g. 10:10:0 (colons, as commas separate values)")
        })?),
        AxisKind::Lights => Value::Lights(match word.to_lowercase().as_str() {
            "one" | "una" => Rig::One,
            "key+fill" | "key" | "principal+relleno" => Rig::KeyFill,
            "coloured" | "colored" | "colour" | "color" | "colores" => Rig::Coloured,
            "spot" | "foco" => Rig::Spot,
            _ => bail!("not a set of lights: use one, key+fill, coloured or spot"),
        }),
        AxisKind::Mesh => Value::Mesh(word.to_owned()),
    })
}

/// "gold" -> "Gold", "plástico_negro" -> "Plástico negro".
fn display_name(name: &str) -> String {
    let spaced = name.replace('_', " ");
    let mut chars = spaced.chars();
    chars.next().map(|c| c.to_uppercase().chain(chars).collect()).unwrap_or_default()
}

/// A number without a needless ".0".
fn number(v: f32) -> String {
    let s = format!("{v}");
    s.strip_suffix(".0").map(str::to_owned).unwrap_or(s)
}

impl Value {
    /// The label of this value in `lang`.
    pub fn label(&self, lang: Lang) -> String {
        let es = lang == Lang::Es;
        match self {
            Self::Material(row) => {
                display_name(if es { row.aliases.first().copied().unwrap_or(row.name) } else { row.name })
            }
            Self::Shading(s) => match (s, es) {
                (ShadingModel::Flat, false) => "Flat".into(),
                (ShadingModel::Flat, true) => "Plano".into(),
                (ShadingModel::Gouraud, _) => "Gouraud".into(),
                (ShadingModel::Phong, _) => "Phong".into(),
            },
            Self::Specular(s) => match (s, es) {
                (SpecularModel::Phong, false) => "Reflection (R·V)".into(),
                (SpecularModel::Phong, true) => "Reflexión (R·V)".into(),
                (SpecularModel::Blinn, false) => "Half vector (N·H)".into(),
                (SpecularModel::Blinn, true) => "Vector medio (N·H)".into(),
            },
            Self::Terms(t) => {
                if *t == Terms::ALL {
                    return if es { "Todos".into() } else { "All".into() };
                }
                let mut parts = Vec::new();
                for (on, en, sp) in [
                    (t.ambient, "Ambient", "Ambiente"),
                    (t.diffuse, "Diffuse", "Difusa"),
                    (t.specular, "Specular", "Especular"),
                ] {
                    if on {
                        parts.push(if es { sp } else { en });
                    }
                }
                if parts.is_empty() {
                    return if es { "Ninguno".into() } else { "None".into() };
                }
                parts.join(" + ")
            }
            Self::Shininess(s) => format!("s = {}", number(*s)),
            Self::Light(p) => {
                format!("{} ({}, {}, {})", if es { "Luz" } else { "Light" }, number(p.x), number(p.y), number(p.z))
            }
            Self::Lights(rig) => match (rig, es) {
                (Rig::One, false) => "One light".into(),
                (Rig::One, true) => "Una luz".into(),
                (Rig::KeyFill, false) => "Key + fill".into(),
                (Rig::KeyFill, true) => "Principal + relleno".into(),
                (Rig::Coloured, false) => "Three coloured".into(),
                (Rig::Coloured, true) => "Tres de color".into(),
                (Rig::Spot, false) => "Spot".into(),
                (Rig::Spot, true) => "Foco".into(),
            },
            Self::Mesh(m) => m.clone(),
        }
    }

    /// Applies this value to a cell's scene and options; a material gets the material flags
    /// (`--ka`, ...) laid over it, as `--material` does.
    fn apply(&self, scene: &mut Scene, options: &mut RenderOptions, flags: &MaterialOverrides) {
        match self {
            Self::Material(row) => scene.objects.iter_mut().for_each(|o| o.material = flags.apply(row.material)),
            Self::Shading(s) => options.shading = *s,
            Self::Specular(s) => options.specular = *s,
            Self::Terms(t) => *scene = scene.clone().with_terms(*t),
            Self::Shininess(s) => scene.objects.iter_mut().for_each(|o| o.material.shininess = *s),
            Self::Light(p) => match scene.lights.first_mut() {
                Some(l) => *l = phong::Light { kind: phong::LightKind::Point { position: *p }, ..*l },
                None => scene.lights.push(phong::Light::point(*p)),
            },
            Self::Lights(rig) => scene.lights = rig.lights(),
            Self::Mesh(_) => {}
        }
    }
}

/// Everything a sheet needs once the flags are read.
pub struct SheetPlan {
    pub rows: Axis,
    pub cols: Axis,
    pub lang: Lang,
    pub title: Option<String>,
    pub cell: (u32, u32),
    pub gap: u32,
    pub dark: bool,
}

/// Renders the cells (in parallel) and puts them on the sheet. `progress` is called after each
/// cell with the number done.
pub fn render_sheet(render: &RenderArgs, plan: &SheetPlan, progress: &(dyn Fn(usize) + Sync)) -> Result<Image> {
    use rayon::prelude::*;
    use std::collections::HashMap;
    let (rows, cols) = (&plan.rows, &plan.cols);
    if rows.kind == cols.kind {
        bail!("rows and columns both vary the {}; pick two different axes", rows.title(Lang::En));
    }
    let n = rows.values.len() * cols.values.len();
    if n > 4096 {
        bail!("{}x{} = {n} cells is too many (at most 4096)", rows.values.len(), cols.values.len());
    }
    // Each mesh is loaded once, with every flag applied; the cells then vary it.
    let default_mesh = render.input.first().cloned().unwrap_or_else(|| "teapot".into());
    let mut bases = HashMap::new();
    for v in rows.values.iter().chain(&cols.values).chain(std::iter::once(&Value::Mesh(default_mesh.clone()))) {
        if let Value::Mesh(m) = v {
            if !bases.contains_key(m) {
                let mut job = render.job_for(m, Some("-".into()))?;
                (job.options.width, job.options.height) = plan.cell;
                job.options.validate()?;
                bases.insert(m.clone(), job);
            }
        }
    }
    let mesh_of = |r: &Value, c: &Value| -> String {
        [r, c]
            .iter()
            .find_map(|v| if let Value::Mesh(m) = v { Some(m.clone()) } else { None })
            .unwrap_or(default_mesh.clone())
    };
    let title = plan.title.clone().unwrap_or_else(|| {
        let (r, c) = (rows.title(plan.lang), cols.title(plan.lang));
        let mut t = format!("{} × {}", display_name(r), c);
        if rows.kind != AxisKind::Mesh && cols.kind != AxisKind::Mesh {
            t += &format!(" — {}", bases[&default_mesh].scene.objects[0].mesh.name);
        }
        t
    });
    let labels = Labels {
        title,
        rows: rows.values.iter().map(|v| v.label(plan.lang)).collect(),
        cols: cols.values.iter().map(|v| v.label(plan.lang)).collect(),
        captions: Vec::new(),
    };
    let style = style(plan.cell.1, plan.dark);
    let layout = SheetLayout::fit(
        rows.values.len() as u32,
        cols.values.len() as u32,
        plan.cell.0,
        plan.cell.1,
        plan.gap,
        &labels,
        &style,
    );
    // The sheet's size is known before any cell is drawn: check it first (36 cells of
    // 6000x6000 were drawn, 3.9 GB, before the sheet was found too large).
    let (width, height) = layout.size();
    if width > phong::MAX_SIZE || height > phong::MAX_SIZE {
        bail!("the sheet would be {width}x{height}, over {}; use smaller cells (--size)", phong::MAX_SIZE);
    }
    let flags = render.material_flags();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let cells: Vec<Image> = (0..n)
        .into_par_iter()
        .map_init(phong::Renderer::new, |renderer, i| {
            let (r, c) = (&rows.values[i / cols.values.len()], &cols.values[i % cols.values.len()]);
            let base = &bases[&mesh_of(r, c)];
            let (mut scene, mut options) = (base.scene.clone(), base.options);
            // A material replaces the whole material, so it goes first: a shininess on the
            // other axis then still applies.
            let (first, second) = if matches!(c, Value::Material(_)) { (c, r) } else { (r, c) };
            first.apply(&mut scene, &mut options, &flags);
            second.apply(&mut scene, &mut options, &flags);
            let image = renderer.render(&scene, &options);
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            image
        })
        .collect::<phong::Result<_>>()?;
    Ok(layout.compose(&cells, &labels, &style)?)
}

fn style(cell_height: u32, dark: bool) -> Style {
    let mut style = Style::for_cells(cell_height);
    if dark {
        (style.background, style.ink) = ([28; 3], [235; 3]);
    }
    style
}

/// The material library as swatches: a sphere per material with its name under it, six to a
/// row.
pub fn materials_sheet(lecture_only: bool, lang: Lang, cell: u32, aa: u32, dark: bool) -> Result<Image> {
    use rayon::prelude::*;
    let rows: Vec<_> = phong::material::LIBRARY.iter().filter(|r| r.in_lecture || !lecture_only).collect();
    let cols = rows.len().min(6);
    let grid_rows = rows.len().div_ceil(cols);
    // One scene; the cells share its mesh and change the material.
    let sphere = Scene::single(phong::Mesh::load("sphere:64x32")?, phong::Material::default());
    let options = RenderOptions { width: cell, height: cell, aa, ..RenderOptions::default() };
    options.validate()?;
    let style = style(cell, dark);
    let mut cells: Vec<Image> = rows
        .par_iter()
        .map(|row| {
            let mut scene = sphere.clone();
            scene.objects[0].material = row.material;
            phong::render(&scene, &options)
        })
        .collect::<phong::Result<_>>()?;
    let mut captions: Vec<String> = rows.iter().map(|r| Value::Material(r).label(lang)).collect();
    while cells.len() < grid_rows * cols {
        cells.push(Image { width: cell, height: cell, data: style.background.repeat((cell * cell) as usize) });
        captions.push(String::new());
    }
    let title = match (lang, lecture_only) {
        (Lang::En, true) => "The lecture's 12 materials (shininess = 128 α)",
        (Lang::En, false) => "The material library (shininess = 128 α)",
        (Lang::Es, true) => "Los 12 materiales de la clase (brillo = 128 α)",
        (Lang::Es, false) => "La biblioteca de materiales (brillo = 128 α)",
    };
    let labels = Labels { title: title.into(), rows: Vec::new(), cols: Vec::new(), captions };
    let layout = SheetLayout::fit(grid_rows as u32, cols as u32, cell, cell, (cell / 16).max(4), &labels, &style);
    Ok(layout.compose(&cells, &labels, &style)?)
}

/// `phong sheet`.
pub fn run(s: &args::SheetArgs) -> Result<()> {
    set_threads(s.render.threads)?;
    let start = Instant::now();
    let plan = SheetPlan {
        rows: Axis::parse(&s.rows, &s.render.input).context("--rows")?,
        cols: Axis::parse(&s.cols, &s.render.input).context("--cols")?,
        lang: s.lang,
        title: s.title.clone(),
        cell: s.render.size.unwrap_or((256, 256)),
        gap: s.gap,
        dark: s.dark,
    };
    let total = plan.rows.values.len() * plan.cols.values.len();
    let progress = show_progress(s.render.quiet);
    let report = |done: usize| {
        if progress {
            eprint!("\r\x1b[Kphong: [{done}/{total}] cells");
        }
    };
    let image = render_sheet(&s.render, &plan, &report)?;
    if progress {
        eprint!("\r\x1b[K");
    }
    let out = s.render.output.clone().unwrap_or_else(|| PathBuf::from("sheet.png"));
    write_image(&image, &out)?;
    if !s.render.quiet {
        eprintln!(
            "phong: wrote {} ({}x{}, {} x {} cells) in {:.2} s",
            if out.as_os_str() == "-" { "standard output".into() } else { out.display().to_string() },
            image.width,
            image.height,
            plan.rows.values.len(),
            plan.cols.values.len(),
            secs(start)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_with_defaults_and_lists() {
        let a = Axis::parse("material", &[]).unwrap();
        assert_eq!(a.values.len(), 12);
        assert_eq!(a.values[0].label(Lang::Es), "Esmeralda");
        assert_eq!(a.values[0].label(Lang::En), "Emerald");
        let a = Axis::parse("shading", &[]).unwrap();
        assert_eq!(a.values.iter().map(|v| v.label(Lang::Es)).collect::<Vec<_>>(), ["Plano", "Gouraud", "Phong"]);
        let a = Axis::parse("term=ambient,diffuse+specular,all", &[]).unwrap();
        assert_eq!(
            a.values.iter().map(|v| v.label(Lang::En)).collect::<Vec<_>>(),
            ["Ambient", "Diffuse + Specular", "All"]
        );
        let a = Axis::parse("light=10:10:0,-1:0:2.5", &[]).unwrap();
        assert_eq!(a.values[1].label(Lang::Es), "Luz (-1, 0, 2.5)");
        let a = Axis::parse("mesh", &["a.obj".into(), "teapot".into()]).unwrap();
        assert_eq!(a.values, [Value::Mesh("a.obj".into()), Value::Mesh("teapot".into())]);
        assert_eq!(Axis::parse("shininess=1,51.2", &[]).unwrap().values[1].label(Lang::En), "s = 51.2");
        assert_eq!(Axis::parse("material=plástico_negro", &[]).unwrap().values[0].label(Lang::Es), "Plástico negro");
        for bad in ["colour", "material=unobtanium", "shading=wire", "light=1,2,3", "shininess=-1", "term=glow"] {
            assert!(Axis::parse(bad, &[]).is_err(), "{bad}");
        }
    }
}
