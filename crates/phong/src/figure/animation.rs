//! Animations: turntables (the camera, or the light, orbiting the scene) written as animated
//! PNG (APNG, lossless, with the `png` crate) or GIF (256 colours per frame, with the `gif`
//! crate), frame by frame as they are rendered.

use crate::error::{Error, Result};
use crate::light::LightSpace;
use crate::output::Image;
use crate::scene::Scene;
use glam::{DMat4, DVec3};
use std::io::Write;

/// The animated formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimationFormat {
    /// Animated PNG: exact colours, every frame, any browser.
    Apng,
    /// GIF: a palette of 256 colours per frame (NeuQuant), delays in hundredths of a second.
    Gif,
}

impl AnimationFormat {
    /// The format an output path asks for by its extension (`.png`, `.apng`, `.gif`).
    #[must_use]
    pub fn from_path(path: &std::path::Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "png" | "apng" => Some(Self::Apng),
            "gif" => Some(Self::Gif),
            _ => None,
        }
    }
}

enum Inner<W: Write> {
    Apng(png::Writer<W>),
    Gif(gif::Encoder<W>),
}

/// Writes an animation of a known number of frames, one [`Image`] at a time, looping forever.
pub struct AnimationWriter<W: Write> {
    inner: Inner<W>,
    size: (u32, u32),
    frames_left: u32,
    fps: u32,
}

/// The most frames per second: GIF's delays are hundredths of a second, and most viewers
/// slow anything under 2/100 s down.
pub const MAX_FPS: u32 = 50;

impl<W: Write> AnimationWriter<W> {
    /// Starts an animation of `frames` frames of `width x height` at `fps` frames per second.
    /// APNG stores the delay exactly (1/fps s); GIF rounds it to hundredths (24 fps becomes
    /// 4/100 s, 25 fps).
    ///
    /// # Errors
    /// [`Error::Invalid`] for no frames, a rate outside 1 to [`MAX_FPS`], or a GIF over 65535
    /// pixels a side; the encoders' errors.
    pub fn new(out: W, format: AnimationFormat, width: u32, height: u32, frames: u32, fps: u32) -> Result<Self> {
        if frames == 0 {
            return Err(Error::invalid("frames", "an animation needs at least one frame"));
        }
        if fps == 0 || fps > MAX_FPS {
            return Err(Error::invalid("fps", format!("{fps} is not from 1 to {MAX_FPS}")));
        }
        let inner = match format {
            AnimationFormat::Apng => {
                let mut encoder = png::Encoder::new(out, width, height);
                encoder.set_color(png::ColorType::Rgb);
                encoder.set_depth(png::BitDepth::Eight);
                encoder.set_compression(png::Compression::Fast);
                encoder.set_animated(frames, 0)?;
                encoder.set_frame_delay(1, fps as u16)?;
                Inner::Apng(encoder.write_header()?)
            }
            AnimationFormat::Gif => {
                let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
                    return Err(Error::invalid("size", format!("{width}x{height}: GIF is at most 65535 a side")));
                };
                let mut encoder = gif::Encoder::new(out, w, h, &[])?;
                encoder.set_repeat(gif::Repeat::Infinite)?;
                Inner::Gif(encoder)
            }
        };
        Ok(Self { inner, size: (width, height), frames_left: frames, fps })
    }

    /// Appends the next frame.
    ///
    /// # Errors
    /// [`Error::Invalid`] for a frame of another size or one past the count; encoders' errors.
    pub fn push(&mut self, frame: &Image) -> Result<()> {
        if (frame.width, frame.height) != self.size {
            return Err(Error::invalid(
                "frame",
                format!("{}x{} in a {}x{} animation", frame.width, frame.height, self.size.0, self.size.1),
            ));
        }
        if self.frames_left == 0 {
            return Err(Error::invalid("frame", "more frames than the animation was started with"));
        }
        self.frames_left -= 1;
        match &mut self.inner {
            Inner::Apng(w) => w.write_image_data(&frame.data)?,
            Inner::Gif(e) => {
                // Speed 10: NeuQuant's default sampling; 1 is best and 4x slower, for little
                // gain on smooth shading.
                let mut f = gif::Frame::from_rgb_speed(self.size.0 as u16, self.size.1 as u16, &frame.data, 10);
                f.delay = gif_delay(self.fps);
                e.write_frame(&f)?;
            }
        }
        Ok(())
    }

    /// Ends the file.
    ///
    /// # Errors
    /// [`Error::Invalid`] when fewer frames came than promised; encoders' errors.
    pub fn finish(self) -> Result<()> {
        if self.frames_left > 0 {
            return Err(Error::invalid("frames", format!("{} frames missing", self.frames_left)));
        }
        match self.inner {
            Inner::Apng(w) => w.finish()?,
            Inner::Gif(e) => {
                e.into_inner()?;
            }
        }
        Ok(())
    }
}

/// A GIF frame's delay in hundredths of a second, at least 2 (browsers slow 0 and 1 down to 10).
#[must_use]
pub fn gif_delay(fps: u32) -> u16 {
    ((100.0 / fps.max(1) as f32).round() as u16).max(2)
}

/// What a turntable turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orbit {
    /// The camera circles the target about the up axis (the scene seems to spin).
    Camera,
    /// The light circles the target about the up axis, the camera stays (the highlight moves).
    Light,
}

/// `scene` turned by `angle_deg` about the up axis through the camera's target: the camera's
/// eye, or the light (moved into world space first, so it circles the object and not the
/// camera). Angle 0 gives the scene unchanged.
#[must_use]
pub fn orbit(scene: &Scene, what: Orbit, angle_deg: f64) -> Scene {
    let mut s = scene.clone();
    let cam = &scene.camera;
    let target = cam.target.as_dvec3();
    let axis = cam.up.as_dvec3().normalize_or(DVec3::Y);
    let turn = DMat4::from_translation(target)
        * DMat4::from_axis_angle(axis, angle_deg.to_radians())
        * DMat4::from_translation(-target);
    match what {
        Orbit::Camera => s.camera.eye = turn.transform_point3(cam.eye.as_dvec3()).as_vec3(),
        Orbit::Light => {
            // Every light, taken to world space and turned: positions about the target,
            // directions (and spot axes) by the rotation alone.
            let world_from_view = cam.view_from_world().inverse();
            for l in &mut s.lights {
                let to_world = |v: glam::Vec3, point: bool| {
                    let v = v.as_dvec3();
                    let world = match (l.space, point) {
                        (LightSpace::World, _) => v,
                        (LightSpace::Eye, true) => world_from_view.transform_point3(v),
                        (LightSpace::Eye, false) => world_from_view.transform_vector3(v),
                    };
                    if point { turn.transform_point3(world) } else { turn.transform_vector3(world) }.as_vec3()
                };
                let point = matches!(l.kind, crate::light::LightKind::Point { .. });
                let v = to_world(l.vector(), point);
                l.spot = l.spot.map(|sp| crate::light::Spot { direction: to_world(sp.direction, false), ..sp });
                *l = l.with_vector(v).in_space(LightSpace::World);
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gif_delays_round_to_hundredths() {
        assert_eq!(gif_delay(25), 4);
        assert_eq!(gif_delay(24), 4);
        assert_eq!(gif_delay(10), 10);
        assert_eq!(gif_delay(50), 2);
    }

    #[test]
    fn formats_from_extensions() {
        use std::path::Path;
        assert_eq!(AnimationFormat::from_path(Path::new("a/spin.GIF")), Some(AnimationFormat::Gif));
        assert_eq!(AnimationFormat::from_path(Path::new("spin.png")), Some(AnimationFormat::Apng));
        assert_eq!(AnimationFormat::from_path(Path::new("spin.mp4")), None);
    }

    /// A quarter turn about Y takes the default eye (0, 0, 3) to (3, 0, 0); the distance to
    /// the target never changes; the light, seen from the default camera, starts where the
    /// eye-space light is.
    #[test]
    fn orbits_by_hand() {
        let mesh = crate::mesh::Mesh::load("cube").unwrap();
        let scene = Scene::single(mesh, crate::Material::default());
        let q = orbit(&scene, Orbit::Camera, 90.0);
        assert!((q.camera.eye - glam::Vec3::new(3.0, 0.0, 0.0)).length() < 1e-5, "{}", q.camera.eye);
        let l0 = orbit(&scene, Orbit::Light, 0.0);
        assert_eq!(l0.lights[0].space, LightSpace::World);
        let eye_space = l0.lights[0].position_in_view(&scene.camera.view_from_world()).unwrap();
        assert!((eye_space - scene.lights[0].vector()).length() < 1e-4, "{eye_space}");
        let l1 = orbit(&scene, Orbit::Light, 180.0);
        // Half a turn about the target (the origin) negates x and z.
        let (a, b) = (l0.lights[0].vector(), l1.lights[0].vector());
        assert!((a.x + b.x).abs() < 1e-4 && (a.y - b.y).abs() < 1e-4 && (a.z + b.z).abs() < 1e-4);
    }
}
