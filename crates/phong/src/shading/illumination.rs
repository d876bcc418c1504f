//! The Phong illumination model, in eye space, as one pure function (docs/model.md, and the
//! lecture's slides "Luz ambiente", "Reflexión difusa", "Reflexión especular").
//!
//! Symbols: `p` surface point, `n` unit normal, `l` unit vector to the light, `v` unit vector
//! to the viewer (the camera sits at the origin), `r` the mirror direction of `l`, `h` the half
//! vector, `s` the shininess exponent.

use super::SpecularModel;
use crate::color::Rgb;
use crate::light::{Light, LightKind, Viewer};
use crate::material::Material;
use crate::scene::Scene;
use glam::Vec3;
use wide::{f32x8, i32x8, CmpGe, CmpGt};

/// What lights a frame, in eye space: the scene's lights moved there, the global ambient,
/// where the viewer stands, and the specular term. Made once per frame
/// ([`Illumination::new`]); every shading model lights its points with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Illumination {
    /// The lights, in eye space ([`Light::in_view`]).
    pub lights: Vec<Light>,
    /// `Ga`.
    pub global_ambient: Rgb,
    /// Local (`V = normalize(-P)`) or infinite (`V = +Z`).
    pub viewer: Viewer,
    /// `(R.V)^s` or `(N.H)^s`.
    pub specular: SpecularModel,
    /// Whether back faces are lit with the normal reversed (the shading models do that; the
    /// functions here light the normal they are given).
    pub two_sided: bool,
}

impl Illumination {
    /// The scene's lighting seen from its camera.
    #[must_use]
    pub fn new(scene: &Scene, specular: SpecularModel) -> Self {
        let view_from_world = scene.camera.view_from_world();
        Self {
            lights: scene.lights.iter().map(|l| l.in_view(&view_from_world)).collect(),
            global_ambient: scene.global_ambient,
            viewer: scene.viewer,
            specular,
            two_sided: scene.two_sided,
        }
    }

    /// One light, given in eye space, and nothing else: the lecture's model.
    #[must_use]
    pub fn one(light: Light, specular: SpecularModel) -> Self {
        Self { lights: vec![light], global_ambient: Vec3::ZERO, viewer: Viewer::Local, specular, two_sided: false }
    }

    /// Whether `m` under this is exactly the lecture's model (one plain point light, no
    /// global ambient, no emission, a local viewer), which has its own fast kernel.
    fn is_lecture(&self, m: &Material) -> bool {
        matches!(&self.lights[..], [l] if l.is_plain_point())
            && self.global_ambient == Vec3::ZERO
            && self.viewer == Viewer::Local
            && m.ke == Vec3::ZERO
    }
}

/// One light's part of a point's colour, every quantity of docs/model.md's formula for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightTerms {
    /// `L`, unit, towards the light.
    pub l: Vec3,
    /// `N.L`.
    pub n_dot_l: f32,
    /// `R = reflect(-L, N)`, or the half vector `H = normalize(L + V)`.
    pub r_or_h: Vec3,
    /// `R.V` or `N.H`, before clamping at 0.
    pub cos: f32,
    /// The distance to a point light (none for a directional one).
    pub distance: Option<f32>,
    /// `1 / (kc + kl d + kq d^2)`, 1 for a directional light.
    pub attenuation: f32,
    /// The spot factor, 1 without a spot.
    pub spot: f32,
    /// `La Ka`.
    pub ambient: Rgb,
    /// `Kd Ld max(N.L, 0)`.
    pub diffuse: Rgb,
    /// `Ks Ls cos^s` where `N.L > 0`, else 0.
    pub specular: Rgb,
}

impl LightTerms {
    /// `att spot (ambient + diffuse + specular)`, what the light adds.
    #[must_use]
    pub fn sum(&self) -> Rgb {
        (self.attenuation * self.spot) * ((self.ambient + self.diffuse) + self.specular)
    }
}

/// A point's colour taken apart: what [`illuminate`] sums, term by term.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    /// The unit normal lit.
    pub n: Vec3,
    /// `V`, unit, towards the viewer.
    pub v: Vec3,
    /// Each light's terms.
    pub lights: Vec<LightTerms>,
    /// `Ke`.
    pub emission: Rgb,
    /// `Ka Ga`.
    pub global_ambient: Rgb,
    /// The sum, before clamping.
    pub sum: Rgb,
    /// The sum clamped to `[0, 1]`: the colour.
    pub color: Rgb,
}

/// The colour of eye-space point `p` with normal `n` (any length > 0; it is normalised here),
/// lit by `lighting` (whose lights are in eye space), clamped to `[0, 1]` per channel.
#[must_use]
#[inline]
pub fn illuminate(p: Vec3, n: Vec3, lighting: &Illumination, material: &Material) -> Rgb {
    let (n, v) = normal_and_viewer(p, n, lighting.viewer);
    // Ke + Ka Ga, then each light's att spot (La Ka + Kd Ld (L.N) + Ks Ls (R.V)^s).
    let mut color = material.ke + material.ka * lighting.global_ambient;
    for light in &lighting.lights {
        color += light_terms(p, n, v, light, material, lighting.specular).sum();
    }
    color.clamp(Vec3::ZERO, Vec3::ONE)
}

/// [`illuminate`], every term kept: for `phong probe`.
#[must_use]
pub fn explain(p: Vec3, n: Vec3, lighting: &Illumination, material: &Material) -> Explanation {
    let (n, v) = normal_and_viewer(p, n, lighting.viewer);
    let (emission, global_ambient) = (material.ke, material.ka * lighting.global_ambient);
    let lights: Vec<LightTerms> =
        lighting.lights.iter().map(|l| light_terms(p, n, v, l, material, lighting.specular)).collect();
    let sum = lights.iter().fold(emission + global_ambient, |c, t| c + t.sum());
    Explanation { n, v, lights, emission, global_ambient, sum, color: sum.clamp(Vec3::ZERO, Vec3::ONE) }
}

/// `N` normalised and `V`.
#[inline]
fn normal_and_viewer(p: Vec3, n: Vec3, viewer: Viewer) -> (Vec3, Vec3) {
    let v = match viewer {
        Viewer::Local => (-p).normalize_or_zero(), // V = normalize(-P): the camera at the origin
        Viewer::Infinite => Vec3::Z,
    };
    (n.normalize_or_zero(), v)
}

/// One light's terms at `p` (unit normal `n`, unit `v`), as docs/model.md writes them. The
/// WebGL page's `shade()` (`crates/phong-cli/web/illumination.glsl`) follows it line for line
/// and names these lines in its comments.
#[inline]
fn light_terms(p: Vec3, n: Vec3, v: Vec3, light: &Light, material: &Material, specular: SpecularModel) -> LightTerms {
    let (l, distance) = match light.kind {
        LightKind::Point { position } => {
            let d = position - p;
            (d.normalize_or_zero(), Some(d.length())) // L = normalize(Light.Position - P)
        }
        LightKind::Directional { direction } => (direction.normalize_or_zero(), None),
    };
    let attenuation = match distance {
        Some(d) if light.attenuation != Vec3::X => {
            let k = light.attenuation;
            1.0 / (k.x + k.y * d + k.z * d * d)
        }
        _ => 1.0,
    };
    let spot = light.spot.map_or(1.0, |s| {
        let cos = (-l).dot(s.direction.normalize_or_zero());
        if cos >= s.cutoff_deg.to_radians().cos() {
            cos.max(0.0).powf(s.exponent)
        } else {
            0.0
        }
    });
    let n_dot_l = n.dot(l);
    let ambient = light.la * material.ka; // Ia = La * Ka
    let diffuse = material.kd * light.ld * n_dot_l.max(0.0); // Id = Kd * Ld * (L.N)
    let (r_or_h, cos) = match specular {
        SpecularModel::Phong => {
            let r = 2.0 * n_dot_l * n - l; // R = reflect(-L, N)
            (r, r.dot(v))
        }
        SpecularModel::Blinn => {
            let h = l + v; // the lecture's H = L + V, normalised; zero length: no highlight
            if h.length_squared() > 0.0 {
                let h = h.normalize();
                (h, n.dot(h))
            } else {
                (Vec3::ZERO, 0.0)
            }
        }
    };
    // Is = Ks * Ls * (R.V)^s, or (N.H)^s with the half vector; none below the horizon.
    let specular =
        if n_dot_l > 0.0 { material.ks * light.ls * cos.max(0.0).powf(material.shininess) } else { Vec3::ZERO };
    LightTerms { l, n_dot_l, r_or_h, cos, distance, attenuation, spot, ambient, diffuse, specular }
}

/// Eight points at once: three lanes of x, y, z.
pub(crate) type Vec3x8 = [f32x8; 3];

#[inline]
fn dot8(a: Vec3x8, b: Vec3x8) -> f32x8 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `v / |v|`, or zero where `|v| = 0` (as `Vec3::normalize_or_zero`).
#[inline]
fn normalize8(v: Vec3x8) -> Vec3x8 {
    let len2 = dot8(v, v);
    let inv = len2.cmp_gt(f32x8::ZERO).blend(f32x8::ONE / len2.sqrt(), f32x8::ZERO);
    [v[0] * inv, v[1] * inv, v[2] * inv]
}

/// The highlight's cosine in eight lanes: `R.V` with `R = reflect(-L, N)`, or `N.H` with the
/// half vector (both kernels share it, so they cannot drift apart).
#[inline(always)]
fn highlight_cos8(n: Vec3x8, l: Vec3x8, v: Vec3x8, n_dot_l: f32x8, specular: SpecularModel) -> f32x8 {
    match specular {
        SpecularModel::Phong => {
            let two_nl = n_dot_l + n_dot_l;
            dot8([two_nl * n[0] - l[0], two_nl * n[1] - l[1], two_nl * n[2] - l[2]], v)
        }
        SpecularModel::Blinn => dot8(n, normalize8([l[0] + v[0], l[1] + v[1], l[2] + v[2]])),
    }
}

/// `x^s` in eight lanes, for the cosines of a highlight: `x` at most a few ulp over 1, `s`
/// at least 0. It is `exp(s ln x)` with Cephes' polynomials for `ln` and `exp`, the same as
/// `wide`'s `pow_f32x8`, less what that one spends on inputs that cannot occur here: lanes
/// below the smallest normal float (zero, negative, NaN) are taken at that float, as the
/// caller discards them, and `s ln x` is a plain product, not a compensated one, with
/// `exp` clamped to `e^-87` below (a lane that small adds nothing to a colour).
/// Its relative error is at most 7.1e-6 where `x^s` is over `1e-30`, and 1.8e-6 where it is
/// over `1e-6` (`tests::pow_unit_is_close_to_f64`; `pow_f32x8`'s: 6.5e-7 and 1.3e-7). The
/// cosine's own rounding, one ulp raised to the power `s = 128`, is already 7.6e-6. (What it
/// saves: docs/perf-notes.md, "The highlight's power".)
#[inline]
pub(crate) fn pow_unit(x: f32x8, s: f32x8) -> f32x8 {
    let splat = f32x8::splat;
    let x = x.max(splat(f32::MIN_POSITIVE));
    // x = m 2^e, with m in [sqrt(1/2), sqrt(2)) so that ln m is accurate near x = 1.
    let bits = i32x8::from(x.to_array().map(|v| v.to_bits() as i32));
    let m = f32x8::from(
        ((bits & i32x8::splat(0x007F_FFFF)) | i32x8::splat(0x3F80_0000)).to_array().map(|b| f32::from_bits(b as u32)),
    );
    let e = ((bits >> 23_i32) - i32x8::splat(127)).round_float();
    let high = m.cmp_gt(splat(std::f32::consts::SQRT_2));
    let (m, e) = (high.blend(m * splat(0.5), m), high.blend(e + f32x8::ONE, e));
    // ln(1 + t) = t - t^2 / 2 + t^3 P(t) (Cephes logf), and ln 2 in two parts (355 / 512
    // and the rest).
    let (ln2_hi, ln2_lo) = (splat(0.693_359_4), splat(-2.121_944_4e-4));
    let t = m - f32x8::ONE;
    let t2 = t * t;
    let c = |v: f32| splat(v);
    let p = estrin8(
        t,
        [
            c(0.333_333_3),
            c(-0.249_999_94),
            c(0.200_007_14),
            c(-0.166_680_57),
            c(0.142_493_23),
            c(-0.124_201_41),
            c(0.116_769_984),
            c(-0.115_146_1),
            c(0.070_376_836),
        ],
    );
    let ln = e.mul_add(ln2_hi, e.mul_add(ln2_lo, (t2 * t).mul_add(p, splat(-0.5).mul_add(t2, t))));
    // exp(y) = 2^k exp(r), k = round(y / ln 2), |r| <= ln 2 / 2; exp(r) by its Taylor series.
    let y = (s * ln).max(splat(-87.0));
    let k = (y * splat(std::f32::consts::LOG2_E)).round();
    let r = k.mul_neg_add(ln2_lo, k.mul_neg_add(ln2_hi, y));
    let r2 = r * r;
    let q = estrin5(r, [c(1.0 / 2.0), c(1.0 / 6.0), c(1.0 / 24.0), c(1.0 / 120.0), c(1.0 / 720.0), c(1.0 / 5040.0)]);
    let z = r2.mul_add(q, r + f32x8::ONE);
    // 2^k, k in [-126, 0]: a normal float's exponent field.
    let scale = (k.fast_round_int() + i32x8::splat(127)) << 23_i32;
    z * f32x8::from(scale.to_array().map(|b| f32::from_bits(b as u32)))
}

/// `c0 + c1 x + ... + c8 x^8`, by Estrin's scheme (a chain of four multiply-adds, not eight).
#[inline]
fn estrin8(x: f32x8, c: [f32x8; 9]) -> f32x8 {
    let (x2, x4) = (x * x, x * x * (x * x));
    let x8 = x4 * x4;
    let low = x2.mul_add(c[3].mul_add(x, c[2]), c[1].mul_add(x, c[0]));
    let high = x2.mul_add(c[7].mul_add(x, c[6]), c[5].mul_add(x, c[4]));
    x4.mul_add(high, x8.mul_add(c[8], low))
}

/// `c0 + c1 x + ... + c5 x^5`, by Estrin's scheme.
#[inline]
fn estrin5(x: f32x8, c: [f32x8; 6]) -> f32x8 {
    let (x2, x4) = (x * x, x * x * (x * x));
    x4.mul_add(c[5].mul_add(x, c[4]), x2.mul_add(c[3].mul_add(x, c[2]), c[1].mul_add(x, c[0])))
}

/// A material under a frame's lights, as [`illuminate_x8`] takes them, computed once per
/// material and frame: the lecture's model with its own kernel, or any other.
#[derive(Clone, Debug)]
#[expect(clippy::large_enum_variant, reason = "one per object and frame, read in place by the kernels")]
pub(crate) enum Lit {
    /// One plain point light, no global ambient or emission, a local viewer.
    One(LitOne),
    /// Anything else (docs/model.md, "Several lights").
    Many(LitMany),
}

impl Lit {
    /// `m` under `lighting` (tinted or not: [`illuminate_tinted_x8`]).
    pub(crate) fn new(lighting: &Illumination, m: &Material) -> Self {
        if lighting.is_lecture(m) {
            Self::One(LitOne::new(&lighting.lights[0], m))
        } else {
            Self::Many(LitMany::new(lighting, m))
        }
    }

    /// This, ready for tinted lanes too: the lecture's kernel then skips the power where no
    /// tinted lane's highlight can show, as it does for untinted ones.
    pub(crate) fn for_tints(self) -> Self {
        match self {
            Self::One(one) => Self::One(one.with_tint_cutoffs()),
            many => many,
        }
    }
}

/// A material under the lecture's one light: the products the kernel needs, and the cosine
/// below which a highlight cannot change a colour.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LitOne {
    position: Vec3,
    ambient: Vec3,
    kd_ld: Vec3,
    ks_ls: Vec3,
    /// The material's `Ka` and `Kd` and the light's `La` and `Ld`, for tinted reflectances.
    ka: Vec3,
    kd: Vec3,
    la: Vec3,
    ld: Vec3,
    shininess: f32,
    /// No lane at or below this cosine needs the power: see [`Lit::new`].
    cutoff: f32,
    /// For tinted lanes, the cutoffs by the binary exponent of their smallest ambient
    /// (see [`TintCutoffs`]); none: the power wherever it may show.
    tinted: Option<TintCutoffs>,
}

/// How many binary exponents below the untinted ambient's the tinted cutoffs cover (a tint
/// of 2^-24 and less computes the power).
const TINT_EXPONENTS: usize = 24;

/// [`LitOne`]'s cutoff for tinted lanes, whose ambient `La (Ka t)` is each lane's own. The
/// bound of [`LitOne::new`] holds with `a` the smallest of the lanes' ambients, and depends
/// on `a` only through its ulp, that is its binary exponent: so per channel, a cutoff for
/// each exponent from the untinted ambient's (a tint is at most 1) down, made once. A lane
/// of a larger exponent takes the top one's, which is smaller, so still exact.
#[derive(Clone, Copy, Debug)]
struct TintCutoffs {
    /// Per channel, the biased exponent of the untinted `La Ka`; `None` where `Ks Ls` is 0
    /// (the channel has no highlight to bound).
    top: [Option<u32>; 3],
    /// `cutoff[c][j]`: channel `c`'s cutoff for a smallest ambient of exponent `top - j`.
    cutoff: [[f32; TINT_EXPONENTS]; 3],
}

impl TintCutoffs {
    /// The cutoff for lanes whose smallest ambient per channel is `least`.
    #[inline]
    fn for_least(&self, least: [f32; 3]) -> f32 {
        let mut cutoff = 1.0f32;
        for ((top, cutoffs), least) in self.top.iter().zip(&self.cutoff).zip(least) {
            let Some(top) = top else { continue };
            if least.is_nan() || least < f32::MIN_POSITIVE {
                return 0.0;
            }
            let j = top.saturating_sub(least.to_bits() >> 23) as usize;
            cutoff = cutoff.min(cutoffs.get(j).copied().unwrap_or(0.0));
        }
        cutoff
    }
}

impl LitOne {
    /// `m` under `light` (a plain point light in eye space).
    ///
    /// The cutoff: a channel is `(La Ka + Kd Ld d) + Ks Ls h`, each step rounded to f32, and
    /// the first sum is at least `a = La Ka`, so its ulp is at least `a`'s. Where `|Ks Ls h|`
    /// is below half an ulp of `a`, adding it changes nothing, exactly, so the power need
    /// not be computed. That holds for `cos^s <= h_max`, a quarter of that bound (room for
    /// the error of [`pow_unit`], under 1e-5 of its value, and the product's ulp); the
    /// cutoff is `h_max^(1/s)`, rounded down.
    /// Emerald under the default light: 0.754, where the highlight stops showing (below
    /// 1/255) at 0.93.
    /// Where some `a` is not positive (plastic's is 0), or `s` is 0 (`pow(x, 0) = 1`), the
    /// cutoff is 0: the power is skipped only where no lane's cosine is positive.
    pub(crate) fn new(light: &Light, m: &Material) -> Self {
        let (ambient, ks_ls) = (light.la * m.ka, m.ks * light.ls);
        let mut h_max = f64::INFINITY;
        for (a, ks) in ambient.to_array().into_iter().zip(ks_ls.to_array()) {
            let ks = f64::from(ks.abs());
            if ks == 0.0 {
                continue; // no highlight in this channel: Ks Ls h is 0
            }
            if !(a > 0.0 && a < f32::MAX) {
                h_max = 0.0;
                break;
            }
            let half_ulp = f64::from(f32::from_bits(a.to_bits() + 1) - a) / 2.0;
            h_max = h_max.min(half_ulp / ks / 4.0);
        }
        Self {
            position: light.vector(),
            ambient,
            kd_ld: m.kd * light.ld,
            ks_ls,
            ka: m.ka,
            kd: m.kd,
            la: light.la,
            ld: light.ld,
            shininess: m.shininess,
            cutoff: cutoff_below(h_max, m.shininess),
            tinted: None,
        }
    }

    /// This, with the cutoffs for tinted lanes ([`TintCutoffs`]): for objects with vertex
    /// colours or a texture (made only for them, some dozens of powers).
    fn with_tint_cutoffs(self) -> Self {
        let mut tc = TintCutoffs { top: [None; 3], cutoff: [[0.0; TINT_EXPONENTS]; 3] };
        for c in 0..3 {
            let (a, ks) = (self.ambient[c], f64::from(self.ks_ls[c].abs()));
            if ks == 0.0 {
                continue;
            }
            if !(f32::MIN_POSITIVE..f32::MAX).contains(&a) {
                return self; // an ambient of 0 (or not normal) bounds nothing, tinted or not
            }
            let top = a.to_bits() >> 23;
            tc.top[c] = Some(top);
            for (j, cutoff) in tc.cutoff[c].iter_mut().enumerate() {
                let Some(e) = top.checked_sub(j as u32).filter(|&e| e >= 1) else { break };
                // Half an ulp of a normal float of biased exponent e: 2^(e - 127 - 24).
                let half_ulp = 2f64.powi(e as i32 - 151);
                *cutoff = cutoff_below(half_ulp / ks / 4.0, self.shininess);
            }
        }
        Self { tinted: Some(tc), ..self }
    }

    /// As [`Lit::new`], with the power computed wherever some lane's cosine is positive.
    #[cfg(test)]
    fn without_cutoff(self) -> Self {
        Self { cutoff: 0.0, tinted: None, ..self }
    }
}

/// The cosine whose power `s` is at most `h_max`, rounded down (0 for no bound).
fn cutoff_below(h_max: f64, s: f32) -> f32 {
    let exact = cutoff_exact(h_max, f64::from(s));
    let cutoff = exact as f32;
    if f64::from(cutoff) > exact {
        f32::from_bits(cutoff.to_bits() - 1) // positive: the next below
    } else {
        cutoff
    }
}

/// `h_max^(1/s)` in f64, or 0 where there is none.
fn cutoff_exact(h_max: f64, s: f64) -> f64 {
    if s > 0.0 && h_max > 0.0 {
        h_max.powf(1.0 / s).min(1.0)
    } else {
        0.0
    }
}

/// [`illuminate`] for eight points sharing one material: the same formulas, line for line,
/// on 8-wide lanes (the per-pixel kernel of Phong shading). The power is [`pow_unit`], not
/// libm's; `tests::simd_matches_scalar` holds the two together.
#[inline]
pub(crate) fn illuminate_x8(p: Vec3x8, n: Vec3x8, lit: &Lit, specular: SpecularModel) -> Vec3x8 {
    let [c] = illuminate_groups([p], [n], lit, specular);
    c
}

/// [`illuminate_x8`] for `K` groups of eight points at once.
#[inline]
pub(crate) fn illuminate_groups<const K: usize>(
    p: [Vec3x8; K],
    n: [Vec3x8; K],
    lit: &Lit,
    specular: SpecularModel,
) -> [Vec3x8; K] {
    match lit {
        Lit::One(one) => lecture_groups(p, n, None, one, specular),
        Lit::Many(many) => std::array::from_fn(|k| many_x8(p[k], n[k], many, specular)),
    }
}

/// The lecture's model for `K` groups of eight points at once, with one test of whether any
/// of them needs the power. Between that test's branches the groups' chains of square roots,
/// divisions and the power are independent, in straight-line code, so the CPU overlaps
/// them; each group alone is a chain of about 200 cycles. A lane whose group would have
/// skipped the power gets the same bits with it (see [`Lit::new`]). With a `tint` per lane,
/// `La (Ka t)` and `(Kd t) Ld` take the material's products, as [`LitOne::new`] forms them
/// for [`Material::tinted`], and the cutoff is the one for the lanes' smallest tinted
/// ambient ([`TintCutoffs`]; without them, the power wherever it may show).
#[inline]
fn lecture_groups<const K: usize>(
    p: [Vec3x8; K],
    n: [Vec3x8; K],
    tint: Option<&[Vec3x8; K]>,
    lit: &LitOne,
    specular: SpecularModel,
) -> [Vec3x8; K] {
    let splat3 = |v: Vec3| [f32x8::splat(v.x), f32x8::splat(v.y), f32x8::splat(v.z)];
    let lp = splat3(lit.position);
    // N.L and the highlight's cosine, per group.
    let geometry: [(f32x8, f32x8); K] = std::array::from_fn(|k| {
        let (p, n) = (p[k], normalize8(n[k]));
        let l = normalize8([lp[0] - p[0], lp[1] - p[1], lp[2] - p[2]]);
        let v = normalize8([-p[0], -p[1], -p[2]]);
        let n_dot_l = dot8(n, l);
        (n_dot_l, highlight_cos8(n, l, v, n_dot_l, specular))
    });
    let s = f32x8::splat(lit.shininess);
    // pow(0, 0) = 1
    let zero_pow = if lit.shininess == 0.0 { f32x8::ONE } else { f32x8::ZERO };
    // The power only where some lit lane's cosine is above the cutoff; otherwise every
    // lane's colour is what it would be with the power (see `Lit::new`), exactly.
    let cutoff = match (tint, &lit.tinted) {
        (None, _) => lit.cutoff,
        (Some(_), None) => 0.0,
        (Some(t), Some(tc)) => {
            // Each channel's smallest ambient over the lanes, formed as `channel` forms it.
            let least = |i: usize| {
                let (la, ka) = (f32x8::splat(lit.la[i]), f32x8::splat(lit.ka[i]));
                let m = t.iter().fold(f32x8::splat(f32::MAX), |m, t| m.fast_min(la * (ka * t[i])));
                m.to_array().into_iter().fold(f32::MAX, f32::min)
            };
            tc.for_least([least(0), least(1), least(2)])
        }
    };
    let cutoff = f32x8::splat(cutoff);
    let needed = geometry
        .iter()
        .fold(f32x8::ZERO, |m, &(n_dot_l, cos)| m | (cos.cmp_gt(cutoff) & n_dot_l.cmp_gt(f32x8::ZERO)))
        .any();
    std::array::from_fn(|k| {
        let (n_dot_l, cos) = geometry[k];
        let highlight = if needed { cos.cmp_gt(f32x8::ZERO).blend(pow_unit(cos, s), zero_pow) } else { zero_pow };
        let highlight = n_dot_l.cmp_gt(f32x8::ZERO).blend(highlight, f32x8::ZERO);
        let diffuse = n_dot_l.fast_max(f32x8::ZERO);
        let splat = f32x8::splat;
        let channel = |i: usize| {
            let (ambient, kd_ld) = match tint {
                None => (splat(lit.ambient[i]), splat(lit.kd_ld[i])),
                Some(t) => {
                    (splat(lit.la[i]) * (splat(lit.ka[i]) * t[k][i]), (splat(lit.kd[i]) * t[k][i]) * splat(lit.ld[i]))
                }
            };
            let c = ambient + kd_ld * diffuse + splat(lit.ks_ls[i]) * highlight;
            c.fast_max(f32x8::ZERO).fast_min(f32x8::ONE)
        };
        [channel(0), channel(1), channel(2)]
    })
}

/// One light of a [`LitMany`], in eye space, with the material's products.
#[derive(Clone, Copy, Debug)]
struct LitLight {
    /// A point light's position, or a directional light's unit direction.
    vector: Vec3,
    directional: bool,
    /// The light's own `La` and `Ld`, for tinted reflectances.
    la: Vec3,
    ld: Vec3,
    ambient: Vec3,
    kd_ld: Vec3,
    ks_ls: Vec3,
    /// `(kc, kl, kq)`, or none for `(1, 0, 0)` (and for directional lights).
    attenuation: Option<Vec3>,
    /// The unit axis, `cos(cutoff)` and the exponent.
    spot: Option<(Vec3, f32, f32)>,
}

/// A material under any lighting: `Ke + Ka Ga`, then its lights.
#[derive(Clone, Debug)]
pub(crate) struct LitMany {
    base: Vec3,
    /// The material's `Ka`, `Kd` and `Ke` and the global ambient, for tinted reflectances.
    ka: Vec3,
    kd: Vec3,
    ke: Vec3,
    global_ambient: Vec3,
    lights: Vec<LitLight>,
    shininess: f32,
    infinite: bool,
}

impl LitMany {
    fn new(lighting: &Illumination, m: &Material) -> Self {
        let lights = lighting
            .lights
            .iter()
            .map(|l| {
                let (vector, directional) = match l.kind {
                    LightKind::Point { position } => (position, false),
                    LightKind::Directional { direction } => (direction.normalize_or_zero(), true),
                };
                LitLight {
                    vector,
                    directional,
                    la: l.la,
                    ld: l.ld,
                    ambient: l.la * m.ka,
                    kd_ld: m.kd * l.ld,
                    ks_ls: m.ks * l.ls,
                    attenuation: (!directional && l.attenuation != Vec3::X).then_some(l.attenuation),
                    spot: l
                        .spot
                        .map(|s| (s.direction.normalize_or_zero(), s.cutoff_deg.to_radians().cos(), s.exponent)),
                }
            })
            .collect();
        Self {
            base: m.ke + m.ka * lighting.global_ambient,
            ka: m.ka,
            kd: m.kd,
            ke: m.ke,
            global_ambient: lighting.global_ambient,
            lights,
            shininess: m.shininess,
            infinite: lighting.viewer == Viewer::Infinite,
        }
    }
}

/// [`illuminate`] on eight lanes for any lighting: the same formulas in the same order, the
/// powers by [`pow_unit`]. Kept out of line, beside the lecture's kernel that the tiles
/// mostly run.
#[inline(never)]
fn many_x8(p: Vec3x8, n: Vec3x8, lit: &LitMany, specular: SpecularModel) -> Vec3x8 {
    many_lanes(p, n, None, lit, specular)
}

/// [`illuminate_x8`] of a material tinted per lane by `t` (vertex colours: `Ka` and `Kd`
/// times `t`, as [`Material::tinted`]). `lit` must be the general kernel's ([`Lit::new`] with
/// `tinted`).
pub(crate) fn illuminate_tinted_x8(p: Vec3x8, n: Vec3x8, t: Vec3x8, lit: &Lit, specular: SpecularModel) -> Vec3x8 {
    match lit {
        Lit::Many(many) => many_tinted_x8(p, n, t, many, specular),
        Lit::One(one) => {
            let [c] = lecture_groups([p], [n], Some(&[t]), one, specular);
            c
        }
    }
}

/// [`illuminate_tinted_x8`] for `K` groups of eight points at once.
#[inline]
pub(crate) fn illuminate_tinted_groups<const K: usize>(
    p: [Vec3x8; K],
    n: [Vec3x8; K],
    t: &[Vec3x8; K],
    lit: &Lit,
    specular: SpecularModel,
) -> [Vec3x8; K] {
    match lit {
        Lit::One(one) => lecture_groups(p, n, Some(t), one, specular),
        Lit::Many(many) => std::array::from_fn(|k| many_tinted_x8(p[k], n[k], t[k], many, specular)),
    }
}

#[inline(never)]
fn many_tinted_x8(p: Vec3x8, n: Vec3x8, t: Vec3x8, lit: &LitMany, specular: SpecularModel) -> Vec3x8 {
    many_lanes(p, n, Some(t), lit, specular)
}

/// The body of [`many_x8`] and [`many_tinted_x8`]: with a tint, each lane's `Ka t` and
/// `Kd t` take the material's place, multiplied in [`Material::tinted`]'s order and then
/// as [`LitMany::new`] multiplies the material's (`La Ka`, `Kd Ld`, `Ke + Ka Ga`), so the
/// bits are those of the tinted material.
#[inline(always)]
fn many_lanes(p: Vec3x8, n: Vec3x8, tint: Option<Vec3x8>, lit: &LitMany, specular: SpecularModel) -> Vec3x8 {
    let splat = f32x8::splat;
    let splat3 = |v: Vec3| [splat(v.x), splat(v.y), splat(v.z)];
    let n = normalize8(n);
    let v = if lit.infinite { splat3(Vec3::Z) } else { normalize8([-p[0], -p[1], -p[2]]) };
    let s = splat(lit.shininess);
    let zero_pow = if lit.shininess == 0.0 { f32x8::ONE } else { f32x8::ZERO };
    let tinted = tint.map(|t| {
        let (ka, kd) = (splat3(lit.ka), splat3(lit.kd));
        ([ka[0] * t[0], ka[1] * t[1], ka[2] * t[2]], [kd[0] * t[0], kd[1] * t[1], kd[2] * t[2]])
    });
    let mut c = match tinted {
        None => splat3(lit.base),
        Some((ka, _)) => {
            let (ke, ga) = (splat3(lit.ke), splat3(lit.global_ambient));
            [ke[0] + ka[0] * ga[0], ke[1] + ka[1] * ga[1], ke[2] + ka[2] * ga[2]]
        }
    };
    for light in &lit.lights {
        let lv = splat3(light.vector);
        let (l, distance) = if light.directional {
            (lv, f32x8::ZERO)
        } else {
            let d = [lv[0] - p[0], lv[1] - p[1], lv[2] - p[2]];
            (normalize8(d), dot8(d, d).sqrt())
        };
        let attenuation = light.attenuation.map_or(f32x8::ONE, |k| {
            f32x8::ONE / (splat(k.x) + splat(k.y) * distance + splat(k.z) * distance * distance)
        });
        let spot = light.spot.map_or(f32x8::ONE, |(axis, cutoff, exponent)| {
            let cos = -dot8(l, splat3(axis));
            let inside = cos.cmp_ge(splat(cutoff));
            inside.blend(pow_unit(cos.fast_max(f32x8::ZERO), splat(exponent)), f32x8::ZERO)
        });
        let n_dot_l = dot8(n, l);
        let cos = highlight_cos8(n, l, v, n_dot_l, specular);
        let lit_lanes = n_dot_l.cmp_gt(f32x8::ZERO);
        let highlight = if (lit_lanes & cos.cmp_gt(f32x8::ZERO)).any() {
            cos.cmp_gt(f32x8::ZERO).blend(pow_unit(cos, s), zero_pow)
        } else {
            zero_pow
        };
        let highlight = lit_lanes.blend(highlight, f32x8::ZERO);
        let diffuse = n_dot_l.fast_max(f32x8::ZERO);
        let factor = attenuation * spot;
        for (i, c) in c.iter_mut().enumerate() {
            let (ambient, kd_ld) = match tinted {
                None => (splat(light.ambient[i]), splat(light.kd_ld[i])),
                Some((ka, kd)) => (splat(light.la[i]) * ka[i], kd[i] * splat(light.ld[i])),
            };
            let terms = (ambient + kd_ld * diffuse) + splat(light.ks_ls[i]) * highlight;
            *c += factor * terms;
        }
    }
    c.map(|c| c.fast_max(f32x8::ZERO).fast_min(f32x8::ONE))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(ka: f32, kd: f32, ks: f32, s: f32) -> Material {
        Material { ka: Vec3::splat(ka), kd: Vec3::splat(kd), ks: Vec3::splat(ks), shininess: s, ke: Vec3::ZERO }
    }

    fn light_at(position: Vec3) -> Light {
        Light::point(position)
    }

    /// The lecture's model: one light in eye space.
    fn illuminate1(p: Vec3, n: Vec3, light: &Light, m: &Material, specular: SpecularModel) -> Rgb {
        illuminate(p, n, &Illumination::one(*light, specular), m)
    }

    /// A plane facing the camera, the light straight behind the camera: N.L = 1, and the
    /// mirror direction points back at the eye, so R.V = N.H = 1.
    #[test]
    fn head_on_light_gives_ambient_plus_diffuse_plus_specular() {
        let p = Vec3::new(0.0, 0.0, -3.0);
        let light = light_at(Vec3::ZERO);
        let m = mat(0.1, 0.5, 0.3, 20.0);
        for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
            let c = illuminate1(p, Vec3::Z, &light, &m, spec);
            assert!((c - Vec3::splat(0.1 + 0.5 + 0.3)).abs().max_element() < 1e-6, "{c}");
        }
        // Without specular reflectance the plane gets exactly Ka La + Kd Ld.
        let c = illuminate1(p, Vec3::Z, &light, &mat(0.0, 0.75, 0.0, 1.0), SpecularModel::Phong);
        assert_eq!(c, Vec3::splat(0.75));
    }

    /// Light at 60 degrees from the normal: diffuse is Kd * cos 60 = Kd / 2.
    #[test]
    fn diffuse_follows_lamberts_cosine() {
        let p = Vec3::ZERO + Vec3::new(0.0, 0.0, -1.0);
        let dir = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
        let light = light_at(p + 1000.0 * dir);
        let c = illuminate1(p, Vec3::Z, &light, &mat(0.0, 0.8, 0.0, 1.0), SpecularModel::Phong);
        assert!((c.x - 0.4).abs() < 1e-4, "{c}");
    }

    /// A light below the surface's horizon: no diffuse and no specular, however the viewer
    /// stands (here exactly on the mirror direction of the light).
    #[test]
    fn nothing_but_ambient_below_the_horizon() {
        let p = Vec3::new(0.0, 0.0, -2.0);
        let n = Vec3::Z;
        let light = light_at(p + Vec3::new(1.0, 0.0, -0.01)); // just under the plane
        let m = mat(0.2, 0.7, 1.0, 1.0);
        for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
            assert_eq!(illuminate1(p, n, &light, &m, spec), Vec3::splat(0.2));
        }
    }

    /// For a viewer on the normal, Phong's highlight peaks where the light is on the normal too
    /// (R = V), and Blinn's at the same place (H = N). Off-peak, with the light at angle θ from
    /// the normal and the viewer on it: R.V = cos θ, N.H = cos(θ/2).
    #[test]
    fn phong_and_blinn_highlights_peak_and_fall_off_as_closed_forms_say() {
        let p = Vec3::new(0.0, 0.0, -1000.0); // far away: directions barely change over the test
        let n = Vec3::Z;
        let s = 8.0;
        let m = mat(0.0, 0.0, 1.0, s);
        let at = |theta: f32| {
            let dir = Vec3::new(theta.sin(), 0.0, theta.cos());
            light_at(p + 1.0e6 * dir)
        };
        for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
            let peak = illuminate1(p, n, &at(0.0), &m, spec).x;
            assert!((peak - 1.0).abs() < 1e-5);
            assert!(illuminate1(p, n, &at(0.2), &m, spec).x < peak);
        }
        let theta = 0.5f32;
        let phong = illuminate1(p, n, &at(theta), &m, SpecularModel::Phong).x;
        let blinn = illuminate1(p, n, &at(theta), &m, SpecularModel::Blinn).x;
        assert!((phong - theta.cos().powf(s)).abs() < 1e-3, "{phong}");
        assert!((blinn - (theta / 2.0).cos().powf(s)).abs() < 1e-3, "{blinn}");
        assert!(blinn > phong, "the half-vector highlight is wider for the same exponent");
    }

    /// With exponent 0 the highlight is Ks Ls wherever N.L > 0, even when R.V <= 0
    /// (docs/model.md takes pow(0, 0) as 1).
    #[test]
    fn zero_exponent_is_a_flat_highlight() {
        let p = Vec3::new(0.0, 0.0, -1.0);
        let light = light_at(p + Vec3::new(1.0, 0.0, 0.001)); // grazing
        let c = illuminate1(p, Vec3::Z, &light, &mat(0.0, 0.0, 0.5, 0.0), SpecularModel::Phong);
        assert!((c.x - 0.5).abs() < 1e-6);
    }

    /// The 8-wide kernel agrees with the scalar definition to well under 1/255, over random
    /// points, normals, lights and both specular models, including grazing and back-facing.
    #[test]
    fn simd_matches_scalar() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let mut worst = 0f32;
        for round in 0..2000 {
            let m = Material {
                ka: Vec3::new(rnd().abs(), rnd().abs(), rnd().abs()) * 0.3,
                kd: Vec3::new(rnd().abs(), rnd().abs(), rnd().abs()),
                ks: Vec3::new(rnd().abs(), rnd().abs(), rnd().abs()),
                shininess: if round % 50 == 0 { 0.0 } else { 128.0 * rnd().abs() },
                ke: Vec3::ZERO,
            };
            let light = light_at(Vec3::new(rnd(), rnd(), rnd()) * 10.0);
            let spec = if round % 2 == 0 { SpecularModel::Phong } else { SpecularModel::Blinn };
            let pts: Vec<(Vec3, Vec3)> =
                (0..8).map(|_| (Vec3::new(rnd(), rnd(), rnd() - 3.0), Vec3::new(rnd(), rnd(), rnd()))).collect();
            let lane = |f: &dyn Fn(&(Vec3, Vec3)) -> f32| f32x8::from(std::array::from_fn::<f32, 8, _>(|i| f(&pts[i])));
            let p = [lane(&|q| q.0.x), lane(&|q| q.0.y), lane(&|q| q.0.z)];
            let n = [lane(&|q| q.1.x), lane(&|q| q.1.y), lane(&|q| q.1.z)];
            let out = illuminate_x8(p, n, &Lit::One(LitOne::new(&light, &m)), spec).map(|c| c.to_array());
            for (i, (pi, ni)) in pts.iter().enumerate() {
                let want = illuminate1(*pi, *ni, &light, &m, spec);
                let got = Vec3::new(out[0][i], out[1][i], out[2][i]);
                worst = worst.max((want - got).abs().max_element());
            }
        }
        assert!(worst < 1e-4, "worst difference {worst}");
    }

    /// The power against f64's, over cosines from 1e-4 to a few ulp over 1 (denser near 1,
    /// where highlights are) and exponents from 0 to 128, the range of `128 shininess`.
    #[test]
    fn pow_unit_is_close_to_f64() {
        let mut worst = 0f64;
        let mut worst_visible = 0f64; // where x^s > 1e-6: what a highlight can show
        let exponents = [0.0, 0.3, 1.0, 2.5, 10.0, 12.8, 76.8, 89.6, 100.0, 128.0];
        for (i, &s) in exponents.iter().enumerate() {
            for j in 0..20_000 {
                let u = j as f32 / 20_000.0;
                let xs: [f32; 8] = std::array::from_fn(|k| {
                    let v = (u + k as f32 / 160_000.0).min(1.0);
                    match (i + k) % 3 {
                        0 => 1.0 - v * v * 0.9999,                            // dense near 1
                        1 => f32::from_bits(1.0f32.to_bits() + k as u32 % 3), // 1 and just over
                        _ => 1e-4f32.powf(v),                                 // 1e-4 .. 1, log-spaced
                    }
                });
                let got = pow_unit(f32x8::from(xs), f32x8::splat(s)).to_array();
                for (x, got) in xs.into_iter().zip(got) {
                    let want = f64::from(x).powf(f64::from(s));
                    assert!(got.is_finite() && got >= 0.0, "{x}^{s} = {got}");
                    let error = (f64::from(got) - want).abs() / want;
                    if want > 1e-6 {
                        worst_visible = worst_visible.max(error);
                    }
                    if want > 1e-30 {
                        worst = worst.max(error);
                    } else {
                        assert!(got < 1e-29, "{x}^{s} = {got}, not {want}");
                    }
                }
            }
        }
        // Measured: 7.1e-6 and 1.8e-6 (`pow_f32x8`: 6.5e-7 and 1.3e-7).
        assert!(worst < 1e-5 && worst_visible < 2.5e-6, "worst relative errors {worst}, {worst_visible}");
        // Lanes the caller discards stay finite: zero, negative, subnormal, NaN.
        let odd = f32x8::from([0.0, -0.5, -1.0, 1e-40, f32::NAN, 0.5, 1.0, -0.0]);
        let got = pow_unit(odd, f32x8::splat(76.8)).to_array();
        assert!(got.iter().all(|v| v.is_finite()), "{got:?}");
        assert_eq!(got[6], 1.0);
    }

    #[test]
    fn cutoff_is_where_a_highlight_falls_below_half_an_ulp_of_the_ambient() {
        // Emerald under the default light: the smallest ambient channels, 0.022 and 0.02, lie
        // in [2^-6, 2^-5), so half an ulp is 2^-30; over Ks = 0.63 and the margin of 4,
        // h_max = 3.6957e-10, and h_max^(1 / 76.8) = exp(-21.7187 / 76.8) = 0.75366.
        let emerald = Material::named("emerald").unwrap();
        let cutoff = LitOne::new(&Light::default(), &emerald).cutoff;
        assert!((cutoff - 0.75366).abs() < 2e-4, "{cutoff}");
        // No ambient (plastic), or a zero exponent: no cutoff.
        assert_eq!(LitOne::new(&Light::default(), &Material::named("plastic").unwrap()).cutoff, 0.0);
        assert_eq!(LitOne::new(&Light::default(), &Material { shininess: 0.0, ..emerald }).cutoff, 0.0);
    }

    /// Eight lanes at `at`, lit from far away in the xz plane so that N.L is about `e` and
    /// the highlight's cosine about `c` for `spec`, the normals' angles `phi` jittered by
    /// `jitter` (eight values in [-1/2, 1/2], times 0.004 rad): the light, the points, the
    /// normals, the angles and the light's angle `lambda` from V. (For R.V, `lambda = 2A -
    /// C`, `phi = A - C`; for N.H, `lambda = 2A + 2C`, `phi = A + 2C`; `A = acos e`, `C =
    /// acos c`.)
    fn lanes_near(
        at: Vec3,
        (e, c): (f32, f32),
        spec: SpecularModel,
        jitter: [f32; 8],
    ) -> (Light, Vec3x8, Vec3x8, [f32; 8], f32) {
        let (a, b) = (e.acos(), c.acos());
        let (lambda, phi) = match spec {
            SpecularModel::Phong => (2.0 * a - b, a - b),
            SpecularModel::Blinn => (2.0 * (a + b), a + 2.0 * b),
        };
        let light = Light::point(at + 1.0e4 * Vec3::new(lambda.sin(), 0.0, lambda.cos()));
        let phi = jitter.map(|j| phi + 0.004 * j);
        let p = [f32x8::splat(at.x), f32x8::splat(at.y), f32x8::splat(at.z)];
        let n = [f32x8::from(phi.map(f32::sin)), f32x8::ZERO, f32x8::from(phi.map(f32::cos))];
        (light, p, n, phi, lambda)
    }

    #[test]
    fn skipping_the_power_below_the_cutoff_changes_no_bit() {
        // Eight lanes at P = (0, 0, -3), so V = +z, lit from the direction at angle `lambda`
        // from V in the xz plane, with normals at angles `phi` near one that gives the wanted
        // N.L = e and highlight cosine c: for R.V, lambda = 2A - C and phi = A - C; for N.H,
        // lambda = 2A + 2C and phi = A + 2C (A = acos e, C = acos c). Small e makes the
        // diffuse term small, so the colour sits near the ambient, where the bound is tight.
        // The cosines reach up to the cutoff (the power is skipped) or a little past it, and
        // the colours must be those computed with the power, bit for bit.
        let mut seed = 7u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut materials: Vec<Material> = crate::material::LIBRARY.iter().map(|r| r.material).collect();
        for _ in 0..200 {
            let ambient = if rnd() < 0.3 { 1e-3 } else { 0.3 };
            let v = |r: &mut dyn FnMut() -> f32, k: f32| Vec3::new(r() * k, r() * k, r() * k);
            materials.push(Material {
                ka: v(&mut rnd, ambient),
                kd: v(&mut rnd, 1.0),
                ks: v(&mut rnd, 1.0),
                shininess: 128.0 * rnd(),
                ke: Vec3::ZERO,
            });
        }
        let at = Vec3::new(0.0, 0.0, -3.0);
        let (mut below, mut batches) = (0, 0);
        for m in &materials {
            let cutoff = LitOne::new(&Light::default(), m).cutoff;
            for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
                for round in 0..40 {
                    let reach = if round % 4 == 0 { 1.05 } else { 1.0 };
                    let e = if round % 2 == 0 { 1e-4 + 0.01 * rnd() } else { rnd() };
                    let c = (cutoff * reach * rnd()).clamp(1e-4, 0.9999);
                    let jitter = std::array::from_fn(|_| rnd() - 0.5);
                    let (light, p, n, phi, lambda) = lanes_near(at, (e, c), spec, jitter);
                    let lit = LitOne::new(&light, m);
                    let with = illuminate_x8(p, n, &Lit::One(lit), spec).map(|c| c.to_array().map(f32::to_bits));
                    let without = illuminate_x8(p, n, &Lit::One(lit.without_cutoff()), spec)
                        .map(|c| c.to_array().map(f32::to_bits));
                    assert_eq!(with, without, "{m:?} {spec:?} e {e} c {c}");
                    batches += 1;
                    // The cosines the lanes got (to a few ulp).
                    let highest = phi
                        .iter()
                        .map(|&f| {
                            if spec == SpecularModel::Phong {
                                (2.0 * f - lambda).cos()
                            } else {
                                (lambda / 2.0 - f).cos()
                            }
                        })
                        .fold(f32::MIN, f32::max);
                    below += usize::from(highest < 0.999 * cutoff);
                }
            }
        }
        assert!(below > batches / 2, "{below} of {batches} batches were below the cutoff");
    }

    /// The tinted lanes' cutoffs change no bit either: random materials under random tints
    /// (some tiny, some 0), with highlight cosines up to the cutoff of the lanes' smallest
    /// ambient or a little past it, against the power computed everywhere; and they skip it.
    #[test]
    fn skipping_the_power_below_the_tinted_cutoff_changes_no_bit() {
        let mut seed = 11u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let at = Vec3::new(0.0, 0.0, -3.0);
        let (mut skipped, mut batches) = (0, 0);
        for i in 0..300 {
            let v = |r: &mut dyn FnMut() -> f32, k: f32| Vec3::new(r() * k, r() * k, r() * k);
            let dim = if rnd() < 0.3 { 1e-3 } else { 0.3 };
            let m = match i {
                0..12 => crate::material::LIBRARY[i].material,
                _ => Material {
                    ka: v(&mut rnd, dim),
                    kd: v(&mut rnd, 1.0),
                    ks: v(&mut rnd, 1.0),
                    shininess: 128.0 * rnd(),
                    ke: Vec3::ZERO,
                },
            };
            // A tint scale per batch: whole, halved, dark, nearly black.
            let scale = [1.0, 0.5, 0.05, 1e-3][i % 4];
            for spec in [SpecularModel::Phong, SpecularModel::Blinn] {
                for round in 0..8 {
                    let t: [[f32; 8]; 3] = std::array::from_fn(|_| {
                        std::array::from_fn(|_| if rnd() < 0.02 { 0.0 } else { scale * (0.5 + 0.5 * rnd()) })
                    });
                    let t = t.map(f32x8::from);
                    let probe = LitOne::new(&Light::default(), &m).with_tint_cutoffs();
                    let least = |c: usize| {
                        t[c].to_array().map(|t| probe.la[c] * (probe.ka[c] * t)).into_iter().fold(f32::MAX, f32::min)
                    };
                    let cutoff = probe.tinted.map_or(0.0, |tc| tc.for_least([least(0), least(1), least(2)]));
                    let reach = if round % 4 == 0 { 1.05 } else { 1.0 };
                    let e = if round % 2 == 0 { 1e-4 + 0.01 * rnd() } else { rnd() };
                    let c = (cutoff * reach * rnd()).clamp(1e-4, 0.9999);
                    let jitter = std::array::from_fn(|_| rnd() - 0.5);
                    let (light, p, n, _, _) = lanes_near(at, (e, c), spec, jitter);
                    let lit = LitOne::new(&light, &m);
                    let bits = |c: Vec3x8| c.map(|c| c.to_array().map(f32::to_bits));
                    let with = bits(illuminate_tinted_x8(p, n, t, &Lit::One(lit.with_tint_cutoffs()), spec));
                    let without = bits(illuminate_tinted_x8(p, n, t, &Lit::One(lit.without_cutoff()), spec));
                    assert_eq!(with, without, "{m:?} {spec:?} tint {scale} e {e} c {c}");
                    batches += 1;
                    skipped += usize::from(cutoff > 0.0 && reach == 1.0);
                }
            }
        }
        assert!(skipped > batches / 3, "{skipped} of {batches} batches could skip the power");
    }

    #[test]
    fn channels_are_independent_and_clamped() {
        let m = Material {
            ka: Vec3::new(1.0, 0.0, 0.5),
            kd: Vec3::new(1.0, 0.0, 0.0),
            ks: Vec3::ZERO,
            shininess: 1.0,
            ke: Vec3::ZERO,
        };
        let c = illuminate1(Vec3::new(0.0, 0.0, -1.0), Vec3::Z, &light_at(Vec3::ZERO), &m, SpecularModel::Phong);
        assert_eq!(c, Vec3::new(1.0, 0.0, 0.5));
    }
}
