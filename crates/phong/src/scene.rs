//! Scenes: objects (a mesh, a transform, a material), a camera, a light and a background,
//! built in code (`scene_file.rs` reads them from TOML).

use crate::camera::Camera;
use crate::color::Rgb;
use crate::error::{Error, Result};
use crate::light::Light;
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
    /// The light.
    pub light: Light,
    /// The colour of pixels no object covers.
    pub background: Rgb,
}

impl Scene {
    /// docs/model.md's default scene for one mesh: fitted to the unit sphere, default camera and
    /// light, black background.
    #[must_use]
    pub fn single(mesh: Mesh, material: Material) -> Self {
        let world_from_object = mesh.unit_sphere_fit();
        Self {
            objects: vec![Object { mesh: Arc::new(mesh), world_from_object, material }],
            camera: Camera::default(),
            light: Light::default(),
            background: Vec3::ZERO,
        }
    }

    /// Checks camera, light, background, meshes, materials and transforms.
    ///
    /// # Errors
    /// The first problem found, naming it.
    pub fn validate(&self) -> Result<()> {
        self.camera.validate()?;
        for (what, v) in
            [("la", self.light.la), ("ld", self.light.ld), ("ls", self.light.ls), ("light", self.light.position)]
        {
            if !v.is_finite() {
                return Err(Error::invalid(what, format!("{v} is not finite")));
            }
        }
        if !(self.background.cmpge(Vec3::ZERO).all() && self.background.cmple(Vec3::ONE).all()) {
            return Err(Error::invalid("background", format!("{} is not in [0, 1]", self.background)));
        }
        for o in &self.objects {
            o.mesh.validate()?;
            o.material.validate().map_err(|e| Error::invalid(&o.mesh.name, e.to_string()))?;
            if !o.world_from_object.is_finite() || o.world_from_object.determinant() == 0.0 {
                return Err(Error::invalid(&o.mesh.name, "its transform is singular or not finite"));
            }
        }
        Ok(())
    }
}
