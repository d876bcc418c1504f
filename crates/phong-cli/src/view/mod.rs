//! `phong view`: a window (winit) showing phong's own CPU render (blitted with softbuffer), driven
//! like the course's WebGL page. It renders only when something changed; while a drag is in
//! progress on a heavy mesh it renders at a fraction of the resolution (nearest-neighbour
//! upscaled), and at full resolution as soon as the mouse is released.

mod overlay;
mod state;

use crate::args::{RenderArgs, ViewArgs};
use anyhow::{bail, Context, Result};
use state::{Entry, Key, Start, ViewState};
use std::num::NonZeroU32;
use std::path::PathBuf;
use std::rc::Rc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::LogicalSize;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key as WinitKey, ModifiersState, NamedKey};
use winit::window::{Window, WindowId};

/// The built-in shapes `M` cycles through after the files given.
const SHAPES: &[&str] = &["teapot", "sphere", "torus", "cube", "cylinder", "cone", "plane"];

/// A drag keeps frames under this many milliseconds by lowering the resolution.
const INTERACTIVE_MS: f64 = 30.0;

/// Opens the viewer; returns when its window is closed.
pub fn run(args: &ViewArgs) -> Result<()> {
    let render = &args.render;
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        bail!("no display to open a window on (DISPLAY is not set); `phong render` draws the same image to a file");
    }
    let mut specs: Vec<String> = render.input.clone();
    for s in SHAPES {
        if !specs.iter().any(|i| i == s) {
            specs.push((*s).to_owned());
        }
    }
    // The entries' lights keep all three terms; the state applies `--terms`, so A/D/S can
    // bring a term back.
    let all_terms = RenderArgs { terms: None, ..render.clone() };
    let mut entries = Vec::new();
    for spec in specs {
        let job = all_terms.job_for(&spec, Some("-".into()))?;
        let name = match job.scene.objects.as_slice() {
            [one] if !spec.to_ascii_lowercase().ends_with(".toml") => one.mesh.name.clone(),
            _ => std::path::Path::new(&spec).file_name().map_or(spec.clone(), |n| n.to_string_lossy().into_owned()),
        };
        entries.push(Entry { name, spec, job });
    }
    let is_scene = render.input.first().is_some_and(|i| i.to_ascii_lowercase().ends_with(".toml"));
    let material = match (&render.material, is_scene) {
        (Some(name), _) => Some(library_index(name)?),
        (None, true) => None,
        (None, false) => Some(library_index("gold")?),
    };
    let (width, height) = render.size.unwrap_or((1280, 720));
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow::anyhow!("cannot open a window ({e}); `phong render` draws the same image to a file without a display")
    })?;
    let mut app = App {
        state: ViewState::new(
            entries,
            Start { material, terms: render.terms.unwrap_or(phong::Terms::ALL), flags: render.material_flags() },
        ),
        render,
        save_to: render.output.clone(),
        stats: args.stats,
        logical_size: (width, height),
        window: None,
        surface: None,
        renderer: phong::Renderer::new(),
        modifiers: ModifiersState::empty(),
        buttons: (false, false),
        cursor: None,
        click: None,
        probe: None,
        full_ms: 0.0,
        last_ms: 0.0,
        frames: 0,
        failure: None,
    };
    event_loop.run_app(&mut app).context("the window's event loop")?;
    match app.failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

fn library_index(name: &str) -> Result<usize> {
    let row = phong::material::lookup(name)?;
    Ok(phong::material::LIBRARY.iter().position(|r| r.name == row.name).unwrap_or(0))
}

struct App<'a> {
    state: ViewState,
    render: &'a RenderArgs,
    save_to: Option<PathBuf>,
    stats: bool,
    logical_size: (u32, u32),
    window: Option<Rc<Window>>,
    surface: Option<softbuffer::Surface<Rc<Window>, Rc<Window>>>,
    renderer: phong::Renderer,
    modifiers: ModifiersState,
    /// Left and right mouse buttons held.
    buttons: (bool, bool),
    cursor: Option<(f64, f64)>,
    /// Where the left button went down, while it has not moved: a click, not a drag.
    click: Option<(f64, f64)>,
    /// The explanation of the pixel last clicked, shown in a panel until Esc.
    probe: Option<Vec<String>>,
    /// The last full-resolution frame's time, which decides the resolution while dragging.
    full_ms: f64,
    last_ms: f64,
    frames: u64,
    failure: Option<anyhow::Error>,
}

impl App<'_> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.failure = Some(e);
        event_loop.exit();
    }

    fn redraw(&self) {
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }

    fn status_line(&self, width: u32, height: u32, divisor: u32) -> String {
        let s = &self.state;
        let mut line = format!(
            "{} · {} · {:?} · {} · {:.1} ms/frame",
            s.entry().name,
            s.material_name(),
            s.shading,
            match s.specular {
                phong::SpecularModel::Phong => "Phong R·V",
                phong::SpecularModel::Blinn => "Blinn N·H",
            },
            self.last_ms
        );
        if s.terms != phong::Terms::ALL {
            line += &format!(" · terms: {}", terms_list(s.terms));
        }
        if let Some(light) = s.light_name() {
            line += &format!(" · right drag: {light}");
        }
        if divisor > 1 {
            line += &format!(" · {}x{} while dragging", width / divisor, height / divisor);
        }
        line + " · H: keys"
    }

    fn draw(&mut self) -> Result<()> {
        let Some(window) = &self.window else { return Ok(()) };
        let size = window.inner_size();
        let (width, height) = (size.width.max(1), size.height.max(1));
        let scale = window.scale_factor();
        // While dragging, as many times fewer pixels a side as keeps the frame interactive.
        let divisor = if self.buttons.0 || self.buttons.1 {
            ((self.full_ms / INTERACTIVE_MS).sqrt().ceil() as u32).clamp(1, 4)
        } else {
            1
        };
        let (w, h) = ((width / divisor).max(1), (height / divisor).max(1));
        let (scene, options) = self.state.frame(w, h);
        let start = Instant::now();
        let mut image = self.renderer.render(&scene, &options)?;
        self.last_ms = start.elapsed().as_secs_f64() * 1e3;
        if divisor == 1 {
            self.full_ms = self.last_ms;
        }
        if divisor > 1 {
            image = upscale(&image, width, height);
        }
        if self.state.overlay {
            overlay::status(&mut image, &self.status_line(width, height, divisor), scale);
        }
        if self.state.help {
            overlay::help(&mut image, scale);
        }
        if let Some(lines) = &self.probe {
            overlay::panel(&mut image, lines, scale);
        }
        let (Some(nw), Some(nh)) = (NonZeroU32::new(width), NonZeroU32::new(height)) else { return Ok(()) };
        let Some(surface) = &mut self.surface else { return Ok(()) };
        surface.resize(nw, nh).map_err(|e| anyhow::anyhow!("resizing the window's buffer: {e}"))?;
        let mut buffer = surface.buffer_mut().map_err(|e| anyhow::anyhow!("the window's buffer: {e}"))?;
        for (dst, px) in buffer.iter_mut().zip(image.data.chunks_exact(3)) {
            *dst = (u32::from(px[0]) << 16) | (u32::from(px[1]) << 8) | u32::from(px[2]);
        }
        buffer.present().map_err(|e| anyhow::anyhow!("showing the frame: {e}"))?;
        self.frames += 1;
        if self.stats {
            eprintln!(
                "phong: frame {} {} {w}x{h} {:?} render {:.2} ms, shown after {:.2} ms{}",
                self.frames,
                self.state.entry().name,
                self.state.shading,
                self.last_ms,
                start.elapsed().as_secs_f64() * 1e3,
                if self.state.overlay { " (overlay)" } else { "" }
            );
        }
        Ok(())
    }

    /// A click at `(x, y)` (logical pixels): the pixel under it explained, as `phong probe`
    /// would, in a panel (or, where it cannot be, why not on stderr).
    fn explain(&mut self, (x, y): (f64, f64)) {
        let Some(window) = &self.window else { return };
        let size = window.inner_size();
        let scale = window.scale_factor();
        let (w, h) = (size.width.max(1), size.height.max(1));
        let (px, py) = ((x * scale) as u32, (y * scale) as u32);
        let (scene, options) = self.state.frame(w, h);
        match phong::probe::probe(&scene, &options, px.min(w - 1), py.min(h - 1)) {
            Ok(p) => {
                let text = crate::probe::as_text(&p, &scene, crate::args::Lang::En);
                let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
                lines.push("Esc closes this".into());
                self.probe = Some(lines);
            }
            Err(e) => eprintln!("phong: cannot explain that pixel: {e}"),
        }
        self.redraw();
    }

    /// Ctrl+S: the current view at the window's size, without overlays, as `phong render`
    /// would draw it; says where it went and the command that makes the same file.
    fn save(&mut self) -> Result<()> {
        let Some(window) = &self.window else { return Ok(()) };
        let size = window.inner_size();
        let (w, h) = (size.width.max(1), size.height.max(1));
        let (scene, options) = self.state.frame(w, h);
        let image = self.renderer.render(&scene, &options)?;
        let path = match &self.save_to {
            Some(p) => p.clone(),
            None => (1..)
                .map(|n| PathBuf::from(format!("phong-view-{n:03}.png")))
                .find(|p| !p.exists())
                .unwrap_or_else(|| PathBuf::from("phong-view.png")),
        };
        image.save_png(&path)?;
        eprintln!("phong: saved {} ({w}x{h}); the same image: {}", path.display(), self.command(w, h, &path));
        Ok(())
    }

    /// The `phong render` command line for the current view.
    fn command(&self, w: u32, h: u32, path: &std::path::Path) -> String {
        let s = &self.state;
        let v = |v: glam::Vec3| format!("{},{},{}", v.x, v.y, v.z);
        let target = s.entry().job.scene.camera.target;
        let mut c = vec!["phong".to_owned(), "render".into(), quote(&s.entry().spec)];
        c.extend(self.render.passthrough_flags());
        c.extend(["--size".into(), format!("{w}x{h}")]);
        if let Some(m) = s.material {
            c.extend(["--material".into(), phong::material::LIBRARY[m].name.to_owned()]);
        }
        c.extend(["--shading".into(), format!("{:?}", s.shading).to_lowercase()]);
        c.extend(["--specular".into(), format!("{:?}", s.specular).to_lowercase()]);
        c.extend([format!("--eye={}", v(s.orbit.eye(target))), "--fov".into(), format!("{}", s.orbit.fov)]);
        for l in &s.lights {
            c.push(quote(&format!("--light={}", crate::lights::light_flag(l))));
        }
        if s.terms != phong::Terms::ALL {
            c.extend(["--terms".into(), terms_list(s.terms)]);
        }
        c.extend(["-o".into(), quote(&path.display().to_string())]);
        c.join(" ")
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, event: &KeyEvent) {
        if event.state != ElementState::Pressed {
            return;
        }
        let ctrl = self.modifiers.control_key();
        let key = match &event.logical_key {
            WinitKey::Named(NamedKey::Escape) if self.probe.is_some() => {
                self.probe = None;
                return self.redraw();
            }
            WinitKey::Named(NamedKey::Escape) => return event_loop.exit(),
            WinitKey::Named(NamedKey::Tab) => Key::Overlay,
            WinitKey::Character(c) => match c.to_lowercase().as_str() {
                "q" => return event_loop.exit(),
                "s" if ctrl => {
                    if let Err(e) = self.save() {
                        eprintln!("phong: error: {e:#}");
                    }
                    return;
                }
                "f" => Key::Flat,
                "g" => Key::Gouraud,
                "p" => Key::Phong,
                "b" => Key::ToggleSpecular,
                "[" => Key::PrevMaterial,
                "]" => Key::NextMaterial,
                "a" => Key::ToggleAmbient,
                "d" => Key::ToggleDiffuse,
                "s" => Key::ToggleSpecularTerm,
                "m" => Key::NextMesh,
                "l" => Key::NextLight,
                "h" | "?" => Key::Help,
                "r" => {
                    self.state.reset();
                    return self.redraw();
                }
                d if d.len() == 1 && ("1"..="9").contains(&d) => Key::Material(d.parse::<usize>().unwrap_or(1) - 1),
                _ => return,
            },
            _ => return,
        };
        if self.state.key(key) {
            self.probe = None; // it explained another picture
            if let (Key::NextMesh, Some(w)) = (key, &self.window) {
                w.set_title(&format!("phong — {}", self.state.entry().name));
            }
            self.redraw();
        }
    }
}

/// "ambient,specular", or "none".
fn terms_list(t: phong::Terms) -> String {
    let on: Vec<&str> = [(t.ambient, "ambient"), (t.diffuse, "diffuse"), (t.specular, "specular")]
        .iter()
        .filter_map(|&(on, n)| on.then_some(n))
        .collect();
    if on.is_empty() {
        "none".into()
    } else {
        on.join(",")
    }
}

/// `"a b"` for a shell, plain when it needs no quotes.
fn quote(s: &str) -> String {
    if s.chars().all(|c| c.is_ascii_alphanumeric() || "-_./:,=".contains(c)) {
        s.to_owned()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// Nearest-neighbour enlargement of a low-resolution frame to the window.
fn upscale(small: &phong::Image, width: u32, height: u32) -> phong::Image {
    let mut data = Vec::with_capacity(width as usize * height as usize * 3);
    for y in 0..height {
        let sy = (u64::from(y) * u64::from(small.height) / u64::from(height)) as u32;
        for x in 0..width {
            let sx = (u64::from(x) * u64::from(small.width) / u64::from(width)) as u32;
            data.extend_from_slice(&small.pixel(sx, sy));
        }
    }
    phong::Image { width, height, data }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let (w, h) = self.logical_size;
        let attributes = Window::default_attributes()
            .with_title(format!("phong — {}", self.state.entry().name))
            .with_inner_size(LogicalSize::new(w, h));
        let window = match event_loop.create_window(attributes) {
            Ok(w) => Rc::new(w),
            Err(e) => return self.fail(event_loop, anyhow::anyhow!("cannot create a window: {e}")),
        };
        let surface = softbuffer::Context::new(window.clone())
            .and_then(|context| softbuffer::Surface::new(&context, window.clone()));
        match surface {
            Ok(s) => self.surface = Some(s),
            Err(e) => return self.fail(event_loop, anyhow::anyhow!("cannot draw into the window: {e}")),
        }
        window.request_redraw();
        self.window = Some(window);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.draw() {
                    self.fail(event_loop, e);
                }
            }
            WindowEvent::Resized(_) | WindowEvent::ScaleFactorChanged { .. } => self.redraw(),
            WindowEvent::ModifiersChanged(m) => self.modifiers = m.state(),
            WindowEvent::KeyboardInput { event, .. } => self.key(event_loop, &event),
            WindowEvent::MouseInput { state, button, .. } => {
                let down = state == ElementState::Pressed;
                match button {
                    MouseButton::Left => self.buttons.0 = down,
                    MouseButton::Right => self.buttons.1 = down,
                    _ => return,
                }
                if button == MouseButton::Left {
                    if down {
                        self.click = self.cursor;
                    } else if let Some(at) = self.click.take() {
                        self.explain(at);
                    }
                }
                if !down {
                    // Full resolution again once the drag is over.
                    self.redraw();
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let scale = self.window.as_ref().map_or(1.0, |w| w.scale_factor());
                let (x, y) = (position.x / scale, position.y / scale);
                if let Some((px, py)) = self.cursor {
                    let (dx, dy) = ((x - px) as f32, (y - py) as f32);
                    if (dx, dy) != (0.0, 0.0) && (self.buttons.0 || self.buttons.1) {
                        self.click = None;
                        self.probe = None;
                    }
                    if self.buttons.0 {
                        self.state.drag(dx, dy);
                        self.redraw();
                    } else if self.buttons.1 {
                        let width = self.window.as_ref().map_or(1.0, |w| w.inner_size().width as f64 / scale);
                        self.state.drag_light(dx, dy, width as f32);
                        self.redraw();
                    }
                }
                self.cursor = Some((x, y));
            }
            WindowEvent::CursorLeft { .. } => self.cursor = None,
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 40.0) as f32,
                };
                self.state.wheel(steps, self.modifiers.shift_key());
                self.redraw();
            }
            _ => {}
        }
    }
}
