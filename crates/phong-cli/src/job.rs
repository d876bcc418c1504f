//! From flags to a job: the flags laid over a loaded scene ([`phong::Overrides`] and the
//! CLI's own: `--material`, the lights, `--terms`, `--view`, `--z-up`), the folders walked
//! for a batch, and where each image goes. `args.rs` holds the flags themselves.

use crate::args::{LimitArgs, RenderArgs, ThumbnailArgs, UpArg, ViewArg};
use anyhow::{bail, Context, Result};
use glam::Vec3;
use phong::{CameraOverrides, Material, MaterialOverrides, Mesh, Overrides, RenderOptions, Scene};
use std::path::PathBuf;

impl ViewArg {
    /// The direction from the target to the camera, and the camera's up.
    fn direction(self) -> (glam::DVec3, glam::DVec3) {
        use glam::DVec3;
        match self {
            Self::Front => (DVec3::Z, DVec3::Y),
            Self::Back => (DVec3::NEG_Z, DVec3::Y),
            Self::Left => (DVec3::NEG_X, DVec3::Y),
            Self::Right => (DVec3::X, DVec3::Y),
            Self::Top => (DVec3::Y, DVec3::NEG_Z),
            Self::Bottom => (DVec3::NEG_Y, DVec3::Z),
            Self::Iso => (DVec3::new(1.5, 1.2, 2.3).normalize(), DVec3::Y),
        }
    }
}

/// Points the camera of `scene` along `view` at the centre of the scene's bounds, as far as
/// makes the bounds' corners fill an image of `aspect` (width / height) with a margin of
/// 5% of each side: the nearest distance at which every corner projects inside.
pub fn frame_view(scene: &mut Scene, view: ViewArg, aspect: f64) {
    use glam::DVec3;
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for o in &scene.objects {
        for p in o.mesh.positions() {
            let w = o.world_from_object.transform_point3(p.as_dvec3());
            (lo, hi) = (lo.min(w), hi.max(w));
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return;
    }
    let (d, up) = view.direction();
    let side = d.cross(up).normalize() * -1.0;
    let true_up = side.cross(-d);
    let centre = (lo + hi) / 2.0;
    let half_y = (f64::from(scene.camera.fov_y_deg).to_radians() / 2.0).tan() * 0.9;
    let half_x = half_y * aspect;
    let mut distance: f64 = 0.0;
    for k in 0..8 {
        let corner = DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        ) - centre;
        let (x, y, z) = (corner.dot(side), corner.dot(true_up), corner.dot(d));
        distance = distance.max(z + x.abs() / half_x).max(z + y.abs() / half_y);
    }
    let radius = (hi - lo).length() / 2.0;
    let distance = distance.max(radius * 1e-3).max(1e-6);
    let cam = &mut scene.camera;
    cam.eye = (centre + d * distance).as_vec3();
    cam.target = centre.as_vec3();
    cam.up = up.as_vec3();
    cam.near = (distance - radius).max(distance * 1e-3) as f32 * 0.5;
    cam.far = ((distance + radius) * 2.0).max(f64::from(cam.near) * 2.0) as f32;
}

impl ThumbnailArgs {
    /// Whether the input, whose format's convention has `up` up, is turned from Z-up to Y-up.
    pub fn turns_z_up(&self, up: phong::mesh::Up) -> bool {
        turns_z_up(self.z_up, Some(self.up), up)
    }
}

/// Whether a file whose format's convention has `up` up is turned from Z-up to Y-up, by
/// `--z-up` and `--up-axis` (Y when neither is given).
fn turns_z_up(z_up: bool, axis: Option<UpArg>, up: phong::mesh::Up) -> bool {
    match (z_up, axis) {
        (true, _) | (_, Some(UpArg::Z)) => true,
        (_, None | Some(UpArg::Y)) => false,
        (_, Some(UpArg::Auto)) => up == phong::mesh::Up::Z,
    }
}

/// Turns every object of `scene` from Z-up to Y-up: a quarter turn about X, after the fit
/// (which only centres and scales, so it does not care which way is up).
pub fn z_up_to_y_up(scene: &mut Scene) {
    let turn = glam::DMat4::from_rotation_x(-std::f64::consts::FRAC_PI_2);
    for o in &mut scene.objects {
        o.world_from_object = turn * o.world_from_object;
    }
}

impl LimitArgs {
    /// The load options these give, over `defaults` for the budgets not given.
    pub fn load_options(&self) -> phong::mesh::LoadOptions {
        phong::mesh::LoadOptions {
            max_triangles: self.max_triangles,
            max_instances: self.max_instances,
            max_file_bytes: self.max_file_size,
            references: if self.allow_outside {
                phong::mesh::References::Anywhere
            } else {
                phong::mesh::References::Beside
            },
            ..phong::mesh::LoadOptions::default()
        }
    }

    /// `options` with the frame budgets given.
    pub fn apply(&self, options: &mut RenderOptions) {
        options.max_image_bytes = self.max_image_size.unwrap_or(options.max_image_bytes);
        options.max_bin_entries = self.max_bin_entries.unwrap_or(options.max_bin_entries);
        options.max_fill = self.max_fill.unwrap_or(options.max_fill);
    }
}

/// Where the PNG goes.
pub enum Output {
    File(PathBuf),
    Stdout,
}

/// A validated render job.
pub struct Job {
    pub scene: Scene,
    pub options: RenderOptions,
    pub output: Output,
    pub quiet: bool,
    /// What the loaders fixed or ignored.
    pub warnings: Vec<String>,
}

/// What `phong render` was asked to do.
pub enum Plan {
    /// One image.
    Single(Box<Job>),
    /// Each mesh file to its own PNG.
    Batch(Batch),
}

/// Many files, each with its output, and what walking their folders found wrong.
pub struct Batch {
    /// (mesh file, PNG), outputs all distinct: `OUT/<path below the folder given>/<stem>.png`,
    /// or `<name>.<ext>.png` where two files of one folder share a stem.
    pub files: Vec<(PathBuf, PathBuf)>,
    /// The output folder.
    pub out: PathBuf,
    /// (folder or file, why) for what could not be walked: one failure among the others.
    pub failures: Vec<(String, String)>,
    /// Folders skipped (symlink loops).
    pub warnings: Vec<String>,
}

/// The mesh files phong reads, by extension, when it walks a folder.
const MESH_EXTENSIONS: &[&str] = &["obj", "stl", "ply", "gltf", "glb", "off", "3mf"];

/// A thumbnail's budgets when no flag gives them: a file manager previews whatever lands in
/// Downloads, and a preview is not worth more of the desktop than this. A 10M-triangle
/// scan (900 MB as OBJ, some 1.4 GB of memory to load) still previews.
pub const THUMBNAIL_MAX_TRIANGLES: u64 = 12_000_000;
/// See [`THUMBNAIL_MAX_TRIANGLES`].
pub const THUMBNAIL_MAX_FILE_BYTES: u64 = 1 << 30;
/// See [`THUMBNAIL_MAX_TRIANGLES`]: a few seconds of drawing at worst.
pub const THUMBNAIL_MAX_BIN_ENTRIES: u64 = 1 << 24;
/// See [`THUMBNAIL_MAX_TRIANGLES`]: 4096 x 4096 sixteen times over, about a second at worst.
pub const THUMBNAIL_MAX_FILL: u64 = 1 << 28;

/// What walking folders gathers.
#[derive(Default)]
struct Walk {
    /// (file, its path below the folder given).
    files: Vec<(PathBuf, PathBuf)>,
    /// Folders walked, by identity: each once, so that a symlink loop ends.
    seen: std::collections::HashSet<(u64, u64)>,
    failures: Vec<(String, String)>,
    warnings: Vec<String>,
}

/// Folders deeper than this below the one given are not walked.
const MAX_DEPTH: usize = 64;

impl Walk {
    /// The mesh files under `dir`, recursively, sorted; `below` is `dir`'s path below the
    /// folder given.
    fn folder(&mut self, dir: &std::path::Path, below: &std::path::Path, depth: usize) {
        let shown = phong::error::shown_path(dir);
        if let Some(id) = phong::input::identity_of(dir) {
            if !self.seen.insert(id) {
                self.warnings.push(format!("{shown}: skipped, a folder already walked (a symlink loop?)"));
                return;
            }
        }
        if depth > MAX_DEPTH {
            self.warnings.push(format!("{shown}: skipped, over {MAX_DEPTH} folders deep"));
            return;
        }
        let entries = match std::fs::read_dir(dir) {
            Ok(entries) => entries,
            Err(e) => {
                self.failures.push((shown.clone(), format!("{shown}: cannot read the folder: {}", e.kind())));
                return;
            }
        };
        let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        entries.sort();
        for p in entries {
            let name = p.file_name().map(PathBuf::from).unwrap_or_default();
            if p.is_dir() {
                self.folder(&p, &below.join(&name), depth + 1);
            } else if p
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| MESH_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
            {
                self.files.push((p, below.join(name)));
            }
        }
    }
}

/// Output paths in `out` for files at `below` (their path below the folder given): the
/// same folders, `<stem>.png`, or `<stem>.<ext>.png` where two files of a folder share a
/// stem. Refuses, naming both, two inputs that would still write one file.
fn output_names(files: &[(PathBuf, PathBuf)], out: &std::path::Path) -> Result<Vec<PathBuf>> {
    use std::collections::HashMap;
    let stem_key = |b: &PathBuf| (b.parent().map(PathBuf::from), b.file_stem().map(std::ffi::OsStr::to_os_string));
    let mut count: HashMap<_, usize> = HashMap::new();
    for (_, below) in files {
        *count.entry(stem_key(below)).or_insert(0) += 1;
    }
    let mut taken: HashMap<PathBuf, &PathBuf> = HashMap::new();
    let mut names = Vec::with_capacity(files.len());
    for (file, below) in files {
        let mut name = if count[&stem_key(below)] > 1 { below.file_name() } else { below.file_stem() }
            .unwrap_or_default()
            .to_os_string();
        name.push(".png");
        let path = out.join(below.parent().unwrap_or(std::path::Path::new(""))).join(name);
        if let Some(other) = taken.insert(path.clone(), file) {
            bail!(
                "{} and {} would both write {}; render them into separate folders",
                phong::error::shown_path(other),
                phong::error::shown_path(file),
                phong::error::shown_path(&path)
            );
        }
        names.push(path);
    }
    Ok(names)
}

impl RenderArgs {
    /// The flags given that the viewer does not control, as `phong render` takes them: with
    /// the viewer's camera, light, material and shading they make the same image.
    #[cfg_attr(not(feature = "viewer"), expect(dead_code, reason = "only the viewer prints commands"))]
    pub fn passthrough_flags(&self) -> Vec<String> {
        let v = |v: Vec3| format!("{},{},{}", v.x, v.y, v.z);
        let mut out = Vec::new();
        let mut flag = |name: &str, value: Option<String>| {
            if let Some(value) = value {
                out.push(format!("--{name}={value}"));
            }
        };
        flag("crease", self.crease.map(|c| c.to_string()));
        flag("file-materials", self.file_materials.clone());
        flag("max-triangles", self.limits.max_triangles.map(|c| c.to_string()));
        flag("max-instances", self.limits.max_instances.map(|c| c.to_string()));
        flag("max-file-size", self.limits.max_file_size.map(|c| c.to_string()));
        flag("max-image-size", self.limits.max_image_size.map(|c| c.to_string()));
        flag("max-bin-entries", self.limits.max_bin_entries.map(|c| c.to_string()));
        flag("max-fill", self.limits.max_fill.map(|c| c.to_string()));
        for (name, value) in [
            ("ka", self.ka),
            ("kd", self.kd),
            ("ks", self.ks),
            ("ke", self.ke),
            ("global-ambient", self.global_ambient),
            ("la", self.la),
            ("ld", self.ld),
            ("ls", self.ls),
            ("target", self.target),
            ("up", self.up),
            ("bg", self.bg),
        ] {
            flag(name, value.map(v));
        }
        flag("shininess", self.shininess.map(|c| c.to_string()));
        flag("near", self.near.map(|c| c.to_string()));
        flag("far", self.far.map(|c| c.to_string()));
        flag("light-space", self.light_space.map(|s| format!("{s:?}").to_lowercase()));
        flag("viewer", self.viewer.map(|s| format!("{s:?}").to_lowercase()));
        flag("cull", self.cull.map(|s| format!("{s:?}").to_lowercase()));
        flag("up-axis", self.up_axis.map(|s| format!("{s:?}").to_lowercase()));
        flag("aa", self.aa.map(|c| c.to_string()));
        for (name, on) in [
            ("angle-weighted", self.angle_weighted),
            ("z-up", self.z_up),
            ("srgb", self.srgb),
            ("two-sided", self.two_sided),
            ("allow-outside", self.limits.allow_outside),
        ] {
            if on {
                out.push(format!("--{name}"));
            }
        }
        out
    }

    /// The light flags (`--light`, `--sun`, `--la`, ...) laid over `scene`'s lights.
    pub fn apply_lights(&self, scene: &mut Scene) {
        let all = crate::lights::AllLights { space: self.light_space, la: self.la, ld: self.ld, ls: self.ls };
        let given: Vec<_> = self.light.iter().chain(&self.sun).cloned().collect();
        crate::lights::apply(&mut scene.lights, all, &given);
    }

    /// The material fields given as flags (`--ka`, `--kd`, `--ks`, `--shininess`, `--ke`),
    /// laid over whatever material an object gets: its own, `--material`, a sheet's
    /// material axis, the viewer's material keys.
    pub fn material_flags(&self) -> MaterialOverrides {
        MaterialOverrides { ka: self.ka, kd: self.kd, ks: self.ks, shininess: self.shininess, ke: self.ke }
    }

    /// The settings the flags give over a scene's and its options'. `material` is
    /// `--material`, looked up.
    pub fn overrides(&self, material: Option<Material>) -> Overrides {
        Overrides {
            size: self.size,
            shading: self.shading,
            specular: self.specular,
            cull: self.cull,
            aa: self.aa,
            encoding: self.srgb.then_some(phong::Encoding::Srgb),
            material,
            material_fields: self.material_flags(),
            camera: self.camera_flags(),
            global_ambient: self.global_ambient,
            viewer: self.viewer,
            // A switch: given, it turns two-sided lighting on; absent, it leaves the scene's.
            two_sided: self.two_sided.then_some(true),
            background: self.bg,
        }
    }

    /// The camera fields given as flags.
    fn camera_flags(&self) -> CameraOverrides {
        CameraOverrides {
            eye: self.eye,
            target: self.target,
            up: self.up,
            fov: self.fov,
            near: self.near,
            far: self.far,
        }
    }

    /// How mesh files are to be read.
    pub fn load_options(&self) -> phong::mesh::LoadOptions {
        phong::mesh::LoadOptions {
            crease_deg: self.crease,
            weighting: if self.angle_weighted {
                phong::mesh::NormalWeighting::Angle
            } else {
                phong::mesh::NormalWeighting::Area
            },
            // An explicit --material replaces the file's appearance, its colours too.
            ignore_file_materials: self.file_materials.as_deref() == Some("off") || self.material.is_some(),
            ..self.limits.load_options()
        }
    }

    /// One image, or a batch of files (several inputs, or a folder).
    pub fn plan(&self) -> Result<Plan> {
        let batch = self.input.len() > 1 || self.input.iter().any(|i| std::path::Path::new(i).is_dir());
        if !batch {
            return Ok(Plan::Single(Box::new(self.single_job()?)));
        }
        let mut walk = Walk::default();
        for input in &self.input {
            let p = PathBuf::from(input);
            if p.is_dir() {
                walk.folder(&p, std::path::Path::new(""), 0);
            } else {
                let below = PathBuf::from(p.file_name().unwrap_or_default());
                walk.files.push((p, below));
            }
        }
        if walk.files.is_empty() && walk.failures.is_empty() {
            bail!("no mesh files ({}) in {}", MESH_EXTENSIONS.join(", "), phong::error::shown(&self.input.join(", ")));
        }
        let out = self.output.clone().unwrap_or_else(|| PathBuf::from("."));
        if out.as_os_str() == "-" || out.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) && !out.is_dir() {
            bail!("{}: several inputs need an output folder (-o DIR), not a file", phong::error::shown_path(&out));
        }
        let names = output_names(&walk.files, &out)?;
        // No output may be an input of the run, whatever name reaches it.
        let inputs: std::collections::HashMap<(u64, u64), &PathBuf> =
            walk.files.iter().filter_map(|(f, _)| phong::input::identity_of(f).map(|id| (id, f))).collect();
        for name in &names {
            if let Some(input) = phong::input::identity_of(name).and_then(|id| inputs.get(&id)) {
                bail!(
                    "{}: the output for one input is another input of this run, {}; choose another output folder",
                    phong::error::shown_path(name),
                    phong::error::shown_path(input)
                );
            }
        }
        std::fs::create_dir_all(&out)
            .with_context(|| format!("{}: cannot create the output folder", phong::error::shown_path(&out)))?;
        let files = walk.files.into_iter().map(|(f, _)| f).zip(names).collect();
        Ok(Plan::Batch(Batch { files, out, failures: walk.failures, warnings: walk.warnings }))
    }

    /// The job for a single input (the first), written where `-o` says.
    pub fn single_job(&self) -> Result<Job> {
        let input = self.input.first().map_or("teapot", String::as_str);
        self.job_for(input, self.output.clone())
    }

    /// Loads `input` (a mesh or a scene), applies the flags over its settings and checks the
    /// result; the image goes to `output` (or `<name>.png`).
    pub fn job_for(&self, input: &str, output: Option<PathBuf>) -> Result<Job> {
        let is_scene = input.to_ascii_lowercase().ends_with(".toml");
        let (scene, options, name) = if is_scene {
            let path = PathBuf::from(input);
            let (scene, options) = Scene::load_toml_with(&path, &self.load_options())?;
            let stem = path.file_stem().map_or("scene".into(), |s| s.to_string_lossy().into_owned());
            (scene, options, (stem, phong::mesh::Up::Y))
        } else {
            let model = Mesh::load_model_spec(input, &self.load_options())?;
            let (name, up) = (model.parts[0].0.name.clone(), model.up);
            (Scene::from_model(model, Material::default()), RenderOptions::default(), (name, up))
        };
        self.finish(scene, options, name, output)
    }

    /// The job for the mesh file `path` (any name, UTF-8 or not), written to `output`.
    pub fn job_for_file(&self, path: &std::path::Path, output: PathBuf) -> Result<Job> {
        let model = Mesh::load_model(path, &self.load_options())?;
        let (name, up) = (model.parts[0].0.name.clone(), model.up);
        self.finish(Scene::from_model(model, Material::default()), RenderOptions::default(), (name, up), Some(output))
    }

    /// Applies the flags over a loaded scene's settings and checks the result.
    fn finish(
        &self,
        mut scene: Scene,
        mut options: RenderOptions,
        (name, up): (String, phong::mesh::Up),
        output: Option<PathBuf>,
    ) -> Result<Job> {
        if turns_z_up(self.z_up, self.up_axis, up) {
            z_up_to_y_up(&mut scene);
        }
        let named = self.material.as_deref().map(Material::named).transpose()?;
        self.overrides(named).apply(&mut scene, &mut options);
        self.limits.apply(&mut options);
        for object in &scene.objects {
            object.material.validate().context("the material given by the flags")?;
        }
        if let Some(bg) = self.bg.filter(|bg| bg.min_element() < 0.0 || bg.max_element() > 1.0) {
            bail!("--bg: {bg} is not in [0, 1]");
        }
        self.apply_lights(&mut scene);
        if let Some(terms) = self.terms {
            scene = scene.with_terms(terms);
        }
        if let Some(view) = self.view {
            frame_view(&mut scene, view, f64::from(options.width) / f64::from(options.height));
            // The view places the eye and target; the other camera flags still hold.
            let given = self.camera_flags();
            CameraOverrides { up: given.up, near: given.near, far: given.far, ..CameraOverrides::default() }
                .apply(&mut scene.camera);
        }
        options.validate()?;
        scene.validate()?;
        let output = match output {
            Some(p) if p.as_os_str() == "-" => Output::Stdout,
            Some(p) => Output::File(p),
            None => Output::File(PathBuf::from(format!("{name}.png"))),
        };
        if let Output::File(p) = &output {
            if p.is_dir() {
                bail!(
                    "{}: is a directory; give a file name, e.g. {}",
                    phong::error::shown_path(p),
                    phong::error::shown_path(&p.join(format!("{name}.png")))
                );
            }
        }
        let warnings = scene.objects.iter().flat_map(|o| o.mesh.warnings.iter().cloned()).collect();
        Ok(Job { scene, options, output, quiet: self.quiet, warnings })
    }
}
