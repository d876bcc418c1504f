//! What the viewer shows, apart from any window: the orbit camera, the light, the lecture's
//! choices, and how keys and the mouse change them. Pure, so it is tested without a display.

use crate::job::Job;
use glam::Vec3;
use phong::MaterialOverrides;
use phong::{RenderOptions, Scene, ShadingModel, SpecularModel, Terms};

/// A key the viewer acts on (translated from the window system's key events).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    Flat,
    Gouraud,
    Phong,
    ToggleSpecular,
    PrevMaterial,
    NextMaterial,
    /// `1` .. `9`: the lecture's first nine materials.
    Material(usize),
    ToggleAmbient,
    ToggleDiffuse,
    ToggleSpecularTerm,
    NextMesh,
    /// `L`: the next light for the right drag to move.
    NextLight,
    Help,
    Overlay,
}

/// The camera as the course page drives it: angles about the target and a distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// About the up axis, degrees (0: looking down -Z, as the default camera).
    pub yaw: f32,
    /// Above the horizontal, degrees, kept within +-89 so the camera never flips over the pole.
    pub pitch: f32,
    /// From the target.
    pub distance: f32,
    /// Vertical field of view, degrees.
    pub fov: f32,
}

pub const PITCH_LIMIT: f32 = 89.0;
pub const FOV_RANGE: (f32, f32) = (5.0, 120.0);
pub const DISTANCE_RANGE: (f32, f32) = (0.2, 100.0);

impl Orbit {
    /// The orbit whose eye is `eye` looking at `target`.
    pub fn from_camera(eye: Vec3, target: Vec3, fov: f32) -> Self {
        let d = eye - target;
        let distance = d.length().max(1e-3);
        let pitch = (d.y / distance).clamp(-1.0, 1.0).asin().to_degrees().clamp(-PITCH_LIMIT, PITCH_LIMIT);
        let yaw = d.x.atan2(d.z).to_degrees();
        Self { yaw, pitch, distance, fov }
    }

    /// The eye position. The default camera (yaw 0, pitch 0, distance 3) is exactly (0, 0, 3).
    pub fn eye(&self, target: Vec3) -> Vec3 {
        let (y, p) = (self.yaw.to_radians(), self.pitch.to_radians());
        target + self.distance * Vec3::new(p.cos() * y.sin(), p.sin(), p.cos() * y.cos())
    }
}

/// One mesh the `M` key cycles through: its scene, as loaded with the flags applied.
pub struct Entry {
    pub name: String,
    /// What `phong render` is given for it (a file path or a built-in name).
    pub spec: String,
    pub job: Job,
}

/// How the viewer starts, and what `R` goes back to.
#[derive(Clone, Copy, Debug)]
pub struct Start {
    /// Index into the library, or `None` for the scene's own materials.
    pub material: Option<usize>,
    /// The terms shown (`--terms`; the entries' lights have all three).
    pub terms: Terms,
    /// `--ka` and the like, laid over any library material the keys pick.
    pub flags: MaterialOverrides,
}

/// Everything the viewer can change.
pub struct ViewState {
    pub entries: Vec<Entry>,
    pub mesh: usize,
    pub orbit: Orbit,
    /// The lights (their positions as the right drag left them), in the scene's spaces.
    pub lights: Vec<phong::Light>,
    /// Which light the right drag moves.
    pub light: usize,
    pub shading: ShadingModel,
    pub specular: SpecularModel,
    /// Index into the library, or `None` for the scene's own materials.
    pub material: Option<usize>,
    pub terms: Terms,
    pub help: bool,
    pub overlay: bool,
    pub start: Start,
}

/// Degrees of orbit per pixel dragged.
const DEGREES_PER_PIXEL: f32 = 0.4;

impl ViewState {
    /// The state showing `entries[0]` with its job's settings, from `start`.
    pub fn new(entries: Vec<Entry>, start: Start) -> Self {
        let job = &entries[0].job;
        let cam = &job.scene.camera;
        Self {
            orbit: Orbit::from_camera(cam.eye, cam.target, cam.fov_y_deg),
            lights: job.scene.lights.clone(),
            light: 0,
            shading: job.options.shading,
            specular: job.options.specular,
            material: start.material,
            terms: start.terms,
            help: false,
            overlay: true,
            mesh: 0,
            entries,
            start,
        }
    }

    pub fn entry(&self) -> &Entry {
        &self.entries[self.mesh]
    }

    /// Back to how the current mesh started (the mesh itself stays).
    pub fn reset(&mut self) {
        let mesh = self.mesh;
        let entries = std::mem::take(&mut self.entries);
        *self = Self::new(entries, self.start);
        self.mesh = mesh;
        let cam = &self.entry().job.scene.camera;
        self.orbit = Orbit::from_camera(cam.eye, cam.target, cam.fov_y_deg);
    }

    /// Applies a key (`R`, reset, is [`ViewState::reset`]); returns whether the picture changes.
    pub fn key(&mut self, key: Key) -> bool {
        let library = phong::material::LIBRARY.len();
        match key {
            Key::Flat => self.shading = ShadingModel::Flat,
            Key::Gouraud => self.shading = ShadingModel::Gouraud,
            Key::Phong => self.shading = ShadingModel::Phong,
            Key::ToggleSpecular => {
                self.specular = match self.specular {
                    SpecularModel::Phong => SpecularModel::Blinn,
                    SpecularModel::Blinn => SpecularModel::Phong,
                }
            }
            Key::NextMaterial => self.material = Some(self.material.map_or(0, |m| (m + 1) % library)),
            Key::PrevMaterial => {
                self.material = Some(self.material.map_or(library - 1, |m| (m + library - 1) % library))
            }
            Key::Material(i) => self.material = Some(i.min(library - 1)),
            Key::ToggleAmbient => self.terms.ambient ^= true,
            Key::ToggleDiffuse => self.terms.diffuse ^= true,
            Key::ToggleSpecularTerm => self.terms.specular ^= true,
            Key::NextMesh => {
                self.mesh = (self.mesh + 1) % self.entries.len();
                let cam = &self.entry().job.scene.camera;
                self.orbit.distance = (cam.eye - cam.target).length();
            }
            Key::NextLight => {
                if self.lights.is_empty() {
                    return false;
                }
                self.light = (self.light + 1) % self.lights.len();
            }
            Key::Help => self.help ^= true,
            Key::Overlay => self.overlay ^= true,
        }
        true
    }

    /// A left drag of `dx, dy` pixels: orbit (right moves the camera left around the object,
    /// as the course page; the pitch is clamped so the camera never flips).
    pub fn drag(&mut self, dx: f32, dy: f32) {
        self.orbit.yaw -= dx * DEGREES_PER_PIXEL;
        self.orbit.pitch = (self.orbit.pitch + dy * DEGREES_PER_PIXEL).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// A right drag: the chosen light moves in the view's plane, a window width = 20 units
    /// (a directional light's direction the same way).
    pub fn drag_light(&mut self, dx: f32, dy: f32, window_width: f32) {
        let scale = 20.0 / window_width.max(1.0);
        if let Some(l) = self.lights.get_mut(self.light) {
            *l = l.with_vector(l.vector() + Vec3::new(dx * scale, -dy * scale, 0.0));
        }
    }

    /// The light the right drag moves, for the status line ("light 2 of 3"), if there are
    /// several.
    pub fn light_name(&self) -> Option<String> {
        (self.lights.len() > 1).then(|| format!("light {} of {}", self.light + 1, self.lights.len()))
    }

    /// Wheel `steps` (positive: towards the object); with shift, the field of view instead.
    pub fn wheel(&mut self, steps: f32, shift: bool) {
        if shift {
            self.orbit.fov = (self.orbit.fov - 2.0 * steps).clamp(FOV_RANGE.0, FOV_RANGE.1);
        } else {
            self.orbit.distance = (self.orbit.distance * 0.9_f32.powf(steps)).clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
        }
    }

    /// The scene and options to render at `width x height`.
    pub fn frame(&self, width: u32, height: u32) -> (Scene, RenderOptions) {
        let job = &self.entry().job;
        let mut scene = job.scene.clone();
        let cam = &mut scene.camera;
        cam.eye = self.orbit.eye(cam.target);
        cam.fov_y_deg = self.orbit.fov;
        scene.lights.clone_from(&self.lights);
        scene = scene.with_terms(self.terms);
        if let Some(m) = self.material {
            let material = self.start.flags.apply(phong::material::LIBRARY[m].material);
            for o in &mut scene.objects {
                o.material = material;
            }
        }
        let options = RenderOptions { width, height, shading: self.shading, specular: self.specular, ..job.options };
        (scene, options)
    }

    /// The material's name, or "scene" for the file's own.
    pub fn material_name(&self) -> &'static str {
        self.material.map_or("scene", |m| phong::material::LIBRARY[m].name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use phong::Material;

    fn state() -> ViewState {
        let args = <crate::args::RenderArgs as clap::FromArgMatches>::from_arg_matches(
            &<crate::args::RenderArgs as clap::Args>::augment_args(clap::Command::new("t")).get_matches_from(["t"]),
        )
        .unwrap();
        let job = args.job_for("cube", Some("-".into())).unwrap();
        let start = Start { material: None, terms: Terms::ALL, flags: MaterialOverrides::default() };
        ViewState::new(vec![Entry { name: "cube".into(), spec: "cube".into(), job }], start)
    }

    #[test]
    fn the_default_orbit_is_the_default_camera_exactly() {
        let s = state();
        assert_eq!(s.orbit.eye(Vec3::ZERO), Vec3::new(0.0, 0.0, 3.0));
        let (scene, options) = s.frame(64, 48);
        assert_eq!(scene.camera, phong::Camera::default());
        assert_eq!((options.width, options.height, options.shading), (64, 48, ShadingModel::Phong));
    }

    #[test]
    fn orbit_round_trips_and_never_flips() {
        let o = Orbit::from_camera(Vec3::new(1.0, 2.0, 2.0), Vec3::ZERO, 45.0);
        assert!((o.eye(Vec3::ZERO) - Vec3::new(1.0, 2.0, 2.0)).length() < 1e-5);
        let mut s = state();
        s.drag(0.0, 10_000.0);
        assert_eq!(s.orbit.pitch, PITCH_LIMIT);
        s.drag(0.0, -100_000.0);
        assert_eq!(s.orbit.pitch, -PITCH_LIMIT);
        // A quarter turn to the right by dragging 90 / 0.4 = 225 pixels left.
        let mut s = state();
        s.drag(-225.0, 0.0);
        assert!((s.orbit.eye(Vec3::ZERO) - Vec3::new(3.0, 0.0, 0.0)).length() < 1e-5);
    }

    #[test]
    fn wheel_zooms_and_shift_wheel_changes_the_field_of_view() {
        let mut s = state();
        s.wheel(1.0, false);
        assert!((s.orbit.distance - 2.7).abs() < 1e-6);
        s.wheel(2.0, true);
        assert_eq!(s.orbit.fov, 41.0);
        s.wheel(-1000.0, true);
        assert_eq!(s.orbit.fov, FOV_RANGE.1);
        s.wheel(1000.0, false);
        assert_eq!(s.orbit.distance, DISTANCE_RANGE.0);
    }

    #[test]
    fn keys_change_the_lectures_choices() {
        let mut s = state();
        s.key(Key::Flat);
        assert_eq!(s.shading, ShadingModel::Flat);
        s.key(Key::ToggleSpecular);
        assert_eq!(s.specular, SpecularModel::Blinn);
        s.key(Key::NextMaterial);
        assert_eq!(s.material_name(), "emerald");
        s.key(Key::PrevMaterial);
        s.key(Key::PrevMaterial);
        assert_eq!(s.material, Some(phong::material::LIBRARY.len() - 2));
        s.key(Key::Material(8));
        assert_eq!(s.material_name(), "gold");
        s.key(Key::ToggleAmbient);
        let (scene, _) = s.frame(8, 8);
        assert_eq!(scene.lights[0].la, Vec3::ZERO);
        assert_eq!(scene.objects[0].material, Material::named("gold").unwrap());
        s.drag_light(100.0, 0.0, 200.0);
        assert_eq!(s.lights[0].vector(), Vec3::new(20.0, 10.0, 0.0));
        // With two lights, L picks the second for the drag, and then the first again.
        s.lights.push(phong::Light::directional(Vec3::Z));
        assert_eq!(s.light_name().as_deref(), Some("light 1 of 2"));
        s.key(Key::NextLight);
        s.drag_light(0.0, -10.0, 200.0);
        assert_eq!(
            (s.lights[0].vector(), s.lights[1].vector()),
            (Vec3::new(20.0, 10.0, 0.0), Vec3::new(0.0, 1.0, 1.0))
        );
        s.key(Key::NextLight);
        assert_eq!(s.light, 0);
        s.reset();
        assert_eq!((s.shading, s.material, s.terms), (ShadingModel::Phong, None, Terms::ALL));
    }
}
