//! Materials: the lecture's table of 12 (Esmeralda ... Goma) and the rest of the classic SGI
//! teapots table, looked up by English or Spanish name, with or without accents.
//!
//! Values are those of `shared/peers/materials.json`: the lecture's 12 exactly as it prints
//! them (two decimals), the others at full precision. The shininess exponent is `128 α`, where
//! `α` is the lecture's normalised value (emerald: α = 0.6, exponent 76.8).

use crate::color::Rgb;
use crate::error::{Error, Result};
use glam::Vec3;

/// The reflectances of a surface in the Phong model, and its shininess exponent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient reflectance `Ka`.
    pub ka: Rgb,
    /// Diffuse reflectance `Kd`.
    pub kd: Rgb,
    /// Specular reflectance `Ks`.
    pub ks: Rgb,
    /// The specular exponent `s` (`128 α` in the lecture's terms).
    pub shininess: f32,
    /// Emission `Ke`, added to the colour whatever the lights (0 in every library material).
    pub ke: Rgb,
}

impl Default for Material {
    /// The lecture's gold, the default of `phong render`.
    fn default() -> Self {
        Self::named("gold").expect("gold is in the table")
    }
}

/// One row of the material library.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamedMaterial {
    /// The canonical (English, snake_case) name.
    pub name: &'static str,
    /// Other names it answers to (the lecture's Spanish first).
    pub aliases: &'static [&'static str],
    /// Whether the lecture's own table lists it.
    pub in_lecture: bool,
    /// Its values.
    pub material: Material,
}

const fn m(ka: [f32; 3], kd: [f32; 3], ks: [f32; 3], shininess: f32) -> Material {
    Material { ka: Vec3::from_array(ka), kd: Vec3::from_array(kd), ks: Vec3::from_array(ks), shininess, ke: Vec3::ZERO }
}

const fn row(
    name: &'static str,
    aliases: &'static [&'static str],
    in_lecture: bool,
    material: Material,
) -> NamedMaterial {
    NamedMaterial { name, aliases, in_lecture, material }
}

/// The library, the lecture's 12 first in the lecture's order.
#[expect(clippy::excessive_precision, reason = "the values as published, digit for digit")]
pub const LIBRARY: &[NamedMaterial] = &[
    row("emerald", &["esmeralda"], true, m([0.022, 0.17, 0.02], [0.08, 0.61, 0.08], [0.63, 0.73, 0.63], 76.8)),
    row("jade", &[], true, m([0.14, 0.22, 0.16], [0.54, 0.89, 0.63], [0.32, 0.32, 0.32], 12.8)),
    row("obsidian", &["obsidiana"], true, m([0.05, 0.05, 0.07], [0.18, 0.17, 0.23], [0.33, 0.33, 0.35], 38.4)),
    row("pearl", &["perla"], true, m([0.25, 0.21, 0.21], [1.0, 0.83, 0.83], [0.3, 0.3, 0.3], 11.52)),
    row("ruby", &["rubí"], true, m([0.18, 0.01, 0.01], [0.61, 0.04, 0.04], [0.73, 0.63, 0.63], 76.8)),
    row("turquoise", &["turquesa"], true, m([0.1, 0.19, 0.17], [0.39, 0.74, 0.69], [0.29, 0.31, 0.31], 12.8)),
    row("bronze", &["bronce"], true, m([0.21, 0.13, 0.05], [0.71, 0.43, 0.18], [0.39, 0.27, 0.17], 25.6)),
    row("copper", &["cobre"], true, m([0.19, 0.07, 0.02], [0.71, 0.27, 0.08], [0.26, 0.14, 0.09], 12.8)),
    row("gold", &["oro"], true, m([0.25, 0.2, 0.07], [0.75, 0.61, 0.23], [0.63, 0.56, 0.37], 51.2)),
    row("silver", &["plata"], true, m([0.2, 0.2, 0.2], [0.51, 0.51, 0.51], [0.51, 0.51, 0.51], 51.2)),
    row("plastic", &["plástico"], true, m([0.0, 0.0, 0.0], [0.55, 0.55, 0.55], [0.7, 0.7, 0.7], 32.0)),
    row("rubber", &["goma"], true, m([0.05, 0.05, 0.05], [0.5, 0.5, 0.5], [0.7, 0.7, 0.7], 10.24)),
    row(
        "brass",
        &["latón"],
        false,
        m([0.329412, 0.223529, 0.027451], [0.780392, 0.568627, 0.113725], [0.992157, 0.941176, 0.807843], 27.897436),
    ),
    row("chrome", &["cromo"], false, m([0.25, 0.25, 0.25], [0.4, 0.4, 0.4], [0.774597, 0.774597, 0.774597], 76.8)),
    row("black_plastic", &["plástico_negro"], false, m([0.0, 0.0, 0.0], [0.01, 0.01, 0.01], [0.5, 0.5, 0.5], 32.0)),
    row(
        "cyan_plastic",
        &["plástico_cian"],
        false,
        m([0.0, 0.1, 0.06], [0.0, 0.50980392, 0.50980392], [0.50196078, 0.50196078, 0.50196078], 32.0),
    ),
    row("green_plastic", &["plástico_verde"], false, m([0.0, 0.0, 0.0], [0.1, 0.35, 0.1], [0.45, 0.55, 0.45], 32.0)),
    row("red_plastic", &["plástico_rojo"], false, m([0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.7, 0.6, 0.6], 32.0)),
    row("white_plastic", &["plástico_blanco"], false, m([0.0, 0.0, 0.0], [0.55, 0.55, 0.55], [0.7, 0.7, 0.7], 32.0)),
    row("yellow_plastic", &["plástico_amarillo"], false, m([0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.6, 0.6, 0.5], 32.0)),
    row("black_rubber", &["goma_negra"], false, m([0.02, 0.02, 0.02], [0.01, 0.01, 0.01], [0.4, 0.4, 0.4], 10.0)),
    row("cyan_rubber", &["goma_cian"], false, m([0.0, 0.05, 0.05], [0.4, 0.5, 0.5], [0.04, 0.7, 0.7], 10.0)),
    row("green_rubber", &["goma_verde"], false, m([0.0, 0.05, 0.0], [0.4, 0.5, 0.4], [0.04, 0.7, 0.04], 10.0)),
    row("red_rubber", &["goma_roja"], false, m([0.05, 0.0, 0.0], [0.5, 0.4, 0.4], [0.7, 0.04, 0.04], 10.0)),
    row("white_rubber", &["goma_blanca"], false, m([0.05, 0.05, 0.05], [0.5, 0.5, 0.5], [0.7, 0.7, 0.7], 10.0)),
    row("yellow_rubber", &["goma_amarilla"], false, m([0.05, 0.05, 0.0], [0.5, 0.5, 0.4], [0.7, 0.7, 0.04], 10.0)),
    row(
        "polished_bronze",
        &["bronce_pulido"],
        false,
        m([0.25, 0.148, 0.06475], [0.4, 0.2368, 0.1036], [0.774597, 0.458561, 0.200621], 76.8),
    ),
    row(
        "polished_copper",
        &["cobre_pulido"],
        false,
        m([0.2295, 0.08825, 0.0275], [0.5508, 0.2118, 0.066], [0.580594, 0.223257, 0.0695701], 51.2),
    ),
    row(
        "polished_gold",
        &["oro_pulido"],
        false,
        m([0.24725, 0.2245, 0.0645], [0.34615, 0.3143, 0.0903], [0.797357, 0.723991, 0.208006], 83.2),
    ),
    row(
        "polished_silver",
        &["plata_pulida"],
        false,
        m([0.23125, 0.23125, 0.23125], [0.2775, 0.2775, 0.2775], [0.773911, 0.773911, 0.773911], 89.6),
    ),
    row(
        "pewter",
        &["peltre"],
        false,
        m([0.105882, 0.058824, 0.113725], [0.427451, 0.470588, 0.541176], [0.333333, 0.333333, 0.521569], 9.84615),
    ),
];

/// Folds a name for lookup: lower case, accents dropped, spaces and hyphens as `_`.
fn fold(name: &str) -> String {
    name.trim()
        .chars()
        .flat_map(char::to_lowercase)
        .map(|c| match c {
            'á' | 'à' | 'ä' | 'â' => 'a',
            'é' | 'è' | 'ë' | 'ê' => 'e',
            'í' | 'ì' | 'ï' | 'î' => 'i',
            'ó' | 'ò' | 'ö' | 'ô' => 'o',
            'ú' | 'ù' | 'ü' | 'û' => 'u',
            ' ' | '-' => '_',
            c => c,
        })
        .collect()
}

/// Levenshtein distance, for suggesting names.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

impl Material {
    /// The library entry called `name` (English or Spanish, any case, accents optional).
    ///
    /// # Errors
    /// [`Error::UnknownMaterial`] with the nearest names when there is none.
    pub fn named(name: &str) -> Result<Self> {
        lookup(name).map(|row| row.material)
    }

    /// The material a file's vertex colours tint where the file has no material of its own:
    /// docs/model.md's glTF rule for a white dielectric of roughness 1/2 (`Kd = 1`, so a
    /// vertex colour becomes `Kd` itself; `Ka = Kd / 4`, `Ks = 0.04`, exponent 30).
    pub const FOR_COLORS: Self =
        Self { ka: Vec3::splat(0.25), kd: Vec3::ONE, ks: Vec3::splat(0.04), shininess: 30.0, ke: Vec3::ZERO };

    /// This material under the tint `t` (a vertex colour): `Ka` and `Kd` multiplied by it,
    /// channel by channel, the rest as it is (docs/model.md, "Vertex colours"). The
    /// renderer computes these products per pixel or vertex in this same order, so a mesh
    /// of one colour draws as the material tinted by it, bit for bit.
    #[must_use]
    pub fn tinted(&self, t: Rgb) -> Self {
        Self { ka: self.ka * t, kd: self.kd * t, ..*self }
    }

    /// Whether every value is finite, reflectances are in `[0, 1]` and the exponent is `>= 0`.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the first field out of range.
    pub fn validate(&self) -> Result<()> {
        for (what, k) in [("Ka", self.ka), ("Kd", self.kd), ("Ks", self.ks)] {
            if !k.is_finite() || k.min_element() < 0.0 || k.max_element() > 1.0 {
                return Err(Error::invalid(what, format!("{k} is not in [0, 1]")));
            }
        }
        if !self.ke.is_finite() || self.ke.min_element() < 0.0 {
            return Err(Error::invalid("Ke", format!("{} is not finite and at least 0", self.ke)));
        }
        if !self.shininess.is_finite() || self.shininess < 0.0 {
            return Err(Error::invalid("shininess", format!("{} is not a finite number >= 0", self.shininess)));
        }
        Ok(())
    }
}

/// The library row called `name`, or an error suggesting the nearest names.
///
/// # Errors
/// [`Error::UnknownMaterial`].
pub fn lookup(name: &str) -> Result<&'static NamedMaterial> {
    let key = fold(name);
    let names = |row: &'static NamedMaterial| std::iter::once(row.name).chain(row.aliases.iter().copied());
    if let Some(row) = LIBRARY.iter().find(|row| names(row).any(|n| fold(n) == key)) {
        return Ok(row);
    }
    let mut near: Vec<(usize, &str)> = LIBRARY
        .iter()
        .flat_map(|row| names(row).map(|n| (edit_distance(&key, &fold(n)), row.name)))
        .filter(|&(d, _)| d <= 2.max(key.chars().count() / 3))
        .collect();
    near.sort_unstable();
    let mut suggestions: Vec<String> = Vec::new();
    for (_, n) in near {
        if !suggestions.iter().any(|s| s == n) && suggestions.len() < 3 {
            suggestions.push(n.to_owned());
        }
    }
    Err(Error::UnknownMaterial { name: name.to_owned(), suggestions })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lecture_has_twelve_and_shininess_is_128_alpha() {
        assert_eq!(LIBRARY.iter().filter(|r| r.in_lecture).count(), 12);
        // The lecture's α for emerald is 0.6, for pearl 0.09, for rubber 0.08.
        assert_eq!(Material::named("emerald").unwrap().shininess, 128.0 * 0.6);
        assert!((Material::named("perla").unwrap().shininess - 128.0 * 0.09).abs() < 1e-5);
        assert!((Material::named("goma").unwrap().shininess - 128.0 * 0.08).abs() < 1e-5);
    }

    #[test]
    fn names_in_both_languages_any_case_any_accent() {
        let gold = Material::named("gold").unwrap();
        for n in ["oro", "ORO", " Gold "] {
            assert_eq!(Material::named(n).unwrap(), gold);
        }
        let ruby = Material::named("ruby").unwrap();
        for n in ["Rubí", "rubi", "RUBÍ"] {
            assert_eq!(Material::named(n).unwrap(), ruby);
        }
        assert_eq!(Material::named("Plástico").unwrap(), Material::named("white plastic").unwrap());
        assert_eq!(Material::named("black-rubber").unwrap().kd, Vec3::splat(0.01));
    }

    #[test]
    fn unknown_names_suggest_the_nearest() {
        match Material::named("gol") {
            Err(Error::UnknownMaterial { suggestions, .. }) => assert_eq!(suggestions[0], "gold"),
            other => panic!("{other:?}"),
        }
        match Material::named("esmerald") {
            Err(Error::UnknownMaterial { suggestions, .. }) => assert_eq!(suggestions, ["emerald"]),
            other => panic!("{other:?}"),
        }
        let msg = Material::named("xyzzyplugh").unwrap_err().to_string();
        assert!(msg.contains("phong materials"), "{msg}");
    }

    #[test]
    fn every_row_is_valid_and_names_are_unique() {
        let mut seen = std::collections::HashSet::new();
        for row in LIBRARY {
            row.material.validate().unwrap();
            for n in std::iter::once(row.name).chain(row.aliases.iter().copied()) {
                assert!(seen.insert(fold(n)), "{n} twice");
            }
        }
    }
}
