//! The fragment stage: one colour per visible pixel, from the visibility buffer. The
//! attributes of the source triangle are interpolated perspective-correct: the screen-space
//! weights are divided by each vertex's `w` and renormalised, then mapped through the clipped
//! triangle's barycentrics back to the source triangle's three vertices.

use super::{illuminate, ShadingModel, SpecularModel};
use crate::color::Rgb;
use crate::light::Light;
use crate::raster::Setup;
use crate::shading::vertex::Transformed;
use glam::Vec3;

/// The perspective-correct barycentrics in the source triangle, from screen weights `l`.
#[inline]
pub(crate) fn source_barycentrics(s: &Setup, l: [f32; 3]) -> Vec3 {
    let q = Vec3::new(l[0] * s.inv_w[0], l[1] * s.inv_w[1], l[2] * s.inv_w[2]);
    let q = q / q.element_sum();
    s.bary[0] * q.x + s.bary[1] * q.y + s.bary[2] * q.z
}

/// The colour of a pixel whose visible triangle is `s`, with screen weights `l`.
#[inline]
pub(crate) fn shade_pixel(
    t: &Transformed,
    s: &Setup,
    l: [f32; 3],
    shading: ShadingModel,
    specular: SpecularModel,
    light: &Light,
) -> Rgb {
    let prim = s.prim as usize;
    match shading {
        ShadingModel::Flat => t.face_color[prim],
        ShadingModel::Gouraud => {
            let b = source_barycentrics(s, l);
            let [i, j, k] = t.triangles[prim].map(|v| v as usize);
            t.vertex_color[i] * b.x + t.vertex_color[j] * b.y + t.vertex_color[k] * b.z
        }
        ShadingModel::Phong => {
            let b = source_barycentrics(s, l);
            let [i, j, k] = t.triangles[prim].map(|v| v as usize);
            let p = t.eye_pos[i] * b.x + t.eye_pos[j] * b.y + t.eye_pos[k] * b.z;
            let n = t.eye_normal[i] * b.x + t.eye_normal[j] * b.y + t.eye_normal[k] * b.z;
            let material = &t.materials[t.material[prim] as usize];
            illuminate(p, n, light, material, specular)
        }
    }
}
