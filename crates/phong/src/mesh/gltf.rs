//! glTF 2.0, `.gltf` (JSON, with buffers in data URIs or files beside it) and `.glb`
//! (binary): every triangle primitive (lists, strips and fans) of every mesh in the default
//! scene, placed by its nodes' transforms, in one mesh. Primitives without normals get
//! crease-angle normals; lines and points are skipped with a warning; materials' factors
//! are mapped to the Phong model ([`phong_material`], for `Mesh::load_model`), textures are
//! not read.
//!
//! The JSON is read with serde_json into the few fields phong uses, and every accessor is
//! read here, each offset, stride, count and type checked against its buffer before a byte
//! is touched: a file is an error or a mesh, never a panic (the `gltf` crate's reader
//! asserted on a stride shorter than its element) nor a silently short one.

use super::{LoadOptions, Mesh};
use crate::error::{Error, Result};
use base64::Engine;
use glam::{Mat3, Mat4, Quat, Vec3};
use rayon::prelude::*;
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Root<'a> {
    asset: Option<Asset>,
    scene: Option<usize>,
    #[serde(default)]
    scenes: Vec<SceneJson>,
    #[serde(default)]
    nodes: Vec<Node>,
    #[serde(default)]
    meshes: Vec<MeshJson>,
    #[serde(default)]
    accessors: Vec<Accessor>,
    #[serde(default)]
    buffer_views: Vec<BufferView>,
    #[serde(default, borrow)]
    buffers: Vec<Buffer<'a>>,
    #[serde(default)]
    extensions_used: Vec<String>,
    #[serde(default)]
    extensions_required: Vec<String>,
    #[serde(default)]
    materials: Vec<MaterialJson>,
    #[serde(default)]
    textures: Vec<TextureJson>,
    #[serde(default, borrow)]
    images: Vec<ImageJson<'a>>,
    #[serde(default)]
    samplers: Vec<SamplerJson>,
}

#[derive(Deserialize)]
struct TextureJson {
    sampler: Option<usize>,
    source: Option<usize>,
}

/// A string borrowed from the file unless it has escapes. (`#[serde(borrow)]` alone does
/// not reach through the `Option`: every data URI was copied.)
fn borrowed<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<std::borrow::Cow<'de, str>>, D::Error> {
    #[derive(Deserialize)]
    struct Borrowed<'a>(#[serde(borrow)] std::borrow::Cow<'a, str>);
    Ok(Option::<Borrowed<'de>>::deserialize(d)?.map(|b| b.0))
}

impl Root<'_> {
    /// The same root, owning what it borrowed from the file, less the buffers' URIs (read
    /// already).
    fn into_owned(self) -> Root<'static> {
        let owned = |u: Option<std::borrow::Cow<'_, str>>| u.map(|u| std::borrow::Cow::Owned(u.into_owned()));
        Root {
            asset: self.asset,
            scene: self.scene,
            scenes: self.scenes,
            nodes: self.nodes,
            meshes: self.meshes,
            accessors: self.accessors,
            buffer_views: self.buffer_views,
            buffers: self.buffers.into_iter().map(|b| Buffer { uri: None, byte_length: b.byte_length }).collect(),
            extensions_used: self.extensions_used,
            extensions_required: self.extensions_required,
            materials: self.materials,
            textures: self.textures,
            images: self
                .images
                .into_iter()
                .map(|i| ImageJson { uri: owned(i.uri), buffer_view: i.buffer_view })
                .collect(),
            samplers: self.samplers,
        }
    }
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct ImageJson<'a> {
    #[serde(borrow, default, deserialize_with = "borrowed")]
    uri: Option<std::borrow::Cow<'a, str>>,
    buffer_view: Option<usize>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct SamplerJson {
    mag_filter: Option<u32>,
    min_filter: Option<u32>,
    wrap_s: Option<u32>,
    wrap_t: Option<u32>,
}

/// A material's colour texture: which texture, which coordinate set, and its transform.
#[derive(Deserialize, Clone)]
#[serde(rename_all = "camelCase")]
struct TextureInfo {
    index: usize,
    tex_coord: Option<u32>,
    #[serde(default)]
    extensions: TextureInfoExtensions,
}

#[derive(Deserialize, Default, Clone)]
struct TextureInfoExtensions {
    #[serde(rename = "KHR_texture_transform")]
    transform: Option<TextureTransformJson>,
}

#[derive(Deserialize, Clone)]
#[serde(rename_all = "camelCase")]
struct TextureTransformJson {
    offset: Option<[f32; 2]>,
    rotation: Option<f32>,
    scale: Option<[f32; 2]>,
    tex_coord: Option<u32>,
}

impl TextureInfo {
    /// The coordinate set it reads (`KHR_texture_transform` may override it).
    fn set(&self) -> u32 {
        self.extensions.transform.as_ref().and_then(|t| t.tex_coord).or(self.tex_coord).unwrap_or(0)
    }

    /// Its `KHR_texture_transform` (non-finite numbers taken as the defaults).
    fn transform(&self) -> crate::texture::UvTransform {
        let Some(t) = &self.extensions.transform else { return crate::texture::UvTransform::default() };
        let v2 = |v: Option<[f32; 2]>, d: f32| {
            let v = v.map_or(glam::Vec2::splat(d), glam::Vec2::from);
            if v.is_finite() {
                v
            } else {
                glam::Vec2::splat(d)
            }
        };
        let rotation = t.rotation.filter(|r| r.is_finite()).unwrap_or(0.0);
        crate::texture::UvTransform::offset_rotation_scale(v2(t.offset, 0.0), rotation, v2(t.scale, 1.0))
    }
}

/// A glTF material: only the factors phong maps to the Phong model (textures are not read).
#[derive(Deserialize, Default)]
#[serde(rename_all = "camelCase")]
struct MaterialJson {
    pbr_metallic_roughness: Option<MetallicRoughness>,
    emissive_factor: Option<[f32; 3]>,
    #[serde(default)]
    extensions: MaterialExtensions,
}

#[derive(Deserialize, Default)]
#[serde(rename_all = "camelCase")]
struct MetallicRoughness {
    base_color_factor: Option<[f32; 4]>,
    base_color_texture: Option<TextureInfo>,
    metallic_factor: Option<f32>,
    roughness_factor: Option<f32>,
}

#[derive(Deserialize, Default)]
struct MaterialExtensions {
    #[serde(rename = "KHR_materials_pbrSpecularGlossiness")]
    specular_glossiness: Option<SpecularGlossiness>,
    #[serde(rename = "KHR_materials_specular")]
    specular: Option<SpecularExt>,
    #[serde(rename = "KHR_materials_emissive_strength")]
    emissive_strength: Option<EmissiveStrength>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct SpecularGlossiness {
    diffuse_factor: Option<[f32; 4]>,
    diffuse_texture: Option<TextureInfo>,
    specular_factor: Option<[f32; 3]>,
    glossiness_factor: Option<f32>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct SpecularExt {
    specular_factor: Option<f32>,
    specular_color_factor: Option<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct EmissiveStrength {
    emissive_strength: Option<f32>,
}

/// The Phong exponent of a glTF roughness `r` (docs/model.md, "Materials from files"):
/// `2 / r^4 - 2` (Blinn-Phong's match of a GGX lobe of that roughness), from 1 to 1000.
pub(crate) fn exponent_of_roughness(r: f32) -> f32 {
    let r = r.clamp(0.0, 1.0).max(0.03);
    (2.0 / (r * r * r * r) - 2.0).clamp(1.0, 1000.0)
}

/// A glTF material as the Phong model (docs/model.md, "Materials from files"): `Kd = base
/// (1 - metallic)`, `Ks = mix(F0, base, metallic)` with `F0 = 0.04` (or
/// `KHR_materials_specular`'s), the exponent from the roughness, `Ka = Kd / 4`, `Ke` the
/// emissive factor (times `KHR_materials_emissive_strength`). With
/// `KHR_materials_pbrSpecularGlossiness`, its diffuse and specular colours are `Kd` and
/// `Ks`, and `1 - glossiness` is the roughness. Every factor is clamped to its range.
fn phong_material(m: &MaterialJson) -> crate::material::Material {
    let unit = |v: f32| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
    let rgb = |c: &[f32]| Vec3::new(unit(c[0]), unit(c[1]), unit(c[2]));
    let strength = m.extensions.emissive_strength.as_ref().and_then(|e| e.emissive_strength).unwrap_or(1.0);
    let strength = if strength.is_finite() { strength.max(0.0) } else { 1.0 };
    let ke = m.emissive_factor.map_or(Vec3::ZERO, |e| rgb(&e) * strength);
    let (kd, ks, roughness) = match &m.extensions.specular_glossiness {
        Some(sg) => (
            sg.diffuse_factor.map_or(Vec3::ONE, |c| rgb(&c)),
            sg.specular_factor.map_or(Vec3::ONE, |c| rgb(&c)),
            1.0 - unit(sg.glossiness_factor.unwrap_or(1.0)),
        ),
        None => {
            let pbr = m.pbr_metallic_roughness.as_ref();
            let base = pbr.and_then(|p| p.base_color_factor).map_or(Vec3::ONE, |c| rgb(&c));
            let metallic = unit(pbr.and_then(|p| p.metallic_factor).unwrap_or(1.0));
            let roughness = unit(pbr.and_then(|p| p.roughness_factor).unwrap_or(1.0));
            let f0 = match &m.extensions.specular {
                Some(s) => {
                    Vec3::splat(0.04)
                        * s.specular_color_factor.map_or(Vec3::ONE, |c| rgb(&c))
                        * unit(s.specular_factor.unwrap_or(1.0))
                }
                None => Vec3::splat(0.04),
            };
            (base * (1.0 - metallic), f0.lerp(base, metallic), roughness)
        }
    };
    crate::material::Material { ka: kd * 0.25, kd, ks, shininess: exponent_of_roughness(roughness), ke }
}

impl MaterialJson {
    /// The texture that tints `Kd` (and `Ka`): the base colour's, or with
    /// `KHR_materials_pbrSpecularGlossiness` the diffuse one.
    fn color_texture(&self) -> Option<&TextureInfo> {
        match &self.extensions.specular_glossiness {
            Some(sg) => sg.diffuse_texture.as_ref(),
            None => self.pbr_metallic_roughness.as_ref().and_then(|p| p.base_color_texture.as_ref()),
        }
    }
}

#[derive(Deserialize)]
struct Asset {
    version: String,
}

#[derive(Deserialize)]
struct SceneJson {
    #[serde(default)]
    nodes: Vec<usize>,
}

#[derive(Deserialize, Default)]
struct Node {
    #[serde(default)]
    children: Vec<usize>,
    mesh: Option<usize>,
    matrix: Option<[f32; 16]>,
    translation: Option<[f32; 3]>,
    rotation: Option<[f32; 4]>,
    scale: Option<[f32; 3]>,
}

#[derive(Deserialize)]
struct MeshJson {
    #[serde(default)]
    primitives: Vec<Primitive>,
}

#[derive(Deserialize)]
struct Primitive {
    #[serde(default)]
    attributes: BTreeMap<String, usize>,
    indices: Option<usize>,
    mode: Option<u32>,
    material: Option<usize>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Accessor {
    buffer_view: Option<usize>,
    #[serde(default)]
    byte_offset: u64,
    component_type: u32,
    #[serde(default)]
    normalized: bool,
    count: u64,
    #[serde(rename = "type")]
    kind: String,
    sparse: Option<Sparse>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Sparse {
    count: u64,
    indices: SparseIndices,
    values: SparseValues,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct SparseIndices {
    buffer_view: usize,
    #[serde(default)]
    byte_offset: u64,
    component_type: u32,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct SparseValues {
    buffer_view: usize,
    #[serde(default)]
    byte_offset: u64,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct BufferView {
    buffer: usize,
    #[serde(default)]
    byte_offset: u64,
    byte_length: u64,
    byte_stride: Option<u64>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Buffer<'a> {
    /// Borrowed from the file where it can be (a data URI is most of a `.gltf` file).
    #[serde(borrow, default, deserialize_with = "borrowed")]
    uri: Option<std::borrow::Cow<'a, str>>,
    byte_length: u64,
}

/// A GLB container's JSON and BIN chunks.
fn split_glb(bytes: &[u8]) -> std::result::Result<(&[u8], Option<&[u8]>), String> {
    let word =
        |at: usize| -> Option<u32> { bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])) };
    let version = word(4).ok_or("a GLB header shorter than 12 bytes")?;
    if version != 2 {
        return Err(format!("GLB version {version}; phong reads glTF 2.0"));
    }
    let total = word(8).ok_or("a GLB header shorter than 12 bytes")? as usize;
    if total > bytes.len() {
        return Err(format!("the GLB header says {total} bytes; the file has {}", bytes.len()));
    }
    let chunk = |at: usize| -> std::result::Result<Option<(u32, &[u8])>, String> {
        if at >= total {
            return Ok(None);
        }
        let (len, kind) =
            (word(at).ok_or("a cut GLB chunk header")? as usize, word(at + 4).ok_or("a cut GLB chunk header")?);
        let data = bytes.get(at + 8..(at + 8).saturating_add(len)).filter(|_| at + 8 + len <= total);
        let data = data.ok_or_else(|| format!("a GLB chunk of {len} bytes runs past the file's {total}"))?;
        Ok(Some((kind, data)))
    };
    let (kind, json) = chunk(12)?.ok_or("a GLB file with no JSON chunk")?;
    if kind != 0x4E4F_534A {
        return Err("a GLB file whose first chunk is not JSON".into());
    }
    let next = 12 + 8 + json.len().next_multiple_of(4);
    let bin = match chunk(next.min(usize::MAX - 16))? {
        Some((0x004E_4942, bin)) => Some(bin),
        _ => None,
    };
    Ok((json, bin))
}

/// What a primitive's accessors hold, read once and shared by every node that instances it.
#[derive(Clone)]
struct PrimitiveData {
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    /// `COLOR_0`'s red, green and blue (its alpha dropped), when the primitive has it.
    colors: Option<Vec<Vec3>>,
    /// The texture coordinates its material's colour texture reads, when it has both.
    uvs: Option<Vec<glam::Vec2>>,
    triangles: Vec<[u32; 3]>,
}

/// The parsed file with its buffers' bytes, for reading accessors.
struct File<'a> {
    root: Root<'a>,
    buffers: Vec<std::borrow::Cow<'a, [u8]>>,
    quantized: bool,
    /// The most elements an accessor may have (three per triangle of the budget).
    max_elements: u64,
}

const FLOAT: u32 = 5126;

fn component_size(component_type: u32) -> Option<u64> {
    match component_type {
        5120 | 5121 => Some(1),
        5122 | 5123 => Some(2),
        5125 | FLOAT => Some(4),
        _ => None,
    }
}

fn component_name(component_type: u32) -> String {
    match component_type {
        5120 => "byte".into(),
        5121 => "unsigned byte".into(),
        5122 => "short".into(),
        5123 => "unsigned short".into(),
        5125 => "unsigned int".into(),
        FLOAT => "float".into(),
        other => format!("component type {other}"),
    }
}

/// Component `c` of `bytes` (little endian) as `f32`, normalised to [-1, 1] or [0, 1] if asked.
fn component(bytes: &[u8], component_type: u32, normalized: bool) -> f32 {
    let b = |i: usize| bytes[i];
    match (component_type, normalized) {
        (5120, false) => f32::from(b(0) as i8),
        (5120, true) => (f32::from(b(0) as i8) / 127.0).max(-1.0),
        (5121, false) => f32::from(b(0)),
        (5121, true) => f32::from(b(0)) / 255.0,
        (5122, false) => f32::from(i16::from_le_bytes([b(0), b(1)])),
        (5122, true) => (f32::from(i16::from_le_bytes([b(0), b(1)])) / 32767.0).max(-1.0),
        (5123, false) => f32::from(u16::from_le_bytes([b(0), b(1)])),
        (5123, true) => f32::from(u16::from_le_bytes([b(0), b(1)])) / 65535.0,
        (5125, _) => u32::from_le_bytes([b(0), b(1), b(2), b(3)]) as f32,
        _ => f32::from_le_bytes([b(0), b(1), b(2), b(3)]),
    }
}

impl File<'_> {
    /// The bytes of buffer view `v` holding `count` elements of `elem` bytes from `offset`,
    /// and their stride, every bound checked.
    fn view(
        &self,
        v: usize,
        offset: u64,
        count: u64,
        elem: u64,
        what: &str,
    ) -> std::result::Result<(&[u8], u64), String> {
        let view = self.root.buffer_views.get(v).ok_or_else(|| format!("{what}: buffer view {v} does not exist"))?;
        let buffer =
            self.buffers.get(view.buffer).ok_or_else(|| format!("{what}: buffer {} does not exist", view.buffer))?;
        let stride = match view.byte_stride {
            None => elem,
            Some(s) if s >= elem && (4..=252).contains(&s) => s,
            Some(s) => {
                return Err(format!("{what}: a byteStride of {s} for {elem}-byte elements (it must be {elem} to 252)"))
            }
        };
        let end = view.byte_offset.checked_add(view.byte_length);
        let slice = end
            .filter(|&e| e <= buffer.len() as u64)
            .map(|e| &buffer[view.byte_offset as usize..e as usize])
            .ok_or_else(|| format!("{what}: buffer view {v} runs past its buffer's {} bytes", buffer.len()))?;
        let need = count.checked_sub(1).map_or(Some(0), |n| n.checked_mul(stride).and_then(|x| x.checked_add(elem)));
        let fits = need.and_then(|n| n.checked_add(offset)).is_some_and(|n| n <= slice.len() as u64);
        if !fits {
            return Err(format!(
                "{what}: {count} elements of {elem} bytes from byte {offset} run past buffer view {v}'s {} bytes",
                slice.len()
            ));
        }
        Ok((&slice[offset as usize..], stride))
    }

    /// Accessor `a` as `width` floats an element; `allowed` says which component types.
    fn floats(
        &self,
        a: usize,
        width: usize,
        what: &str,
        allowed: &dyn Fn(u32, bool) -> bool,
    ) -> std::result::Result<Vec<f32>, String> {
        let acc = self.root.accessors.get(a).ok_or_else(|| format!("{what}: accessor {a} does not exist"))?;
        let kind = match width {
            1 => "SCALAR",
            2 => "VEC2",
            4 => "VEC4",
            _ => "VEC3",
        };
        if acc.kind != kind {
            return Err(format!("{what}: accessor {a} is {}, not {kind}", crate::error::quoted(&acc.kind)));
        }
        if !allowed(acc.component_type, acc.normalized) {
            return Err(format!(
                "{what}: accessor {a} holds {}{} numbers, which glTF does not allow here",
                if acc.normalized { "normalized " } else { "" },
                component_name(acc.component_type)
            ));
        }
        let size = component_size(acc.component_type)
            .ok_or_else(|| format!("{what}: accessor {a} has an unknown component type"))?;
        let elem = size * width as u64;
        // Checked before allocating: an accessor with no buffer view (zeros) costs the file
        // nothing, so its count is bounded by what the triangle budget can use.
        // Without a buffer view the elements are zeros (and a few sparse values) that cost
        // the file nothing: their count is bounded as if the file held them.
        let free = 65_536 + 64 * acc.sparse.as_ref().map_or(0, |s| s.count);
        if acc.buffer_view.is_none() && acc.count > free {
            return Err(format!("{what}: accessor {a} has {} elements and no buffer view", acc.count));
        }
        if acc.count > self.max_elements {
            return Err(format!(
                "{what}: accessor {a} has {} elements, more than the triangle budget can use (raise it with --max-triangles)",
                acc.count
            ));
        }
        let dense = acc.buffer_view.map(|v| self.view(v, acc.byte_offset, acc.count, elem, what)).transpose()?;
        let mut out = vec![0f32; acc.count as usize * width];
        if let Some((bytes, stride)) = dense {
            for (i, e) in out.chunks_exact_mut(width).enumerate() {
                let at = i * stride as usize;
                for (k, x) in e.iter_mut().enumerate() {
                    *x = component(&bytes[at + k * size as usize..], acc.component_type, acc.normalized);
                }
            }
        }
        if let Some(sparse) = &acc.sparse {
            let ct = sparse.indices.component_type;
            let isize = match ct {
                5121 | 5123 | 5125 => component_size(ct).unwrap_or(4),
                _ => return Err(format!("{what}: accessor {a}'s sparse indices are not unsigned integers")),
            };
            let view = |v: usize, offset: u64, size: u64| {
                if self.root.buffer_views.get(v).is_some_and(|bv| bv.byte_stride.is_some()) {
                    return Err(format!("{what}: a sparse buffer view with a byteStride"));
                }
                self.view(v, offset, sparse.count, size, what)
            };
            let (idx, _) = view(sparse.indices.buffer_view, sparse.indices.byte_offset, isize)?;
            let (vals, _) = view(sparse.values.buffer_view, sparse.values.byte_offset, elem)?;
            for j in 0..sparse.count as usize {
                let i = component(&idx[j * isize as usize..], sparse.indices.component_type, false) as u64;
                if i >= acc.count {
                    return Err(format!("{what}: accessor {a}'s sparse index {i} is past its {} elements", acc.count));
                }
                for k in 0..width {
                    out[i as usize * width + k] =
                        component(&vals[j * elem as usize + k * size as usize..], acc.component_type, acc.normalized);
                }
            }
        }
        Ok(out)
    }

    /// An index accessor: unsigned byte, short or int scalars, read exactly.
    fn indices(&self, a: usize, what: &str) -> std::result::Result<Vec<u32>, String> {
        let acc = self.root.accessors.get(a).ok_or_else(|| format!("{what}: accessor {a} does not exist"))?;
        if acc.sparse.is_some() {
            return Err(format!("{what}: sparse index accessors are not read"));
        }
        if acc.kind != "SCALAR" || ![5121, 5123, 5125].contains(&acc.component_type) {
            return Err(format!(
                "{what}: indices are {} {}, not unsigned byte, short or int scalars",
                component_name(acc.component_type),
                crate::error::quoted(&acc.kind)
            ));
        }
        let size = component_size(acc.component_type).unwrap_or(4);
        let Some(v) = acc.buffer_view else { return Err(format!("{what}: indices with no buffer view")) };
        let (bytes, stride) = self.view(v, acc.byte_offset, acc.count, size, what)?;
        Ok((0..acc.count as usize)
            .map(|i| {
                let b = &bytes[i * stride as usize..];
                match size {
                    1 => u32::from(b[0]),
                    2 => u32::from(u16::from_le_bytes([b[0], b[1]])),
                    _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                }
            })
            .collect())
    }

    /// The triangles a primitive's accessors describe, before reading them: for budgets.
    fn triangle_count(&self, prim: &Primitive) -> u64 {
        let count = |a: Option<usize>| a.and_then(|a| self.root.accessors.get(a)).map_or(0, |a| a.count);
        let n = match prim.indices {
            Some(i) => count(Some(i)),
            None => count(prim.attributes.get("POSITION").copied()),
        };
        match prim.mode.unwrap_or(4) {
            4 => n / 3,
            5 | 6 => n.saturating_sub(2),
            _ => 0,
        }
    }

    fn primitive(&self, m: usize, p: usize) -> std::result::Result<PrimitiveData, String> {
        let prim = &self.root.meshes[m].primitives[p];
        let what = format!("mesh {m} primitive {p}");
        let quantized = self.quantized;
        let position = prim.attributes.get("POSITION").ok_or_else(|| format!("{what}: no POSITION"))?;
        let float_or_quantized =
            |t: u32, normalized: bool| t == FLOAT && !normalized || quantized && t != 5125 && t != FLOAT;
        let positions = self.floats(*position, 3, &format!("{what} POSITION"), &float_or_quantized)?;
        let positions: Vec<Vec3> = positions.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let normals = match prim.attributes.get("NORMAL") {
            None => None,
            Some(&a) => {
                let normal_type = |t: u32, normalized: bool| {
                    t == FLOAT && !normalized || quantized && normalized && (t == 5120 || t == 5122)
                };
                let n = self.floats(a, 3, &format!("{what} NORMAL"), &normal_type)?;
                if n.len() != 3 * positions.len() {
                    return Err(format!("{what}: {} normals for {} positions", n.len() / 3, positions.len()));
                }
                Some(n.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect())
            }
        };
        let colors = match prim.attributes.get("COLOR_0") {
            None => None,
            Some(&a) => {
                // glTF 2.0, 3.7.2.1: floats, or normalized unsigned bytes or shorts; VEC3 or VEC4.
                let color_type =
                    |t: u32, normalized: bool| t == FLOAT && !normalized || normalized && (t == 5121 || t == 5123);
                let width = match self.root.accessors.get(a).map(|acc| acc.kind.as_str()) {
                    Some("VEC4") => 4,
                    _ => 3,
                };
                let c = self.floats(a, width, &format!("{what} COLOR_0"), &color_type)?;
                if c.len() != width * positions.len() {
                    return Err(format!("{what}: {} colours for {} positions", c.len() / width, positions.len()));
                }
                let unit = |v: f32| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
                Some(c.chunks_exact(width).map(|c| Vec3::new(unit(c[0]), unit(c[1]), unit(c[2]))).collect())
            }
        };
        let set = prim
            .material
            .and_then(|m| self.root.materials.get(m))
            .and_then(|m| m.color_texture())
            .map(TextureInfo::set);
        let uvs = match set.and_then(|n| prim.attributes.get(&format!("TEXCOORD_{n}"))) {
            None => None,
            Some(&a) => {
                // glTF 2.0, 3.7.2.1: floats, or normalized unsigned bytes or shorts (any
                // integer type with KHR_mesh_quantization).
                let uv_type = |t: u32, normalized: bool| {
                    t == FLOAT && !normalized
                        || normalized && (t == 5121 || t == 5123)
                        || quantized && t != 5125 && t != FLOAT
                };
                let name = format!("{what} TEXCOORD_{}", set.unwrap_or(0));
                let c = self.floats(a, 2, &name, &uv_type)?;
                if c.len() != 2 * positions.len() {
                    return Err(format!(
                        "{what}: {} texture coordinates for {} positions",
                        c.len() / 2,
                        positions.len()
                    ));
                }
                // A non-finite coordinate would fail the mesh's check: it samples black instead.
                let finite = |v: f32| if v.is_finite() { v } else { 0.0 };
                Some(c.chunks_exact(2).map(|c| glam::Vec2::new(finite(c[0]), finite(c[1]))).collect())
            }
        };
        let count = positions.len() as u32;
        let flat: Vec<u32> = match prim.indices {
            Some(a) => self.indices(a, &format!("{what} indices"))?,
            None => (0..count).collect(),
        };
        if let Some(&i) = flat.iter().find(|&&i| i >= count) {
            return Err(format!("{what}: index {i} past its {count} vertices"));
        }
        let triangles = match prim.mode.unwrap_or(4) {
            4 => flat.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
            // glTF 2.0, section 3.7.2.1: strip triangle i is (i, i+1+i%2, i+2-i%2); fan
            // triangle i is (i+1, i+2, 0).
            5 => {
                (0..flat.len().saturating_sub(2)).map(|i| [flat[i], flat[i + 1 + i % 2], flat[i + 2 - i % 2]]).collect()
            }
            _ => (0..flat.len().saturating_sub(2)).map(|i| [flat[i + 1], flat[i + 2], flat[0]]).collect(),
        };
        Ok(PrimitiveData { positions, normals, colors, uvs, triangles })
    }
}

/// The glTF extensions phong reads files with (none changes what it draws, or it reads them).
const UNDERSTOOD: &[&str] = &["KHR_mesh_quantization", "KHR_materials_emissive_strength", "KHR_texture_transform"];

fn node_matrix(node: &Node) -> Mat4 {
    if let Some(m) = node.matrix {
        return Mat4::from_cols_array(&m);
    }
    let t = node.translation.map_or(Vec3::ZERO, Vec3::from);
    let r = node.rotation.map_or(Quat::IDENTITY, |q| Quat::from_array(q).normalize());
    let s = node.scale.map_or(Vec3::ONE, Vec3::from);
    Mat4::from_scale_rotation_translation(s, if r.is_finite() { r } else { Quat::IDENTITY }, t)
}

pub(crate) fn parse_gltf(bytes: std::borrow::Cow<'_, [u8]>, path: &Path, options: &LoadOptions) -> Result<Mesh> {
    parse_gltf_parts(bytes, path, options).map(|(mesh, _)| mesh)
}

/// Each triangle's material (an index into the list, or `obj::NO_MATERIAL`), the file's
/// materials as the Phong model, and each one's colour texture with its coordinate
/// transform.
pub(crate) struct Materials {
    pub per_triangle: Vec<u32>,
    pub materials: Vec<Option<crate::material::Material>>,
    pub textures: Vec<Option<(std::sync::Arc<crate::texture::Texture>, crate::texture::UvTransform)>>,
}

impl File<'_> {
    /// The bytes of image `i`: a data URI, a buffer view, or a file inside the model's folder
    /// (within the file budget).
    fn image_bytes(&self, i: usize, path: &Path, options: &LoadOptions) -> std::result::Result<Vec<u8>, String> {
        let image = self.root.images.get(i).ok_or_else(|| format!("image {i} does not exist"))?;
        match (&image.uri, image.buffer_view) {
            (Some(uri), _) if uri.starts_with("data:") => {
                let b64 = uri.split_once(";base64,").map(|(_, d)| d).ok_or("a data URI that is not base64")?;
                base64::engine::general_purpose::STANDARD.decode(b64).map_err(|e| format!("a data URI: {e}"))
            }
            (Some(uri), _) => {
                let file = crate::input::resolve_reference(path, uri, true, options.references)?;
                crate::input::read_file(&file, options.max_file_bytes()).map_err(|e| e.to_string())
            }
            (None, Some(v)) => {
                let view = self.root.buffer_views.get(v).ok_or_else(|| format!("buffer view {v} does not exist"))?;
                let buffer =
                    self.buffers.get(view.buffer).ok_or_else(|| format!("buffer {} does not exist", view.buffer))?;
                let end = view.byte_offset.checked_add(view.byte_length).filter(|&e| e <= buffer.len() as u64);
                let end =
                    end.ok_or_else(|| format!("buffer view {v} runs past its buffer's {} bytes", buffer.len()))?;
                Ok(buffer[view.byte_offset as usize..end as usize].to_vec())
            }
            (None, None) => Err("neither a uri nor a bufferView".into()),
        }
    }

    /// Each material's colour texture, decoded once per image and sampler; one that cannot
    /// be read is a warning, and its part is drawn untextured.
    fn textures(
        &self,
        path: &Path,
        options: &LoadOptions,
        warnings: &mut Vec<String>,
    ) -> Vec<Option<(std::sync::Arc<crate::texture::Texture>, crate::texture::UvTransform)>> {
        use crate::texture::{wrap_from_gl, Filter};
        let mut decoded: HashMap<usize, Option<crate::texture::Texture>> = HashMap::new();
        let mut budget = super::image::MODEL_TEXELS;
        let mut made: HashMap<(usize, Option<usize>), std::sync::Arc<crate::texture::Texture>> = HashMap::new();
        let shown = crate::error::shown_path(path);
        let mut out = Vec::with_capacity(self.root.materials.len());
        for (m, material) in self.root.materials.iter().enumerate() {
            let Some(info) = material.color_texture() else {
                out.push(None);
                continue;
            };
            let Some(texture) = self.root.textures.get(info.index) else {
                warnings.push(format!(
                    "{shown}: material {m} uses texture {}, which does not exist; drawn untextured",
                    info.index
                ));
                out.push(None);
                continue;
            };
            let Some(source) = texture.source else {
                // An image only in an extension (KHR_texture_basisu, EXT_texture_webp).
                warnings.push(format!(
                    "{shown}: texture {} has no PNG or JPEG source phong reads; drawn untextured",
                    info.index
                ));
                out.push(None);
                continue;
            };
            let image = decoded.entry(source).or_insert_with(|| {
                let name = format!("{shown} image {source}");
                match self.image_bytes(source, path, options).and_then(|b| super::image::decode(&b, &name, &mut budget))
                {
                    Ok(t) => Some(t),
                    Err(e) => {
                        warnings.push(format!("{shown}: image {source}: {e}; drawn untextured"));
                        None
                    }
                }
            });
            let Some(image) = image else {
                out.push(None);
                continue;
            };
            let texture = made.entry((source, texture.sampler)).or_insert_with(|| {
                let sampler = texture.sampler.and_then(|s| self.root.samplers.get(s));
                let wrap = [wrap_from_gl(sampler.and_then(|s| s.wrap_s)), wrap_from_gl(sampler.and_then(|s| s.wrap_t))];
                let filter = Filter::from_gl(sampler.and_then(|s| s.mag_filter), sampler.and_then(|s| s.min_filter));
                std::sync::Arc::new(image.clone().with_sampler(wrap, filter))
            });
            out.push(Some((texture.clone(), info.transform())));
        }
        out
    }
}

/// [`parse_gltf`], with each triangle's material where the file's primitives have some.
///
/// Given the file's bytes to own, a `.gltf` file lets them go once its buffers are decoded
/// (a data URI is most of the file, and the decoded buffer three quarters of it again).
pub(crate) fn parse_gltf_parts(
    bytes: std::borrow::Cow<'_, [u8]>,
    path: &Path,
    options: &LoadOptions,
) -> Result<(Mesh, Option<Materials>)> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    if bytes.starts_with(b"glTF") {
        let (json, bin) = split_glb(&bytes).map_err(|m| bad(format!("not a readable glTF binary (GLB) file: {m}")))?;
        let root = parse_root(json, path)?;
        let buffers = read_buffers(&root, bin, path, options)?;
        return parts_of(root, buffers, path, options);
    }
    let root = parse_root(bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(&bytes), path)?;
    let buffers = read_buffers(&root, None, path, options)?;
    // (Without a GLB chunk every buffer was decoded or read into its own memory.)
    let buffers = buffers.into_iter().map(|b| std::borrow::Cow::Owned(b.into_owned())).collect();
    let root = root.into_owned();
    drop(bytes);
    parts_of(root, buffers, path, options)
}

/// The file's JSON, checked to be glTF 2.0 whose required extensions phong reads.
fn parse_root<'a>(json: &'a [u8], path: &Path) -> Result<Root<'a>> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    let root: Root = serde_json::from_slice(json).map_err(|e| bad(format!("not a readable glTF file: {e}")))?;
    let Some(asset) = &root.asset else {
        return Err(bad("JSON without glTF's \"asset\": not a glTF file".into()));
    };
    if !asset.version.starts_with("2.") {
        return Err(bad(format!("glTF version {}; phong reads 2.0", crate::error::quoted(&asset.version))));
    }
    if let Some(e) = root.extensions_required.iter().find(|e| !UNDERSTOOD.contains(&e.as_str())) {
        return Err(bad(format!(
            "the file requires the extension {}, which phong does not read",
            crate::error::quoted(e)
        )));
    }
    Ok(root)
}

/// Characters of base64 decoded as one parallel piece (a multiple of four, so that each
/// piece decodes alone).
const BASE64_PIECE: usize = 4 << 20;

/// A data URI's base64, decoded in parallel pieces of `piece` characters: the decoder runs
/// on one core at about 1 GB/s, and a 10M-triangle `.gltf` carries 320 MB of it. Anything
/// the pieces do not all take (a bad character, padding before the end, a length that is not
/// a multiple of four) is decoded again whole, for the decoder's own verdict and message.
fn decode_base64(b64: &str, piece: usize) -> std::result::Result<Vec<u8>, base64::DecodeError> {
    let engine = &base64::engine::general_purpose::STANDARD;
    let bytes = b64.as_bytes();
    if bytes.len() <= piece || bytes.len() % 4 != 0 || piece % 4 != 0 {
        return engine.decode(b64);
    }
    let out_piece = piece / 4 * 3;
    let mut out = vec![0u8; bytes.len() / 4 * 3];
    let written: Vec<Option<usize>> = out
        .par_chunks_mut(out_piece)
        .zip(bytes.par_chunks(piece))
        .map(|(o, i)| engine.decode_slice(i, o).ok())
        .collect();
    let (last, whole) = written.split_last().expect("more than one piece");
    match last {
        Some(n) if whole.iter().all(|&w| w == Some(out_piece)) => {
            out.truncate(whole.len() * out_piece + n);
            Ok(out)
        }
        _ => engine.decode(b64),
    }
}

/// Every buffer's bytes: the GLB chunk `bin`, decoded data URIs, or files beside the model.
fn read_buffers<'a>(
    root: &Root<'_>,
    bin: Option<&'a [u8]>,
    path: &Path,
    options: &LoadOptions,
) -> Result<Vec<std::borrow::Cow<'a, [u8]>>> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    // Every buffer's bytes, checked against its declared length; external ones read only
    // inside the model's folder, up to their declared length, and all of them together
    // within the file budget.
    let mut buffers = Vec::with_capacity(root.buffers.len());
    let mut external = 0u64;
    for (i, buffer) in root.buffers.iter().enumerate() {
        let data: std::borrow::Cow<'_, [u8]> = match &buffer.uri {
            None => bin
                .map(std::borrow::Cow::Borrowed)
                .ok_or_else(|| bad(format!("buffer {i} refers to a GLB chunk the file lacks")))?,
            Some(uri) if uri.starts_with("data:") => {
                let b64 = uri
                    .split_once(";base64,")
                    .map(|(_, d)| d)
                    .ok_or_else(|| bad(format!("buffer {i}: a data URI that is not base64")))?;
                let decoded =
                    decode_base64(b64, BASE64_PIECE).map_err(|e| bad(format!("buffer {i}: a data URI: {e}")))?;
                std::borrow::Cow::Owned(decoded)
            }
            Some(uri) => {
                let file = crate::input::resolve_reference(path, uri, true, options.references)
                    .map_err(|m| bad(format!("buffer {i}: {m}")))?;
                external = external.saturating_add(buffer.byte_length);
                let budget = options.max_file_bytes();
                if external > budget {
                    return Err(bad(format!("its buffers declare {external} bytes, over the file budget of {budget} (raise it with --max-file-size)")));
                }
                std::borrow::Cow::Owned(crate::input::read_prefix(&file, buffer.byte_length, budget)?)
            }
        };
        if (data.len() as u64) < buffer.byte_length {
            return Err(bad(format!(
                "buffer {i} holds {} bytes, not the {} it declares",
                data.len(),
                buffer.byte_length
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// The file's meshes placed by its nodes, as one mesh, with each triangle's material.
fn parts_of(
    root: Root<'_>,
    buffers: Vec<std::borrow::Cow<'_, [u8]>>,
    path: &Path,
    options: &LoadOptions,
) -> Result<(Mesh, Option<Materials>)> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    let quantized = root.extensions_used.iter().any(|e| e == "KHR_mesh_quantization");
    let max_elements = options.max_triangles().saturating_mul(3).saturating_add(2);
    let file = File { root, buffers, quantized, max_elements };
    let root = &file.root;
    let scene = root
        .scene
        .map(|s| root.scenes.get(s).ok_or_else(|| bad(format!("the default scene {s} does not exist"))))
        .transpose()?;
    let scene = scene.or_else(|| root.scenes.first());
    // A file with meshes and no nodes at all shows each mesh once, untransformed.
    let loose: Vec<Node> = if root.nodes.is_empty() {
        (0..root.meshes.len()).map(|m| Node { mesh: Some(m), ..Node::default() }).collect()
    } else {
        Vec::new()
    };
    let nodes = if loose.is_empty() { &root.nodes } else { &loose };
    let roots: Vec<usize> = match scene {
        Some(s) if !loose.is_empty() && !s.nodes.is_empty() => {
            return Err(bad(format!("node {} does not exist", s.nodes[0])));
        }
        Some(s) if loose.is_empty() => s.nodes.clone(),
        _ => (0..nodes.len()).collect(),
    };
    let mut out = Mesh { name: super::name_from_path(path), ..Mesh::blank() };
    let (max_triangles, max_instances) = (options.max_triangles(), options.max_instances());
    let (mut skipped, mut visits, mut triangles) = (0usize, 0u64, 0u64);
    let mut cache: HashMap<(usize, usize), PrimitiveData> = HashMap::new();
    let uses = placements(nodes, &roots, max_instances);
    let mut remaining: HashMap<(usize, usize), u64> = HashMap::new();
    let mut per_triangle: Vec<u32> = Vec::new();
    let mut stack: Vec<(usize, Mat4, usize)> = roots.iter().map(|&n| (n, Mat4::IDENTITY, 0)).collect();
    while let Some((n, parent, depth)) = stack.pop() {
        let node = nodes.get(n).ok_or_else(|| bad(format!("node {n} does not exist")))?;
        // A node graph that reuses nodes (40 levels of 2 children is 2^40 visits) is bounded
        // by the instance budget, and a cycle by the depth.
        visits += 1;
        if visits > max_instances {
            return Err(bad(format!(
                "more than {max_instances} node instances, over the instance budget (raise it with --max-instances)"
            )));
        }
        if depth > 256 {
            return Err(bad("nodes nested over 256 deep (a cycle?)".into()));
        }
        let world = parent * node_matrix(node);
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        if let Some(m) = node.mesh {
            let mesh =
                root.meshes.get(m).ok_or_else(|| bad(format!("node {n} uses mesh {m}, which does not exist")))?;
            for (p, prim) in mesh.primitives.iter().enumerate() {
                if !(4..=6).contains(&prim.mode.unwrap_or(4)) {
                    skipped += 1;
                    continue;
                }
                triangles = triangles.saturating_add(file.triangle_count(prim));
                if triangles > max_triangles {
                    return Err(bad(format!("over {max_triangles} triangles after instancing, over the triangle budget (raise it with --max-triangles)")));
                }
                // The last placement of a primitive takes its data from the cache, so that
                // a file placed once holds its mesh once (a count cut short by the budgets
                // only keeps data longer).
                let left = remaining.entry((m, p)).or_insert_with(|| uses.get(&m).copied().unwrap_or(1));
                *left = left.saturating_sub(1);
                let data = if *left == 0 {
                    match cache.remove(&(m, p)) {
                        Some(d) => d,
                        None => file.primitive(m, p).map_err(|e| bad(format!("glTF {e}")))?,
                    }
                } else {
                    match cache.entry((m, p)) {
                        std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                        std::collections::hash_map::Entry::Vacant(e) => {
                            e.insert(file.primitive(m, p).map_err(|e| bad(format!("glTF {e}")))?)
                        }
                    }
                    .clone()
                };
                let PrimitiveData { mut positions, normals, colors, uvs, triangles: tris } = data;
                positions.iter_mut().for_each(|p| *p = world.transform_point3(*p));
                let colors = colors.filter(|_| !options.ignore_file_materials);
                let uvs = uvs.filter(|_| !options.ignore_file_materials);
                let (positions, normals, tris, colors, uvs) = match normals {
                    Some(mut n) => {
                        n.iter_mut().for_each(|n| *n = normal_matrix * *n);
                        (positions, n, tris, colors, uvs)
                    }
                    None => {
                        let (p, n, t, sources) = super::normals::crease_normals_from(
                            &positions,
                            &tris,
                            options.crease_deg(),
                            options.weighting,
                            colors.is_some() || uvs.is_some(),
                        );
                        let follow = |c: Vec<Vec3>| sources.iter().map(|&v| c[v as usize]).collect();
                        let follow_uv = |c: Vec<glam::Vec2>| sources.iter().map(|&v| c[v as usize]).collect();
                        (p, n, t, colors.map(follow), uvs.map(follow_uv))
                    }
                };
                let base = u32::try_from(out.positions.len()).map_err(|_| bad("over 4 billion vertices".into()))?;
                // Colours for all vertices once any primitive has them: white (no tint) for
                // the others.
                match colors {
                    Some(c) => {
                        out.colors.resize(out.positions.len(), Vec3::ONE);
                        append(&mut out.colors, c);
                    }
                    None if !out.colors.is_empty() => {
                        out.colors.resize(out.positions.len() + positions.len(), Vec3::ONE)
                    }
                    None => {}
                }
                // Likewise texture coordinates: (0, 0) where a primitive has none (its part
                // has no texture to read them).
                match uvs {
                    Some(c) => {
                        out.uvs.resize(out.positions.len(), glam::Vec2::ZERO);
                        append(&mut out.uvs, c);
                    }
                    None if !out.uvs.is_empty() => {
                        out.uvs.resize(out.positions.len() + positions.len(), glam::Vec2::ZERO)
                    }
                    None => {}
                }
                append(&mut out.positions, positions);
                append(&mut out.normals, normals);
                if base == 0 {
                    append(&mut out.triangles, tris);
                } else {
                    out.triangles.extend(tris.iter().map(|t| t.map(|i| i + base)));
                }
                let material = match prim.material {
                    Some(i) if i < root.materials.len() => i as u32,
                    Some(i) => return Err(bad(format!("a primitive uses material {i}, which does not exist"))),
                    None => super::obj::NO_MATERIAL,
                };
                per_triangle.resize(out.triangles.len(), material);
            }
        }
        for &c in &node.children {
            stack.push((c, world, depth + 1));
        }
    }
    if out.triangles.is_empty() {
        if skipped > 0 {
            return Err(bad(format!("only points/lines ({skipped} primitives): nothing to shade")));
        }
        return Err(Error::EmptyMesh { what: path.display().to_string() });
    }
    if skipped > 0 {
        out.warnings
            .push(format!("{}: skipped {skipped} primitives of points or lines", crate::error::shown_path(path)));
    }
    out.validate().map_err(|e| bad(e.to_string()))?;
    let any = per_triangle.iter().any(|&m| m != super::obj::NO_MATERIAL);
    let materials = any.then(|| {
        let textures =
            if options.ignore_file_materials { Vec::new() } else { file.textures(path, options, &mut out.warnings) };
        let materials = root.materials.iter().map(|m| Some(phong_material(m))).collect();
        Materials { per_triangle, materials, textures }
    });
    Ok((out, materials))
}

/// `v` after the end of `to` (moved, when `to` is empty).
fn append<T>(to: &mut Vec<T>, v: Vec<T>) {
    if to.is_empty() {
        *to = v;
    } else {
        to.extend(v);
    }
}

/// How many times the node graph from `roots` places each mesh, up to `max_instances` node
/// visits (the walk of [`parts_of`], which reports what is wrong with the graph).
fn placements(nodes: &[Node], roots: &[usize], max_instances: u64) -> HashMap<usize, u64> {
    let mut uses = HashMap::new();
    let mut stack: Vec<(usize, usize)> = roots.iter().map(|&n| (n, 0)).collect();
    let mut visits = 0u64;
    while let Some((n, depth)) = stack.pop() {
        visits += 1;
        let Some(node) = nodes.get(n).filter(|_| visits <= max_instances && depth <= 256) else {
            break;
        };
        if let Some(m) = node.mesh {
            *uses.entry(m).or_insert(0) += 1;
        }
        stack.extend(node.children.iter().map(|&c| (c, depth + 1)));
    }
    uses
}

/// The buffer of `mesh` (positions, normals, u32 indices, little endian) and the glTF JSON
/// describing it, the buffer at `uri` (a `.glb`'s own chunk when `None`).
fn gltf_parts(mesh: &Mesh, uri: Option<&str>) -> (Vec<u8>, String) {
    let mut bin = Vec::new();
    for p in &mesh.positions {
        bin.extend(p.to_array().iter().flat_map(|c| c.to_le_bytes()));
    }
    for n in &mesh.normals {
        bin.extend(n.to_array().iter().flat_map(|c| c.to_le_bytes()));
    }
    for t in &mesh.triangles {
        bin.extend(t.iter().flat_map(|i| i.to_le_bytes()));
    }
    let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
    let (lo, hi) =
        mesh.positions.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(l, h), p| (l.min(*p), h.max(*p)));
    let uri = uri.map(|u| format!(",\"uri\":\"{u}\"")).unwrap_or_default();
    let json = format!(
        r#"{{"asset":{{"version":"2.0","generator":"phong"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1}},"indices":2}}]}}],
"buffers":[{{"byteLength":{len}{uri}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pv}}},{{"buffer":0,"byteOffset":{pv},"byteLength":{pv}}},{{"buffer":0,"byteOffset":{iv0},"byteLength":{iv}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{nv},"type":"VEC3","min":[{},{},{}],"max":[{},{},{}]}},
{{"bufferView":1,"componentType":5126,"count":{nv},"type":"VEC3"}},{{"bufferView":2,"componentType":5125,"count":{ni},"type":"SCALAR"}}]}}"#,
        lo.x,
        lo.y,
        lo.z,
        hi.x,
        hi.y,
        hi.z,
        len = bin.len(),
        pv = 12 * nv,
        iv0 = 24 * nv,
        iv = 12 * nt,
        ni = 3 * nt,
    );
    (bin, json)
}

/// Writes `mesh` as a `.gltf` with its buffer in a data URI: for round-trip tests and for
/// handing meshes to other tools.
pub(crate) fn write_gltf(mesh: &Mesh) -> String {
    let (bin, _) = gltf_parts(mesh, None);
    let data =
        format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bin));
    gltf_parts(mesh, Some(&data)).1
}

/// Writes `mesh` as a `.glb`.
pub(crate) fn write_glb(mesh: &Mesh) -> Vec<u8> {
    let (bin, json) = gltf_parts(mesh, None);
    glb(json.as_bytes(), &bin)
}

/// A `.glb` of glTF JSON and its binary buffer: the header, the JSON chunk (padded with
/// spaces) and the binary chunk (padded with zeros), each 4-byte aligned as the
/// specification wants.
#[must_use]
pub fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let (json_len, bin_len) = (json.len().next_multiple_of(4), bin.len().next_multiple_of(4));
    let total = 12 + 8 + json_len + 8 + bin_len;
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json_len as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.resize(20 + json_len, b' ');
    out.extend((bin_len as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out.resize(total, 0);
    out
}

#[cfg(test)]
mod tests {

    /// Base64 decoded in pieces gives what the decoder gives the whole: the same bytes, or
    /// the same error (bad characters, padding in the middle, cut lengths).
    #[test]
    fn base64_in_pieces_decodes_as_whole() {
        use base64::Engine;
        let engine = &base64::engine::general_purpose::STANDARD;
        let mut next = crate::xorshift(0x1234_5678_9abc_def1u64);
        let (mut decoded, mut refused) = (0, 0);
        for round in 0..3000 {
            let data: Vec<u8> = (0..next() % 200).map(|_| next() as u8).collect();
            let mut text = engine.encode(&data).into_bytes();
            match next() % 5 {
                0 if !text.is_empty() => {
                    let at = (next() as usize) % text.len();
                    text[at] = b"=-*A \n"[(next() % 6) as usize];
                }
                1 => text.truncate(text.len().saturating_sub((next() % 4) as usize)),
                _ => {}
            }
            let text = String::from_utf8(text).unwrap();
            let whole = engine.decode(&text).map_err(|e| e.to_string());
            for piece in [4, 8, 12, 64] {
                let pieces = decode_base64(&text, piece).map_err(|e| e.to_string());
                assert_eq!(pieces, whole, "round {round}, pieces of {piece}: {text:?}");
            }
            if whole.is_ok() {
                decoded += 1
            } else {
                refused += 1
            }
        }
        assert!(decoded > 500 && refused > 500, "{decoded} decoded, {refused} refused");
    }
    use super::*;
    use crate::mesh::builtin;

    #[test]
    fn materials_map_to_the_phong_model_by_the_documented_rule() {
        let m = builtin("sphere:8x4").unwrap();
        let text = write_gltf(&m)
            .replace(r#""scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}]"#, r#""scenes":[{"nodes":[0,1,2]}],"nodes":[{"mesh":0},{"mesh":1,"translation":[3,0,0]},{"mesh":0,"translation":[6,0,0]}]"#)
            .replace(
                r#""meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2}]}]"#,
                r#""meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2,"material":0}]},
                  {"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2,"material":1}]}],
                  "materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.2,0.1,1],"metallicFactor":0,"roughnessFactor":0.5}},
                  {"pbrMetallicRoughness":{"baseColorFactor":[1,0.8,0.3,1],"metallicFactor":1,"roughnessFactor":0.2},"emissiveFactor":[0.1,0,0]}]"#,
            );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.gltf");
        std::fs::write(&path, &text).unwrap();
        let model = crate::Mesh::load_model(&path, &LoadOptions::default()).unwrap();
        // Nodes 0 and 2 share material 0: two parts, the first twice the triangles.
        assert_eq!(
            model.parts.iter().map(|(p, _)| p.triangles.len()).collect::<Vec<_>>(),
            [2 * m.triangles.len(), m.triangles.len()]
        );
        let (a, b) = (model.parts[0].1.unwrap(), model.parts[1].1.unwrap());
        // Dielectric: Kd = base, Ks = 0.04, s = 2 / 0.5^4 - 2 = 30, Ka = Kd / 4.
        assert_eq!((a.kd, a.ks, a.shininess, a.ke), (Vec3::new(0.8, 0.2, 0.1), Vec3::splat(0.04), 30.0, Vec3::ZERO));
        assert_eq!(a.ka, a.kd * 0.25);
        // Metal: Kd = 0, Ks = base, s = 2 / 0.2^4 - 2 = 1248, clamped to 1000; Ke emissive.
        assert_eq!(
            (b.kd, b.ks, b.shininess, b.ke),
            (Vec3::ZERO, Vec3::new(1.0, 0.8, 0.3), 1000.0, Vec3::new(0.1, 0.0, 0.0))
        );
        assert!(a.validate().is_ok() && b.validate().is_ok());
        // A primitive naming a material the file lacks is an error; without the file's
        // materials, one part.
        let broken = text.replace(r#""indices":2,"material":1"#, r#""indices":2,"material":7"#);
        std::fs::write(&path, broken).unwrap();
        let e = crate::Mesh::load_model(&path, &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("material 7, which does not exist"), "{e}");
        std::fs::write(&path, &text).unwrap();
        let off = LoadOptions { ignore_file_materials: true, ..LoadOptions::default() };
        assert_eq!(crate::Mesh::load_model(&path, &off).unwrap().parts.len(), 1);
        // Specular-glossiness: its colours, and 1 - glossiness as the roughness.
        let sg = MaterialJson {
            extensions: MaterialExtensions {
                specular_glossiness: Some(SpecularGlossiness {
                    diffuse_factor: Some([0.5, 0.5, 0.2, 1.0]),
                    diffuse_texture: None,
                    specular_factor: Some([0.3, 0.3, 0.3]),
                    glossiness_factor: Some(0.5),
                }),
                ..MaterialExtensions::default()
            },
            ..MaterialJson::default()
        };
        let p = phong_material(&sg);
        assert_eq!((p.kd, p.ks, p.shininess), (Vec3::new(0.5, 0.5, 0.2), Vec3::splat(0.3), 30.0));
    }

    #[test]
    fn a_written_gltf_reads_back_bit_exact() {
        let m = builtin("teapot:3").unwrap();
        let text = write_gltf(&m);
        assert!(super::super::is_gltf(text.as_bytes()));
        let back = parse_gltf(text.as_bytes().into(), Path::new("t.gltf"), &LoadOptions::default()).unwrap();
        assert_eq!((back.positions, back.normals, back.triangles), (m.positions, m.normals, m.triangles));
    }

    #[test]
    fn a_written_glb_reads_back_bit_exact() {
        let m = builtin("cube").unwrap();
        let glb = write_glb(&m);
        assert!(glb.starts_with(b"glTF") && glb.len() % 4 == 0);
        let back = parse_gltf(glb.as_slice().into(), Path::new("c.glb"), &LoadOptions::default()).unwrap();
        assert_eq!((back.positions, back.normals, back.triangles), (m.positions, m.normals, m.triangles));
    }

    #[test]
    fn node_transforms_place_the_meshes() {
        // The same triangle under two nodes: one as is, one moved 5 along X and scaled by 2.
        let m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            ..Mesh::blank()
        };
        let text = write_gltf(&m).replace(
            r#""scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}]"#,
            r#""scenes":[{"nodes":[0, 1]}],"nodes":[{"mesh":0},{"mesh":0,"translation":[5,0,0],"scale":[2,2,2]}]"#,
        );
        let back = parse_gltf(text.as_bytes().into(), Path::new("n.gltf"), &LoadOptions::default()).unwrap();
        assert_eq!(back.triangles.len(), 2);
        assert!(back.positions.contains(&Vec3::new(7.0, 0.0, 0.0)), "{:?}", back.positions);
        assert!(back.positions.contains(&Vec3::new(5.0, 2.0, 0.0)));
    }

    #[test]
    fn broken_files_are_errors() {
        let m = builtin("cube").unwrap();
        let text = write_gltf(&m);
        let short = text.replacen(&format!("\"byteLength\":{},", 24 * 24 + 12 * 12), "\"byteLength\":999999,", 1);
        assert_ne!(short, text, "the test edits the buffer's length");
        let e =
            parse_gltf(short.as_bytes().into(), Path::new("s.gltf"), &LoadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("s.gltf"), "{e}");
        for junk in [&b"glTF\x02\x00\x00\x00\xff\xff\xff\xff"[..], b"{\"asset\": 3}", b"glTF"] {
            assert!(parse_gltf(junk.into(), Path::new("j.glb"), &LoadOptions::default()).is_err());
        }
    }
}
