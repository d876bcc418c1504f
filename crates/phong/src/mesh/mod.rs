//! Triangle meshes: the one in-memory form every loader and generator produces, and the
//! geometry helpers the default scene needs (vertex normals, the unit-sphere fit).

#[cfg(feature = "formats")]
mod gltf;
mod image;
mod mtl;
mod normals;
mod obj;
mod off;
#[cfg(feature = "formats")]
mod ply;
mod shapes;
mod stl;
mod teapot;
mod teapot_data;
#[cfg(feature = "format-3mf")]
mod threemf;

#[cfg(feature = "formats")]
pub use gltf::glb;
pub use normals::{crease_normals, NormalWeighting};
pub use shapes::{builtin, builtin_within, BUILTIN_SHAPES};

use crate::error::{Error, Result};
use crate::material::Material;
use glam::{DMat4, Vec3};
use rayon::prelude::*;
use std::borrow::Cow;
use std::path::Path;

/// An indexed triangle mesh in object space, front faces counter-clockwise.
///
/// A `Mesh` can always be drawn: every way to make one ([`Mesh::new`], the readers, the
/// built-in shapes) checks it, and its geometry is read through accessors, so a frame never
/// checks it again (docs/model.md's mesh rules: at least one triangle, indices in range, one
/// normal per vertex, every number finite).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// A name for messages and output files (the file stem or the built-in's name).
    pub name: String,
    /// Vertex positions.
    pub(crate) positions: Vec<Vec3>,
    /// One normal per vertex (any length > 0; the renderer normalises).
    pub(crate) normals: Vec<Vec3>,
    /// Triangles as indices into `positions` and `normals`.
    pub(crate) triangles: Vec<[u32; 3]>,
    /// A colour per vertex, or none (empty): the file's vertex colours, which tint the
    /// material's `Ka` and `Kd` (docs/model.md, "Vertex colours"; [`Material::tinted`]).
    pub(crate) colors: Vec<crate::color::Rgb>,
    /// A texture coordinate per vertex, or none (empty), row 0 of the image at `v = 0`
    /// (glTF's convention; OBJ's `vt` are flipped to it on reading).
    pub(crate) uvs: Vec<glam::Vec2>,
    /// The colour texture, which tints `Ka` and `Kd` per pixel at the `uvs` (docs/model.md,
    /// "Textures"); drawn only with `uvs`.
    pub(crate) texture: Option<std::sync::Arc<crate::texture::Texture>>,
    /// What the loader fixed or ignored (degenerate triangles dropped, materials not read),
    /// for the user to hear about.
    pub warnings: Vec<String>,
}

/// Whether every component of every vector is finite (its exponent field is not all ones,
/// which marks infinity and NaN), folded without short-circuit so the compiler vectorises it.
pub(crate) fn all_finite(v: &[Vec3]) -> bool {
    const EXPONENT: u32 = 0x7f80_0000;
    v.par_chunks(CHECK_CHUNK).all(|v| {
        v.iter().fold(true, |ok, p| {
            let finite = |c: f32| c.to_bits() & EXPONENT != EXPONENT;
            ok & finite(p.x) & finite(p.y) & finite(p.z)
        })
    })
}

/// The first vector of `v` with a component that is not finite, and its index: the fast
/// [`all_finite`] first, the search only for a bad mesh.
fn first_not_finite(v: &[Vec3]) -> Option<(usize, Vec3)> {
    if all_finite(v) {
        return None;
    }
    v.iter().position(|p| !p.is_finite()).map(|i| (i, v[i]))
}

/// Items per parallel task of the checks every frame runs.
const CHECK_CHUNK: usize = 1 << 14;

/// The crease angle used for files without usable normals, whatever their format (as
/// Unity's model importer). Measured on the 3.7k-triangle Stanford bunny: at 30 degrees
/// facets show on its chin, ears and base; at 60 it is smooth, and a cube keeps its edges.
pub const DEFAULT_CREASE_DEG: f32 = 60.0;

/// The most triangles a file or scene may have, after instancing, unless raised: some 90
/// bytes each to load and draw, so about 1 GB at the limit.
pub const DEFAULT_MAX_TRIANGLES: u64 = 12_000_000;

/// The most instances (glTF node visits, scene objects) a file may make unless raised.
pub const DEFAULT_MAX_INSTANCES: u64 = 100_000;

pub use crate::input::{References, DEFAULT_MAX_FILE_BYTES};

/// How mesh files are read, and the budgets a file must keep to (checked before the memory
/// is taken, so that a small file cannot demand a large amount).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Crease angle in degrees for computed normals (an OBJ file's smoothing groups, where
    /// it has them, decide instead). `None`: [`DEFAULT_CREASE_DEG`]. 180 is docs/model.md's plain
    /// area-weighted normals, which the references use.
    pub crease_deg: Option<f32>,
    /// How face normals are weighted at a vertex.
    pub weighting: NormalWeighting,
    /// Refuse files (and scenes) with more triangles than this, after instancing. `None`:
    /// [`DEFAULT_MAX_TRIANGLES`].
    pub max_triangles: Option<u64>,
    /// Refuse files and scenes that make more instances than this. `None`:
    /// [`DEFAULT_MAX_INSTANCES`].
    pub max_instances: Option<u64>,
    /// Refuse files (and a glTF file's buffers, together) of more bytes than this. `None`:
    /// [`DEFAULT_MAX_FILE_BYTES`].
    pub max_file_bytes: Option<u64>,
    /// Where a model's references may lead.
    pub references: References,
    /// Leave out the file's own materials ([`Model`]): every part gets the caller's.
    pub ignore_file_materials: bool,
}

/// A mesh file as parts, each with the file's material for it (or none: the caller's), and
/// the one fit into the unit sphere of them all.
#[derive(Clone, Debug)]
pub struct Model {
    /// The parts, in the order the file first uses their materials.
    pub parts: Vec<(Mesh, Option<Material>)>,
    /// docs/model.md's fit of the whole file into the unit sphere.
    pub fit: glam::DMat4,
    /// The file's up axis by its format's convention.
    pub up: Up,
}

/// The most MTL files one OBJ file's `mtllib` statements may have read.
const MAX_MTLLIBS: usize = 64;

/// A mesh file's contents, as [`read_mesh_file`] hands them over.
enum Contents {
    /// All of its bytes.
    Bytes(Vec<u8>),
    /// A binary STL file of this many triangles (its size checked against the count), left
    /// open to be welded a block at a time: its bytes are most of the peak memory otherwise.
    BinaryStl(crate::input::InputFile, u64),
    /// An OBJ file bigger than a window, left open to be read a window at a time
    /// ([`obj::Source::File`]): its text would be most of the peak memory otherwise.
    Obj(crate::input::InputFile),
}

/// How much of a file [`Format::sniff`] and [`unsupported_format`] look at.
pub(crate) const HEAD_BYTES: usize = 4096;

/// A mesh file's contents (within the file budget; formats phong does not read refused by
/// name), its format by content, and its up axis by that format's convention.
fn read_mesh_file(path: &Path, options: &LoadOptions) -> Result<(Contents, Format, Up)> {
    let mut input = crate::input::InputFile::open(path, options.max_file_bytes())?;
    let head = input.head(HEAD_BYTES)?;
    refuse_unsupported(&head, path)?;
    let len = input.len();
    // The head decides as the whole file would, unless it is all blank (glTF's `{` may
    // follow): then the file is read whole.
    if !head.trim_ascii().is_empty() {
        match Format::sniff_head(&head, len) {
            Format::Stl => {
                if let Some(triangles) = stl::binary_count(&head, len) {
                    return Ok((Contents::BinaryStl(input, triangles), Format::Stl, Format::Stl.up(&head)));
                }
            }
            Format::Obj if len > obj::WINDOW_BYTES as u64 => {
                return Ok((Contents::Obj(input), Format::Obj, Format::Obj.up(&head)));
            }
            _ => {}
        }
    }
    let bytes = input.read_all(None)?;
    let format = Format::sniff(&bytes);
    let up = format.up(&bytes);
    Ok((Contents::Bytes(bytes), format, up))
}

/// Texturing a part of a file.
mod texture {
    use super::Mesh;
    use crate::texture::{Texture, UvTransform};
    use std::sync::Arc;

    /// A vertex per distinct (vertex, texture coordinate) pair of the corners (`corner_uvs`,
    /// indices into `uvs`, for `mesh`'s triangles in order): each vertex keeps its first
    /// corner's coordinate, and the others make copies after it, with its normal and colour.
    /// After the normals are made, so a texture seam is no crease.
    pub(super) fn split_by_corner_uvs(mesh: &mut Mesh, corner_uvs: &[[u32; 3]], uvs: &[glam::Vec2]) {
        const NONE: u32 = u32::MAX;
        if corner_uvs.len() != mesh.triangles.len() {
            return;
        }
        let n = mesh.positions.len();
        let mut first = vec![NONE; n];
        let mut extra: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
        let mut copies: Vec<(u32, u32)> = Vec::new();
        for (t, c) in mesh.triangles.iter_mut().zip(corner_uvs) {
            for (v, &uv) in t.iter_mut().zip(c) {
                let f = &mut first[*v as usize];
                if *f == NONE {
                    *f = uv;
                } else if *f != uv {
                    let next = (n + copies.len()) as u32;
                    *v = *extra.entry((*v, uv)).or_insert_with(|| {
                        copies.push((*v, uv));
                        next
                    });
                }
            }
        }
        let uv = |i: u32| uvs.get(i as usize).copied().unwrap_or(glam::Vec2::ZERO);
        mesh.uvs = first.iter().map(|&i| uv(i)).chain(copies.iter().map(|&(_, i)| uv(i))).collect();
        for &(v, _) in &copies {
            mesh.positions.push(mesh.positions[v as usize]);
            mesh.normals.push(mesh.normals[v as usize]);
            if !mesh.colors.is_empty() {
                mesh.colors.push(mesh.colors[v as usize]);
            }
        }
    }

    /// Each OBJ material's texture (its `map_Kd`, resolved beside its MTL file), decoded once
    /// per file and within the file budget; one that cannot be read, or a file without a
    /// texture coordinate at every corner, is a warning.
    pub(super) fn obj_textures(
        obj: &std::path::Path,
        maps: &[Option<&(std::path::PathBuf, super::mtl::TextureMap)>],
        has_uvs: bool,
        options: &super::LoadOptions,
        warnings: &mut Vec<String>,
    ) -> Vec<Option<(Arc<Texture>, UvTransform)>> {
        use crate::texture::{Filter, Wrap};
        let shown = crate::error::shown_path(obj);
        if maps.iter().all(Option::is_none) {
            return Vec::new();
        }
        if !has_uvs {
            warnings.push(format!("{shown}: its materials have textures, but not every face corner has a texture coordinate (v/vt); drawn untextured"));
            return Vec::new();
        }
        let (mut budget, mut texels) = (options.max_file_bytes(), super::image::MODEL_TEXELS);
        let mut cache: std::collections::HashMap<(std::path::PathBuf, bool), Option<Arc<Texture>>> =
            std::collections::HashMap::new();
        maps.iter()
            .map(|map| {
                let (mtl, map) = (*map)?;
                let file = match crate::input::resolve_reference(mtl, &map.file, false, options.references) {
                    Ok(f) => f,
                    Err(why) => {
                        warnings.push(format!(
                            "{shown}: map_Kd {}: {why}; drawn untextured",
                            crate::error::quoted(&map.file)
                        ));
                        return None;
                    }
                };
                let texture = cache.entry((file.clone(), map.clamp)).or_insert_with(|| {
                    let decoded = crate::input::read_file(&file, budget).map_err(|e| e.to_string()).and_then(|bytes| {
                        budget = budget.saturating_sub(bytes.len() as u64);
                        super::image::decode(&bytes, &crate::error::shown_path(&file), &mut texels)
                    });
                    match decoded {
                        Ok(t) => {
                            let wrap = if map.clamp { Wrap::Clamp } else { Wrap::Repeat };
                            Some(Arc::new(t.with_sampler([wrap; 2], Filter::default())))
                        }
                        Err(e) => {
                            warnings.push(format!(
                                "{shown}: map_Kd {}: {e}; drawn untextured",
                                crate::error::quoted(&map.file)
                            ));
                            None
                        }
                    }
                });
                Some((texture.clone()?, map.transform))
            })
            .collect()
    }

    /// `part` with `texture`, its coordinates mapped by `transform`; a part without
    /// coordinates stays untextured (its file said why, if it was wrong).
    pub(super) fn textured(part: &mut Mesh, texture: &Arc<Texture>, transform: &UvTransform) {
        if part.uvs.is_empty() {
            return;
        }
        if !transform.is_identity() {
            for uv in &mut part.uvs {
                // A hostile transform (a scale of 1e38) must not make the mesh invalid: a
                // coordinate that overflows reads the texture at 0.
                let t = transform.apply(*uv);
                *uv = if t.is_finite() { t } else { glam::Vec2::ZERO };
            }
        }
        part.texture = Some(texture.clone());
    }
}

/// `model`, its parts checked again: they were split from a checked mesh and given their
/// textures, and a `Mesh` is drawn unchecked.
fn checked(model: Model) -> Result<Model> {
    for (part, _) in &model.parts {
        part.validate()?;
    }
    Ok(model)
}

/// A part of a file with its material; one with vertex colours and no material of its own
/// gets [`Material::FOR_COLORS`] for them to tint.
fn with_colors_material(mesh: Mesh, material: Option<Material>) -> (Mesh, Option<Material>) {
    let material = material.or_else(|| (!mesh.colors.is_empty()).then_some(Material::FOR_COLORS));
    (mesh, material)
}

/// Positions, vertex colours and triangles from triangles whose corners each have a colour:
/// a vertex per distinct (position index, colour) pair, so a vertex whose corners have
/// different colours becomes one vertex per colour.
#[cfg(any(feature = "formats", feature = "format-3mf"))]
pub(crate) fn split_by_corner_colors(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    corner_colors: &[[crate::color::Rgb; 3]],
) -> (Vec<Vec3>, Vec<crate::color::Rgb>, Vec<[u32; 3]>) {
    let mut split: std::collections::HashMap<(u32, [u32; 3]), u32> = std::collections::HashMap::new();
    let (mut out_pos, mut colors) = (Vec::new(), Vec::new());
    let out_tri = triangles
        .iter()
        .zip(corner_colors)
        .map(|(t, c)| {
            std::array::from_fn(|k| {
                let key = (t[k], c[k].to_array().map(f32::to_bits));
                *split.entry(key).or_insert_with(|| {
                    out_pos.push(positions[t[k] as usize]);
                    colors.push(c[k]);
                    (out_pos.len() - 1) as u32
                })
            })
        })
        .collect();
    (out_pos, colors, out_tri)
}

/// An error if a file's `n` materials, each a part of its own, are over the instance budget.
fn over_material_budget(path: &Path, n: usize, options: &LoadOptions) -> Result<()> {
    if n as u64 > options.max_instances() {
        return Err(Error::Mesh {
            path: path.to_owned(),
            line: None,
            message: format!(
                "{n} materials, over the instance budget of {} (raise it with --max-instances)",
                options.max_instances()
            ),
        });
    }
    Ok(())
}

/// An MTL material and its texture, with the MTL file it was named in.
type MtlEntry = (Material, Option<(std::path::PathBuf, mtl::TextureMap)>);

/// The MTL files `names` (beside the OBJ file `obj`, inside its folder unless the options
/// allow references anywhere), their materials in order; what goes wrong is a warning.
fn read_mtllibs(
    obj: &Path,
    names: &[String],
    options: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Vec<(String, MtlEntry)> {
    let mut out = Vec::new();
    let shown = crate::error::shown_path(obj);
    // Each file once, at most MAX_MTLLIBS of them, all within the file budget together.
    let mut seen = std::collections::HashSet::new();
    let mut names: Vec<&String> = names.iter().filter(|n| seen.insert(n.as_str())).collect();
    if names.len() > MAX_MTLLIBS {
        warnings.push(format!("{shown}: {} MTL files named; the first {MAX_MTLLIBS} are read", names.len()));
        names.truncate(MAX_MTLLIBS);
    }
    let mut budget = options.max_file_bytes();
    for name in names {
        let file = match crate::input::resolve_reference(obj, name, false, options.references) {
            Ok(f) => f,
            Err(why) => {
                warnings
                    .push(format!("{shown}: mtllib {}: {why}; its materials are left out", crate::error::quoted(name)));
                continue;
            }
        };
        let text = match crate::input::read_file(&file, budget).map(String::from_utf8) {
            Ok(Ok(text)) => text,
            Ok(Err(_)) => {
                warnings.push(format!("{shown}: mtllib {}: not UTF-8 text; left out", crate::error::quoted(name)));
                continue;
            }
            Err(e) => {
                warnings
                    .push(format!("{shown}: mtllib {}: {e}; its materials are left out", crate::error::quoted(name)));
                continue;
            }
        };
        budget = budget.saturating_sub(text.len() as u64);
        let (materials, notes) = mtl::parse_mtl(&text, &crate::error::shown_path(&file));
        out.extend(materials.into_iter().map(|(name, m, map)| (name, (m, map.map(|t| (file.clone(), t))))));
        warnings.extend(notes);
    }
    out
}

/// `mesh` cut into one mesh per material, each with its material's id: triangle `t` goes
/// to part `per_triangle[t]` (a material's index, or `NO_MATERIAL`), each part's vertices
/// the ones it uses, in order, and triangles kept in the file's order. Parts come in the
/// order of their first triangle. A mesh of one material is returned whole.
fn split_by_material(mesh: Mesh, per_triangle: &[u32]) -> Vec<(Mesh, u32)> {
    let mut order: Vec<u32> = Vec::new();
    let mut slot: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
    for &id in per_triangle {
        slot.entry(id).or_insert_with(|| {
            order.push(id);
            order.len() - 1
        });
    }
    if order.len() <= 1 {
        let id = order.first().copied().unwrap_or(obj::NO_MATERIAL);
        return vec![(mesh, id)];
    }
    let mut parts: Vec<(Mesh, Vec<u32>)> = order
        .iter()
        .map(|_| {
            let part = Mesh { name: mesh.name.clone(), ..Mesh::blank() };
            (part, vec![u32::MAX; mesh.positions.len()])
        })
        .collect();
    for (t, &id) in mesh.triangles.iter().zip(per_triangle) {
        let (part, remap) = &mut parts[slot[&id]];
        let corner = |v: u32, part: &mut Mesh, remap: &mut Vec<u32>| {
            if remap[v as usize] == u32::MAX {
                remap[v as usize] = part.positions.len() as u32;
                part.positions.push(mesh.positions[v as usize]);
                part.normals.push(mesh.normals[v as usize]);
                if let Some(&c) = mesh.colors.get(v as usize) {
                    part.colors.push(c);
                }
                if let Some(&uv) = mesh.uvs.get(v as usize) {
                    part.uvs.push(uv);
                }
            }
            remap[v as usize]
        };
        let tri = [corner(t[0], part, remap), corner(t[1], part, remap), corner(t[2], part, remap)];
        part.triangles.push(tri);
    }
    let mut out: Vec<(Mesh, u32)> = parts.into_iter().zip(&order).map(|((m, _), &id)| (m, id)).collect();
    out[0].0.warnings = mesh.warnings;
    out
}

/// A mesh's name from its file: the file's stem.
pub(crate) fn name_from_path(path: &Path) -> String {
    path.file_stem().map_or_else(|| "mesh".to_owned(), |s| s.to_string_lossy().into_owned())
}

impl LoadOptions {
    /// The crease angle for files without normals.
    pub(crate) fn crease_deg(&self) -> f32 {
        self.crease_deg.unwrap_or(DEFAULT_CREASE_DEG)
    }

    /// The triangle budget.
    #[must_use]
    pub fn max_triangles(&self) -> u64 {
        self.max_triangles.unwrap_or(DEFAULT_MAX_TRIANGLES)
    }

    /// The instance budget.
    #[must_use]
    pub fn max_instances(&self) -> u64 {
        self.max_instances.unwrap_or(DEFAULT_MAX_INSTANCES)
    }

    /// The file budget, in bytes.
    #[must_use]
    pub fn max_file_bytes(&self) -> u64 {
        self.max_file_bytes.unwrap_or(DEFAULT_MAX_FILE_BYTES)
    }

    pub(crate) fn check_triangles(&self, path: &Path, n: u64) -> Result<()> {
        let max = self.max_triangles();
        if n > max {
            return Err(Error::Mesh {
                path: path.to_owned(),
                line: None,
                message: format!("{n} triangles, over the triangle budget of {max} (raise it with --max-triangles)"),
            });
        }
        Ok(())
    }
}

/// The file formats phong reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// STL, ASCII or binary.
    Stl,
    /// PLY, ASCII or binary.
    Ply,
    /// glTF 2.0, `.gltf` or `.glb`.
    Gltf,
    /// OFF (and COFF, NOFF, 4OFF, nOFF), as text.
    Off,
    /// 3MF: a ZIP of XML (with the cargo feature `format-3mf`).
    ThreeMf,
}

/// Which of a mesh file's axes points up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Up {
    /// Y, as in phong, OBJ, PLY and glTF.
    Y,
    /// Z, as in most STL files (3D printing and CAD).
    Z,
}

/// The words [`Mesh::write_stl`] starts its header with, by which [`Format::up`] knows an
/// STL file of phong's own, which is Y-up.
const STL_BY_PHONG: &str = "written by phong";

impl Format {
    /// The axis that is up, by convention, in a file of this format whose content is
    /// `bytes`: Z for STL, unless its header says phong wrote it; Y for the others.
    #[must_use]
    pub fn up(self, bytes: &[u8]) -> Up {
        if self == Self::ThreeMf {
            return Up::Z;
        }
        if self != Self::Stl {
            return Up::Y;
        }
        let header = &bytes[..bytes.len().min(80)];
        let ours = header.windows(STL_BY_PHONG.len()).any(|w| w == STL_BY_PHONG.as_bytes());
        if ours {
            Up::Y
        } else {
            Up::Z
        }
    }

    /// The format of `bytes`, by their content (extensions lie, or are missing): PLY's
    /// magic line, binary STL's size rule, ASCII STL's `solid ... facet`; other binary data
    /// (a NUL byte near the start) is taken for a binary STL, whose reader then says what is
    /// wrong with its header; text is OBJ.
    #[must_use]
    pub fn sniff(bytes: &[u8]) -> Self {
        Self::sniff_head(bytes, bytes.len() as u64)
    }

    /// [`Format::sniff`] of a file of `len` bytes from its first [`HEAD_BYTES`] (`head`),
    /// which is all that it looks at.
    fn sniff_head(bytes: &[u8], len: u64) -> Self {
        if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
            Self::Ply
        } else if cfg!(feature = "format-3mf") && bytes.starts_with(b"PK\x03\x04") {
            Self::ThreeMf
        } else if is_gltf(bytes) {
            Self::Gltf
        } else if off::is_off(bytes) {
            Self::Off
        } else if stl::binary_count(bytes, len).is_some() || stl::is_ascii_stl(bytes) || looks_binary(bytes) {
            Self::Stl
        } else {
            Self::Obj
        }
    }
}

/// Whether `bytes` are glTF: the GLB magic, or a JSON object (whatever order its keys come
/// in; no other format phong reads starts with `{`).
fn is_gltf(bytes: &[u8]) -> bool {
    let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    bytes.starts_with(b"glTF") || text.trim_ascii_start().starts_with(b"{")
}

/// The error for a format this build of phong leaves out.
#[cfg(any(not(feature = "formats"), not(feature = "format-3mf")))]
fn left_out(path: &Path, what: &str, feature: &str) -> Error {
    Error::Mesh {
        path: path.to_owned(),
        line: None,
        message: format!("{what}, which this phong, built without the feature {feature}, does not read"),
    }
}

/// Whether a mesh spec names a file rather than a built-in shape, by its look alone: a `/` or
/// `\\`, or an extension without the `:` of a shape's parameters (`sphere:64x32`).
pub(crate) fn looks_like_file(spec: &str) -> bool {
    spec.contains(['/', '\\']) || (Path::new(spec).extension().is_some() && !spec.contains(':'))
}

/// An error naming what `bytes` are, when they are a format phong does not read.
fn refuse_unsupported(bytes: &[u8], path: &Path) -> Result<()> {
    match unsupported_format(bytes) {
        Some(what) => Err(Error::Mesh { path: path.to_owned(), line: None, message: what.to_owned() }),
        None => Ok(()),
    }
}

/// Whether the start of `bytes` is binary data rather than text with a stray byte: more than
/// one byte in 16 is a NUL or another control character. (Binary data is taken for a binary
/// STL, whose reader then says what is wrong with its header; an OBJ file with a NUL byte in
/// it is text, and its reader names the line.)
fn looks_binary(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(1024)];
    let odd = head.iter().filter(|&&b| b < 0x20 && !b"\t\n\r\x0c".contains(&b)).count();
    odd * 16 > head.len()
}

/// What `bytes` are, when they are a known format that phong does not read: the rest of a
/// message for the user ("a ZIP archive ..."). Checked before the readers, so that a ZIP is
/// not called a binary STL with an absurd triangle count.
#[must_use]
pub fn unsupported_format(bytes: &[u8]) -> Option<&'static str> {
    let magic: &[(&[u8], &str)] = &[
        #[cfg(not(feature = "format-3mf"))]
        (b"PK\x03\x04", "a ZIP archive (3MF?), which phong does not read"),
        (b"PK\x05\x06", "a ZIP archive (empty), which phong does not read"),
        (b"\x1f\x8b", "gzip-compressed: decompress it first"),
        (b"BZh", "bzip2-compressed: decompress it first"),
        (b"\xfd7zXZ\x00", "xz-compressed: decompress it first"),
        (b"\x28\xb5\x2f\xfd", "zstd-compressed: decompress it first"),
        (b"7z\xbc\xaf\x27\x1c", "a 7-Zip archive, which phong does not read"),
        (b"Rar!", "a RAR archive, which phong does not read"),
        (b"Kaydara FBX Binary", "FBX, not supported (export OBJ, STL, PLY or glTF)"),
        (b"\x89PNG", "a PNG image, not a mesh"),
        (b"\xff\xd8\xff", "a JPEG image, not a mesh"),
        (b"GIF8", "a GIF image, not a mesh"),
        (b"%PDF", "a PDF document, not a mesh"),
        (b"#VRML", "VRML, not supported (export OBJ, STL, PLY or glTF)"),
        (b"ISO-10303-21", "STEP (a CAD exchange file), not supported: export STL, OBJ or glTF from the CAD tool"),
        (b"\x7fELF", "an executable, not a mesh"),
    ];
    if let Some((_, what)) = magic.iter().find(|(m, _)| bytes.starts_with(m)) {
        return Some(what);
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(HEAD_BYTES)]);
    let text = head.trim_start_matches('\u{feff}').trim_start();
    if text.starts_with('<') {
        return Some(if head.contains("<COLLADA") {
            "COLLADA XML, not supported (export OBJ, STL, PLY or glTF)"
        } else if head.contains("<X3D") {
            "X3D XML, not supported (export OBJ, STL, PLY or glTF)"
        } else if head.contains("<model") && head.contains("3mf") {
            "a 3MF model part, which phong does not read"
        } else {
            "XML, which is not a mesh format phong reads"
        });
    }
    None
}

impl Mesh {
    /// Loads a mesh file (OBJ) or makes a built-in shape: `spec` is a path when a file of
    /// that name exists or it looks like one (has an extension or a `/`), else a built-in
    /// name such as `teapot` or `sphere:32x16`.
    ///
    /// # Errors
    /// Unreadable or malformed files, unknown shapes, empty meshes.
    pub fn load(spec: &str) -> Result<Self> {
        Self::load_with(spec, &LoadOptions::default())
    }

    /// [`Mesh::load`] with options for the files' normals and size.
    ///
    /// # Errors
    /// As [`Mesh::load`].
    pub fn load_with(spec: &str, options: &LoadOptions) -> Result<Self> {
        Self::load_with_up(spec, options).map(|(mesh, _)| mesh)
    }

    /// [`Mesh::load_with`], also saying which axis is up by the file format's convention
    /// ([`Format::up`]; Y for the built-in shapes).
    ///
    /// # Errors
    /// As [`Mesh::load`].
    pub fn load_with_up(spec: &str, options: &LoadOptions) -> Result<(Self, Up)> {
        let path = Path::new(spec);
        if path.exists() || looks_like_file(spec) {
            Self::load_file_with_up(path, options)
        } else {
            Ok((shapes::builtin_within(spec, options.max_triangles())?, Up::Y))
        }
    }

    /// A built-in shape or a mesh file (as [`Mesh::load_with_up`] takes them) as a [`Model`]
    /// (a built-in has one part and no material of its own).
    ///
    /// # Errors
    /// As [`Mesh::load_model`] and [`Mesh::load`].
    pub fn load_model_spec(spec: &str, options: &LoadOptions) -> Result<Model> {
        let path = Path::new(spec);
        if path.exists() || looks_like_file(spec) {
            Self::load_model(path, options)
        } else {
            let mesh = shapes::builtin_within(spec, options.max_triangles())?;
            Ok(Model { fit: mesh.unit_sphere_fit(), parts: vec![(mesh, None)], up: Up::Y })
        }
    }

    /// Reads a mesh file as [`Mesh::load_file_with_up`] does, with its own materials where it
    /// has them (an OBJ file's `usemtl` groups and their MTL files): one mesh per material,
    /// placed together.
    ///
    /// # Errors
    /// As [`Mesh::load_file`]; more materials than the instance budget.
    pub fn load_model(path: &Path, options: &LoadOptions) -> Result<Model> {
        let (bytes, format, up) = match read_mesh_file(path, options)? {
            (Contents::Bytes(bytes), format, up) => (bytes, format, up),
            (Contents::Obj(input), _, up) => {
                return Self::obj_model(obj::Source::File(input, obj::WINDOW_BYTES), path, options, up)
            }
            (streamed, format, up) => {
                let mesh = Self::parse_contents(format, streamed, path, options)?;
                return Ok(Model { fit: mesh.unit_sphere_fit(), parts: vec![with_colors_material(mesh, None)], up });
            }
        };
        #[cfg(feature = "formats")]
        if format == Format::Gltf && !bytes.is_empty() {
            let (mesh, materials) = gltf::parse_gltf_parts(Cow::Owned(bytes), path, options)?;
            if let Some(m) = &materials {
                over_material_budget(path, m.materials.len(), options)?;
            }
            let fit = mesh.unit_sphere_fit();
            let parts = match materials.filter(|_| !options.ignore_file_materials) {
                Some(m) => {
                    let (textures, parts) = (&m.textures, split_by_material(mesh, &m.per_triangle));
                    parts
                        .into_iter()
                        .map(|(mut part, id)| {
                            if let Some(Some((texture, transform))) = textures.get(id as usize) {
                                texture::textured(&mut part, texture, transform);
                            }
                            (part, m.materials.get(id as usize).copied().flatten())
                        })
                        .collect()
                }
                None => vec![(mesh, None)],
            };
            let parts = parts.into_iter().map(|(mesh, m)| with_colors_material(mesh, m)).collect();
            return checked(Model { fit, parts, up });
        }
        if format != Format::Obj || bytes.is_empty() {
            let mesh = Self::parse(format, Cow::Owned(bytes), path, options)?;
            return Ok(Model { fit: mesh.unit_sphere_fit(), parts: vec![with_colors_material(mesh, None)], up });
        }
        Self::obj_model(obj::Source::Bytes(&bytes), path, options, up)
    }

    /// [`Mesh::load_model`] of an OBJ file: its `usemtl` groups in the materials of its MTL
    /// files, with their textures.
    fn obj_model(source: obj::Source<'_>, path: &Path, options: &LoadOptions, up: Up) -> Result<Model> {
        let (mut mesh, materials) = obj::parse_obj_parts(source, path, options, !options.ignore_file_materials)?;
        let fit = mesh.unit_sphere_fit();
        let Some(materials) = materials.filter(|_| !options.ignore_file_materials) else {
            return Ok(Model { fit, parts: vec![with_colors_material(mesh, None)], up });
        };
        over_material_budget(path, materials.names.len(), options)?;
        // By name, the last definition winning (a hash map: a hostile file may have a
        // million names and a million definitions).
        let library: std::collections::HashMap<String, MtlEntry> =
            read_mtllibs(path, &materials.mtllibs, options, &mut mesh.warnings).into_iter().collect();
        let looked_up: Vec<Option<Material>> = materials
            .names
            .iter()
            .map(|name| {
                let found = library.get(name).map(|(m, _)| *m);
                if found.is_none() {
                    mesh.warnings.push(format!(
                        "{}: material {} is in no MTL file read; its faces get the default",
                        crate::error::shown_path(path),
                        crate::error::quoted(name)
                    ));
                }
                found
            })
            .collect();
        let maps: Vec<Option<&(std::path::PathBuf, mtl::TextureMap)>> =
            materials.names.iter().map(|name| library.get(name).and_then(|(_, t)| t.as_ref())).collect();
        let textures = texture::obj_textures(path, &maps, materials.corner_uvs.is_some(), options, &mut mesh.warnings);
        if let (Some(corner_uvs), true) = (&materials.corner_uvs, textures.iter().any(Option::is_some)) {
            texture::split_by_corner_uvs(&mut mesh, corner_uvs, &materials.uvs);
        }
        let parts = split_by_material(mesh, &materials.per_triangle);
        let parts: Vec<_> = parts
            .into_iter()
            .map(|(mut part, id)| {
                if let Some(Some((texture, transform))) = textures.get(id as usize) {
                    texture::textured(&mut part, texture, transform);
                }
                with_colors_material(part, looked_up.get(id as usize).copied().flatten())
            })
            .collect();
        checked(Model { fit, parts, up })
    }

    /// Reads a mesh file of any format phong knows, chosen by its content.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read (missing, a directory), [`Error::Mesh`] when it
    /// is malformed, [`Error::EmptyMesh`] when it has no triangles.
    pub fn load_file(path: &Path, options: &LoadOptions) -> Result<Self> {
        Self::load_file_with_up(path, options).map(|(mesh, _)| mesh)
    }

    /// [`Mesh::load_file`], also saying which axis is up in the file by its format's
    /// convention ([`Format::up`]: a thumbnailer turns Z-up files to phong's Y-up).
    ///
    /// # Errors
    /// As [`Mesh::load_file`].
    pub fn load_file_with_up(path: &Path, options: &LoadOptions) -> Result<(Self, Up)> {
        let (contents, format, up) = read_mesh_file(path, options)?;
        Ok((Self::parse_contents(format, contents, path, options)?, up))
    }

    /// Parses a file's contents as `format`.
    fn parse_contents(format: Format, contents: Contents, path: &Path, options: &LoadOptions) -> Result<Self> {
        match contents {
            Contents::Bytes(bytes) => Self::parse(format, Cow::Owned(bytes), path, options),
            Contents::BinaryStl(input, triangles) => stl::read_binary_file(input, triangles, path, options),
            Contents::Obj(input) => obj::parse_obj_with(obj::Source::File(input, obj::WINDOW_BYTES), path, options),
        }
    }

    /// Parses a mesh file's contents, the format chosen by [`Format::sniff`]; `path` names it
    /// in messages (and locates a glTF file's external buffers).
    ///
    /// # Errors
    /// As [`Mesh::load_file`].
    pub fn from_bytes(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Self> {
        refuse_unsupported(bytes, path)?;
        Self::from_bytes_as(Format::sniff(bytes), bytes, path, options)
    }

    /// Parses `bytes` as `format`, whatever they look like (for the fuzz targets, one per
    /// reader).
    ///
    /// # Errors
    /// As [`Mesh::load_file`].
    pub fn from_bytes_as(format: Format, bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Self> {
        Self::parse(format, Cow::Borrowed(bytes), path, options)
    }

    /// Parses `bytes` as `format`. A reader given the bytes to own may let them go before it
    /// is done (a binary STL's, once welded).
    fn parse(format: Format, bytes: Cow<'_, [u8]>, path: &Path, options: &LoadOptions) -> Result<Self> {
        if bytes.is_empty() {
            return Err(Error::EmptyMesh { what: format!("{} (an empty file)", path.display()) });
        }
        match format {
            Format::Stl => stl::parse_stl(bytes, path, options),
            #[cfg(feature = "formats")]
            Format::Ply => ply::parse_ply(&bytes, path, options),
            #[cfg(feature = "formats")]
            Format::Gltf => gltf::parse_gltf(bytes, path, options),
            #[cfg(not(feature = "formats"))]
            Format::Ply => Err(left_out(path, "a PLY file", "formats")),
            #[cfg(not(feature = "formats"))]
            Format::Gltf => Err(left_out(path, "a glTF file", "formats")),
            Format::Off => off::parse_off(&bytes, path, options),
            #[cfg(feature = "format-3mf")]
            Format::ThreeMf => threemf::parse_3mf(&bytes, path, options),
            #[cfg(not(feature = "format-3mf"))]
            Format::ThreeMf => Err(left_out(path, "a ZIP archive (3MF?)", "format-3mf")),
            Format::Obj => obj::parse_obj_with(obj::Source::Bytes(&bytes), path, options),
        }
    }

    /// A mesh from unconnected triangles (a "soup", as STL stores them): vertices welded by
    /// position, then as [`Mesh::from_welded`].
    pub(crate) fn from_soup(
        path: &Path,
        positions: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        options: &LoadOptions,
    ) -> Result<Self> {
        let (positions, triangles) = normals::weld(&positions, &triangles);
        Self::from_welded(path, positions, triangles, options)
    }

    /// A mesh from indexed triangles without normals: degenerate triangles dropped (with a
    /// warning), crease-angle normals.
    pub(crate) fn from_welded(
        path: &Path,
        positions: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        options: &LoadOptions,
    ) -> Result<Self> {
        Self::from_welded_colored(path, positions, Vec::new(), triangles, options)
    }

    /// [`Mesh::from_welded`] with a colour per vertex (or none, empty), which follows its
    /// vertex where the crease angle splits it.
    pub(crate) fn from_welded_colored(
        path: &Path,
        positions: Vec<Vec3>,
        colors: Vec<crate::color::Rgb>,
        mut triangles: Vec<[u32; 3]>,
        options: &LoadOptions,
    ) -> Result<Self> {
        let crease_deg = options.crease_deg();
        let dropped = normals::drop_degenerate(&positions, &mut triangles);
        let (positions, normals, triangles, sources) =
            normals::crease_normals_from(&positions, &triangles, crease_deg, options.weighting, !colors.is_empty());
        let colors: Vec<crate::color::Rgb> = sources.iter().map(|&v| colors[v as usize]).collect();
        let name = name_from_path(path);
        let mut warnings = Vec::new();
        if dropped > 0 {
            warnings.push(format!("{}: dropped {dropped} degenerate triangles (no area)", path.display()));
        }
        if triangles.is_empty() {
            return Err(Error::EmptyMesh { what: path.display().to_string() });
        }
        let mesh = Self { name, positions, normals, triangles, colors, warnings, ..Self::blank() };
        mesh.validate()?;
        Ok(mesh)
    }

    /// A mesh of `positions`, one of `normals` per position, and `triangles` indexing them.
    ///
    /// # Errors
    /// [`Error::EmptyMesh`] without triangles; [`Error::Invalid`] for an index out of range,
    /// a count of normals that is not the count of positions, or a number that is not finite.
    pub fn new(
        name: impl Into<String>,
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Self> {
        let mesh = Self { name: name.into(), positions, normals, triangles, ..Self::blank() };
        mesh.validate()?;
        Ok(mesh)
    }

    /// This mesh with a colour per vertex, which tints its material (docs/model.md, "Vertex
    /// colours").
    ///
    /// # Errors
    /// [`Error::Invalid`] for a count that is not the count of vertices, or a colour that
    /// is not finite.
    pub fn with_colors(self, colors: Vec<crate::color::Rgb>) -> Result<Self> {
        let mesh = Self { colors, ..self };
        mesh.validate()?;
        Ok(mesh)
    }

    /// This mesh with a colour texture at per-vertex coordinates `uvs` (docs/model.md,
    /// "Textures").
    ///
    /// # Errors
    /// [`Error::Invalid`] for a count that is not the count of vertices, or a coordinate
    /// that is not finite.
    pub fn with_texture(self, uvs: Vec<glam::Vec2>, texture: std::sync::Arc<crate::texture::Texture>) -> Result<Self> {
        let mesh = Self { uvs, texture: Some(texture), ..self };
        mesh.validate()?;
        Ok(mesh)
    }

    /// This mesh without its texture and texture coordinates.
    #[must_use]
    pub fn without_texture(self) -> Self {
        Self { uvs: Vec::new(), texture: None, ..self }
    }

    /// Vertex positions.
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// One normal per vertex (any length > 0; the renderer normalises).
    #[must_use]
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// Triangles as indices into [`Mesh::positions`] and [`Mesh::normals`].
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// A colour per vertex, or none (empty): the file's vertex colours.
    #[must_use]
    pub fn colors(&self) -> &[crate::color::Rgb] {
        &self.colors
    }

    /// A texture coordinate per vertex, or none (empty).
    #[must_use]
    pub fn uvs(&self) -> &[glam::Vec2] {
        &self.uvs
    }

    /// The colour texture, if any (drawn only with [`Mesh::uvs`]).
    #[must_use]
    pub fn texture(&self) -> Option<&std::sync::Arc<crate::texture::Texture>> {
        self.texture.as_ref()
    }

    /// A mesh of nothing, for the readers to fill (and check).
    pub(crate) fn blank() -> Self {
        Self {
            name: String::new(),
            positions: Vec::new(),
            normals: Vec::new(),
            triangles: Vec::new(),
            colors: Vec::new(),
            uvs: Vec::new(),
            texture: None,
            warnings: Vec::new(),
        }
    }

    /// Whether the mesh has a texture to draw: one and its coordinates.
    #[must_use]
    pub fn textured(&self) -> bool {
        self.texture.is_some() && !self.uvs.is_empty()
    }

    /// Whether Phong shading tints its pixels one by one: it has vertex colours or a texture.
    #[must_use]
    pub fn tinted_per_pixel(&self) -> bool {
        !self.colors.is_empty() || self.textured()
    }

    /// Checks that the mesh can be drawn: at least one triangle, indices in range, one normal
    /// per vertex, every number finite. Every way to make a mesh ends here.
    ///
    /// # Errors
    /// [`Error::EmptyMesh`] or [`Error::Invalid`].
    pub(crate) fn validate(&self) -> Result<()> {
        if self.triangles.is_empty() {
            return Err(Error::EmptyMesh { what: self.name.clone() });
        }
        if self.normals.len() != self.positions.len() {
            return Err(Error::invalid(
                &self.name,
                format!("{} normals for {} vertices", self.normals.len(), self.positions.len()),
            ));
        }
        // The common case (all is well) is a branch-free pass the compiler vectorises (the
        // short-circuiting searches were 6% of the 100k torus's frame, when every frame
        // checked its meshes), in parallel; the searches run only to name what is wrong.
        let n = self.positions.len();
        let largest =
            self.triangles.as_flattened().par_chunks(CHECK_CHUNK).map(|t| t.iter().fold(0, |m, &i| m.max(i))).max();
        let largest = largest.unwrap_or(0);
        if largest as usize >= n {
            let t = self.triangles.iter().find(|t| t.iter().any(|&i| i as usize >= n)).expect("one is past the end");
            return Err(Error::invalid(&self.name, format!("triangle {t:?} indexes past the {n} vertices")));
        }
        if let Some((i, p)) = first_not_finite(&self.positions) {
            return Err(Error::invalid(&self.name, format!("vertex {} is {p}, not finite", i + 1)));
        }
        if let Some((i, n)) = first_not_finite(&self.normals) {
            return Err(Error::invalid(&self.name, format!("normal {} is {n}, not finite", i + 1)));
        }
        if !self.colors.is_empty() && self.colors.len() != self.positions.len() {
            return Err(Error::invalid(
                &self.name,
                format!("{} colours for {} vertices", self.colors.len(), self.positions.len()),
            ));
        }
        if let Some((i, c)) = first_not_finite(&self.colors) {
            return Err(Error::invalid(&self.name, format!("colour {} is {c}, not finite", i + 1)));
        }
        if !self.uvs.is_empty() && self.uvs.len() != self.positions.len() {
            return Err(Error::invalid(
                &self.name,
                format!("{} texture coordinates for {} vertices", self.uvs.len(), self.positions.len()),
            ));
        }
        if let Some(i) = self.uvs.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid(
                &self.name,
                format!("texture coordinate {} is {}, not finite", i + 1, self.uvs[i]),
            ));
        }
        Ok(())
    }

    /// Writes the mesh as OBJ (`v`, `vn`, `f v//vn`). Numbers are printed in the shortest form
    /// that reads back to the same `f32`, so a reader sees bit-identical input.
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_obj<W: std::io::Write>(&self, mut out: W) -> std::io::Result<()> {
        writeln!(
            out,
            "# {}: {} vertices, {} triangles, written by phong",
            self.name,
            self.positions.len(),
            self.triangles.len()
        )?;
        for p in &self.positions {
            writeln!(out, "v {} {} {}", p.x, p.y, p.z)?;
        }
        for n in &self.normals {
            writeln!(out, "vn {} {} {}", n.x, n.y, n.z)?;
        }
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| i + 1);
            writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
        out.flush()
    }

    /// Writes the mesh as binary STL (positions only: STL has no vertex normals).
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_stl<W: std::io::Write>(&self, mut out: W) -> std::io::Result<()> {
        // Those words first, so that a long name cannot cut them off: they say the file is
        // Y-up (`Format::up`).
        let mut header = [0u8; 80];
        let note = format!("{STL_BY_PHONG}, Y-up: {}", self.name);
        let n = note.len().min(80);
        header[..n].copy_from_slice(&note.as_bytes()[..n]);
        out.write_all(&header)?;
        out.write_all(&(self.triangles.len() as u32).to_le_bytes())?;
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a).normalize_or_zero();
            for v in [n, a, b, c] {
                for x in v.to_array() {
                    out.write_all(&x.to_le_bytes())?;
                }
            }
            out.write_all(&[0, 0])?;
        }
        out.flush()
    }

    /// Writes the mesh as binary little-endian PLY with normals.
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_ply<W: std::io::Write>(&self, mut out: W) -> std::io::Result<()> {
        write!(
            out,
            "ply\nformat binary_little_endian 1.0\ncomment {}, written by phong\nelement vertex {}\n\
             property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
             element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
            self.name,
            self.positions.len(),
            self.triangles.len()
        )?;
        for (p, n) in self.positions.iter().zip(&self.normals) {
            for x in p.to_array().into_iter().chain(n.to_array()) {
                out.write_all(&x.to_le_bytes())?;
            }
        }
        for t in &self.triangles {
            out.write_all(&[3])?;
            for i in t {
                out.write_all(&i.to_le_bytes())?;
            }
        }
        out.flush()
    }

    /// Writes the mesh as glTF 2.0 JSON with an embedded buffer (a `.gltf` file).
    #[cfg(feature = "formats")]
    #[must_use]
    pub fn to_gltf(&self) -> String {
        gltf::write_gltf(self)
    }

    /// Writes the mesh as binary glTF 2.0 (a `.glb` file).
    #[cfg(feature = "formats")]
    #[must_use]
    pub fn to_glb(&self) -> Vec<u8> {
        gltf::write_glb(self)
    }

    /// docs/model.md's fit: `scale(1/r) * translate(-c)`, `c` the centre of the bounding box and
    /// `r` the largest distance of a vertex from `c` (so the mesh fits in the unit sphere).
    #[must_use]
    pub fn unit_sphere_fit(&self) -> DMat4 {
        // f64 as in the reference (numpy), so both see the same matrix to the last bit or so.
        let (mut lo, mut hi) = (glam::DVec3::splat(f64::INFINITY), glam::DVec3::splat(f64::NEG_INFINITY));
        for p in &self.positions {
            lo = lo.min(p.as_dvec3());
            hi = hi.max(p.as_dvec3());
        }
        let c = (lo + hi) / 2.0;
        let r = self.positions.iter().map(|p| (p.as_dvec3() - c).length()).fold(0.0, f64::max);
        if !(r > 0.0 && r.is_finite()) {
            return DMat4::IDENTITY;
        }
        DMat4::from_scale_rotation_translation(glam::DVec3::splat(1.0 / r), glam::DQuat::IDENTITY, -c / r)
    }
}

/// Area-weighted vertex normals: each vertex gets the sum of the (unnormalised) cross products
/// of the triangles around it, so big triangles weigh more. Zero where no triangle has area.
#[must_use]
pub fn area_weighted_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut sum = vec![glam::DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
        let n = (b - a).cross(c - a);
        for &i in t {
            sum[i as usize] += n;
        }
    }
    sum.into_iter().map(|n| n.normalize_or_zero().as_vec3()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_maps_into_the_unit_sphere_with_one_vertex_on_it() {
        let mesh = builtin("cube").unwrap();
        let m = Mesh {
            positions: mesh
                .positions
                .iter()
                .map(|p| *p * Vec3::new(3.0, 1.0, 0.5) + Vec3::new(10.0, -2.0, 7.0))
                .collect(),
            ..mesh
        };
        let fit = m.unit_sphere_fit();
        let r = m.positions.iter().map(|p| fit.transform_point3(p.as_dvec3()).length()).fold(0.0, f64::max);
        assert!((r - 1.0).abs() < 1e-6, "{r}");
    }

    #[test]
    fn obj_round_trip_is_bit_exact() {
        let mesh = builtin("teapot:3").unwrap();
        let mut text = Vec::new();
        mesh.write_obj(&mut text).unwrap();
        let back = obj::parse_obj(&text, Path::new("teapot3.obj")).unwrap();
        // The reader may number vertices differently; every corner must read back bit-exact.
        let corners = |m: &Mesh| -> Vec<(Vec3, Vec3)> {
            m.triangles.iter().flatten().map(|&i| (m.positions[i as usize], m.normals[i as usize])).collect()
        };
        assert!(corners(&back) == corners(&mesh), "corners differ after the round trip");
    }

    #[test]
    fn area_weighted_normals_of_a_flat_fan_are_the_plane_normal() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(-1.0, -1.0, 0.0)];
        let n = area_weighted_normals(&positions, &[[0, 1, 2], [0, 2, 3]]);
        assert!((n[0] - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn area_weighting_favours_the_big_triangle() {
        // Vertex 0 between a large triangle facing +Z and a small one facing +X.
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let n = area_weighted_normals(&positions, &[[0, 1, 2], [0, 3, 4]]);
        // Cross products: (0,0,100) and (1,0,0) -> normalize((1, 0, 100)).
        assert!((n[0] - Vec3::new(1.0, 0.0, 100.0).normalize()).length() < 1e-6, "{}", n[0]);
    }
}
