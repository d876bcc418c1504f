//! `--light` and `--sun`: one light per occurrence, written `X,Y,Z` and then optional
//! `key=value` words (separated by spaces or colons), laid over the scene's lights in order.

use glam::Vec3;
use phong::{Light, LightKind, LightSpace, Spot};

/// One `--light` or `--sun`: its kind's vector and the keys it gave.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightArg {
    /// A point light's position or a directional light's direction (towards the light).
    pub kind: Option<LightKind>,
    pub space: Option<LightSpace>,
    pub la: Option<Vec3>,
    pub ld: Option<Vec3>,
    pub ls: Option<Vec3>,
    pub attenuation: Option<Vec3>,
    pub spot: Option<Vec3>,
    pub cutoff: Option<f32>,
    pub exponent: Option<f32>,
    /// The text given, for error messages and the viewer's command line.
    pub text: String,
}

/// What `--light` takes, for `--help`.
pub const LIGHT_HELP: &str = "A light, repeatable (each occurrence one more light): a point light's position \
X,Y,Z (in eye space unless space=world), then optional KEY=VALUE words separated by spaces or colons: \
dir=X,Y,Z (a directional light instead: the direction towards it), space=eye|world, la=/ld=/ls=R,G,B, \
color=R,G,B (both ld and ls), att=KC,KL,KQ (divided by kc + kl d + kq d^2), spot=X,Y,Z (a spot's axis), \
cutoff=DEG (0 to 90), exponent=E. Example: --light '0,3,0 spot=0,-1,0 cutoff=25 exponent=8 space=world'. \
The k-th light given replaces the k-th light of a scene file, keeping what it does not set. [default: 10,10,0]";

/// Parses a `--light` value.
pub fn parse_light(s: &str) -> Result<LightArg, String> {
    parse(s, false)
}

/// Parses a `--sun` value: a directional light, `X,Y,Z` its direction towards the light.
pub fn parse_sun(s: &str) -> Result<LightArg, String> {
    parse(s, true)
}

fn parse(s: &str, sun: bool) -> Result<LightArg, String> {
    let mut arg = LightArg { text: s.to_owned(), ..LightArg::default() };
    let vec3 = |key: &str, v: &str| crate::args::parse_vec3(v).map_err(|e| format!("{key}: {e}"));
    let number = |key: &str, v: &str| crate::args::parse_f32(v).map_err(|e| format!("{key}: {e}"));
    for (i, word) in s.split([' ', ':', '\t']).filter(|w| !w.is_empty()).enumerate() {
        let Some((key, value)) = word.split_once('=') else {
            if i > 0 {
                return Err(format!(
                    "'{word}' is not KEY=VALUE (keys: dir, space, la, ld, ls, color, att, spot, cutoff, exponent)"
                ));
            }
            let v = vec3("position", word)?;
            arg.kind =
                Some(if sun { LightKind::Directional { direction: v } } else { LightKind::Point { position: v } });
            continue;
        };
        match key.to_ascii_lowercase().as_str() {
            "pos" | "position" => arg.kind = Some(LightKind::Point { position: vec3(key, value)? }),
            "dir" | "direction" => arg.kind = Some(LightKind::Directional { direction: vec3(key, value)? }),
            "space" => {
                arg.space = Some(match value.to_ascii_lowercase().as_str() {
                    "eye" => LightSpace::Eye,
                    "world" => LightSpace::World,
                    _ => return Err(format!("space: '{value}' is not eye or world")),
                });
            }
            "la" => arg.la = Some(vec3(key, value)?),
            "ld" => arg.ld = Some(vec3(key, value)?),
            "ls" => arg.ls = Some(vec3(key, value)?),
            "color" | "colour" => {
                let c = vec3(key, value)?;
                (arg.ld, arg.ls) = (Some(c), Some(c));
            }
            "att" | "attenuation" => arg.attenuation = Some(vec3(key, value)?),
            "spot" => arg.spot = Some(vec3(key, value)?),
            "cutoff" => arg.cutoff = Some(number(key, value)?),
            "exponent" | "exp" => arg.exponent = Some(number(key, value)?),
            _ => {
                return Err(format!(
                    "'{key}' is not a light's key: use dir, space, la, ld, ls, color, att, spot, cutoff or exponent"
                ))
            }
        }
    }
    if sun && !matches!(arg.kind, Some(LightKind::Directional { .. })) {
        return Err("--sun takes a direction X,Y,Z (towards the light)".into());
    }
    Ok(arg)
}

/// What the flags say of every light: `--light-space`, `--la`, `--ld`, `--ls`.
#[derive(Clone, Copy, Debug, Default)]
pub struct AllLights {
    pub space: Option<LightSpace>,
    pub la: Option<Vec3>,
    pub ld: Option<Vec3>,
    pub ls: Option<Vec3>,
}

impl LightArg {
    /// `base` with what this gave laid over it.
    pub fn apply(&self, base: Light) -> Light {
        let mut l = Light {
            kind: self.kind.unwrap_or(base.kind),
            space: self.space.unwrap_or(base.space),
            la: self.la.unwrap_or(base.la),
            ld: self.ld.unwrap_or(base.ld),
            ls: self.ls.unwrap_or(base.ls),
            attenuation: self.attenuation.unwrap_or(base.attenuation),
            ..base
        };
        if self.spot.is_some() || self.cutoff.is_some() || self.exponent.is_some() {
            let old = base.spot.unwrap_or(Spot { direction: -Vec3::Z, cutoff_deg: 180.0, exponent: 0.0 });
            let spot = Spot {
                direction: self.spot.unwrap_or(old.direction),
                // An axis alone makes a 30-degree spot, so that `spot=` shows something.
                cutoff_deg: self.cutoff.unwrap_or(if old.cutoff_deg == 180.0 { 30.0 } else { old.cutoff_deg }),
                exponent: self.exponent.unwrap_or(old.exponent),
            };
            l.spot = (spot.cutoff_deg != 180.0).then_some(spot);
        }
        l
    }
}

/// The scene's lights with the flags laid over them: `all` over every light, then the k-th
/// of `given` over the k-th light (a default light where the scene has fewer).
pub fn apply(lights: &mut Vec<Light>, all: AllLights, given: &[LightArg]) {
    while lights.len() < given.len() {
        lights.push(Light::default());
    }
    for l in lights.iter_mut() {
        l.space = all.space.unwrap_or(l.space);
        l.la = all.la.unwrap_or(l.la);
        l.ld = all.ld.unwrap_or(l.ld);
        l.ls = all.ls.unwrap_or(l.ls);
    }
    for (l, arg) in lights.iter_mut().zip(given) {
        *l = arg.apply(*l);
    }
}

/// A light as one `--light` value, one shell word (for the viewer's command line).
#[cfg(any(feature = "viewer", test))]
pub fn light_flag(l: &Light) -> String {
    let v = |v: Vec3| format!("{},{},{}", v.x, v.y, v.z);
    let mut words = vec![match l.kind {
        LightKind::Point { position } => v(position),
        LightKind::Directional { direction } => format!("dir={}", v(direction)),
    }];
    if l.space == LightSpace::World {
        words.push("space=world".into());
    }
    for (key, value, default) in
        [("la", l.la, Vec3::ONE), ("ld", l.ld, Vec3::ONE), ("ls", l.ls, Vec3::ONE), ("att", l.attenuation, Vec3::X)]
    {
        if value != default {
            words.push(format!("{key}={}", v(value)));
        }
    }
    if let Some(s) = l.spot {
        words.push(format!("spot={}:cutoff={}:exponent={}", v(s.direction), s.cutoff_deg, s.exponent));
    }
    // Colons, not spaces: one shell word.
    words.join(":")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_light_reads_as_written_and_round_trips() {
        let arg =
            parse_light("0,3,0 spot=0,-1,0:cutoff=25 exponent=8 space=world color=1,0.5,0.25 att=1,0.1,0").unwrap();
        let l = arg.apply(Light::default());
        assert_eq!(l.kind, LightKind::Point { position: Vec3::new(0.0, 3.0, 0.0) });
        assert_eq!(l.space, LightSpace::World);
        assert_eq!((l.ld, l.ls, l.la), (Vec3::new(1.0, 0.5, 0.25), Vec3::new(1.0, 0.5, 0.25), Vec3::ONE));
        assert_eq!(l.attenuation, Vec3::new(1.0, 0.1, 0.0));
        assert_eq!(l.spot, Some(Spot { direction: -Vec3::Y, cutoff_deg: 25.0, exponent: 8.0 }));
        assert_eq!(parse_light(&light_flag(&l)).unwrap().apply(Light::default()), l);
        let sun = parse_sun("-1,0.5,0.2").unwrap().apply(Light::default());
        assert_eq!(sun.kind, LightKind::Directional { direction: Vec3::new(-1.0, 0.5, 0.2) });
        assert_eq!(parse_light(&light_flag(&sun)).unwrap().apply(Light::default()), sun);
        for bad in ["1,2", "1,2,3 4,5,6", "1,2,3 colour=red", "1,2,3 size=4", "1,2,3 space=moon"] {
            assert!(parse_light(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn lights_are_laid_over_the_scenes_in_order() {
        let scene = vec![Light { la: Vec3::splat(0.5), ..Light::point(Vec3::X) }];
        let mut lights = scene.clone();
        apply(&mut lights, AllLights::default(), &[parse_light("1,2,3").unwrap()]);
        assert_eq!(lights, [Light { la: Vec3::splat(0.5), ..Light::point(Vec3::new(1.0, 2.0, 3.0)) }]);
        let mut lights = scene;
        let all = AllLights { ld: Some(Vec3::ZERO), ..AllLights::default() };
        apply(&mut lights, all, &[parse_light("1,2,3").unwrap(), parse_sun("0,0,1 ld=1,1,1").unwrap()]);
        assert_eq!(lights.len(), 2);
        assert_eq!((lights[0].ld, lights[1].ld), (Vec3::ZERO, Vec3::ONE));
    }
}
