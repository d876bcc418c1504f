//! The vertex stage: objects to eye and clip space, and the lighting that happens before
//! rasterisation. What it hands on is all that tells the three shading models apart:
//! flat gets one colour per triangle (lit at its centroid), Gouraud one colour per vertex,
//! Phong the eye-space position and normal per vertex, to be interpolated and lit per pixel.

use super::illumination::{illuminate, illuminate_tinted_x8, illuminate_x8, Illumination, Lit, Vec3x8};
use super::ShadingModel;
use crate::color::{Encoding, Rgb};
use crate::frame::Frame;
use crate::material::Material;
use crate::mesh::Mesh;
use glam::{DMat3, DMat4, Mat3, Mat4, Vec3, Vec4};
use rayon::prelude::*;
use wide::{f32x8, f64x4, CmpGt, CmpLt};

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
    /// ([`Transformed::light_late`]).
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

/// Flat shading's colours, per triangle of the frame.
#[derive(Default)]
pub(crate) struct FaceColors {
    /// Each face's colour as written to the image, packed `0x00bbggrr`; or [`UNLIT`] for a
    /// face the vertex stage took for a back face (see [`light_faces`]).
    pub color: Vec<u32>,
    /// With two-sided lighting, each face's colour lit with its normal reversed, packed.
    pub back: Vec<u32>,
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

impl FaceColors {
    /// Flat shading's label of triangle `prim`: its colour, packed as in
    /// [`FaceColors::color`], or for an [`UNLIT`] face `LATE | prim`, to be lit by
    /// [`Transformed::light_late`] once its tile is drawn.
    /// With two-sided lighting a face that shows its back (`back`) has its reversed colour.
    #[inline]
    pub(crate) fn label(&self, prim: u32, back: bool) -> u32 {
        if back {
            return self.back[prim as usize];
        }
        let stored = self.color[prim as usize];
        if stored != UNLIT {
            stored
        } else {
            LATE | prim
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
    /// any reversal: what [`flat_points_x8`] lights.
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

    /// Replaces each label `LATE | prim` of `labels` by the colour of face `prim`, lit now by
    /// the same eight-wide kernel, eight faces of one object at a time (the last group's
    /// empty lanes repeat its first face), so the same bits as if the vertex stage had lit
    /// it. `frame` must be what this frame was filled with. (Every visible face of a mesh
    /// wound inside out is lit here. One face per kernel call, its 512x512 flat frames took
    /// 1.09 to 1.18 times as long as now, frames alternating: sphere and torus.)
    pub(crate) fn light_late(&self, frame: &Frame<'_>, labels: &mut [u32]) {
        let objects = &frame.objects;
        let mut group = [[0u32; 3]; 8];
        let mut at = [0usize; 8];
        let (mut n, mut object) = (0, 0);
        let flush = |group: &mut [[u32; 3]; 8], at: &[usize; 8], n: usize, o: usize, labels: &mut [u32]| {
            let (view, nm) = &self.views[o];
            light_group(objects[o].mesh, (group, at, n), (view, nm, false), (frame, &self.lit[o]), labels);
        };
        for i in 0..labels.len() {
            if labels[i] & LATE == 0 {
                continue;
            }
            let prim = labels[i] & !LATE;
            let o = self.object_of(prim);
            if n == 8 || (n > 0 && o != object) {
                flush(&mut group, &at, n, object, labels);
                n = 0;
            }
            object = o;
            (group[n], at[n]) = (objects[o].mesh.triangles[(prim - self.first_triangle[o]) as usize], i);
            n += 1;
        }
        if n > 0 {
            flush(&mut group, &at, n, object, labels);
        }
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
            let lit = Lit::new(lighting, m);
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

/// Where docs/model.md's flat shading lights a triangle: once, at the centroid, with the face
/// normal `normalize(cross(b - a, c - a))` taken to eye space by the normal matrix. (For a
/// transform that keeps orientation this is the eye-space cross product; under a mirror it
/// still points out of the surface.) Centroid and normal in f64, as the references compute
/// them. Returns the eye-space point and normal.
fn flat_point(mesh: &Mesh, t: &[u32; 3], view: &Mat4, nm: &Mat3) -> (Vec3, Vec3) {
    // Indexed one by one: `t.map` with its bounds checks was an out-of-line call per triangle.
    let p = &mesh.positions;
    let (a, b, c) = (p[t[0] as usize].as_dvec3(), p[t[1] as usize].as_dvec3(), p[t[2] as usize].as_dvec3());
    let centroid = ((a + b + c) / 3.0).as_vec3();
    let face = (b - a).cross(c - a).normalize_or_zero().as_vec3();
    (view.transform_point3(centroid), *nm * face)
}

/// A flat face's tint (`mesh` has vertex colours): the mean of its vertices' colours, where
/// it is lit, the centroid. In f64, rounded once, so a face of one colour has that colour.
pub(crate) fn flat_tint(mesh: &Mesh, t: &[u32; 3]) -> Vec3 {
    let c = |k: usize| mesh.colors[t[k] as usize].as_dvec3();
    ((c(0) + c(1) + c(2)) / 3.0).as_vec3()
}

/// [`flat_point`] for eight triangles, in lanes: the f64 part four triangles at a time in
/// `f64x4`, the f32 transforms eight at a time, each with glam's operations in glam's order,
/// so the same values. (100k torus at 512x512, flat, 2 threads, best of 7 alternating
/// medians: frame 7.65 -> 6.05 ms, vertex stage 2.9 -> 1.9 ms. Vectorising one triangle's x,
/// y and z instead was slower than scalar.)
fn flat_points_x8(mesh: &Mesh, tris: &[[u32; 3]; 8], view: &Mat4, nm: &Mat3) -> ([f32x8; 3], [f32x8; 3]) {
    let p = &mesh.positions;
    let mut centroid = [[0.0f32; 8]; 3];
    let mut face = [[0.0f32; 8]; 3];
    for half in 0..2 {
        let t = &tris[4 * half..4 * half + 4];
        let (a, b, c) = (corner(p, t, 0), corner(p, t, 1), corner(p, t, 2));
        let third = f64x4::splat(3.0);
        let sum = [(a[0] + b[0]) + c[0], (a[1] + b[1]) + c[1], (a[2] + b[2]) + c[2]];
        let (e, f) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
        // DVec3::cross, then normalize_or_zero: `1 / length`, kept where finite and positive.
        let cross = [e[1] * f[2] - f[1] * e[2], e[2] * f[0] - f[2] * e[0], e[0] * f[1] - f[0] * e[1]];
        let rcp = f64x4::ONE / ((cross[0] * cross[0] + cross[1] * cross[1]) + cross[2] * cross[2]).sqrt();
        let ok = rcp.cmp_gt(f64x4::ZERO) & rcp.cmp_lt(f64x4::splat(f64::INFINITY));
        for k in 0..3 {
            let cen = (sum[k] / third).to_array();
            let n = ok.blend(cross[k] * rcp, f64x4::ZERO).to_array();
            for l in 0..4 {
                centroid[k][4 * half + l] = cen[l] as f32;
                face[k][4 * half + l] = n[l] as f32;
            }
        }
    }
    let (c, f) = (centroid.map(f32x8::from), face.map(f32x8::from));
    let splat = f32x8::splat;
    // Mat4::transform_point3 and Mat3 * Vec3, lane-wise.
    let (x, y, z, w) = (view.x_axis, view.y_axis, view.z_axis, view.w_axis);
    let point = |i: usize| ((splat(x[i]) * c[0] + splat(y[i]) * c[1]) + splat(z[i]) * c[2]) + splat(w[i]);
    let normal = |i: usize| (splat(nm.x_axis[i]) * f[0] + splat(nm.y_axis[i]) * f[1]) + splat(nm.z_axis[i]) * f[2];
    ([point(0), point(1), point(2)], [normal(0), normal(1), normal(2)])
}

/// Corner `v` of the four triangles `t`, coordinate by coordinate, in f64 lanes. (Always
/// inlined: as a closure LLVM called it, six times a group.)
#[inline(always)]
fn corner(p: &[Vec3], t: &[[u32; 3]], v: usize) -> [f64x4; 3] {
    let (q0, q1, q2, q3) = (p[t[0][v] as usize], p[t[1][v] as usize], p[t[2][v] as usize], p[t[3][v] as usize]);
    let lanes = |a: f32, b: f32, c: f32, d: f32| f64x4::from([f64::from(a), f64::from(b), f64::from(c), f64::from(d)]);
    [lanes(q0.x, q1.x, q2.x, q3.x), lanes(q0.y, q1.y, q2.y, q3.y), lanes(q0.z, q1.z, q2.z, q3.z)]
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

/// Marks, in [`FaceColors::color`], a face not lit yet.
pub(crate) const UNLIT: u32 = u32::MAX;

/// The bit of a flat label that says its face is still to be lit (a colour has its top byte
/// clear, and a triangle's index fits in the other bits: see [`Transformed::flat_label`]).
pub(crate) const LATE: u32 = 1 << 31;
const _: () = assert!(crate::raster::MAX_TRIANGLES <= LATE as usize);

/// Which faces flat shading lights in the vertex stage; the others are lit only if the
/// rasteriser draws some pixel of them ([`Transformed::light_late`]).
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
/// ([`Transformed::light_late`]). On a closed mesh that is never, and half of a mesh's faces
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

/// Lights the first `n` faces of `group` (of `mesh`) and writes their packed colours to
/// `out` at `at`; the group's empty lanes repeat its first face.
#[inline]
fn light_group(
    mesh: &Mesh,
    (group, at, n): (&mut [[u32; 3]; 8], &[usize; 8], usize),
    place: (&Mat4, &Mat3, bool),
    lighting: (&Frame<'_>, &Lit),
    out: &mut [u32],
) {
    let first = group[0];
    group[n..].fill(first);
    let c = light_x8(mesh, group, place, lighting);
    for k in 0..n {
        out[at[k]] = c[k];
    }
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

/// The packed colours of the eight faces `tris` of `mesh`, placed by the view and normal
/// matrices, lit with their normals reversed if `back` (two-sided lighting's back faces).
#[inline]
fn light_x8(
    mesh: &Mesh,
    tris: &[[u32; 3]; 8],
    (view, nm, back): (&Mat4, &Mat3, bool),
    (frame, lit): (&Frame<'_>, &Lit),
) -> [u32; 8] {
    let (lighting, encoding) = (&frame.lighting, frame.encoding);
    let (p, n) = flat_points_x8(mesh, tris, view, nm);
    let n = if back { n.map(|v| -v) } else { n };
    let c = if mesh.colors.is_empty() {
        illuminate_x8(p, n, lit, lighting.specular)
    } else {
        let t: [Vec3; 8] = std::array::from_fn(|k| flat_tint(mesh, &tris[k]));
        let t = [f32x8::from(t.map(|t| t.x)), f32x8::from(t.map(|t| t.y)), f32x8::from(t.map(|t| t.z))];
        illuminate_tinted_x8(p, n, t, lit, lighting.specular)
    };
    let pack = |r: u32, g: u32, b: u32| r | g << 8 | b << 16;
    // Branching once, outside the loop (see `Shader::shade_tile` on speculated powf).
    if encoding == Encoding::Linear {
        let q = crate::color::to_rgb8_x8(c);
        std::array::from_fn(|k| pack(q[0][k] as u32, q[1][k] as u32, q[2][k] as u32))
    } else {
        let c = c.map(|c| c.to_array());
        std::array::from_fn(|k| {
            let [r, g, b] = encoding.encode(Vec3::new(c[0][k], c[1][k], c[2][k]));
            pack(r.into(), g.into(), b.into())
        })
    }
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

    /// The eight-lane flat points are the scalar ones, bit for bit: 256 random triangles, a
    /// degenerate one (zero normal) and a tiny one, under a non-uniform, mirroring transform
    /// with no zero in its 3x3 (so a change in the f32 transforms' order shows; a last-bit
    /// change in the f64 part rarely survives the rounding to f32, and the speed check's
    /// byte-identical images guard that).
    #[test]
    fn flat_points_in_lanes_are_the_scalar_flat_points() {
        let mut seed = 12345u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1 << 24) as f32 * 4.0 - 2.0
        };
        let mut positions: Vec<Vec3> = (0..3 * 256).map(|_| Vec3::new(rnd(), rnd(), rnd())).collect();
        // Triangle 2 is degenerate (two equal corners); triangle 5 is tiny.
        positions[7] = positions[6];
        positions[16] = positions[15] + Vec3::splat(1e-30);
        positions[17] = positions[15] + Vec3::new(1e-30, 0.0, 1e-30);
        let mesh = Mesh {
            name: "random".into(),
            normals: vec![Vec3::Z; positions.len()],
            triangles: (0..256).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect(),
            positions,
            ..Mesh::default()
        };
        let axis = Vec3::new(1.0, 2.0, 3.0).normalize();
        let view = Mat4::from_scale(Vec3::new(-1.5, 0.5, 2.0))
            * Mat4::from_axis_angle(axis, 0.7)
            * Mat4::from_translation(Vec3::new(0.1, 0.2, -3.0));
        let nm = normal_matrix(&view.as_dmat4());
        for tris in mesh.triangles.chunks(8) {
            let (p, n) = flat_points_x8(&mesh, tris.try_into().unwrap(), &view, &nm);
            for (k, t) in tris.iter().enumerate() {
                let (ps, ns) = flat_point(&mesh, t, &view, &nm);
                let lane = |v: &[f32x8; 3]| Vec3::new(v[0].to_array()[k], v[1].to_array()[k], v[2].to_array()[k]);
                assert_eq!(lane(&p).to_array().map(f32::to_bits), ps.to_array().map(f32::to_bits), "point of {t:?}");
                assert_eq!(lane(&n).to_array().map(f32::to_bits), ns.to_array().map(f32::to_bits), "normal of {t:?}");
            }
        }
        assert_eq!(flat_point(&mesh, &mesh.triangles[2], &view, &nm).1, Vec3::ZERO, "the degenerate one has no normal");
    }

    /// A face left unlit by the vertex stage and lit when drawn gets the colour it would have
    /// had, bit for bit, in whatever group of eight: every face of a sphere seen from outside
    /// and from inside, in both encodings.
    #[test]
    fn faces_lit_late_get_the_colours_they_would_have_had() {
        let mesh = crate::mesh::builtin("sphere:24x12").unwrap();
        let light = Illumination::one(crate::Light::default(), crate::SpecularModel::Phong);
        let proj = crate::camera::Camera::default().clip_from_view(1.0);
        for (eye_z, encoding) in [(-3.0, Encoding::Linear), (0.0, Encoding::Srgb), (-3.0, Encoding::Srgb)] {
            let frame = Frame {
                objects: vec![DrawObject {
                    mesh: &mesh,
                    view_from_object: DMat4::from_translation(DVec3::new(0.1, -0.2, eye_z)),
                    material: Material::named("jade").unwrap(),
                }],
                clip_from_view: proj,
                lighting: light.clone(),
                shading: ShadingModel::Flat,
                encoding,
                background: [0; 3],
                viewport: crate::raster::Viewport::default(),
            };
            let fill = |eager| {
                let mut t = Transformed::default();
                t.fill(&frame, eager);
                t
            };
            let faces = |t: &Transformed| match &t.varyings {
                Varyings::Flat(f) => f.color.clone(),
                _ => unreachable!("flat shading's varyings"),
            };
            let mut t = fill(Eager::CounterClockwise);
            let unlit = faces(&t).iter().filter(|&&c| c == UNLIT).count();
            let n = mesh.triangles.len();
            // From 3 away a unit sphere shows a third of itself; from inside, the faces
            // ahead (whose backs it sees) face away, those behind the eye are lit anyway.
            let expected = if eye_z == 0.0 { n / 4..3 * n / 4 } else { n / 2..4 * n / 5 };
            assert!(expected.contains(&unlit), "{unlit} of {n} unlit, from z = {eye_z}");
            // With front faces culled, what shows faces away: every face is lit at once.
            let every = fill(Eager::Every);
            assert!(faces(&every).iter().all(|&c| c != UNLIT), "culling front faces, a face is unlit");
            // Leading with clockwise faces, the other side is left: each face lit by one of
            // the two, the same colour, and from outside most faces by the first.
            let other = faces(&fill(Eager::Clockwise));
            for (prim, (&a, &b)) in faces(&t).iter().zip(&other).enumerate() {
                assert!((a == UNLIT) != (b == UNLIT) || a == b && a != UNLIT, "face {prim}: {a:x} {b:x}");
            }
            let other_unlit = other.iter().filter(|&&c| c == UNLIT).count();
            assert!(eye_z == 0.0 || other_unlit < unlit, "{other_unlit} against {unlit}");
            // Each face alone in its group of eight (lit late), against the frame's colours
            // of the lit faces and against groups of its neighbours.
            let lit = faces(&t);
            let (view, nm) = t.views[0];
            let set = |t: &mut Transformed, prim: usize, color: u32| match &mut t.varyings {
                Varyings::Flat(f) => f.color[prim] = color,
                _ => unreachable!("flat shading's varyings"),
            };
            let label = |t: &Transformed, prim: u32| match &t.varyings {
                Varyings::Flat(f) => f.label(prim, false),
                _ => unreachable!("flat shading's varyings"),
            };
            for (prim, &color) in lit.iter().enumerate() {
                set(&mut t, prim, UNLIT);
                let mut alone = [label(&t, prim as u32)];
                assert_eq!(alone[0], LATE | prim as u32);
                t.light_late(&frame, &mut alone);
                let late = alone[0];
                set(&mut t, prim, color);
                if color != UNLIT {
                    assert_eq!(late, color, "face {prim}");
                }
                let group: [[u32; 3]; 8] = std::array::from_fn(|k| mesh.triangles[(prim + k * 7) % n]);
                assert_eq!(
                    light_x8(&mesh, &group, (&view, &nm, false), (&frame, &t.lit[0]))[0],
                    late,
                    "face {prim} among others"
                );
            }
            // A tile's labels: colours kept, late faces lit in groups of eight (here 21 of
            // them, with a colour between each), each as it would be alone.
            let unlit: Vec<usize> = (0..n).filter(|&p| lit[p] == UNLIT).take(21).collect();
            let mut labels: Vec<u32> = unlit.iter().flat_map(|&p| [label(&t, p as u32), 0x0012_3456]).collect();
            t.light_late(&frame, &mut labels);
            for (k, &p) in unlit.iter().enumerate() {
                let mut alone = [LATE | p as u32];
                t.light_late(&frame, &mut alone);
                assert_eq!((labels[2 * k], labels[2 * k + 1]), (alone[0], 0x0012_3456), "face {p} in a tile");
            }
        }
    }

    #[test]
    fn normal_matrix_of_a_rotation_is_the_rotation() {
        let m = DMat4::from_rotation_y(0.7) * DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0));
        let nm = normal_matrix(&m);
        let r = Mat3::from_mat4(m.as_mat4());
        assert!((nm * Vec3::X - r * Vec3::X).length() < 1e-6);
    }
}
