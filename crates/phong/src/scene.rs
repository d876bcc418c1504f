//! Scenes: objects (a mesh, a transform, a material), a camera, lights and a background,
//! built in code (`scene_file.rs` reads them from TOML).

use crate::camera::Camera;
use crate::color::Rgb;
use crate::error::{Error, Result};
use crate::light::{Light, Terms, Viewer, MAX_LIGHTS};
use crate::material::Material;
use crate::mesh::Mesh;
use glam::{DMat4, Vec3};
use std::sync::Arc;

/// A mesh placed in the world with a material.
#[derive(Clone, Debug)]
pub struct Object {
    /// The mesh (shared, so many objects can use one).
    pub mesh: Arc<Mesh>,
    /// Object to world transform.
    pub world_from_object: DMat4,
    /// Its material.
    pub material: Material,
}

/// Everything an image shows.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The objects, drawn in order.
    pub objects: Vec<Object>,
    /// The camera.
    pub camera: Camera,
    /// The lights (the lecture's one by default; none leaves emission and global ambient).
    pub lights: Vec<Light>,
    /// The global ambient `Ga`: every material gets `Ka Ga` besides its lights (0 by default).
    pub global_ambient: Rgb,
    /// Where the viewer stands for highlights: at the camera (default) or at infinity.
    pub viewer: Viewer,
    /// Two-sided lighting: back faces (clockwise in NDC) are lit with their normals
    /// reversed. Off by default, as in the lecture.
    pub two_sided: bool,
    /// The colour of pixels no object covers.
    pub background: Rgb,
}

impl Scene {
    /// `objects` (placed as they are) under docs/model.md's camera and light, on black.
    #[must_use]
    pub fn new(objects: Vec<Object>) -> Self {
        Self {
            objects,
            camera: Camera::default(),
            lights: vec![Light::default()],
            global_ambient: Vec3::ZERO,
            viewer: Viewer::Local,
            two_sided: false,
            background: Vec3::ZERO,
        }
    }

    /// docs/model.md's default scene for a mesh file's parts, all fitted together into the
    /// unit sphere: each part in its own material from the file, or `fallback`.
    #[must_use]
    pub fn from_model(model: crate::mesh::Model, fallback: Material) -> Self {
        let fit = model.fit;
        Self::new(
            model
                .parts
                .into_iter()
                .map(|(mesh, m)| Object {
                    mesh: Arc::new(mesh),
                    world_from_object: fit,
                    material: m.unwrap_or(fallback),
                })
                .collect(),
        )
    }

    /// docs/model.md's default scene for one mesh: fitted to the unit sphere, default camera and
    /// light, black background.
    #[must_use]
    pub fn single(mesh: Mesh, material: Material) -> Self {
        let world_from_object = mesh.unit_sphere_fit();
        Self::new(vec![Object { mesh: Arc::new(mesh), world_from_object, material }])
    }

    /// The same scene showing only some of the lecture's three terms (each light's
    /// [`Light::with_terms`]; the global ambient goes with the ambient term).
    #[must_use]
    pub fn with_terms(mut self, terms: Terms) -> Self {
        for l in &mut self.lights {
            *l = l.with_terms(terms);
        }
        if !terms.ambient {
            self.global_ambient = Vec3::ZERO;
        }
        self
    }

    /// Checks camera, lights, background, materials and transforms (each mesh was checked
    /// when it was made).
    ///
    /// # Errors
    /// The first problem found, naming it.
    pub fn validate(&self) -> Result<()> {
        self.camera.validate()?;
        if self.lights.len() > MAX_LIGHTS {
            return Err(Error::invalid(
                "lights",
                format!("{} lights; a scene takes at most {MAX_LIGHTS}", self.lights.len()),
            ));
        }
        for (i, l) in self.lights.iter().enumerate() {
            l.validate(&format!("light {}", i + 1))?;
        }
        let ga = self.global_ambient;
        if !ga.is_finite() || ga.min_element() < 0.0 {
            return Err(Error::invalid("global ambient", format!("{ga} is not finite and at least 0")));
        }
        if !(self.background.cmpge(Vec3::ZERO).all() && self.background.cmple(Vec3::ONE).all()) {
            return Err(Error::invalid("background", format!("{} is not in [0, 1]", self.background)));
        }
        for o in &self.objects {
            // A mesh was checked when it was made (see `Mesh`): a frame need not read its
            // vertices again. Debug builds, the tests', still do, to catch a maker that forgot.
            debug_assert!(o.mesh.validate().is_ok(), "{}: {:?}", o.mesh.name, o.mesh.validate());
            o.material.validate().map_err(|e| Error::invalid(&o.mesh.name, e.to_string()))?;
            if !o.world_from_object.is_finite() || o.world_from_object.determinant() == 0.0 {
                return Err(Error::invalid(&o.mesh.name, "its transform is singular or not finite"));
            }
        }
        Ok(())
    }
}
