//! Scene files: a [`Scene`] and its render settings from TOML (the cargo feature
//! `scene-files`).
//!
//! ```toml
//! size = [640, 480]            # the render settings are optional, as every field here
//! shading = "phong"            # flat | gouraud | phong
//! specular = "blinn"           # phong | blinn
//! cull = "none"                # none | back | front
//! background = [0, 0, 0]
//!
//! [camera]
//! eye = [0, 1, 4]
//! target = [0, 0, 0]
//! up = [0, 1, 0]
//! fov = 45                     # degrees, vertical
//! near = 0.1
//! far = 100
//!
//! global_ambient = [0, 0, 0]  # Ga: every material gets Ka Ga (docs/model.md, "Several lights")
//! viewer = "local"             # local | infinite
//! two_sided = false            # light back faces with the normal reversed
//!
//! [[light]]                    # as many as wanted; a single [light] table works too
//! position = [10, 10, 0]       # a point light; or direction = [x, y, z] (towards the light)
//! space = "eye"                # eye | world
//! la = [1, 1, 1]
//! ld = [1, 1, 1]
//! ls = [1, 1, 1]
//! attenuation = [1, 0, 0]      # kc, kl, kq: divided by kc + kl d + kq d^2
//! spot_direction = [0, 0, -1]  # a spot cone: its axis,
//! spot_cutoff = 180            # its half angle in degrees (0 to 90; 180: no spot)
//! spot_exponent = 0            # and its fall-off
//!
//! [[object]]
//! mesh = "teapot"              # a built-in shape, or a file relative to this one
//! material = "oro"             # any library name; ka/kd/ks/shininess/ke override it
//! fit = true                   # first fit the mesh into the unit sphere (default)
//! scale = 0.8                  # a number or [x, y, z]; then rotate (degrees about X, Y, Z)
//! rotate = [0, 30, 0]
//! translate = [-0.6, 0, 0]
//! ```

use crate::error::{Error, Result};
use crate::light::{Light, LightKind, LightSpace, Spot, Viewer};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::options::RenderOptions;
use crate::overrides::{CameraOverrides, MaterialOverrides, Overrides};
use crate::raster::Cull;
use crate::scene::{Object, Scene};
use crate::shading::{ShadingModel, SpecularModel};
use glam::{DMat4, DVec3, Vec3};
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

impl Scene {
    /// Reads a TOML scene file; meshes named by relative paths are found beside it.
    /// Returns the scene and the render settings it gives (defaults for those it omits).
    ///
    /// # Errors
    /// [`Error::Scene`] with line and column for malformed files; the errors of
    /// [`Mesh::load`] and [`Material::named`] for what it names.
    pub fn load_toml(path: &Path) -> Result<(Self, RenderOptions)> {
        Self::load_toml_with(path, &crate::mesh::LoadOptions::default())
    }

    /// [`Scene::load_toml`], reading the mesh files it names with `load` (crease angle,
    /// normal weighting, the triangle limit).
    ///
    /// # Errors
    /// As [`Scene::load_toml`].
    pub fn load_toml_with(path: &Path, load: &crate::mesh::LoadOptions) -> Result<(Self, RenderOptions)> {
        let bytes = crate::input::read_file(path, load.max_file_bytes())?;
        let text = String::from_utf8(bytes)
            .map_err(|e| Error::Scene { path: path.to_owned(), message: format!("not UTF-8 text: {e}") })?;
        let file: SceneFile = toml::from_str(&text)
            .map_err(|e| Error::Scene { path: path.to_owned(), message: format_toml_error(&text, &e) })?;
        let bad = |message: String| Error::Scene { path: path.to_owned(), message };
        // The file's settings, laid over the defaults once its objects and lights are read.
        let settings = Overrides {
            size: file.size.map(|[w, h]| (w, h)),
            shading: file.shading,
            specular: file.specular,
            cull: file.cull,
            camera: file.camera.unwrap_or_default(),
            global_ambient: file.global_ambient.map(Vec3::from),
            viewer: file.viewer,
            two_sided: file.two_sided,
            background: file.background.map(Vec3::from),
            ..Overrides::default()
        };
        let lights = match file.light {
            None => vec![Light::default()],
            Some(value) => read_lights(&text, value).map_err(bad)?,
        };
        if file.object.is_empty() {
            return Err(bad("no [[object]]: a scene needs at least one".into()));
        }
        let objects_asked = file.object.len() as u64;
        if objects_asked > load.max_instances() {
            return Err(bad(format!(
                "{objects_asked} objects, over the instance budget of {} (raise it with --max-instances)",
                load.max_instances()
            )));
        }
        // One mesh per distinct name, shared by the objects that use it (3000 teapots are
        // one teapot in memory), and the triangles of every object counted against the budget.
        let mut meshes: std::collections::HashMap<String, Arc<Mesh>> = std::collections::HashMap::new();
        let mut triangles = 0u64;
        let mut objects = Vec::new();
        for (i, o) in file.object.into_iter().enumerate() {
            let mesh = match meshes.get(&o.mesh) {
                Some(m) => Arc::clone(m),
                None => {
                    let m = Arc::new(load_object_mesh(path, &o.mesh, load).map_err(|e| match e {
                        Error::Shape(m) => bad(format!("object {}: {m}", i + 1)),
                        e => e,
                    })?);
                    meshes.insert(o.mesh.clone(), Arc::clone(&m));
                    m
                }
            };
            triangles = triangles.saturating_add(mesh.triangles.len() as u64);
            if triangles > load.max_triangles() {
                return Err(bad(format!(
                    "over {} triangles by object {} of {objects_asked}, over the triangle budget (raise it with --max-triangles)",
                    load.max_triangles(),
                    i + 1
                )));
            }
            let base = match &o.material {
                Some(name) => Material::named(name)?,
                None => Material::default(),
            };
            let fields = MaterialOverrides {
                ka: o.ka.map(Vec3::from),
                kd: o.kd.map(Vec3::from),
                ks: o.ks.map(Vec3::from),
                shininess: o.shininess,
                ke: o.ke.map(Vec3::from),
            };
            let material = fields.apply(base);
            material.validate().map_err(|e| bad(format!("object {} ({}): {e}", i + 1, o.mesh)))?;
            let fit = if o.fit.unwrap_or(true) { mesh.unit_sphere_fit() } else { DMat4::IDENTITY };
            let scale = match o.scale {
                None => DVec3::ONE,
                Some(Scale::Uniform(s)) => DVec3::splat(s),
                Some(Scale::Axes(v)) => DVec3::from(v),
            };
            let [rx, ry, rz] = o.rotate.unwrap_or([0.0; 3]).map(f64::to_radians);
            let world_from_object = DMat4::from_translation(DVec3::from(o.translate.unwrap_or([0.0; 3])))
                * DMat4::from_rotation_z(rz)
                * DMat4::from_rotation_y(ry)
                * DMat4::from_rotation_x(rx)
                * DMat4::from_scale(scale)
                * fit;
            objects.push(Object { mesh, world_from_object, material });
        }
        let mut scene = Self { lights, ..Self::new(objects) };
        let mut options = RenderOptions::default();
        settings.apply(&mut scene, &mut options);
        scene.validate().map_err(|e| bad(e.to_string()))?;
        options.validate().map_err(|e| bad(e.to_string()))?;
        Ok((scene, options))
    }
}

/// The mesh an object of the scene file `scene` names: a built-in shape, or a file beside the
/// scene (inside its folder unless `load` allows references anywhere).
fn load_object_mesh(scene: &Path, spec: &str, load: &crate::mesh::LoadOptions) -> Result<Mesh> {
    let beside = scene.parent().unwrap_or(Path::new(".")).join(spec);
    if !crate::mesh::looks_like_file(spec) && !beside.exists() {
        return crate::mesh::builtin_within(spec, load.max_triangles());
    }
    let file = crate::input::resolve_reference(scene, spec, false, load.references)
        .map_err(|message| Error::Scene { path: scene.to_owned(), message })?;
    Mesh::load_file(&file, load)
}

/// The lights of a `[light]` table or `[[light]]` array (`value`, spanned in `text`).
fn read_lights(text: &str, value: toml::Spanned<toml::Value>) -> std::result::Result<Vec<Light>, String> {
    let line = text[..value.span().start.min(text.len())].matches('\n').count() + 1;
    let tables = match value.into_inner() {
        toml::Value::Array(items) => items,
        one @ toml::Value::Table(_) => vec![one],
        other => {
            return Err(format!(
                "line {line}: light is {} {}, not a [light] table or [[light]] tables",
                if other.type_str().starts_with(['a', 'i', 'o']) { "an" } else { "a" },
                other.type_str()
            ))
        }
    };
    if tables.len() > crate::light::MAX_LIGHTS {
        return Err(format!(
            "line {line}: {} lights; a scene takes at most {}",
            tables.len(),
            crate::light::MAX_LIGHTS
        ));
    }
    let many = tables.len() > 1;
    let mut lights = Vec::with_capacity(tables.len());
    for (i, table) in tables.into_iter().enumerate() {
        let which = if many { format!("light {}", i + 1) } else { "light".to_owned() };
        let l: LightFile =
            table.try_into().map_err(|e: toml::de::Error| format!("line {line}: {which}: {}", e.message().trim()))?;
        let kind = match (l.position, l.direction) {
            (Some(_), Some(_)) => {
                return Err(format!("line {line}: {which}: both position and direction: a light is one or the other"))
            }
            (_, Some(d)) => LightKind::Directional { direction: Vec3::from(d) },
            (p, None) => LightKind::Point { position: p.map_or(crate::light::LECTURE_LIGHT, Vec3::from) },
        };
        let d = Light::default();
        let cutoff = l.spot_cutoff.unwrap_or(180.0);
        let spot = (cutoff != 180.0).then(|| Spot {
            direction: l.spot_direction.map_or(-Vec3::Z, Vec3::from),
            cutoff_deg: cutoff,
            exponent: l.spot_exponent.unwrap_or(0.0),
        });
        let light = Light {
            kind,
            space: l.space.unwrap_or(LightSpace::Eye),
            la: l.la.map_or(d.la, Vec3::from),
            ld: l.ld.map_or(d.ld, Vec3::from),
            ls: l.ls.map_or(d.ls, Vec3::from),
            attenuation: l.attenuation.map_or(d.attenuation, Vec3::from),
            spot,
        };
        light.validate(&which).map_err(|e| format!("line {line}: {e}"))?;
        lights.push(light);
    }
    Ok(lights)
}

/// "line L, column C: message".
fn format_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().to_owned();
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("line {line}, column {col}: {msg}")
        }
        None => msg,
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    size: Option<[u32; 2]>,
    shading: Option<ShadingModel>,
    specular: Option<SpecularModel>,
    cull: Option<Cull>,
    background: Option<[f32; 3]>,
    camera: Option<CameraOverrides>,
    light: Option<toml::Spanned<toml::Value>>,
    global_ambient: Option<[f32; 3]>,
    viewer: Option<Viewer>,
    two_sided: Option<bool>,
    #[serde(default)]
    object: Vec<ObjectFile>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct LightFile {
    position: Option<[f32; 3]>,
    direction: Option<[f32; 3]>,
    space: Option<LightSpace>,
    la: Option<[f32; 3]>,
    ld: Option<[f32; 3]>,
    ls: Option<[f32; 3]>,
    attenuation: Option<[f32; 3]>,
    spot_direction: Option<[f32; 3]>,
    spot_cutoff: Option<f32>,
    spot_exponent: Option<f32>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Scale {
    Uniform(f64),
    Axes([f64; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    mesh: String,
    material: Option<String>,
    ka: Option<[f32; 3]>,
    kd: Option<[f32; 3]>,
    ks: Option<[f32; 3]>,
    shininess: Option<f32>,
    ke: Option<[f32; 3]>,
    fit: Option<bool>,
    scale: Option<Scale>,
    rotate: Option<[f64; 3]>,
    translate: Option<[f64; 3]>,
}
