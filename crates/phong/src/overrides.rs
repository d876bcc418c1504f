//! Settings laid over a scene and its options: one type for every source that changes some of
//! them — a scene file's keys over the defaults, the command line's flags over a file, a
//! contact sheet's cells, the viewer's material keys. A field left `None` leaves its setting
//! as it was.

use crate::camera::Camera;
use crate::color::{Encoding, Rgb};
use crate::light::Viewer;
use crate::material::Material;
use crate::options::RenderOptions;
use crate::raster::Cull;
use crate::scene::Scene;
use crate::shading::{ShadingModel, SpecularModel};

/// Fields of a material, each replacing the material's own where given.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MaterialOverrides {
    /// `Ka`.
    pub ka: Option<Rgb>,
    /// `Kd`.
    pub kd: Option<Rgb>,
    /// `Ks`.
    pub ks: Option<Rgb>,
    /// The exponent `s`.
    pub shininess: Option<f32>,
    /// `Ke`.
    pub ke: Option<Rgb>,
}

impl MaterialOverrides {
    /// `m` with the fields given over it.
    #[must_use]
    pub fn apply(&self, m: Material) -> Material {
        Material {
            ka: self.ka.unwrap_or(m.ka),
            kd: self.kd.unwrap_or(m.kd),
            ks: self.ks.unwrap_or(m.ks),
            shininess: self.shininess.unwrap_or(m.shininess),
            ke: self.ke.unwrap_or(m.ke),
        }
    }
}

/// Fields of the camera, each replacing the camera's own where given (a scene file's
/// `[camera]` table, with its key names).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(deny_unknown_fields))]
pub struct CameraOverrides {
    /// The eye, in world space.
    pub eye: Option<glam::Vec3>,
    /// The point looked at.
    pub target: Option<glam::Vec3>,
    /// The up direction.
    pub up: Option<glam::Vec3>,
    /// The vertical field of view, degrees.
    pub fov: Option<f32>,
    /// The near plane's distance.
    pub near: Option<f32>,
    /// The far plane's distance.
    pub far: Option<f32>,
}

impl CameraOverrides {
    /// Lays the fields given over `camera`.
    pub fn apply(&self, camera: &mut Camera) {
        camera.eye = self.eye.unwrap_or(camera.eye);
        camera.target = self.target.unwrap_or(camera.target);
        camera.up = self.up.unwrap_or(camera.up);
        camera.fov_y_deg = self.fov.unwrap_or(camera.fov_y_deg);
        camera.near = self.near.unwrap_or(camera.near);
        camera.far = self.far.unwrap_or(camera.far);
    }
}

/// Settings of a scene and of its [`RenderOptions`], each replacing the one it names where
/// given. The lights and the objects themselves are not here: a source that gives lights
/// gives all of them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Width and height.
    pub size: Option<(u32, u32)>,
    /// The shading model.
    pub shading: Option<ShadingModel>,
    /// The specular term.
    pub specular: Option<SpecularModel>,
    /// Which faces to skip.
    pub cull: Option<Cull>,
    /// Anti-aliasing's samples per pixel.
    pub aa: Option<u32>,
    /// How colours become 8 bits.
    pub encoding: Option<Encoding>,
    /// A material for every object, in place of its own (before [`Overrides::material_fields`]).
    pub material: Option<Material>,
    /// Material fields laid over every object's material.
    pub material_fields: MaterialOverrides,
    /// The camera's fields.
    pub camera: CameraOverrides,
    /// The global ambient `Ga`.
    pub global_ambient: Option<Rgb>,
    /// Where the viewer stands for highlights.
    pub viewer: Option<Viewer>,
    /// Two-sided lighting.
    pub two_sided: Option<bool>,
    /// The colour where no object is.
    pub background: Option<Rgb>,
}

impl Overrides {
    /// Lays the settings given over `scene` and `options`. (Nothing is checked here: a
    /// frame checks what it is given, and a caller that wants to know sooner can call
    /// [`Scene::validate`] and [`RenderOptions::validate`].)
    pub fn apply(&self, scene: &mut Scene, options: &mut RenderOptions) {
        if let Some((w, h)) = self.size {
            (options.width, options.height) = (w, h);
        }
        options.shading = self.shading.unwrap_or(options.shading);
        options.specular = self.specular.unwrap_or(options.specular);
        options.cull = self.cull.unwrap_or(options.cull);
        options.aa = self.aa.unwrap_or(options.aa);
        options.encoding = self.encoding.unwrap_or(options.encoding);
        for object in &mut scene.objects {
            object.material = self.material_fields.apply(self.material.unwrap_or(object.material));
        }
        self.camera.apply(&mut scene.camera);
        scene.global_ambient = self.global_ambient.unwrap_or(scene.global_ambient);
        scene.viewer = self.viewer.unwrap_or(scene.viewer);
        scene.two_sided = self.two_sided.unwrap_or(scene.two_sided);
        scene.background = self.background.unwrap_or(scene.background);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;
    use glam::Vec3;

    /// Each field given replaces its setting and nothing else; none given changes nothing.
    #[test]
    fn each_override_replaces_its_setting_and_only_it() {
        let base = Scene::single(Mesh::load("cube").unwrap(), Material::named("ruby").unwrap());
        let (mut scene, mut options) = (base.clone(), RenderOptions::default());
        Overrides::default().apply(&mut scene, &mut options);
        assert_eq!(format!("{scene:?}"), format!("{base:?}"));
        assert_eq!(options, RenderOptions::default());

        let o = Overrides {
            size: Some((30, 20)),
            shading: Some(ShadingModel::Flat),
            aa: Some(4),
            material_fields: MaterialOverrides { ks: Some(Vec3::ZERO), ..MaterialOverrides::default() },
            camera: CameraOverrides { eye: Some(Vec3::new(1.0, 2.0, 3.0)), ..CameraOverrides::default() },
            two_sided: Some(true),
            ..Overrides::default()
        };
        o.apply(&mut scene, &mut options);
        let want =
            RenderOptions { width: 30, height: 20, shading: ShadingModel::Flat, aa: 4, ..RenderOptions::default() };
        assert_eq!(options, want);
        let ruby = Material::named("ruby").unwrap();
        assert_eq!(scene.objects[0].material, Material { ks: Vec3::ZERO, ..ruby });
        assert_eq!(scene.camera, Camera { eye: Vec3::new(1.0, 2.0, 3.0), ..base.camera });
        assert!(scene.two_sided && scene.background == base.background && scene.viewer == base.viewer);
        // A material replaces the object's own before the fields go over it.
        let gold = Material::named("oro").unwrap();
        let o = Overrides {
            material: Some(gold),
            material_fields: MaterialOverrides { shininess: Some(7.0), ..MaterialOverrides::default() },
            ..Overrides::default()
        };
        o.apply(&mut scene, &mut options);
        assert_eq!(scene.objects[0].material, Material { shininess: 7.0, ..gold });
    }
}
