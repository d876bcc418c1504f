//! The vertex stage: objects to eye and clip space, and the lighting that happens before
//! rasterisation. What it hands on is all that tells the three shading models apart:
//! flat gets one colour per triangle (lit at its centroid), Gouraud one colour per vertex,
//! Phong the eye-space position and normal per vertex, to be interpolated and lit per pixel.

use super::faces::{flat_point, light_group, FaceColors, UNLIT};
use super::illumination::{illuminate, illuminate_tinted_x8, illuminate_x8, Illumination, Lit, Vec3x8};
use super::ShadingModel;
use crate::color::Rgb;
use crate::frame::Frame;
use crate::material::Material;
use crate::mesh::Mesh;
use glam::{DMat3, DMat4, Mat3, Mat4, Vec3, Vec4};
use rayon::prelude::*;
use wide::f32x8;

/// One object as the vertex stage sees it.
pub(crate) struct DrawObject<'a> {
    pub mesh: &'a Mesh,
    pub view_from_object: DMat4,
    pub material: Material,
}

/// Every vertex and triangle of the scene, transformed and (for flat and Gouraud) lit: the
/// vertex stage's output.
#[derive(Default)]
pub(crate) struct Transformed {
    /// Clip-space position per vertex.
    pub clip: Vec<Vec4>,
    /// What the fragment stage interpolates or looks up, by shading model.
    pub varyings: Varyings,
    /// With more than one object, their triangles, indexing the per-vertex arrays (see
    /// [`Transformed::triangles`]).
    triangles: Vec<[u32; 3]>,
    /// Per object, its view and normal matrices in f32, for faces lit later
    /// ([`light_late`](super::faces::light_late)).
    views: Vec<(Mat4, Mat3)>,
    /// Per object, the index of its first triangle in `triangles`.
    pub first_triangle: Vec<u32>,
    /// The objects' materials under the light.
    pub lit: Vec<Lit>,
}

/// The normal matrix: the inverse transpose of the upper 3x3 of `view_from_object`, in f64
/// then rounded (it stays right under non-uniform scale, where the 3x3 itself would not).
#[must_use]
pub fn normal_matrix(view_from_object: &DMat4) -> Mat3 {
    DMat3::from_mat4(*view_from_object).inverse().transpose().as_mat3()
}

/// What the vertex stage hands the fragment stage: the one thing that tells the three
/// shading models apart (docs/model.md, "Shading models"). The vertex stage chooses it from
/// the frame's shading model; every stage after it follows the variant it finds.
pub(crate) enum Varyings {
    /// A colour per triangle, lit at its centroid.
    Flat(FaceColors),
    /// A colour per vertex, interpolated per pixel.
    Gouraud(VertexColors),
    /// Eye-space position and normal per vertex, interpolated and lit per pixel.
    Phong(EyeSpace),
}

impl Default for Varyings {
    fn default() -> Self {
        Self::Phong(EyeSpace::default())
    }
}

/// Gouraud shading's colours, per vertex of the frame.
#[derive(Default)]
pub(crate) struct VertexColors {
    /// Each vertex's lit colour.
    pub color: Vec<Rgb>,
    /// With two-sided lighting, each vertex's colour lit with its normal reversed, for the
    /// triangles that show their backs.
    pub back: Vec<Rgb>,
    /// For textured objects, `color` and `back` hold only the tintable part (emission and
    /// global ambient aside: `Ka Ga` and each light's ambient and diffuse) and these the
    /// rest, `Ke` and the highlights, so that each pixel forms `texel x tintable + rest`
    /// (docs/model.md, "Textures"). Filled through the last textured object's vertices
    /// (zeros for untextured ones before it, which never read it).
    pub rest: Vec<Rgb>,
    pub back_rest: Vec<Rgb>,
}

/// Phong shading's eye-space vertices.
#[derive(Default)]
pub(crate) struct EyeSpace {
    pub position: Vec<Vec3>,
    /// `normal_matrix * n`, not renormalised.
    pub normal: Vec<Vec3>,
}

impl Varyings {
    /// Emptied for a frame of `shading`, keeping the vectors' memory when the last frame's
    /// model was the same (fresh pages cost a fifth of a 1M-triangle frame in page faults).
    fn start(&mut self, shading: ShadingModel) {
        match (shading, &mut *self) {
            (ShadingModel::Flat, Self::Flat(f)) => {
                f.color.clear();
                f.back.clear();
            }
            (ShadingModel::Gouraud, Self::Gouraud(g)) => {
                for v in [&mut g.color, &mut g.back, &mut g.rest, &mut g.back_rest] {
                    v.clear();
                }
            }
            (ShadingModel::Phong, Self::Phong(e)) => {
                e.position.clear();
                e.normal.clear();
            }
            (ShadingModel::Flat, _) => *self = Self::Flat(FaceColors::default()),
            (ShadingModel::Gouraud, _) => *self = Self::Gouraud(VertexColors::default()),
            (ShadingModel::Phong, _) => *self = Self::Phong(EyeSpace::default()),
        }
    }
}

impl VertexColors {
    /// The vertex colours a triangle's pixels take (`rest`: the textured objects' other
    /// part): with two-sided lighting, those lit reversed where it shows its back.
    #[inline]
    pub(crate) fn of_side(&self, back: bool, rest: bool) -> &[Rgb] {
        match (back, rest) {
            (false, false) => &self.color,
            (true, false) => &self.back,
            (false, true) => &self.rest,
            (true, true) => &self.back_rest,
        }
    }
}

impl Transformed {
    /// The frame's triangles, indexing the per-vertex arrays: one object's own (copying the
    /// 100k torus's took 0.1 to 0.2 ms a frame), or the objects' one after the other.
    pub(crate) fn triangles<'s>(&'s self, objects: &'s [DrawObject<'_>]) -> &'s [[u32; 3]] {
        match objects {
            [one] => &one.mesh.triangles,
            _ => &self.triangles,
        }
    }

    /// Flat shading's eye-space point and normal of triangle `prim` (of the frame), before
    /// any reversal: what [`flat_points_x8`](super::faces::flat_points_x8) lights.
    pub(crate) fn flat_point_of(&self, objects: &[DrawObject<'_>], prim: u32) -> (Vec3, Vec3) {
        let o = self.object_of(prim);
        let (view, nm) = &self.views[o];
        let mesh = objects[o].mesh;
        flat_point(mesh, &mesh.triangles[(prim - self.first_triangle[o]) as usize], view, nm)
    }

    /// Object `o`'s view and normal matrices, as the vertex stage used them.
    pub(crate) fn view_of(&self, o: usize) -> (Mat4, Mat3) {
        self.views[o]
    }

    /// The object (the index into `lit`) that triangle `prim` belongs to.
    #[inline]
    pub(crate) fn object_of(&self, prim: u32) -> usize {
        self.first_triangle.partition_point(|&first| first <= prim) - 1
    }

    /// Fills these buffers with the frame's vertices and triangles (keeping their memory
    /// from frame to frame: fresh pages cost a fifth of a 1M-triangle frame in page faults).
    /// `eager` says which faces flat shading lights here ([`Eager`]).
    pub(crate) fn fill(&mut self, frame: &Frame<'_>, eager: Eager) {
        let Frame { objects, clip_from_view, lighting, .. } = frame;
        let out = self;
        // The one place the shading model is read: the stages after follow the varyings.
        out.varyings.start(frame.shading);
        out.clip.clear();
        out.triangles.clear();
        out.views.clear();
        out.first_triangle.clear();
        out.lit.clear();
        let mut first = 0;
        for object in objects {
            let mesh = object.mesh;
            let view = object.view_from_object.as_mat4(); // the references' MV uniform
            let proj = clip_from_view.as_mat4(); // and P
            let nm = normal_matrix(&object.view_from_object);
            let m = &object.material;
            let base = out.clip.len() as u32;

            // One pass per object over its vertices, `proj * (view * p)` in the references'
            // order. Extended straight into the vectors, which keep their memory: the vertex
            // stage moves little else (four passes, with the eye-space positions stored
            // between them, moved 112 bytes per vertex, now 64 for Phong and 28 for flat).
            let vertices = mesh.positions.par_iter().zip(&mesh.normals);
            let eye_space = |(p, n): (&Vec3, &Vec3)| {
                let e = view * p.extend(1.0);
                (proj * e, (e.truncate(), nm * *n))
            };
            // Tinted lanes (vertex colours, textures) get their own highlight cutoffs.
            let lit = if mesh.tinted_per_pixel() { Lit::new(lighting, m).for_tints() } else { Lit::new(lighting, m) };
            let two_sided = lighting.two_sided;
            match &mut out.varyings {
                Varyings::Phong(e) => {
                    let (c0, n) = (out.clip.len(), mesh.positions.len());
                    out.clip.resize(c0 + n, Vec4::ZERO);
                    e.position.resize(c0 + n, Vec3::ZERO);
                    e.normal.resize(c0 + n, Vec3::ZERO);
                    let outputs = out.clip[c0..].par_iter_mut().zip(&mut e.position[c0..]).zip(&mut e.normal[c0..]);
                    outputs.zip(vertices).for_each(|(((c, p), q), v)| (*c, (*p, *q)) = eye_space(v));
                }
                Varyings::Gouraud(g) if mesh.textured() => {
                    // The tintable part, then the rest (into a scratch clip: the positions
                    // are those of the first pass).
                    let zero = Vec3::ZERO;
                    let tintable = Material { ks: zero, ke: zero, ..*m };
                    let rest = Material { ka: zero, kd: zero, ..*m };
                    let lit_t = Lit::new(lighting, &tintable);
                    let back = two_sided.then_some(&mut g.back);
                    light_vertices(mesh, eye_space, (lighting, &tintable, &lit_t), (&mut out.clip, &mut g.color), back);
                    let lit_r = Lit::new(lighting, &rest);
                    let at = base as usize;
                    g.rest.resize(at, zero);
                    let back = two_sided.then(|| {
                        g.back_rest.resize(at, zero);
                        &mut g.back_rest
                    });
                    let mut scratch = Vec::new();
                    light_vertices(mesh, eye_space, (lighting, &rest, &lit_r), (&mut scratch, &mut g.rest), back);
                }
                Varyings::Gouraud(g) => {
                    let back = two_sided.then_some(&mut g.back);
                    light_vertices(mesh, eye_space, (lighting, m, &lit), (&mut out.clip, &mut g.color), back);
                }
                Varyings::Flat(f) => {
                    out.clip.par_extend(mesh.positions.par_iter().map(|p| proj * (view * p.extend(1.0))));
                    let clip = &out.clip[base as usize..];
                    // Two-sided: both colours of every face, the side shown chosen when drawn.
                    let eager = if two_sided { Eager::Every } else { eager };
                    light_faces(mesh, (clip, eager), (&view, &nm, false), (frame, &lit), &mut f.color);
                    if two_sided {
                        light_faces(mesh, (clip, Eager::Every), (&view, &nm, true), (frame, &lit), &mut f.back);
                    }
                }
            }
            out.first_triangle.push(first);
            out.views.push((view, nm));
            first += mesh.triangles.len() as u32;
            if objects.len() > 1 {
                out.triangles.par_extend(mesh.triangles.par_iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
            }
            out.lit.push(lit);
        }
    }
}

/// Gouraud's vertices of `mesh`: each one's clip-space position and lit colour, appended to
/// `clip` and `colors`, from `eye_space` (clip, eye-space point and normal of a position and
/// normal), in one parallel pass that lights groups of eight as they are transformed (a
/// last partial group of a chunk scalar, as before). Transformed into three vectors in one
/// pass and lit from two of them in a second, the 20k sphere's vertex stage took 0.22 ms
/// (2 threads), now 0.165; frames take 0.97 to 0.98 of the time (512x512 sphere and torus,
/// 1080p torus; the 1080p sphere 1.00), with the same images (`scripts/ab-versions.sh`).
fn light_vertices(
    mesh: &Mesh,
    eye_space: impl Fn((&Vec3, &Vec3)) -> (Vec4, (Vec3, Vec3)) + Sync,
    (lighting, m, lit): (&Illumination, &Material, &Lit),
    (clip, colors): (&mut Vec<Vec4>, &mut Vec<Rgb>),
    back: Option<&mut Vec<Rgb>>,
) {
    const CHUNK: usize = 8 * 512;
    let specular = lighting.specular;
    let (c0, k0, n) = (clip.len(), colors.len(), mesh.positions.len());
    clip.resize(c0 + n, Vec4::ZERO);
    colors.resize(k0 + n, Vec3::ZERO);
    // Two-sided lighting: each chunk also lights its vertices with the normals reversed.
    let mut backs: Vec<Option<&mut [Rgb]>> = match back {
        Some(back) => {
            back.resize(k0 + n, Vec3::ZERO);
            back[k0..].chunks_mut(CHUNK).map(Some).collect()
        }
        None => std::iter::repeat_with(|| None).take(n.div_ceil(CHUNK)).collect(),
    };
    let vertices = mesh.positions.par_chunks(CHUNK).zip(mesh.normals.par_chunks(CHUNK)).enumerate();
    let outputs = clip[c0..].par_chunks_mut(CHUNK).zip(colors[k0..].par_chunks_mut(CHUNK)).zip(&mut backs);
    outputs.zip(vertices).for_each(|(((clip, colors), back), (chunk, (positions, normals)))| {
        // The chunk's vertex colours, which tint the material (none: the material itself).
        let chunk_len = positions.len();
        let tints = (!mesh.colors.is_empty()).then(|| &mesh.colors[chunk * CHUNK..chunk * CHUNK + chunk_len]);
        let material_at = |i: usize| tints.map_or(*m, |t| m.tinted(t[i]));
        let (mut clip, mut colors) = (clip.chunks_exact_mut(8), colors.chunks_exact_mut(8));
        let (mut positions, mut normals) = (positions.chunks_exact(8), normals.chunks_exact(8));
        for (g, (((clip, colors), positions), normals)) in
            (&mut clip).zip(&mut colors).zip(&mut positions).zip(&mut normals).enumerate()
        {
            let (mut p, mut q) = ([Vec3::ZERO; 8], [Vec3::ZERO; 8]);
            for k in 0..8 {
                let (c, (e, n)) = eye_space((&positions[k], &normals[k]));
                (clip[k], p[k], q[k]) = (c, e, n);
            }
            let lanes = |v: &[Vec3; 8]| -> Vec3x8 {
                [f32x8::from(v.map(|v| v.x)), f32x8::from(v.map(|v| v.y)), f32x8::from(v.map(|v| v.z))]
            };
            let (p, q) = (lanes(&p), lanes(&q));
            let tint = tints.map(|t| lanes(t[8 * g..8 * g + 8].try_into().expect("eight")));
            let light = |q: Vec3x8| match tint {
                None => illuminate_x8(p, q, lit, specular),
                Some(t) => illuminate_tinted_x8(p, q, t, lit, specular),
            };
            let c = light(q).map(|c| c.to_array());
            for (k, color) in colors.iter_mut().enumerate() {
                *color = Vec3::new(c[0][k], c[1][k], c[2][k]);
            }
            if let Some(back) = back.as_deref_mut() {
                let c = light(q.map(|v| -v)).map(|c| c.to_array());
                for (k, color) in back[8 * g..8 * g + 8].iter_mut().enumerate() {
                    *color = Vec3::new(c[0][k], c[1][k], c[2][k]);
                }
            }
        }
        let start = positions.remainder().len();
        let rest = clip.into_remainder().iter_mut().zip(colors.into_remainder());
        let first = chunk_len - start;
        let (positions, normals) = (positions.remainder(), normals.remainder());
        for (i, ((clip, color), (position, normal))) in rest.zip(positions.iter().zip(normals)).enumerate() {
            let (c, (e, n)) = eye_space((position, normal));
            let m = material_at(first + i);
            (*clip, *color) = (c, illuminate(e, n, lighting, &m));
            if let Some(back) = back.as_deref_mut() {
                let at = back.len() - start + i;
                back[at] = illuminate(e, -n, lighting, &m);
            }
        }
    });
}

/// Which faces flat shading lights in the vertex stage; the others are lit only if the
/// rasteriser draws some pixel of them ([`light_late`](super::faces::light_late)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Eager {
    /// Every face: front faces are culled, and what shows faces away.
    Every,
    /// All but those surely clockwise in NDC: the frame leads with counter-clockwise faces.
    CounterClockwise,
    /// All but those surely counter-clockwise: the frame leads with clockwise faces (a mesh
    /// wound inside out, or seen from inside; see `Renderer`).
    Clockwise,
}

/// Flat shading's colour per triangle of `mesh` (whose vertices' clip-space positions are
/// `clip`), packed, appended to `into`: [`flat_point`] and the illumination eight triangles
/// at a time, in parallel, straight from the triangles (as [`light_vertices`]). Only the
/// faces that may show are lit here, as `eager` says: a face surely of the other side is
/// [`UNLIT`], and lit only if the rasteriser draws some pixel of it
/// ([`light_late`](super::faces::light_late)). On a closed mesh that is never, and half of a mesh's faces
/// or more face away (the 100k torus at 512x512: 52k of 95k). A face's colour is the same
/// whichever group of eight it is lit in, so it does not depend on the guess: a face guessed
/// wrongly is only lit later.
/// (Collecting points and normals into two arrays first, lighting
/// them, then encoding them in a pass of its own took 9.2 ms of the 100k torus's frame at
/// 512x512 on one thread; 6.5 ms once the points came straight from the triangles.)
fn light_faces(
    mesh: &Mesh,
    (clip, eager): (&[Vec4], Eager),
    place: (&Mat4, &Mat3, bool),
    lighting: (&Frame<'_>, &Lit),
    into: &mut Vec<u32>,
) {
    const CHUNK: usize = 8 * 512;
    let start = into.len();
    // Every face starts UNLIT (resizing fills the new entries); the loop lights the others.
    into.resize(start + mesh.triangles.len(), UNLIT);
    into[start..].par_chunks_mut(CHUNK).zip(mesh.triangles.par_chunks(CHUNK)).for_each(|(out, tris)| {
        // Faces to light, gathered eight at a time; `at` says where each goes in `out`.
        let mut group = [[0u32; 3]; 8];
        let mut at = [0usize; 8];
        let mut n = 0;
        for (i, t) in tris.iter().enumerate() {
            let later = match eager {
                Eager::Every => false,
                Eager::CounterClockwise => surely_wound(clip, t, true),
                Eager::Clockwise => surely_wound(clip, t, false),
            };
            if later {
                continue;
            }
            (group[n], at[n]) = (*t, i);
            n += 1;
            if n == 8 {
                light_group(mesh, (&mut group, &at, n), place, lighting, out);
                n = 0;
            }
        }
        if n > 0 {
            light_group(mesh, (&mut group, &at, n), place, lighting, out);
        }
    });
}

/// Whether the triangle `t` is surely clockwise (or with `clockwise` false, surely
/// counter-clockwise) in normalised device coordinates: all three vertices in front of the
/// camera (`w > 0`) and the determinant of the clip-space `(x, y, w)`, which has the sign of
/// the NDC area then, negative (positive). A guess: setup's snapped area decides, and a face
/// guessed wrongly is lit when drawn.
#[inline]
fn surely_wound(clip: &[Vec4], t: &[u32; 3], clockwise: bool) -> bool {
    let (a, b, c) = (clip[t[0] as usize], clip[t[1] as usize], clip[t[2] as usize]);
    let det = a.x * (b.y * c.w - c.y * b.w) - a.y * (b.x * c.w - c.x * b.w) + a.w * (b.x * c.y - c.x * b.y);
    a.w > 0.0 && b.w > 0.0 && c.w > 0.0 && if clockwise { det < 0.0 } else { det > 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// Under a non-uniform scale, transformed tangents must stay perpendicular to the
    /// transformed normal. The normal of the plane x + y = 0 is (1, 1, 0)/sqrt 2; scaling x by
    /// 4 makes the plane 4y + x' = 0 ... by hand: tangent (1, -1, 0) -> (4, -1, 0); the normal
    /// matrix diag(1/4, 1, 1) sends (1, 1, 0) to (1/4, 1, 0), and (4, -1, 0) . (1/4, 1, 0) = 0.
    #[test]
    fn normal_matrix_stays_right_under_non_uniform_scale() {
        let m = DMat4::from_scale(DVec3::new(4.0, 1.0, 1.0));
        let nm = normal_matrix(&m);
        let n = nm * Vec3::new(1.0, 1.0, 0.0);
        assert!((n - Vec3::new(0.25, 1.0, 0.0)).length() < 1e-7, "{n}");
        let tangent = m.transform_vector3(DVec3::new(1.0, -1.0, 0.0)).as_vec3();
        assert_eq!(n.dot(tangent), 0.0);
        // The naive choice, the 3x3 itself, would give (4, 1, 0): not perpendicular.
        assert!((Mat3::from_mat4(m.as_mat4()) * Vec3::new(1.0, 1.0, 0.0)).dot(tangent) > 1.0);
    }

    #[test]
    fn normal_matrix_of_a_rotation_is_the_rotation() {
        let m = DMat4::from_rotation_y(0.7) * DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0));
        let nm = normal_matrix(&m);
        let r = Mat3::from_mat4(m.as_mat4());
        assert!((nm * Vec3::X - r * Vec3::X).length() < 1e-6);
    }
}
