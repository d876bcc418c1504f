//! Flat shading's faces: where a face is lit (its centroid and face normal, docs/model.md,
//! "Flat"), eight faces at a time, into the packed colours the rasteriser keeps as labels.
//! The vertex stage lights the faces that may show ([`crate::shading::vertex`]'s `light_faces`);
//! the fragment stage lights, with the same kernel, those it left ([`light_late`]), so a face
//! has the same bits whichever stage lit it.

use super::illumination::{illuminate_tinted_x8, illuminate_x8, Lit};
use super::vertex::Transformed;
use crate::color::Encoding;
use crate::frame::Frame;
use crate::mesh::Mesh;
use glam::{Mat3, Mat4, Vec3};
use wide::{f32x8, f64x4, CmpGt, CmpLt};

/// Flat shading's colours, per triangle of the frame.
#[derive(Default)]
pub(crate) struct FaceColors {
    /// Each face's colour as written to the image, packed `0x00bbggrr`; or [`UNLIT`] for a
    /// face the vertex stage took for a back face (see `light_faces` in the vertex stage).
    pub color: Vec<u32>,
    /// With two-sided lighting, each face's colour lit with its normal reversed, packed.
    pub back: Vec<u32>,
}

impl FaceColors {
    /// Flat shading's label of triangle `prim`: its colour, packed as in
    /// [`FaceColors::color`], or for an [`UNLIT`] face `LATE | prim`, to be lit by
    /// [`light_late`] once its tile is drawn.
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

/// Marks, in [`FaceColors::color`], a face not lit yet.
pub(crate) const UNLIT: u32 = u32::MAX;

// A flat label, what the rasteriser keeps per slot for flat shading, is one of:
//   0x00bbggrr                     the face's colour as written (the top byte clear);
//   LATE | prim                    a face still to light (`light_late`);
//   FLAT_TEXTURED [| FLAT_BACK] | prim   a textured face, formed per pixel after the tile.
// (Gouraud and Phong label a slot with its setup's id instead.)

/// The bit of a flat label that says its face is still to be lit (see [`FaceColors::label`]).
pub(crate) const LATE: u32 = 1 << 31;
const _: () = assert!(crate::raster::MAX_TRIANGLES <= LATE as usize);

/// A flat label's bit for a textured face, `FLAT_TEXTURED | [FLAT_BACK] | prim`: the pixel is
/// formed after the tile's colours (`Shader::flat_textured_x8`). Colours use the low 24
/// bits and late faces [`LATE`]; triangle indices stay below `FLAT_BACK`.
pub(crate) const FLAT_TEXTURED: u32 = 1 << 30;
/// With two-sided lighting, a textured face that shows its back.
pub(crate) const FLAT_BACK: u32 = 1 << 29;
const _: () = assert!(crate::raster::MAX_TRIANGLES <= FLAT_BACK as usize);

/// Replaces each label `LATE | prim` of `labels` by the colour of face `prim`, lit now by
/// the same eight-wide kernel, eight faces of one object at a time (the last group's
/// empty lanes repeat its first face), so the same bits as if the vertex stage had lit
/// it. `frame` must be what this frame was filled with. (Every visible face of a mesh
/// wound inside out is lit here. One face per kernel call, its 512x512 flat frames took
/// 1.09 to 1.18 times as long as now, frames alternating: sphere and torus.)
pub(crate) fn light_late(frame: &Frame<'_>, vertices: &Transformed, labels: &mut [u32]) {
    let objects = &frame.objects;
    let mut group = [[0u32; 3]; 8];
    let mut at = [0usize; 8];
    let (mut n, mut object) = (0, 0);
    let flush = |group: &mut [[u32; 3]; 8], at: &[usize; 8], n: usize, o: usize, labels: &mut [u32]| {
        let (view, nm) = vertices.view_of(o);
        light_group(objects[o].mesh, (group, at, n), (&view, &nm, false), (frame, &vertices.lit[o]), labels);
    };
    for i in 0..labels.len() {
        if labels[i] & LATE == 0 {
            continue;
        }
        let prim = labels[i] & !LATE;
        let o = vertices.object_of(prim);
        if n == 8 || (n > 0 && o != object) {
            flush(&mut group, &at, n, object, labels);
            n = 0;
        }
        object = o;
        (group[n], at[n]) = (objects[o].mesh.triangles[(prim - vertices.first_triangle[o]) as usize], i);
        n += 1;
    }
    if n > 0 {
        flush(&mut group, &at, n, object, labels);
    }
}

/// Where docs/model.md's flat shading lights a triangle: once, at the centroid, with the face
/// normal `normalize(cross(b - a, c - a))` taken to eye space by the normal matrix. (For a
/// transform that keeps orientation this is the eye-space cross product; under a mirror it
/// still points out of the surface.) Centroid and normal in f64, as the references compute
/// them. Returns the eye-space point and normal.
pub(crate) fn flat_point(mesh: &Mesh, t: &[u32; 3], view: &Mat4, nm: &Mat3) -> (Vec3, Vec3) {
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
pub(crate) fn flat_points_x8(mesh: &Mesh, tris: &[[u32; 3]; 8], view: &Mat4, nm: &Mat3) -> ([f32x8; 3], [f32x8; 3]) {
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

/// Lights the first `n` faces of `group` (of `mesh`) and writes their packed colours to
/// `out` at `at`; the group's empty lanes repeat its first face.
#[inline]
pub(crate) fn light_group(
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
    use crate::material::Material;
    use crate::shading::vertex::{normal_matrix, DrawObject, Eager, Varyings};
    use crate::shading::{Illumination, ShadingModel};
    use glam::{DMat4, DVec3};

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
            ..Mesh::blank()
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
            let (view, nm) = t.view_of(0);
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
                light_late(&frame, &t, &mut alone);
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
            light_late(&frame, &t, &mut labels);
            for (k, &p) in unlit.iter().enumerate() {
                let mut alone = [LATE | p as u32];
                light_late(&frame, &t, &mut alone);
                assert_eq!((labels[2 * k], labels[2 * k + 1]), (alone[0], 0x0012_3456), "face {p} in a tile");
            }
        }
    }
}
