//! Flags as the user types them (clap) and the parsers of their values. What they make of a
//! scene, the job the library runs, is `job.rs`.

use clap::{Args, Parser, Subcommand, ValueEnum};
use glam::Vec3;
use phong::{Cull, LightSpace, ShadingModel, SpecularModel};
use std::path::PathBuf;

/// Renders meshes with the Phong illumination model (flat, Gouraud or Phong shading) to PNG,
/// on the CPU: no GPU, display or OpenGL needed.
#[derive(Parser, Debug)]
#[command(name = "phong", version, about, long_about = None, max_term_width = 100)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a mesh or a scene file to a PNG image.
    #[command(after_help = AFTER_RENDER)]
    Render(Box<RenderArgs>),
    /// List the material library: name, aliases, Ka, Kd, Ks, shininess.
    Materials(MaterialsArgs),
    /// Write a mesh (a built-in shape or a file) as OBJ, STL, PLY, glTF or GLB (by the extension).
    Export(ExportArgs),
    /// A square preview of a mesh file for file managers (freedesktop thumbnailer: %i %o %s).
    Thumbnail(ThumbnailArgs),
    /// Time the rendering of a scene: N frames after a warm-up, file loading and PNG excluded.
    Bench(Box<BenchArgs>),
    /// Explain one pixel: the triangle that covers it, where its colour was computed, and
    /// the lighting formula with the numbers filled in, light by light.
    #[command(
        after_help = AFTER_PROBE,
        mut_arg("output", |a| a.help("Also write the rendered image here. [default: none]"))
    )]
    Probe(Box<ProbeArgs>),
    /// Write the lecture's WebGL 2.0 page for a mesh or scene: one self-contained HTML file
    /// with live, editable shaders, the lecture's exercises, and a comparison with phong.
    #[command(
        after_help = AFTER_WEB,
        mut_arg("output", |a| a.help("The HTML file to write. [default: <mesh name>.html]"))
    )]
    Web(Box<WebArgs>),
    /// A labelled grid comparing two things: materials, shading, specular, terms, shininess,
    /// light positions or meshes (default: the lecture's 12 materials x flat/Gouraud/Phong).
    #[command(
        after_help = AFTER_SHEET,
        mut_arg("size", |a| a.help("Size of each cell. [default: 256x256]")),
        mut_arg("output", |a| a.help("The PNG to write; `-` for standard output. [default: sheet.png]")),
        mut_arg("input", |a| a.help("The mesh (or scene file) of every cell; with --rows/--cols mesh, several."))
    )]
    Sheet(Box<SheetArgs>),
    /// An orbit of the camera (or the light) around a mesh: animated PNG, GIF or PNG sequence.
    #[command(
        after_help = AFTER_TURNTABLE,
        mut_arg("output", |a| a.help(
            "spin.png (animated PNG), spin.gif, a sequence pattern like frames/%04d.png, or a folder. \
             [default: <mesh>-turntable.png]"
        )),
        mut_arg("input", |a| a.help("The mesh or scene file to turn."))
    )]
    Turntable(Box<TurntableArgs>),
    /// Open a window and look around: drag to orbit, wheel to zoom, keys for the lecture's
    /// choices (H lists them). Rendered by phong on the CPU: no GPU or OpenGL needed.
    #[command(
        after_help = AFTER_VIEW,
        mut_arg("size", |a| a.help("The window's size, in logical pixels. [default: 1280x720]")),
        mut_arg("output", |a| a.help("Where Ctrl+S saves. [default: phong-view-001.png, -002, ...]")),
        mut_arg("input", |a| a.help("Meshes or a scene file to view (M cycles through them and the built-in shapes)."))
    )]
    View(Box<ViewArgs>),
}

const AFTER_VIEW: &str = "Mouse: drag to orbit, wheel to zoom, shift+wheel for the field of view, right-drag to move
the light. Keys: F/G/P flat/Gouraud/Phong, B Phong/Blinn specular, [ ] or 1-9 materials,
A/D/S ambient/diffuse/specular terms, M next mesh, R reset, Ctrl+S save a PNG (and print the
`phong render` command that makes the same image), Tab status line, H or ? help, Esc/Q quit.

Examples:
  phong view
  phong view bunny.obj --material jade --shading gouraud
  phong view examples/two-teapots.toml";

#[derive(Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// Print each frame's size and time on stderr.
    #[arg(long)]
    pub stats: bool,
}

const AFTER_SHEET: &str = "Axes for --rows and --cols, each optionally with its values:
  material[=gold,silver,...]      [default: the lecture's 12]
  shading[=flat,gouraud,phong]
  specular[=phong,blinn]
  term[=ambient,diffuse,specular,all]    (combine with +: ambient+diffuse)
  shininess[=2,8,32,128]
  light[=10:10:0,-10:10:0,...]    (positions as X:Y:Z)
  lights[=one,key+fill,coloured,spot]    (sets of lights)
  mesh[=teapot,sphere,...]        [default: the inputs, when several]

Examples:
  phong sheet                                       12 materials x flat/Gouraud/Phong, teapot
  phong sheet --rows term --cols specular --lang es -o terminos.png
  phong sheet sphere --rows shininess=1,10,50,200 --cols material=gold,plastic --aa 4
  phong sheet bunny.obj teapot --rows mesh --cols shading
  phong sheet --rows lights --cols shading --lang es";

const AFTER_TURNTABLE: &str = "Examples:
  phong turntable                                   the teapot, 36 frames -> teapot-turntable.png
  phong turntable bunny.obj -o bunny.gif --frames 48 --fps 24 --size 320x320 --aa 4
  phong turntable sphere --orbit light -o highlight.png       the camera stays, the light circles
  phong turntable torus -o frames/%04d.png                    numbered PNGs for ffmpeg";

#[derive(Args, Debug)]
pub struct SheetArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// What varies down the rows: AXIS or AXIS=V1,V2,... (see below).
    #[arg(long, default_value = "material", value_name = "AXIS[=VALUES]")]
    pub rows: String,
    /// What varies across the columns.
    #[arg(long, default_value = "shading", value_name = "AXIS[=VALUES]")]
    pub cols: String,
    /// Language of the labels and the title: English, or Spanish as the lecture.
    #[arg(long, value_enum, default_value = "en")]
    pub lang: Lang,
    /// The title line; "" for none. [default: the two axes, and the mesh]
    #[arg(long)]
    pub title: Option<String>,
    /// Pixels between cells.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(0..=512))]
    pub gap: u32,
    /// Light text on dark paper instead of black on white.
    #[arg(long)]
    pub dark: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum OrbitArg {
    /// The camera circles the mesh.
    Camera,
    /// The light circles the mesh; the camera stays.
    Light,
}

#[derive(Args, Debug)]
pub struct TurntableArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// Number of frames in one turn.
    #[arg(long, default_value_t = 36, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub frames: u32,
    /// Frames per second (GIF keeps hundredths of a second: 24 plays as 25).
    #[arg(long, default_value_t = 24, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub fps: u32,
    /// What circles: the camera, or the light.
    #[arg(long, value_enum, default_value = "camera")]
    pub orbit: OrbitArg,
    /// How far the orbit turns over all the frames, in degrees (360: a loop that repeats
    /// seamlessly, the last frame one step before the first).
    #[arg(long, default_value_t = 360.0, value_parser = parse_f32, allow_hyphen_values = true)]
    pub degrees: f32,
}

#[derive(Args, Debug)]
pub struct ThumbnailArgs {
    /// The mesh file (OBJ, STL, PLY, glTF).
    pub input: PathBuf,
    /// The PNG to write.
    pub output: PathBuf,
    /// Width and height in pixels.
    #[arg(long, short, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub size: u32,
    /// Material for the whole mesh. [default: the file's own materials (an OBJ file's MTL),
    /// else a neutral silver]
    #[arg(long, short)]
    pub material: Option<String>,
    /// Worker threads. [default: one per core]
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
    /// Which axis of the file is up. `auto`: Z for STL files (3D-printing and CAD exports
    /// are Z-up) except those `phong export` wrote, Y for the others (OBJ, PLY and glTF are
    /// Y-up by convention).
    #[arg(long, value_enum, default_value_t = UpArg::Auto)]
    pub up: UpArg,
    /// Same as `--up z`.
    #[arg(long, conflicts_with = "up")]
    pub z_up: bool,
    /// Anti-aliasing samples per pixel: 1 (off), 4, 9, ... 64.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub aa: u32,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// A standard view (`--view`): where the camera looks from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ViewArg {
    /// From +Z, looking at the front.
    Front,
    /// From -Z.
    Back,
    /// From -X.
    Left,
    /// From +X.
    Right,
    /// From +Y, looking down (the front at the bottom of the image).
    Top,
    /// From -Y, looking up.
    Bottom,
    /// Three-quarter, from above the front and right: where `thumbnail` looks from.
    Iso,
}

/// A mesh file's up axis, for thumbnails.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum UpArg {
    /// By the format: Z for STL (but Y for phong's own), Y otherwise.
    Auto,
    /// Y is up (phong's own convention).
    Y,
    /// Z is up: the mesh is turned a quarter about X.
    Z,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// Timed frames.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// Untimed frames first: at least this many, and as many more as start within
    /// --warmup-ms.
    #[arg(long, default_value_t = 3)]
    pub warmup: u32,
    /// Keep warming up until this many milliseconds have passed. From a cold start the first
    /// frames take up to 4 times as long, for some 30 ms on this project's machines (llvmpipe's
    /// timed frames come after its context and shaders are made, some 75 ms).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(0..=60_000))]
    pub warmup_ms: u64,
    /// Print one JSON line (with `ms_median`) instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A built-in shape (teapot, sphere:64x32, ...) or a mesh file.
    pub input: String,
    /// The file to write: .obj, .stl (binary), .ply (binary), .gltf or .glb; `-` for OBJ on
    /// standard output.
    #[arg(short, long, value_name = "OUT.obj")]
    pub output: PathBuf,
    #[command(flatten)]
    pub limits: LimitArgs,
}

const AFTER_WEB: &str = "The page works from file:// and any static host, with no network. It shows
phong's shaders of the current shading model beside the canvas, editable (they recompile as you
type), the lecture's four exercises as presets, and the difference from phong's own image of
the first view (R returns there).

Examples:
  phong web sphere:128x80 -o sphere.html
  phong web teapot --shading gouraud --lang es -o tetera.html
  phong web examples/lights.toml -o lights.html";

#[derive(Args, Debug)]
pub struct WebArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// Language of the page: English, or Spanish as the lecture.
    #[arg(long, value_enum, default_value = "en")]
    pub lang: Lang,
}

const AFTER_PROBE: &str = "The value printed last is the one the image has at that pixel (the same
computation). With flat shading the colour was computed once, at the triangle's centroid; with
Gouraud at its three vertices, then interpolated with the weights shown.

Examples:
  phong probe sphere:64x32 --at 256,200
  phong probe teapot --shading gouraud --light 0,3,0 --sun=-1,0,1:ld=0.2,0.2,0.5 --at 100,120 --lang es
  phong probe bunny.obj --at 300,250 --json";

#[derive(Args, Debug)]
pub struct ProbeArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// The pixel to explain: column and row from the top-left corner.
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel)]
    pub at: (u32, u32),
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Language of the terms' names: English, or Spanish as the lecture (ambiente, difusa,
    /// especular).
    #[arg(long, value_enum, default_value = "en")]
    pub lang: Lang,
}

fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let (x, y) = s.split_once(',').ok_or_else(|| format!("'{s}' is not X,Y like 120,80"))?;
    let n = |v: &str| v.trim().parse::<u32>().map_err(|_| format!("'{v}' is not a whole number >= 0"));
    Ok((n(x)?, n(y)?))
}

const AFTER_RENDER: &str = "Examples:
  phong render                                   the teapot in gold, Phong shading -> teapot.png
  phong render sphere:64x32 --material rubí --shading gouraud -o ruby.png
  phong render bunny.obj --specular blinn --size 1920x1080 --eye 1,1,3 -o bunny.png
  phong render scene.toml -o scene.png          objects, transforms, camera, light from a file
  phong render cube --shading flat -o - | display

Built-in shapes: plane[:N] cube cone[:N] cylinder[:N] sphere[:SxT] torus[:MxN] teapot[:N]";

#[derive(Args, Debug)]
pub struct MaterialsArgs {
    /// Only the lecture's 12.
    #[arg(long)]
    pub lecture: bool,
    /// Instead of the table, render the library as a swatch sheet (a sphere per material,
    /// named) to this PNG.
    #[arg(long, value_name = "OUT.png")]
    pub sheet: Option<PathBuf>,
    /// Language of the swatch names (--sheet).
    #[arg(long, value_enum, default_value = "en")]
    pub lang: Lang,
    /// Size of each swatch in pixels (--sheet).
    #[arg(long, default_value_t = 160, value_parser = clap::value_parser!(u32).range(16..=2048))]
    pub cell: u32,
    /// Anti-aliasing samples per pixel (--sheet): 1, 4, 9, ... 64.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub aa: u32,
    /// Light text on dark paper (--sheet).
    #[arg(long)]
    pub dark: bool,
    /// Worker threads. [default: one per core]
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
}

/// The budgets a file must keep to, and where its references may lead (README, "Untrusted
/// files"): checked before the memory is taken.
#[derive(Args, Clone, Debug, Default)]
pub struct LimitArgs {
    /// Refuse files and scenes with more triangles than this, counted after instancing.
    /// [default: 12000000]
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<u64>,
    /// Refuse files and scenes that make more instances than this (glTF node visits, scene
    /// objects). [default: 100000]
    #[arg(long, value_name = "N")]
    pub max_instances: Option<u64>,
    /// Refuse mesh and scene files (and a glTF file's buffers, together) of more bytes than
    /// this; K, M and G suffixes (powers of 1024). [default: 2G]
    #[arg(long, value_name = "BYTES", value_parser = parse_bytes)]
    pub max_file_size: Option<u64>,
    /// Refuse frames whose pictures (the image, and the supersampled one with --aa) take more
    /// bytes than this; K, M and G suffixes. [default: 1G]
    #[arg(long, value_name = "BYTES", value_parser = parse_bytes)]
    pub max_image_size: Option<u64>,
    /// Refuse frames with more tile-bin entries (a triangle per 64x64 tile it touches) than
    /// this: what bounds a frame's time when huge triangles overlap. [default: 67108864]
    #[arg(long, value_name = "N")]
    pub max_bin_entries: Option<u64>,
    /// Refuse frames whose triangles' bounds cover more pixels than this, summed: what bounds
    /// the time of overdraw (100k copies of one triangle). [default: 4294967296]
    #[arg(long, value_name = "PIXELS")]
    pub max_fill: Option<u64>,
    /// Let a model's references (glTF buffers, a scene file's meshes) lead outside the model's
    /// folder: absolute paths, `..`, symlinks out. By default they are refused.
    #[arg(long)]
    pub allow_outside: bool,
}

/// `123`, `64K`, `512M`, `2G` (powers of 1024).
fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (digits, shift) = match t.char_indices().last() {
        Some((i, 'k' | 'K')) => (&t[..i], 10),
        Some((i, 'm' | 'M')) => (&t[..i], 20),
        Some((i, 'g' | 'G')) => (&t[..i], 30),
        _ => (t, 0),
    };
    let n: u64 = digits.parse().map_err(|_| format!("'{s}' is not a size in bytes like 512M"))?;
    n.checked_mul(1 << shift).ok_or_else(|| format!("'{s}' is too large"))
}

#[derive(Args, Clone, Debug)]
pub struct RenderArgs {
    /// Mesh files (OBJ, STL, PLY, glTF; the format is read from the content), folders of them, a
    /// built-in shape (teapot, sphere:64x32, ...) or a scene file (.toml). Several inputs or a
    /// folder render each to OUT/<name>.png.
    #[arg(default_value = "teapot", value_name = "MESH")]
    pub input: Vec<String>,
    /// Output PNG; `-` writes to standard output; a folder for several inputs.
    /// [default: <mesh name>.png, or the current folder for several]
    #[arg(short, long, value_name = "OUT.png")]
    pub output: Option<PathBuf>,
    /// Crease angle in degrees for files without normals (and OBJ files without smoothing
    /// groups): edges sharper than this stay sharp; 180 smooths everywhere, as the
    /// references do. [default: 60]
    #[arg(long, value_name = "DEG", value_parser = parse_f32, allow_hyphen_values = true)]
    pub crease: Option<f32>,
    /// Weight face normals by the corner's angle instead of the face's area.
    #[arg(long)]
    pub angle_weighted: bool,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// The mesh is Z-up (as most 3D-printing and CAD files are): turn it to phong's Y-up.
    /// Same as `--up-axis z`.
    #[arg(long, conflicts_with = "up_axis")]
    pub z_up: bool,
    /// Which axis of a mesh file is up: `y` (phong's own, and docs/model.md's default scene),
    /// `z` (turned a quarter about X), or `auto`: Z for STL (but Y for files `phong export`
    /// wrote) and 3MF, Y for the others, as `thumbnail` takes them. [default: y]
    #[arg(long, value_enum, value_name = "AXIS")]
    pub up_axis: Option<UpArg>,
    /// A standard view of the scene, framed by its bounds to fill the image with a small
    /// margin: front, back, left, right, top, bottom, or iso (three-quarter, from above the
    /// front and right). [default: docs/model.md's camera at 0,0,3]
    #[arg(long, value_enum, value_name = "VIEW", conflicts_with_all = ["eye", "target"])]
    pub view: Option<ViewArg>,
    /// Image size. [default: 512x512]
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Material from the library, English or Spanish (`phong materials`), for the whole mesh:
    /// it replaces the file's own materials and colours too. [default: the file's materials
    /// (an OBJ file's MTL, glTF's, vertex colours, textures), else gold]
    #[arg(long, short)]
    pub material: Option<String>,
    /// Use the file's own materials (an OBJ file's `usemtl` groups and their MTL files, glTF
    /// materials), vertex colours (PLY, glTF, OBJ, 3MF) and textures (glTF baseColorTexture, MTL
    /// map_Kd; PNG or JPEG), which tint Ka and Kd, or not.
    /// --ka/--kd/--ks/--shininess/--ke override those fields of every part. [default: on]
    #[arg(long, value_name = "on|off", value_parser = ["on", "off"])]
    pub file_materials: Option<String>,
    /// Ambient reflectance, overriding the material's.
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub ka: Option<Vec3>,
    /// Diffuse reflectance, overriding the material's.
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub kd: Option<Vec3>,
    /// Specular reflectance, overriding the material's.
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub ks: Option<Vec3>,
    /// Specular exponent s (the lecture's 128 x alpha), overriding the material's.
    #[arg(long, value_name = "S", value_parser = parse_f32, allow_hyphen_values = true)]
    pub shininess: Option<f32>,
    /// Emission Ke, added whatever the lights, overriding the material's (0 in the library).
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub ke: Option<Vec3>,
    /// Where lighting is evaluated: per triangle, per vertex or per pixel. [default: phong]
    #[arg(long, short)]
    pub shading: Option<ShadingModel>,
    /// Specular term: Phong's reflection vector or Blinn's half vector. [default: phong]
    #[arg(long)]
    pub specular: Option<SpecularModel>,
    #[arg(long, value_name = "X,Y,Z [KEY=V...]", value_parser = crate::lights::parse_light,
          allow_hyphen_values = true, help = crate::lights::LIGHT_HELP, help_heading = "Lights")]
    pub light: Vec<crate::lights::LightArg>,
    /// A directional light shining from X,Y,Z (the direction towards it), repeatable, with the
    /// keys of --light; added after the --light lights.
    #[arg(long, value_name = "X,Y,Z [KEY=V...]", value_parser = crate::lights::parse_sun,
          allow_hyphen_values = true, help_heading = "Lights")]
    pub sun: Vec<crate::lights::LightArg>,
    /// Frame of every light's position or direction: eye (moves with the camera) or world.
    /// [default: eye]
    #[arg(long, help_heading = "Lights")]
    pub light_space: Option<LightSpace>,
    /// Ambient intensity La of every light. [default: 1,1,1]
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true, help_heading = "Lights")]
    pub la: Option<Vec3>,
    /// Diffuse intensity Ld of every light. [default: 1,1,1]
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true, help_heading = "Lights")]
    pub ld: Option<Vec3>,
    /// Specular intensity Ls of every light. [default: 1,1,1]
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true, help_heading = "Lights")]
    pub ls: Option<Vec3>,
    /// Global ambient Ga: every material gets Ka x Ga besides its lights. [default: 0,0,0]
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true, help_heading = "Lights")]
    pub global_ambient: Option<Vec3>,
    /// Where the viewer is for highlights: local (at the camera, the lecture's) or infinite
    /// (V = +Z everywhere, OpenGL's default). [default: local]
    #[arg(long, help_heading = "Lights")]
    pub viewer: Option<phong::Viewer>,
    /// Two-sided lighting: back faces are lit with their normals reversed (for open meshes
    /// seen from behind).
    #[arg(long, help_heading = "Lights")]
    pub two_sided: bool,
    /// Camera position, world space (meshes are fitted to the unit sphere). [default: 0,0,3]
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// The point the camera looks at. [default: 0,0,0]
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// The camera's up direction. [default: 0,1,0]
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<Vec3>,
    /// Vertical field of view in degrees. [default: 45]
    #[arg(long, value_name = "DEG", value_parser = parse_f32, allow_hyphen_values = true)]
    pub fov: Option<f32>,
    /// Near plane distance. [default: 0.1]
    #[arg(long, value_parser = parse_f32, allow_hyphen_values = true)]
    pub near: Option<f32>,
    /// Far plane distance. [default: 100]
    #[arg(long, value_parser = parse_f32, allow_hyphen_values = true)]
    pub far: Option<f32>,
    /// Background colour, each channel in [0, 1]. [default: 0,0,0]
    #[arg(long, value_name = "R,G,B", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub bg: Option<Vec3>,
    /// Skip back faces (or front faces). [default: none]
    #[arg(long)]
    pub cull: Option<Cull>,
    /// Show only these terms of the model: ambient, diffuse, specular, comma-separated (or
    /// all), as the lecture's slides show each alone. [default: all]
    #[arg(long, value_name = "LIST", value_parser = parse_terms)]
    pub terms: Option<phong::Terms>,
    /// Anti-aliasing: N samples per pixel on a square grid (4, 9, 16, ... 64), supersampled
    /// and averaged in linear light. [default: 1, off, as docs/model.md]
    #[arg(long, value_name = "N")]
    pub aa: Option<u32>,
    /// Encode the output with the sRGB curve for display (beyond the lecture, whose WebGL page
    /// and docs/model.md write linear values). Mid-tones come out brighter, as a monitor expects.
    #[arg(long)]
    pub srgb: bool,
    /// Worker threads. [default: one per core]
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
    /// Print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn parse_f32(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

fn parse_terms(s: &str) -> Result<phong::Terms, String> {
    phong::Terms::parse(s)
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("'{s}' is not three comma-separated numbers like 1,0.5,0"));
    }
    let v: Result<Vec<f32>, String> = parts.iter().map(|p| parse_f32(p)).collect();
    let v = v?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT like 640x480"))?;
    let side = |v: &str| -> Result<u32, String> {
        let n: u64 = v.trim().parse().map_err(|_| format!("'{v}' is not a whole number"))?;
        if n == 0 || n > u64::from(phong::MAX_SIZE) {
            return Err(format!("{n} is not from 1 to {}", phong::MAX_SIZE));
        }
        Ok(n as u32)
    };
    Ok((side(w)?, side(h)?))
}

/// The language of labels and explanations (sheets, probes, the web page).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Lang {
    /// English.
    En,
    /// Spanish, the lecture's.
    Es,
}
