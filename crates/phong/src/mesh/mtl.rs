//! Wavefront MTL files, an OBJ file's materials: literally the Phong model (`Ka`, `Kd`,
//! `Ks`, `Ns`, and `Ke`), one per `newmtl`. `illum 0` is colour only (`Kd` shown as it is),
//! `illum 1` has no highlight, 2 and above are Phong. Anything else is noted and ignored;
//! a malformed statement is a warning that names its line, never a failed mesh.

use crate::material::Material;
use glam::Vec3;

/// A material statement's defaults where the file leaves them out: a mid-grey diffuse
/// surface (`Ka 0.2`, `Kd 0.8`, no highlight, `Ns 10`).
fn unset() -> Material {
    Material { ka: Vec3::splat(0.2), kd: Vec3::splat(0.8), ks: Vec3::ZERO, shininess: 10.0, ke: Vec3::ZERO }
}

/// The materials of MTL `text` (`file` names it in warnings), in order, and what was
/// ignored or wrong.
pub(crate) fn parse_mtl(text: &str, file: &str) -> (Vec<(String, Material)>, Vec<String>) {
    let (mut out, mut warnings): (Vec<(String, Material)>, Vec<String>) = (Vec::new(), Vec::new());
    let mut ignored: Vec<&str> = Vec::new();
    let mut illum: Vec<(usize, u32)> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        let bad = |what: &str| format!("{file} line {}: {key}: expected {what}", i + 1);
        if key == "newmtl" {
            out.push((rest.join(" "), unset()));
            continue;
        }
        let Some((_, m)) = out.last_mut() else {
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
                Some(n) => illum.push((out.len() - 1, n)),
                None => warnings.push(bad("a whole number")),
            },
            _ => {
                if !ignored.contains(&key) {
                    ignored.push(key);
                }
            }
        }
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
        let textures = ignored.iter().any(|k| k.starts_with("map_") || *k == "bump" || *k == "disp");
        warnings.push(format!(
            "{file}: {} read and ignored{}",
            ignored.join(", "),
            if textures { " (phong does not apply textures yet)" } else { "" }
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
        assert_eq!(m.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(), ["shiny red", "dull", "lamp", "bad"]);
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
        assert!(all.contains("d, map_Kd read and ignored (phong does not apply textures yet)"), "{all}");
        for (_, m) in &m {
            assert!(m.validate().is_ok());
        }
    }
}
