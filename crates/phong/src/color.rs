//! Colours: linear RGB triples in `[0, 1]`, and the one conversion to 8 bits that MODEL.md fixes.

use glam::Vec3;

/// A linear RGB colour or reflectance, one `f32` per channel (`x` = red).
pub type Rgb = Vec3;

/// `round(255 * c)` per channel, after clamping to `[0, 1]` (MODEL.md: no sRGB encoding).
#[must_use]
#[inline]
pub fn to_rgb8(c: Rgb) -> [u8; 3] {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c.x), q(c.y), q(c.z)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_to_nearest_and_clamps() {
        assert_eq!(to_rgb8(Vec3::new(0.0, 1.0, 0.5)), [0, 255, 128]);
        // 0.5/255 is the rounding boundary between 0 and 1.
        assert_eq!(to_rgb8(Vec3::splat(0.49 / 255.0)), [0; 3]);
        assert_eq!(to_rgb8(Vec3::splat(0.51 / 255.0)), [1; 3]);
        assert_eq!(to_rgb8(Vec3::new(-3.0, 7.0, f32::NAN)), [0, 255, 0]);
    }
}
