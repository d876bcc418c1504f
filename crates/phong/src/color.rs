//! Colours: linear RGB triples in `[0, 1]`, the conversion to 8 bits that docs/model.md fixes, and
//! (beyond the lecture, on request) sRGB encoding for display.

use glam::Vec3;

/// A linear RGB colour or reflectance, one `f32` per channel (`x` = red).
pub type Rgb = Vec3;

/// `round(255 * c)` per channel, after clamping to `[0, 1]` (docs/model.md: no sRGB encoding).
#[must_use]
#[inline]
pub fn to_rgb8(c: Rgb) -> [u8; 3] {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c.x), q(c.y), q(c.z)]
}

/// [`to_rgb8`] for eight colours already in `[0, 1]`, as lanes of red, green and blue: the
/// same `round(255 c)`, as 8-bit values in `i32` lanes.
#[inline]
pub(crate) fn to_rgb8_x8(c: [wide::f32x8; 3]) -> [[i32; 8]; 3] {
    use wide::f32x8;
    c.map(|c| (c * f32x8::splat(255.0) + f32x8::splat(0.5)).fast_trunc_int().to_array())
}

/// How linear colours become 8-bit values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize), serde(rename_all = "lowercase"))]
pub enum Encoding {
    /// `round(255 c)`: docs/model.md's, the lecture's and the references' (WebGL without an sRGB
    /// framebuffer writes the shader's value as it is).
    #[default]
    Linear,
    /// The sRGB transfer curve (IEC 61966-2-1), then `round(255 c)`: what a display expects,
    /// so mid-tones look as bright as the light says. Beyond the lecture.
    Srgb,
}

impl Encoding {
    /// One colour to 8 bits, clamped to `[0, 1]` first.
    #[must_use]
    #[inline]
    pub fn encode(self, c: Rgb) -> [u8; 3] {
        match self {
            Self::Linear => to_rgb8(c),
            Self::Srgb => to_rgb8(c.clamp(Vec3::ZERO, Vec3::ONE).map(srgb_from_linear)),
        }
    }
}

/// The sRGB decoding of a stored value in `[0, 1]` to linear (IEC 61966-2-1): `v / 12.92`
/// in the toe, `((v + 0.055) / 1.055)^2.4` above it. For textures in sRGB frames.
#[must_use]
#[inline]
pub fn linear_from_srgb(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB encoding of a linear value in `[0, 1]`: `12.92 v` in the toe, `1.055 v^(1/2.4) -
/// 0.055` above it.
#[must_use]
#[inline]
pub fn srgb_from_linear(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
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

    /// The sRGB curve's fixed points and its well-known mid value: linear 0.5 displays as
    /// 188/255 (0.7354), and linear 0.216 as 128/255. The two branches meet at the knee.
    #[test]
    fn srgb_by_hand() {
        assert_eq!(Encoding::Srgb.encode(Vec3::new(0.0, 1.0, 0.5)), [0, 255, 188]);
        assert_eq!(Encoding::Srgb.encode(Vec3::splat(0.216)), [128; 3]);
        assert_eq!(Encoding::Linear.encode(Vec3::splat(0.5)), [128; 3]);
        let knee = 0.003_130_8_f32;
        assert!((12.92 * knee - (1.055 * knee.powf(1.0 / 2.4) - 0.055)).abs() < 1e-6);
        assert_eq!(Encoding::Srgb.encode(Vec3::splat(2.0)), [255; 3]);
    }
}
