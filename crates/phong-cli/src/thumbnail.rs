//! `phong thumbnail`: a file manager's square preview of a mesh file.

use crate::args::ThumbnailArgs;
use crate::job;
use crate::output::set_threads;
use crate::render::render_seen;
use anyhow::Result;

/// `phong thumbnail`.
pub fn run(t: &ThumbnailArgs) -> Result<()> {
    set_threads(t.threads)?;
    // A file manager's budgets: a preview is not worth more than this of a desktop.
    let mut load = t.limits.load_options();
    load.max_triangles = load.max_triangles.or(Some(job::THUMBNAIL_MAX_TRIANGLES));
    load.max_file_bytes = load.max_file_bytes.or(Some(job::THUMBNAIL_MAX_FILE_BYTES));
    load.ignore_file_materials = t.material.is_some();
    let model = phong::Mesh::load_model(&t.input, &load)?;
    let up = model.up;
    let fallback = phong::Material::named(t.material.as_deref().unwrap_or("silver"))?;
    let mut scene = phong::Scene::from_model(model, fallback);
    if t.turns_z_up(up) {
        job::z_up_to_y_up(&mut scene);
    }
    // A preview, not the lecture's scene: a three-quarter view, lit from over the
    // viewer's shoulder, on white (file managers show thumbnails on light backgrounds).
    scene.background = glam::Vec3::ONE;
    scene.camera.eye = glam::Vec3::new(1.5, 1.2, 2.3);
    scene.lights = vec![phong::Light::point(glam::Vec3::new(4.0, 8.0, 10.0))];
    let mut options =
        phong::RenderOptions { width: t.size, height: t.size, aa: t.aa, ..phong::RenderOptions::default() };
    options.max_bin_entries = job::THUMBNAIL_MAX_BIN_ENTRIES;
    options.max_fill = job::THUMBNAIL_MAX_FILL;
    t.limits.apply(&mut options);
    let (image, visible) = render_seen(&scene, &options)?;
    if !visible {
        anyhow::bail!(
            "{}: nothing visible: the mesh is degenerate (no triangle with area); no thumbnail written",
            phong::error::shown_path(&t.input)
        );
    }
    image.save_png(&t.output)?;
    Ok(())
}
