//! Wavefront MTL files, an OBJ file's materials: literally the Phong model (`Ka`, `Kd`,
//! `Ks`, `Ns`, and `Ke`), one per `newmtl`. `illum 0` is colour only (`Kd` shown as it is),
//! `illum 1` has no highlight, 2 and above are Phong. Anything else is noted and ignored;
//! a malformed statement is a warning that names its line, never a failed mesh. `map_Kd`
//! (or, without it, `map_Ka`) is the colour texture, with its `-o`, `-s` and `-clamp`
//! options.

use crate::material::Material;
use glam::Vec3;

/// A material statement's defaults where the file leaves them out: a mid-grey diffuse
/// surface (`Ka 0.2`, `Kd 0.8`, no highlight, `Ns 10`).
fn unset() -> Material {
    Material { ka: Vec3::splat(0.2), kd: Vec3::splat(0.8), ks: Vec3::ZERO, shininess: 10.0, ke: Vec3::ZERO }
}

/// A material's colour texture as the MTL file names it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TextureMap {
    /// The image file, as written (relative to the MTL file).
    pub file: String,
    /// `-o` and `-s`, as a map of phong's coordinates (row 0 of the image at `v = 0`; MTL's
    /// apply to OBJ's, whose `v` points up).
    pub transform: crate::texture::UvTransform,
    /// `-clamp on`: clamp to the edge, else repeat.
    pub clamp: bool,
}

/// The options of a `map_*` statement and how many values each takes (MTL spec; only `-o`,
/// `-s` and `-clamp` change what phong draws).
const MAP_OPTIONS: &[(&str, usize)] = &[
    ("-blendu", 1),
    ("-blendv", 1),
    ("-bm", 1),
    ("-boost", 1),
    ("-cc", 1),
    ("-clamp", 1),
    ("-imfchan", 1),
    ("-mm", 2),
    ("-o", 3),
    ("-s", 3),
    ("-t", 3),
    ("-texres", 1),
    ("-type", 1),
];

/// A `map_Kd` statement's words: its options, then the file name (which may hold spaces).
fn texture_map(words: &[&str]) -> Result<TextureMap, String> {
    let (mut offset, mut scale, mut clamp) = ([0.0f32; 2], [1.0f32; 2], false);
    let mut at = 0;
    while let Some(&(name, n)) = words.get(at).and_then(|w| MAP_OPTIONS.iter().find(|(o, _)| o == w)) {
        // `-o`, `-s` and `-t` take 1 to 3 numbers: as many as follow.
        let values: Vec<&str> = if n == 3 {
            words[at + 1..].iter().take(3).take_while(|w| w.parse::<f32>().is_ok()).copied().collect()
        } else {
            words[at + 1..].iter().take(n).copied().collect()
        };
        if values.is_empty() || (n != 3 && values.len() < n) {
            return Err(format!("{name} without its value"));
        }
        let num =
            |k: usize, d: f32| values.get(k).and_then(|w| w.parse::<f32>().ok()).filter(|v| v.is_finite()).unwrap_or(d);
        match name {
            "-o" => offset = [num(0, 0.0), num(1, 0.0)],
            "-s" => scale = [num(0, 1.0), num(1, 1.0)],
            "-clamp" => clamp = values[0] == "on",
            _ => {}
        }
        at += 1 + values.len();
    }
    let file = words[at.min(words.len())..].join(" ");
    if file.is_empty() {
        return Err("an image file name".into());
    }
    // OBJ's (u, v_up) maps to (s u + o, s v_up + o); phong's v is 1 - v_up on both sides.
    let transform =
        crate::texture::UvTransform([[scale[0], 0.0, offset[0]], [0.0, scale[1], 1.0 - scale[1] - offset[1]]]);
    Ok(TextureMap { file, transform, clamp })
}

/// A `newmtl`: its name, its material and its colour texture.
pub(crate) type Named = (String, Material, Option<TextureMap>);

/// The materials of MTL `text` (`file` names it in warnings), in order, each with its
/// colour texture if it names one, and what was ignored or wrong.
pub(crate) fn parse_mtl(text: &str, file: &str) -> (Vec<Named>, Vec<String>) {
    let (mut out, mut warnings): (Vec<Named>, Vec<String>) = (Vec::new(), Vec::new());
    // `map_Ka` where the material has no `map_Kd`.
    let mut ambient_maps: Vec<(usize, TextureMap)> = Vec::new();
    let mut ignored: Vec<&str> = Vec::new();
    let mut illum: Vec<(usize, u32)> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        let bad = |what: &str| format!("{file} line {}: {key}: expected {what}", i + 1);
        if key == "newmtl" {
            out.push((rest.join(" "), unset(), None));
            continue;
        }
        let at = out.len().wrapping_sub(1);
        let Some((_, m, map)) = out.last_mut() else {
            warnings.push(format!("{file} line {}: {key} before any newmtl, ignored", i + 1));
            continue;
        };
        let rgb = || -> Option<Vec3> {
            let v: Vec<f32> =
                rest.iter().map(|w| w.parse::<f32>().ok().filter(|v| v.is_finite())).collect::<Option<_>>()?;
            match v[..] {
                [g] => Some(Vec3::splat(g)),
                [r, g, b] => Some(Vec3::new(r, g, b)),
                _ => None,
            }
        };
        match key {
            "Ka" | "Kd" | "Ks" | "Ke" => {
                // `Ka spectral file` and `Ka xyz x y z` are other forms: not read.
                let Some(c) = rgb() else {
                    warnings.push(bad("R G B (or one number)"));
                    continue;
                };
                let clamped = c.clamp(Vec3::ZERO, if key == "Ke" { Vec3::splat(f32::MAX) } else { Vec3::ONE });
                if clamped != c {
                    warnings.push(format!("{file} line {}: {key} {c} taken as {clamped}", i + 1));
                }
                match key {
                    "Ka" => m.ka = clamped,
                    "Kd" => m.kd = clamped,
                    "Ks" => m.ks = clamped,
                    _ => m.ke = clamped,
                }
            }
            "Ns" => match rest.first().and_then(|w| w.parse::<f32>().ok()).filter(|v| v.is_finite()) {
                // MTL's exponent is the power itself, 0 to 1000.
                Some(s) => m.shininess = s.clamp(0.0, 1000.0),
                None => warnings.push(bad("a number, the specular exponent")),
            },
            "illum" => match rest.first().and_then(|w| w.parse::<u32>().ok()) {
                Some(n) => illum.push((at, n)),
                None => warnings.push(bad("a whole number")),
            },
            "map_Kd" | "map_Ka" => match texture_map(&rest) {
                Ok(t) if key == "map_Kd" => *map = Some(t),
                Ok(t) => ambient_maps.push((at, t)),
                Err(what) => warnings.push(bad(&what)),
            },
            _ => {
                if !ignored.contains(&key) {
                    ignored.push(key);
                }
            }
        }
    }
    for (at, t) in ambient_maps {
        out[at].2.get_or_insert(t);
    }
    for (at, n) in illum {
        let m = &mut out[at].1;
        match n {
            // Colour only: Kd as it is, whatever the light.
            0 => *m = Material { ka: Vec3::ZERO, kd: Vec3::ZERO, ks: Vec3::ZERO, ke: m.kd, ..*m },
            1 => m.ks = Vec3::ZERO,
            _ => {}
        }
    }
    if !ignored.is_empty() {
        let maps = ignored.iter().any(|k| k.starts_with("map_") || *k == "bump" || *k == "disp");
        warnings.push(format!(
            "{file}: {} read and ignored{}",
            ignored.join(", "),
            if maps { " (phong applies only the colour texture, map_Kd)" } else { "" }
        ));
    }
    if warnings.len() > MAX_WARNINGS {
        let more = warnings.len() - MAX_WARNINGS;
        warnings.truncate(MAX_WARNINGS);
        warnings.push(format!("{file}: {more} more problems like these"));
    }
    (out, warnings)
}

/// The most warnings one MTL file gives, one per line of it (a hostile file could have
/// millions).
const MAX_WARNINGS: usize = 20;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_mtl_file_is_the_phong_model() {
        let text = "# a comment\nnewmtl shiny red\nKa 0.1 0 0\nKd 0.8 0.1 0.1 # trailing\nKs 1 1 1\nNs 96\nd 0.5\nmap_Kd red.png\n\
                    newmtl dull\nKd 0.5\nillum 1\nKs 0.3 0.3 0.3\nnewmtl lamp\nKd 1 0.9 0.2\nillum 0\nnewmtl bad\nKd red\nKs 2 0.5 0.5\n";
        let (m, warnings) = parse_mtl(text, "x.mtl");
        assert_eq!(m.iter().map(|(n, _, _)| n.as_str()).collect::<Vec<_>>(), ["shiny red", "dull", "lamp", "bad"]);
        assert_eq!(m[0].2.as_ref().map(|t| t.file.as_str()), Some("red.png"));
        assert!(m[1].2.is_none());
        let red = m[0].1;
        assert_eq!(
            (red.ka, red.kd, red.ks, red.shininess),
            (Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.8, 0.1, 0.1), Vec3::ONE, 96.0)
        );
        assert_eq!((m[1].1.kd, m[1].1.ks), (Vec3::splat(0.5), Vec3::ZERO), "illum 1: no highlight");
        assert_eq!((m[2].1.kd, m[2].1.ke), (Vec3::ZERO, Vec3::new(1.0, 0.9, 0.2)), "illum 0: the colour alone");
        assert_eq!((m[3].1.kd, m[3].1.ks), (unset().kd, Vec3::new(1.0, 0.5, 0.5)));
        let all = warnings.join("\n");
        assert!(all.contains("x.mtl line 17: Kd: expected R G B"), "{all}");
        assert!(all.contains("Ks [2, 0.5, 0.5] taken as [1, 0.5, 0.5]"), "{all}");
        assert!(all.contains("x.mtl: d read and ignored"), "{all}");
        for (_, m, _) in &m {
            assert!(m.validate().is_ok());
        }
    }
}

#[cfg(test)]
mod map_tests {
    use super::*;
    use glam::Vec2;

    #[test]
    fn map_options_offset_scale_and_clamp() {
        let words: Vec<&str> = "-s 2 3 1 -o 0.25 0.5 0 -clamp on -bm 0.5 my texture.png".split(' ').collect();
        let t = texture_map(&words).unwrap();
        assert_eq!(t.file, "my texture.png");
        assert!(t.clamp);
        // OBJ's (u, v_up) = (0.5, 0.25), phong's (0.5, 0.75): MTL maps it to (1.25, 1.25) up,
        // phong's 1 - 1.25.
        let p = t.transform.apply(Vec2::new(0.5, 0.75));
        assert!((p - Vec2::new(1.25, -0.25)).length() < 1e-6, "{p}");
        let plain = texture_map(&["wood.jpg"]).unwrap();
        assert!(plain.transform.is_identity() && !plain.clamp);
        // `-s` with one number scales u only.
        let one = texture_map(&["-s", "2", "a.png"]).unwrap();
        assert_eq!(one.transform.apply(Vec2::new(0.5, 0.5)), Vec2::new(1.0, 0.5));
        assert!(texture_map(&["-clamp"]).is_err());
        assert!(texture_map(&["-o", "1", "2"]).is_err(), "no file after the numbers");
    }

    #[test]
    fn map_ka_serves_where_map_kd_is_missing() {
        let (m, w) = parse_mtl(
            "newmtl a\nmap_Ka amb.png\nnewmtl b\nmap_Ka amb.png\nmap_Kd dif.png\nnewmtl c\nmap_Kd\n",
            "m.mtl",
        );
        assert_eq!(m[0].2.as_ref().unwrap().file, "amb.png");
        assert_eq!(m[1].2.as_ref().unwrap().file, "dif.png");
        assert!(m[2].2.is_none());
        assert!(w.iter().any(|w| w.contains("m.mtl line 7: map_Kd: expected an image file name")), "{w:?}");
    }
}
