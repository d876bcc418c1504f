//! Colour textures: an 8-bit RGB image with OpenGL's sampler state (wrap and filter modes),
//! its mipmaps, and sampling at a texture coordinate with its derivatives across the pixel
//! (docs/model.md, "Textures"). Decoding files is the mesh readers' job
//! (`mesh/image.rs`); this module only samples.

use crate::color::Encoding;
use glam::{Vec2, Vec3};
use std::sync::{Arc, OnceLock};
use wide::{f32x8, i32x8, CmpGt, CmpLt};

/// What happens to a texture coordinate outside `[0, 1]` (OpenGL's and glTF's wrap modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// The image repeats (`GL_REPEAT`).
    #[default]
    Repeat,
    /// The edge texels repeat (`GL_CLAMP_TO_EDGE`).
    Clamp,
    /// The image repeats, every other copy mirrored (`GL_MIRRORED_REPEAT`).
    Mirror,
}

/// How texels become a colour, magnified or minified (OpenGL's filters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Filter {
    /// Magnified (`GL_TEXTURE_MAG_FILTER`): the nearest texel, or bilinear.
    pub mag_linear: bool,
    /// Minified within a level: the nearest texel, or bilinear.
    pub min_linear: bool,
    /// Between levels: none (level 0 only), the nearest level, or a blend of the two nearest.
    pub mipmap: Mipmap,
}

/// How the mipmap level is chosen when minifying.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mipmap {
    /// No mipmaps: level 0 (`GL_NEAREST`, `GL_LINEAR`).
    None,
    /// The nearest level (`GL_*_MIPMAP_NEAREST`).
    Nearest,
    /// The two nearest levels blended (`GL_*_MIPMAP_LINEAR`).
    Linear,
}

impl Default for Filter {
    /// Trilinear: bilinear within levels, blended between them (`GL_LINEAR_MIPMAP_LINEAR`).
    fn default() -> Self {
        Self { mag_linear: true, min_linear: true, mipmap: Mipmap::Linear }
    }
}

impl Filter {
    /// glTF's (OpenGL's) filter enums; `None` for one left out (the default's then).
    #[must_use]
    pub fn from_gl(mag: Option<u32>, min: Option<u32>) -> Self {
        let d = Self::default();
        let mag_linear = mag.map_or(d.mag_linear, |m| m != 9728);
        let (min_linear, mipmap) = match min {
            Some(9728) => (false, Mipmap::None),
            Some(9729) => (true, Mipmap::None),
            Some(9984) => (false, Mipmap::Nearest),
            Some(9985) => (true, Mipmap::Nearest),
            Some(9986) => (false, Mipmap::Linear),
            _ => (d.min_linear, d.mipmap),
        };
        Self { mag_linear, min_linear, mipmap }
    }
}

/// glTF's (OpenGL's) wrap enum; `None` or an unknown value: repeat.
#[must_use]
pub fn wrap_from_gl(v: Option<u32>) -> Wrap {
    match v {
        Some(33071) => Wrap::Clamp,
        Some(33648) => Wrap::Mirror,
        _ => Wrap::Repeat,
    }
}

/// The most texels an image may have on a side (a hostile file's 65535 x 65535 PNG is 12 GB
/// of texels): OpenGL implementations commonly stop at 16384.
pub const MAX_SIDE: u32 = 16384;

/// The most texels one image may have in all (64 Mi: 256 MB at four bytes a texel).
pub const MAX_TEXELS: u64 = 1 << 26;

/// One mipmap level: `width x height` texels, row 0 at `v = 0`, four bytes each (RGB and a
/// pad, so a texel is one aligned load).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Level {
    width: u32,
    height: u32,
    texels: Vec<[u8; 4]>,
}

/// A colour texture and how it is sampled.
#[derive(Debug)]
pub struct Texture {
    /// A name for messages (the image's file or the glTF image's index).
    pub name: String,
    level0: Arc<Level>,
    /// Wrap in `u` (`S`) and `v` (`T`).
    pub wrap: [Wrap; 2],
    /// The filters.
    pub filter: Filter,
    /// The mipmaps made for each encoding on first use: the lecture's levels average the
    /// stored values, sRGB's average the linear values (as OpenGL's `glGenerateMipmap` does
    /// for an `SRGB8` texture).
    mips: [OnceLock<Vec<Arc<Level>>>; 2],
}

impl Clone for Texture {
    fn clone(&self) -> Self {
        Self::from_level(self.name.clone(), self.level0.clone(), self.wrap, self.filter)
    }
}

impl PartialEq for Texture {
    fn eq(&self, o: &Self) -> bool {
        self.level0 == o.level0 && self.wrap == o.wrap && self.filter == o.filter
    }
}

/// Why an image cannot be a texture.
#[derive(Debug, PartialEq, Eq)]
pub struct TooLarge(pub String);

impl Texture {
    /// A texture of `width x height` RGB texels (`rgb`, row 0 first, at `v = 0`), repeated
    /// and trilinear.
    ///
    /// # Errors
    /// A side of 0 or over [`MAX_SIDE`], more than [`MAX_TEXELS`], or `rgb` not three bytes a
    /// texel.
    pub fn from_rgb8(name: &str, width: u32, height: u32, rgb: &[u8]) -> Result<Self, TooLarge> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(TooLarge(format!("an image of {width} x {height}; a texture is 1 to {MAX_SIDE} on a side")));
        }
        if u64::from(width) * u64::from(height) > MAX_TEXELS {
            return Err(TooLarge(format!("an image of {width} x {height}, over {MAX_TEXELS} texels")));
        }
        if rgb.len() as u64 != 3 * u64::from(width) * u64::from(height) {
            return Err(TooLarge(format!("{} bytes for {width} x {height} RGB texels", rgb.len())));
        }
        let texels = rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2], 0]).collect();
        Ok(Self::from_level(
            name.to_owned(),
            Arc::new(Level { width, height, texels }),
            [Wrap::Repeat; 2],
            Filter::default(),
        ))
    }

    fn from_level(name: String, level0: Arc<Level>, wrap: [Wrap; 2], filter: Filter) -> Self {
        Self { name, level0, wrap, filter, mips: [OnceLock::new(), OnceLock::new()] }
    }

    /// The same texture with other sampler state.
    #[must_use]
    pub fn with_sampler(mut self, wrap: [Wrap; 2], filter: Filter) -> Self {
        (self.wrap, self.filter) = (wrap, filter);
        self
    }

    /// Width and height of level 0.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        (self.level0.width, self.level0.height)
    }

    /// The texture's levels for `encoding`, made on first use.
    fn levels(&self, encoding: Encoding) -> &[Arc<Level>] {
        let srgb = encoding == Encoding::Srgb;
        self.mips[usize::from(srgb)].get_or_init(|| mip_chain(&self.level0, srgb))
    }

    /// A sampler for frames in `encoding`: the levels made, the texel decoding chosen.
    #[must_use]
    pub fn sampler(&self, encoding: Encoding) -> Sampler<'_> {
        let srgb = encoding == Encoding::Srgb;
        let decode = if srgb { srgb_table() } else { unit_table() };
        Sampler { levels: self.levels(encoding), wrap: self.wrap, filter: self.filter, decode, as_stored: !srgb }
    }

    /// The mean colour of the texture as `encoding` decodes it (its last mipmap level's
    /// one texel, when the chain goes down to 1 x 1).
    #[must_use]
    pub fn mean(&self, encoding: Encoding) -> Vec3 {
        let s = self.sampler(encoding);
        let last = s.levels.last().expect("level 0 at least");
        let sum = last.texels.iter().fold(Vec3::ZERO, |a, t| a + s.texel(t));
        sum / last.texels.len() as f32
    }
}

/// `i / 255` for each byte: the lecture's texels, as stored.
fn unit_table() -> &'static [f32; 256] {
    static T: OnceLock<[f32; 256]> = OnceLock::new();
    T.get_or_init(|| std::array::from_fn(|i| i as f32 / 255.0))
}

/// sRGB's decoding of each byte to linear.
fn srgb_table() -> &'static [f32; 256] {
    static T: OnceLock<[f32; 256]> = OnceLock::new();
    T.get_or_init(|| std::array::from_fn(|i| crate::color::linear_from_srgb(i as f32 / 255.0)))
}

/// The mipmap chain from `level0` down to 1 x 1: each level a 2 x 2 box filter of the one
/// above (a side of 1 stays 1; an odd side drops its last texel row or column, as
/// `floor(size / 2)` does), averaged as stored or, for sRGB, in linear and encoded back.
fn mip_chain(level0: &Arc<Level>, srgb: bool) -> Vec<Arc<Level>> {
    let mut levels = vec![level0.clone()];
    let table = srgb_table();
    loop {
        let up = levels.last().expect("one level");
        if up.width == 1 && up.height == 1 {
            break;
        }
        let (w, h) = ((up.width / 2).max(1), (up.height / 2).max(1));
        let (sx, sy) = (usize::from(up.width > 1), usize::from(up.height > 1));
        let uw = up.width as usize;
        let mut texels = Vec::with_capacity(w as usize * h as usize);
        for y in 0..h as usize {
            for x in 0..w as usize {
                let at = |dx: usize, dy: usize| up.texels[(y * (1 + sy) + dy * sy) * uw + x * (1 + sx) + dx * sx];
                let four = [at(0, 0), at(1, 0), at(0, 1), at(1, 1)];
                let mut t = [0u8; 4];
                for c in 0..3 {
                    t[c] = if srgb {
                        let mean = four.iter().map(|q| table[q[c] as usize]).sum::<f32>() / 4.0;
                        (crate::color::srgb_from_linear(mean) * 255.0 + 0.5) as u8
                    } else {
                        ((four.iter().map(|q| u32::from(q[c])).sum::<u32>() + 2) / 4) as u8
                    };
                }
                texels.push(t);
            }
        }
        levels.push(Arc::new(Level { width: w, height: h, texels }));
    }
    levels
}

/// A texture ready to sample in one encoding.
#[derive(Clone, Copy)]
pub struct Sampler<'a> {
    levels: &'a [Arc<Level>],
    wrap: [Wrap; 2],
    filter: Filter,
    decode: &'static [f32; 256],
    /// Whether `decode` is `i / 255`: bilinear blends then run on the stored values and
    /// divide once (the same texel, exactly, where the four are equal).
    as_stored: bool,
}

impl std::fmt::Debug for Sampler<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sampler").field("levels", &self.levels.len()).field("wrap", &self.wrap).finish()
    }
}

/// Coordinates reduced to one period of `wrap`, so that their texels fold without a
/// division ([`fold`]): `[0, 1]` for repeat, `[0, 2]` for mirrored repeat, as they are for
/// clamp.
#[inline]
fn reduce_x8(c: f32x8, wrap: Wrap) -> f32x8 {
    match wrap {
        Wrap::Repeat => c - c.floor(),
        Wrap::Mirror => c - f32x8::splat(2.0) * (f32x8::splat(0.5) * c).floor(),
        Wrap::Clamp => c,
    }
}

/// Texel indices `i` of sides `n` under `wrap` (OpenGL 4.6, 8.14.2), in lanes, for `i` made
/// from a [`reduce_x8`]d coordinate: from -1 to `n` for repeat, to `2 n` for mirrored repeat
/// (any `i` for clamp).
#[inline]
fn fold_x8(i: i32x8, n: i32x8, wrap: Wrap) -> i32x8 {
    let (zero, one) = (i32x8::ZERO, i32x8::splat(1));
    match wrap {
        Wrap::Repeat => {
            let i = i + (i.cmp_lt(zero) & n);
            i - (i.cmp_gt(n - one) & n)
        }
        Wrap::Clamp => i.max(zero).min(n - one),
        Wrap::Mirror => {
            let two = n + n;
            let i = i + (i.cmp_lt(zero) & two);
            let i = i - (i.cmp_gt(two - one) & two);
            i.cmp_gt(n - one).blend(two - one - i, i)
        }
    }
}

/// Texel index `i` of a side of `size` under `wrap` (OpenGL 4.6, 8.14.2), for any `i`: the
/// definition [`fold`] is tested against.
#[cfg(test)]
fn wrap_index(i: i64, size: u32, wrap: Wrap) -> usize {
    let n = i64::from(size);
    let i = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp => i.clamp(0, n - 1),
        Wrap::Mirror => {
            let m = i.rem_euclid(2 * n) - n;
            (n - 1) - if m >= 0 { m } else { -(1 + m) }
        }
    };
    i as usize
}

impl Sampler<'_> {
    #[inline]
    fn texel(&self, t: &[u8; 4]) -> Vec3 {
        Vec3::new(self.decode[t[0] as usize], self.decode[t[1] as usize], self.decode[t[2] as usize])
    }

    /// The texture at `uv` for a pixel whose `uv` changes by `dx` to the next pixel right and
    /// `dy` to the next one down: [`Sampler::sample_x8`] of one pixel.
    #[must_use]
    pub fn sample(&self, uv: Vec2, dx: Vec2, dy: Vec2) -> Vec3 {
        let s = f32x8::splat;
        let c = self.sample_x8([s(uv.x), s(uv.y)], [s(dx.x), s(dx.y)], [s(dy.x), s(dy.y)]);
        Vec3::new(c[0].to_array()[0], c[1].to_array()[0], c[2].to_array()[0])
    }

    /// The texture at eight coordinates `uv` (lanes of u and v) whose pixels' steps right and
    /// down are `dx` and `dy`: the level of detail is `log2` of the longer step in texels
    /// (OpenGL 4.6, 8.14.1), then the filters. Non-finite coordinates give black. Levels are
    /// chosen lane by lane ([`Sampler::levels_for`]); coordinates, weights and blends run in
    /// lanes, and only the texels' loads are lane by lane.
    #[must_use]
    pub fn sample_x8(&self, uv: [f32x8; 2], dx: [f32x8; 2], dy: [f32x8; 2]) -> [f32x8; 3] {
        let finite = uv[0].is_finite() & uv[1].is_finite();
        // Non-finite lanes read at 0 (and are black below): no index is made of a NaN.
        let u = reduce_x8(finite.blend(uv[0], f32x8::ZERO), self.wrap[0]);
        let v = reduce_x8(finite.blend(uv[1], f32x8::ZERO), self.wrap[1]);
        let (w, h) = (f32x8::splat(self.levels[0].width as f32), f32x8::splat(self.levels[0].height as f32));
        let (ax, ay, bx, by) = (dx[0] * w, dx[1] * h, dy[0] * w, dy[1] * h);
        // log2 of the longer step, from the squares: one logarithm, no square root.
        let rho2 = (ax * ax + ay * ay).max(bx * bx + by * by);
        // A step of 0 (a constant coordinate), or none that is finite: magnified.
        let measured = rho2.is_finite() & rho2.cmp_gt(f32x8::ZERO);
        // All eight magnified (a texture seen close, most pixels of a 1080p frame): level 0
        // and the magnifying filter, with no choice lane by lane and no logarithm (a lane
        // whose `lod` is 0 or below is magnified, and `levels_for` gives it the same).
        if (measured & rho2.cmp_gt(f32x8::ONE)).none() {
            let a = self.bilinear_x8(u, v, &[0; 8], &[self.filter.mag_linear; 8]);
            return a.map(|c| finite.blend(c, f32x8::ZERO));
        }
        let lod = measured.blend(f32x8::splat(0.5) * rho2.log2(), f32x8::ZERO);
        let lod = lod.to_array();
        let (mut lo, mut hi, mut t, mut linear) = ([0usize; 8], [0usize; 8], [0.0f32; 8], [false; 8]);
        for k in 0..8 {
            (lo[k], hi[k], t[k], linear[k]) = self.levels_for(lod[k]);
        }
        let a = self.bilinear_x8(u, v, &lo, &linear);
        let c = if t.iter().any(|&t| t != 0.0) {
            let b = self.bilinear_x8(u, v, &hi, &linear);
            let t = f32x8::from(t);
            [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t)
        } else {
            a
        };
        c.map(|c| finite.blend(c, f32x8::ZERO))
    }

    /// For level of detail `lod`: the two levels blended, the weight of the second, and
    /// whether each is filtered bilinearly. Magnified at `lod <= 0` (level 0, the
    /// magnifying filter); minified, the minifying filter on the level its mipmap mode
    /// picks, or on two levels.
    #[inline]
    fn levels_for(&self, lod: f32) -> (usize, usize, f32, bool) {
        let f = self.filter;
        if lod <= 0.0 {
            return (0, 0, 0.0, f.mag_linear);
        }
        let last = self.levels.len() - 1;
        let d = lod.min(last as f32);
        match f.mipmap {
            Mipmap::None => (0, 0, 0.0, f.min_linear),
            Mipmap::Nearest => {
                // OpenGL: level ceil(d + 1/2) - 1.
                let l = ((d + 0.5).ceil() - 1.0).max(0.0) as usize;
                (l, l, 0.0, f.min_linear)
            }
            Mipmap::Linear => {
                let l = d.floor() as usize;
                if l >= last {
                    (last, last, 0.0, f.min_linear)
                } else {
                    (l, l + 1, d.fract(), f.min_linear)
                }
            }
        }
    }

    /// Lane `k` filtered on level `level[k]`, bilinearly (the four texels around
    /// `uv size - 1/2`, texel centres at half integers as OpenGL's) or, where not `linear[k]`,
    /// the nearest texel (`floor(uv size)`, weights 0). `uv` is reduced ([`reduce_x8`]). The
    /// blends are `p + (q - p) a`, so a constant texture gives back its texel exactly; on
    /// the lecture's stored bytes, divided once by 255.
    #[inline]
    fn bilinear_x8(&self, u: f32x8, v: f32x8, level: &[usize; 8], linear: &[bool; 8]) -> [f32x8; 3] {
        // Sizes and filters in lanes: splatted where the lanes agree (a magnified texture,
        // most pixels), gathered lane by lane where they do not.
        let uniform = level.iter().all(|&l| l == level[0]) && linear.iter().all(|&l| l == linear[0]);
        let (wl, hl, half, on) = if uniform {
            let l = &self.levels[level[0]];
            let (half, on) = if linear[0] { (0.5, 1.0) } else { (0.0, 0.0) };
            (f32x8::splat(l.width as f32), f32x8::splat(l.height as f32), f32x8::splat(half), f32x8::splat(on))
        } else {
            let (mut w, mut h, mut half, mut on) = ([0.0f32; 8], [0.0f32; 8], [0.0f32; 8], [0.0f32; 8]);
            for k in 0..8 {
                let l = &self.levels[level[k]];
                (w[k], h[k]) = (l.width as f32, l.height as f32);
                (half[k], on[k]) = if linear[k] { (0.5, 1.0) } else { (0.0, 0.0) };
            }
            (f32x8::from(w), f32x8::from(h), f32x8::from(half), f32x8::from(on))
        };
        let x = u * wl - half;
        let y = v * hl - half;
        let (fx, fy) = (x.floor(), y.floor());
        let (a, b) = ((x - fx) * on, (y - fy) * on);
        // Texel indices in lanes: whole numbers from -1 to twice the side after reduction,
        // except a clamped coordinate, which is cut to that range first (the clamp folds it
        // to the same texel), so no lane converts a float out of `i32`'s range.
        let index = |f: f32x8, side: f32x8| (f.fast_max(f32x8::splat(-1.0)).fast_min(side + side)).round_int();
        let (i0, j0) = (index(fx, wl), index(fy, hl));
        let (wi, hi) = (wl.round_int(), hl.round_int());
        let one = i32x8::splat(1);
        let (x0, x1) = (fold_x8(i0, wi, self.wrap[0]), fold_x8(i0 + one, wi, self.wrap[0]));
        let (y0, y1) = (fold_x8(j0, hi, self.wrap[1]), fold_x8(j0 + one, hi, self.wrap[1]));
        let at = [y0 * wi + x0, y0 * wi + x1, y1 * wi + x0, y1 * wi + x1].map(|i| i.to_array());
        // The four texels of each lane, as loaded: 0x00bbggrr.
        let mut q = [[0u32; 8]; 4];
        if uniform {
            let texels = &self.levels[level[0]].texels;
            for (q, at) in q.iter_mut().zip(&at) {
                for k in 0..8 {
                    q[k] = u32::from_le_bytes(texels[at[k] as usize]);
                }
            }
        } else {
            for (q, at) in q.iter_mut().zip(&at) {
                for k in 0..8 {
                    q[k] = u32::from_le_bytes(self.levels[level[k]].texels[at[k] as usize]);
                }
            }
        }
        // Channel by channel, written out: as an array `map`, LLVM called the channel's
        // closure out of line, a call per channel of every eight pixels.
        if self.as_stored {
            let words = [as_lanes(&q[0]), as_lanes(&q[1]), as_lanes(&q[2]), as_lanes(&q[3])].map(i32x8::from);
            let c = |shift: i32| {
                let byte = |w: i32x8| ((w >> shift) & i32x8::splat(0xFF)).round_float();
                blend4([byte(words[0]), byte(words[1]), byte(words[2]), byte(words[3])], a, b) / f32x8::splat(255.0)
            };
            [c(0), c(8), c(16)]
        } else {
            let c = |shift: u32| {
                let decoded = |q: &[u32; 8]| f32x8::from(q.map(|t| self.decode[((t >> shift) & 0xFF) as usize]));
                blend4([decoded(&q[0]), decoded(&q[1]), decoded(&q[2]), decoded(&q[3])], a, b)
            };
            [c(0), c(8), c(16)]
        }
    }
}

/// Bilinear filtering's blend of four texels' channel (`p00, p10, p01, p11`) by the weights
/// `a` (along x) and `b` (along y): `p + (q - p) t` twice along x, then along y.
#[inline(always)]
fn blend4([p00, p10, p01, p11]: [f32x8; 4], a: f32x8, b: f32x8) -> f32x8 {
    let lerp = |p: f32x8, q: f32x8, t: f32x8| p + (q - p) * t;
    lerp(lerp(p00, p10, a), lerp(p01, p11, a), b)
}

/// Texel words as lanes (each below 2^24, so as `i32` the same).
#[inline]
fn as_lanes(q: &[u32; 8]) -> [i32; 8] {
    let mut out = [0i32; 8];
    for (o, &t) in out.iter_mut().zip(q) {
        *o = t as i32;
    }
    out
}

/// A 2 x 3 affine map of texture coordinates: `uv' = m * (u, v, 1)` (KHR_texture_transform,
/// MTL's `-o` and `-s`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform(pub [[f32; 3]; 2]);

impl Default for UvTransform {
    fn default() -> Self {
        Self([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    }
}

impl UvTransform {
    /// KHR_texture_transform's `T * R * S`: scale, then rotate by `rotation` radians (the
    /// extension's matrix, columns `(cos, sin)` and `(-sin, cos)`), then offset.
    #[must_use]
    pub fn offset_rotation_scale(offset: Vec2, rotation: f32, scale: Vec2) -> Self {
        let (s, c) = rotation.sin_cos();
        Self([[c * scale.x, -s * scale.y, offset.x], [s * scale.x, c * scale.y, offset.y]])
    }

    /// `uv` mapped.
    #[must_use]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [a, b] = self.0;
        Vec2::new(a[0] * uv.x + a[1] * uv.y + a[2], b[0] * uv.x + b[1] * uv.y + b[2])
    }

    /// Whether it maps every coordinate to itself.
    #[must_use]
    pub fn is_identity(&self) -> bool {
        *self == Self::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(n: u32) -> Texture {
        let rgb: Vec<u8> =
            (0..n * n).flat_map(|i| if (i % n + i / n) % 2 == 0 { [255u8; 3] } else { [0u8; 3] }).collect();
        Texture::from_rgb8("checker", n, n, &rgb).unwrap()
    }

    #[test]
    fn wrap_modes_follow_opengl() {
        let r: Vec<usize> = (-3..6).map(|i| wrap_index(i, 3, Wrap::Repeat)).collect();
        assert_eq!(r, [0, 1, 2, 0, 1, 2, 0, 1, 2]);
        let c: Vec<usize> = (-3..6).map(|i| wrap_index(i, 3, Wrap::Clamp)).collect();
        assert_eq!(c, [0, 0, 0, 0, 1, 2, 2, 2, 2]);
        // Mirrored: ... 2 1 0 | 0 1 2 | 2 1 0 ...
        let m: Vec<usize> = (-3..6).map(|i| wrap_index(i, 3, Wrap::Mirror)).collect();
        assert_eq!(m, [2, 1, 0, 0, 1, 2, 2, 1, 0]);
    }

    /// [`fold_x8`] of one lane.
    fn fold(i: i32, n: i32, wrap: Wrap) -> usize {
        fold_x8(i32x8::splat(i), i32x8::splat(n), wrap).to_array()[0] as usize
    }

    #[test]
    fn folding_a_reduced_coordinate_is_the_wrap_of_its_texel() {
        for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            // Every index a reduced coordinate can make: `[0, 1]` for repeat, `[0, 2]` for
            // mirrored repeat, cut to `[-1, 2 n]` for clamp.
            for n in 1..=9 {
                let top = if wrap == Wrap::Repeat { n } else { 2 * n };
                for i in -1..=top {
                    assert_eq!(fold(i, n, wrap), wrap_index(i64::from(i), n as u32, wrap), "{wrap:?} n {n} i {i}");
                }
            }
            for n in [1u32, 2, 3, 7, 64] {
                for k in -400..400 {
                    let c = k as f32 * 0.0137 + 0.0005;
                    let r = reduce_x8(f32x8::splat(c), wrap).to_array()[0];
                    let want = wrap_index((c * n as f32).floor() as i64, n, wrap);
                    assert_eq!(fold((r * n as f32).floor() as i32, n as i32, wrap), want, "{wrap:?} n {n} at {c}");
                    // The texel after it, as bilinear filtering takes it.
                    let next = wrap_index((c * n as f32).floor() as i64 + 1, n, wrap);
                    assert_eq!(
                        fold((r * n as f32).floor() as i32 + 1, n as i32, wrap),
                        next,
                        "{wrap:?} n {n} after {c}"
                    );
                }
            }
        }
    }

    #[test]
    fn magnified_bilinear_blends_texel_centres_by_hand() {
        // Two texels, black and white: at u = 1/4 and 3/4 their centres, between them the
        // linear blend, at the edges the clamp (or the wrap back to the other).
        let t = Texture::from_rgb8("2x1", 2, 1, &[0, 0, 0, 255, 255, 255]).unwrap();
        let clamp = t.clone().with_sampler([Wrap::Clamp; 2], Filter::default());
        let s = clamp.sampler(Encoding::Linear);
        let at = |u: f32| s.sample(Vec2::new(u, 0.5), Vec2::ZERO, Vec2::ZERO).x;
        assert_eq!(at(0.25), 0.0);
        assert_eq!(at(0.75), 1.0);
        assert!((at(0.5) - 0.5).abs() < 1e-6);
        assert!((at(0.375) - 0.25).abs() < 1e-6);
        assert_eq!(at(0.1), 0.0);
        let s = t.sampler(Encoding::Linear);
        // Repeat: at u = 0 half the way from the white texel (wrapped) to the black one.
        assert!((s.sample(Vec2::new(0.0, 0.5), Vec2::ZERO, Vec2::ZERO).x - 0.5).abs() < 1e-6);
    }

    #[test]
    fn nearest_magnification_picks_the_texel_under_the_coordinate() {
        let t = checker(4).with_sampler([Wrap::Repeat; 2], Filter { mag_linear: false, ..Filter::default() });
        let s = t.sampler(Encoding::Linear);
        for (u, v, want) in [(0.1, 0.1, 1.0), (0.3, 0.1, 0.0), (0.3, 0.3, 1.0), (1.1, 0.1, 1.0), (-0.1, 0.1, 0.0)] {
            assert_eq!(s.sample(Vec2::new(u, v), Vec2::ZERO, Vec2::ZERO).x, want, "at {u}, {v}");
        }
    }

    #[test]
    fn a_constant_texture_samples_to_its_texel_exactly_at_every_level() {
        let rgb: Vec<u8> = [200u8, 100, 7].repeat(37 * 19);
        let t = Texture::from_rgb8("c", 37, 19, &rgb).unwrap();
        for encoding in [Encoding::Linear, Encoding::Srgb] {
            let s = t.sampler(encoding);
            let want = s.texel(&[200, 100, 7, 0]);
            for k in 0..12 {
                let d = Vec2::new(0.01 * (1 << k) as f32, 0.003);
                let got = s.sample(Vec2::new(0.37 * k as f32, -0.2), d, d.perp());
                assert_eq!(got, want, "step {d} in {encoding:?}");
            }
        }
    }

    #[test]
    fn minified_checkers_average_to_grey_through_the_mipmaps() {
        let t = checker(64);
        let s = t.sampler(Encoding::Linear);
        assert_eq!(s.levels.len(), 7);
        // A pixel covering 16 texels: level 4, where the 2x2 checker is already grey.
        let d = Vec2::new(16.0 / 64.0, 0.0);
        for k in 0..20 {
            let c = s.sample(Vec2::new(0.013 * k as f32, 0.029 * k as f32), d, d.perp());
            assert!((c.x - 0.5).abs() < 0.01, "{c}");
        }
        // Without mipmaps the same footprint reads single texels: black or white.
        let plain = checker(64)
            .with_sampler([Wrap::Repeat; 2], Filter { mipmap: Mipmap::None, min_linear: false, mag_linear: true });
        let s = plain.sampler(Encoding::Linear);
        let c = s.sample(Vec2::new(0.3 / 64.0, 0.3 / 64.0), d, d.perp());
        assert!(c.x == 0.0 || c.x == 1.0, "{c}");
        assert_eq!(t.mean(Encoding::Linear), Vec3::splat(128.0 / 255.0));
    }

    #[test]
    fn srgb_mipmaps_average_light_not_code_values() {
        let t = checker(2);
        // Black and white averaged in linear light is 0.5 linear: sRGB code 188, not 128.
        let s = t.sampler(Encoding::Srgb);
        assert_eq!(s.levels[1].texels[0][0], 188);
        assert_eq!(t.sampler(Encoding::Linear).levels[1].texels[0][0], 128);
    }

    #[test]
    fn texture_transform_is_offset_rotation_scale() {
        let m =
            UvTransform::offset_rotation_scale(Vec2::new(0.5, 0.25), std::f32::consts::FRAC_PI_2, Vec2::new(2.0, 3.0));
        // (1, 0) scaled to (2, 0), rotated by the extension's matrix to (0, 2), offset;
        // (0, 1) to (0, 3), then (-3, 0).
        let p = m.apply(Vec2::new(1.0, 0.0));
        assert!((p - Vec2::new(0.5, 2.25)).length() < 1e-6, "{p}");
        let q = m.apply(Vec2::new(0.0, 1.0));
        assert!((q - Vec2::new(-2.5, 0.25)).length() < 1e-6, "{q}");
        assert!(UvTransform::default().is_identity());
    }

    #[test]
    fn oversized_and_malformed_images_are_refused() {
        assert!(Texture::from_rgb8("big", MAX_SIDE + 1, 1, &[]).is_err());
        assert!(Texture::from_rgb8("zero", 0, 4, &[]).is_err());
        assert!(Texture::from_rgb8("short", 2, 2, &[0; 11]).is_err());
        assert!(Texture::from_rgb8("huge", MAX_SIDE, MAX_SIDE, &[]).is_err());
    }
}
