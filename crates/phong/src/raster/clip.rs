//! Clipping in homogeneous clip space, before the divide by `w`.
//!
//! Every triangle is clipped against the near and far planes (docs/model.md: crossing the near
//! plane clips, it does not drop) and against a guard band of `GUARD` times the viewport in x
//! and y, which keeps snapped coordinates small enough for exact 64-bit edge functions at
//! 16384 x 16384. Triangles inside every plane (nearly all) pass untouched; triangles outside
//! one plane entirely are dropped. Each output vertex carries its barycentric coordinates in
//! the original triangle, so attributes are always interpolated from the original vertices.

use glam::{Vec3, Vec4};

/// The guard band, in viewports: x and y are kept within `[-GUARD w, GUARD w]`.
pub(super) const GUARD: f32 = 2.0;

/// A vertex of a clipped polygon: clip-space position and barycentrics in the source triangle.
#[derive(Clone, Copy, Debug)]
pub(super) struct ClipVertex {
    pub pos: Vec4,
    pub bary: Vec3,
}

/// Signed distances of `p` to the six planes (inside when `>= 0`).
#[inline]
fn distances(p: Vec4) -> [f32; 6] {
    [
        p.w + p.z,         // near: z >= -w
        p.w - p.z,         // far: z <= w
        GUARD * p.w + p.x, // left
        GUARD * p.w - p.x, // right
        GUARD * p.w + p.y, // bottom
        GUARD * p.w - p.y, // top
    ]
}

/// Outcode: bit `i` set when outside plane `i`.
#[inline]
pub(crate) fn outcode(p: Vec4) -> u8 {
    distances(p).iter().enumerate().fold(0, |code, (i, &d)| code | (u8::from(d < 0.0 || d.is_nan()) << i))
}

/// What clipping makes of one triangle.
pub(super) enum Clipped {
    /// Wholly inside: draw as is.
    Inside,
    /// Wholly outside (or degenerate in a way no plane keeps): nothing to draw.
    Outside,
    /// A convex polygon (3 to 9 vertices) to draw as a fan.
    Polygon(Vec<ClipVertex>),
}

/// Clips the triangle `p`, whose vertices have outcodes `codes`, against the near, far and
/// guard-band planes.
pub(super) fn clip_triangle(p: [Vec4; 3], codes: [u8; 3]) -> Clipped {
    if codes[0] | codes[1] | codes[2] == 0 {
        return Clipped::Inside;
    }
    if codes[0] & codes[1] & codes[2] != 0 {
        return Clipped::Outside;
    }
    let mut poly: Vec<ClipVertex> = (0..3).map(|i| ClipVertex { pos: p[i], bary: Vec3::AXES[i] }).collect();
    let mut next = Vec::with_capacity(9);
    for plane in 0..6 {
        if (codes[0] | codes[1] | codes[2]) & (1 << plane) == 0 {
            continue;
        }
        next.clear();
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (da, db) = (distances(a.pos)[plane], distances(b.pos)[plane]);
            if da >= 0.0 {
                next.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                // The crossing, computed from the inside vertex so that shared edges of
                // neighbouring triangles get bit-identical new vertices.
                let (inside, outside, di, dout) = if da >= 0.0 { (a, b, da, db) } else { (b, a, db, da) };
                let t = di / (di - dout);
                next.push(ClipVertex {
                    pos: inside.pos + (outside.pos - inside.pos) * t,
                    bary: inside.bary + (outside.bary - inside.bary) * t,
                });
            }
        }
        std::mem::swap(&mut poly, &mut next);
        if poly.len() < 3 {
            return Clipped::Outside;
        }
    }
    Clipped::Polygon(poly)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_and_outside_are_decided_without_clipping() {
        let tri = [Vec4::new(0.0, 0.0, 0.0, 1.0), Vec4::new(0.5, 0.0, 0.0, 1.0), Vec4::new(0.0, 0.5, 0.0, 1.0)];
        assert!(matches!(clip_triangle(tri, tri.map(outcode)), Clipped::Inside));
        let behind = tri.map(|p| Vec4::new(p.x, p.y, -2.0, 1.0));
        assert!(matches!(clip_triangle(behind, behind.map(outcode)), Clipped::Outside));
    }

    #[test]
    fn near_clipping_keeps_the_part_in_front_with_consistent_barycentrics() {
        // One vertex behind the near plane (z < -w): the result is a quad.
        let tri = [Vec4::new(0.0, 0.0, 0.0, 1.0), Vec4::new(0.5, 0.0, 0.0, 1.0), Vec4::new(0.0, 0.5, -3.0, 1.0)];
        let Clipped::Polygon(poly) = clip_triangle(tri, tri.map(outcode)) else { panic!("not clipped") };
        assert_eq!(poly.len(), 4);
        for v in &poly {
            assert!(v.pos.z >= -v.pos.w - 1e-6);
            // Each clipped vertex is the barycentric combination of the originals.
            let back = tri[0] * v.bary.x + tri[1] * v.bary.y + tri[2] * v.bary.z;
            assert!((back - v.pos).length() < 1e-5);
            assert!((v.bary.element_sum() - 1.0).abs() < 1e-6);
        }
    }
}
