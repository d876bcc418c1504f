//! The fragment stage: one colour per visible pixel of a tile, from its visibility buffer.
//!
//! Flat shading looks up its triangle's colour; Gouraud interpolates vertex colours; Phong
//! interpolates eye-space position and normal, gathers them for the whole tile, then lights
//! them eight at a time (`illuminate_x8`). Attributes are interpolated perspective-correct,
//! from the source triangle's three vertices even when it was clipped.

use super::illumination::{illuminate, illuminate_x8};
use super::{ShadingModel, SpecularModel};
use crate::color::{to_rgb8, Rgb};
use crate::light::Light;
use crate::raster::{Setups, Visibility, EMPTY, TILE};
use crate::shading::vertex::Transformed;
use glam::Vec3;
use wide::f32x8;

/// What shading a tile needs, shared by every tile of a frame.
pub(crate) struct Shader<'a> {
    pub transformed: &'a Transformed,
    pub setups: &'a Setups,
    pub shading: ShadingModel,
    pub specular: SpecularModel,
    pub light: &'a Light,
    pub background: [u8; 3],
}

/// Per-thread buffers for one tile of Phong shading, structure of arrays, written by index
/// (pushing onto eight vectors per pixel cost a third of the gather).
pub(crate) struct Scratch {
    p: [Vec<f32>; 3],
    n: [Vec<f32>; 3],
    material: Vec<u32>,
    pixel: Vec<u32>,
}

impl Scratch {
    pub(crate) fn new() -> Self {
        let v = || vec![0.0; TILE * TILE];
        Self { p: [v(), v(), v()], n: [v(), v(), v()], material: vec![0; TILE * TILE], pixel: vec![0; TILE * TILE] }
    }
}

#[inline]
fn put(out: &mut [u8], pixel: usize, rgb: [u8; 3]) {
    out[3 * pixel..3 * pixel + 3].copy_from_slice(&rgb);
}

impl Shader<'_> {
    /// Shades the `w x h` tile at `(x0, y0)` into `out` (`w * h` RGB pixels, row-major).
    #[expect(clippy::too_many_arguments, reason = "a tile's position, size and buffers")]
    pub(crate) fn shade_tile(
        &self,
        vis: &Visibility,
        scratch: &mut Scratch,
        x0: i32,
        y0: i32,
        w: usize,
        h: usize,
        out: &mut [u8],
    ) {
        let t = self.transformed;
        let tris = &self.setups.tris;
        let mut gathered = 0;
        for y in 0..h {
            let texels = &vis.texel[y * TILE..y * TILE + w];
            let row = &mut out[3 * y * w..3 * (y + 1) * w];
            for (x, (&texel, rgb)) in texels.iter().zip(row.chunks_exact_mut(3)).enumerate() {
                let id = texel as u32;
                if id == EMPTY {
                    rgb.copy_from_slice(&self.background);
                    continue;
                }
                let s = &tris[id as usize];
                let prim = s.prim as usize;
                if self.shading == ShadingModel::Flat {
                    rgb.copy_from_slice(&t.face_rgb8[prim]);
                    continue;
                }
                let (fx, fy) = ((x0 + x as i32 - s.bounds[0]) as f32, (y0 + y as i32 - s.bounds[1]) as f32);
                let b = self.setups.source_barycentrics(s, fx, fy);
                let [i, j, k] = t.triangles[prim].map(|v| v as usize);
                if self.shading == ShadingModel::Gouraud {
                    let c = t.vertex_color[i] * b.x + t.vertex_color[j] * b.y + t.vertex_color[k] * b.z;
                    rgb.copy_from_slice(&to_rgb8(c));
                    continue;
                }
                let p = t.eye_pos[i] * b.x + t.eye_pos[j] * b.y + t.eye_pos[k] * b.z;
                let n = t.eye_normal[i] * b.x + t.eye_normal[j] * b.y + t.eye_normal[k] * b.z;
                let g = gathered;
                (scratch.p[0][g], scratch.p[1][g], scratch.p[2][g]) = (p.x, p.y, p.z);
                (scratch.n[0][g], scratch.n[1][g], scratch.n[2][g]) = (n.x, n.y, n.z);
                scratch.material[g] = t.material[prim];
                scratch.pixel[g] = (y * w + x) as u32;
                gathered += 1;
            }
        }
        if gathered > 0 {
            self.light_gathered(scratch, gathered, out);
        }
    }

    /// Lights the gathered Phong pixels, eight at a time where the eight share a material.
    fn light_gathered(&self, s: &Scratch, count: usize, out: &mut [u8]) {
        let materials = &self.transformed.materials;
        let mut start = 0;
        while start < count {
            let end = (start + 8).min(count);
            let m = s.material[start];
            if end - start == 8 && s.material[start..end].iter().all(|&x| x == m) {
                let lane = |v: &[f32]| f32x8::from(<[f32; 8]>::try_from(&v[start..end]).unwrap());
                let p = [lane(&s.p[0]), lane(&s.p[1]), lane(&s.p[2])];
                let n = [lane(&s.n[0]), lane(&s.n[1]), lane(&s.n[2])];
                let c = illuminate_x8(p, n, self.light, &materials[m as usize], self.specular).map(|c| c.to_array());
                for (i, &pixel) in s.pixel[start..end].iter().enumerate() {
                    put(out, pixel as usize, to_rgb8(Vec3::new(c[0][i], c[1][i], c[2][i])));
                }
            } else {
                for i in start..end {
                    let p = Vec3::new(s.p[0][i], s.p[1][i], s.p[2][i]);
                    let n = Vec3::new(s.n[0][i], s.n[1][i], s.n[2][i]);
                    let c: Rgb = illuminate(p, n, self.light, &materials[s.material[i] as usize], self.specular);
                    put(out, s.pixel[i] as usize, to_rgb8(c));
                }
            }
            start = end;
        }
    }
}
