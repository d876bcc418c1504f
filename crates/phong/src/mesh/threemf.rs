//! 3MF, the format of today's 3D-printing tools (PrusaSlicer, Bambu Studio, Cura): a ZIP
//! of XML parts. Read with `zip` and `quick-xml`: every item of the build, each object with
//! its mesh or its components (also those in other parts of the package, the production
//! extension's `p:path`, as Bambu and Prusa write them), each placed by its transforms, in
//! millimetres whatever the file's unit. 3MF is Z-up and has no normals: vertices get
//! crease-angle normals, as STL's. Colours come from `basematerials` display colours and
//! the materials extension's colour groups, per triangle or per corner (vertex colours:
//! docs/model.md).
//!
//! A package is hostile input too: each part is inflated up to the file budget and all of
//! them together within it (a small ZIP can inflate to gigabytes), components nest at most
//! [`MAX_DEPTH`] deep and every instance counts against the instance budget.

use super::{LoadOptions, Mesh};
use crate::error::{Error, Result};
use glam::{Mat4, Vec3, Vec4};
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

/// Components nested deeper than this are refused (a cycle, or an attack).
const MAX_DEPTH: usize = 32;

/// A model part's objects, by id.
#[derive(Default)]
struct Part {
    /// Millimetres per unit of this part.
    unit: f32,
    objects: HashMap<String, Object>,
    /// Its property groups that give colours, by id: `basematerials` (each base's
    /// `displaycolor`) and the materials extension's `colorgroup`s.
    colors: HashMap<String, Vec<Vec3>>,
    /// The build's items (the root part's): object id, transform, part path.
    build: Vec<(String, Mat4, Option<String>)>,
}

#[derive(Default)]
struct Object {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// The object's default property: group id and index (`pid`, `pindex`).
    property: Option<(String, u32)>,
    /// Per triangle, when some triangle names properties: its group (an index into
    /// `groups`, or `NO_GROUP` for the object's default) and its corners' indices.
    properties: Vec<(u32, [Option<u32>; 3])>,
    groups: Vec<String>,
    /// (object id, transform, part path) of each component.
    components: Vec<(String, Mat4, Option<String>)>,
}

/// The package's parts, read on demand within the file budget.
struct Package<'a> {
    zip: zip::ZipArchive<std::io::Cursor<&'a [u8]>>,
    parts: HashMap<String, Part>,
    inflated: u64,
    budget: u64,
}

fn unit_mm(unit: &str) -> Option<f32> {
    Some(match unit {
        "micron" => 0.001,
        "millimeter" => 1.0,
        "centimeter" => 10.0,
        "inch" => 25.4,
        "foot" => 304.8,
        "meter" => 1000.0,
        _ => return None,
    })
}

/// A 3MF transform: 12 numbers, `m00 m01 m02 m10 ... m32`, rows of a 4x3 matrix that row
/// vectors multiply; as glam's column-vector matrix its columns are the triples in order.
fn transform(text: &str) -> std::result::Result<Mat4, String> {
    let v: Vec<f32> = text
        .split_ascii_whitespace()
        .map(str::parse)
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("the transform {} is not 12 numbers", crate::error::quoted(text)))?;
    if v.len() != 12 || !v.iter().all(|x| x.is_finite()) {
        return Err(format!("the transform {} is not 12 finite numbers", crate::error::quoted(text)));
    }
    let col = |i: usize, w: f32| Vec4::new(v[i], v[i + 1], v[i + 2], w);
    Ok(Mat4::from_cols(col(0, 0.0), col(3, 0.0), col(6, 0.0), col(9, 1.0)))
}

/// A triangle whose properties are the object's.
const NO_GROUP: u32 = u32::MAX;

/// A 3MF colour, `#RRGGBB` or `#RRGGBBAA` (sRGB values, taken as stored: docs/model.md,
/// "Vertex colours"); the alpha is dropped.
fn color(text: &str) -> std::result::Result<Vec3, String> {
    let hex = text.trim().strip_prefix('#').filter(|h| (h.len() == 6 || h.len() == 8) && h.is_ascii());
    let byte = |h: &str, i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    match hex.and_then(|h| Some([byte(h, 0)?, byte(h, 2)?, byte(h, 4)?])) {
        Some(rgb) => Ok(Vec3::from_array(rgb.map(|c| f32::from(c) / 255.0))),
        None => Err(format!("the colour {} is not #RRGGBB or #RRGGBBAA", crate::error::quoted(text))),
    }
}

fn attributes(e: &BytesStart<'_>) -> std::result::Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("a malformed attribute: {e}"))?;
        let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|e| format!("a malformed attribute value: {e}"))?
            .into_owned();
        out.insert(key, value);
    }
    Ok(out)
}

/// Parses one model part's XML.
fn parse_part(xml: &[u8]) -> std::result::Result<Part, String> {
    let mut reader = quick_xml::Reader::from_reader(xml);
    let mut part = Part { unit: 1.0, ..Part::default() };
    let mut current: Option<(String, Object)> = None;
    // The colour group being read: its id and colours.
    let mut group: Option<(String, Vec<Vec3>)> = None;
    let mut buf = Vec::new();
    loop {
        let event = reader
            .read_event_into(&mut buf)
            .map_err(|e| format!("malformed XML at byte {}: {e}", reader.buffer_position()))?;
        let empty = matches!(event, Event::Empty(_));
        match event {
            Event::Start(e) | Event::Empty(e) => {
                let name = e.local_name();
                let a = || attributes(&e);
                match name.as_ref() {
                    b"model" => {
                        if let Some(u) = a()?.get("unit") {
                            part.unit = unit_mm(u)
                                .ok_or_else(|| format!("the unit {} is not a 3MF unit", crate::error::quoted(u)))?;
                        }
                    }
                    b"object" => {
                        let mut at = a()?;
                        let id = at.remove("id").ok_or("an object with no id")?;
                        let pindex = at.get("pindex").and_then(|v| v.trim().parse::<u32>().ok()).unwrap_or(0);
                        let property = at.remove("pid").map(|pid| (pid, pindex));
                        current = Some((id, Object { property, ..Object::default() }));
                    }
                    b"basematerials" | b"colorgroup" => {
                        let id = a()?.remove("id").ok_or("a basematerials or colorgroup with no id")?;
                        group = Some((id, Vec::new()));
                        if empty {
                            let (id, colors) = group.take().expect("just set");
                            part.colors.insert(id, colors);
                        }
                    }
                    b"base" | b"color" => {
                        if let Some((_, colors)) = group.as_mut() {
                            let key = if name.as_ref() == b"base" { "displaycolor" } else { "color" };
                            // A base without a display colour shows grey, as slicers do.
                            colors.push(a()?.get(key).map(|c| color(c)).transpose()?.unwrap_or(Vec3::splat(0.5)));
                        }
                    }
                    b"vertex" => {
                        let Some((_, o)) = current.as_mut() else { return Err("a vertex outside an object".into()) };
                        let at = a()?;
                        let c =
                            |k: &str| at.get(k).and_then(|v| v.trim().parse::<f32>().ok()).filter(|x| x.is_finite());
                        match (c("x"), c("y"), c("z")) {
                            (Some(x), Some(y), Some(z)) => o.positions.push(Vec3::new(x, y, z)),
                            _ => return Err(format!("vertex {} has no finite x, y and z", o.positions.len())),
                        }
                    }
                    b"triangle" => {
                        let Some((_, o)) = current.as_mut() else { return Err("a triangle outside an object".into()) };
                        let at = a()?;
                        let i = |k: &str| at.get(k).and_then(|v| v.trim().parse::<u32>().ok());
                        match (i("v1"), i("v2"), i("v3")) {
                            (Some(a), Some(b), Some(c)) => o.triangles.push([a, b, c]),
                            _ => return Err(format!("triangle {} has no v1, v2 and v3", o.triangles.len())),
                        }
                        let p1 = i("p1");
                        let corners = [p1, i("p2").or(p1), i("p3").or(p1)];
                        if at.contains_key("pid") || p1.is_some() {
                            let g = match at.get("pid") {
                                Some(pid) => match o.groups.iter().position(|g| g == pid) {
                                    Some(k) => k as u32,
                                    None => {
                                        o.groups.push(pid.clone());
                                        (o.groups.len() - 1) as u32
                                    }
                                },
                                None => NO_GROUP,
                            };
                            o.properties.resize(o.triangles.len() - 1, (NO_GROUP, [None; 3]));
                            o.properties.push((g, corners));
                        }
                    }
                    b"component" | b"item" => {
                        let mut at = a()?;
                        let id = at.remove("objectid").ok_or("a component or item with no objectid")?;
                        let m = at.get("transform").map(|t| transform(t)).transpose()?.unwrap_or(Mat4::IDENTITY);
                        let path = at.remove("path");
                        if name.as_ref() == b"item" {
                            part.build.push((id, m, path));
                        } else {
                            let Some((_, o)) = current.as_mut() else {
                                return Err("a component outside an object".into());
                            };
                            o.components.push((id, m, path));
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) if e.local_name().as_ref() == b"object" => {
                if let Some((id, mut o)) = current.take() {
                    if !o.properties.is_empty() {
                        o.properties.resize(o.triangles.len(), (NO_GROUP, [None; 3]));
                    }
                    part.objects.insert(id, o);
                }
            }
            Event::End(e) if matches!(e.local_name().as_ref(), b"basematerials" | b"colorgroup") => {
                if let Some((id, colors)) = group.take() {
                    part.colors.insert(id, colors);
                }
            }
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    Ok(part)
}

impl Package<'_> {
    /// The bytes of the part named `name`, within what is left of the budget.
    fn read(&mut self, name: &str) -> std::result::Result<Vec<u8>, String> {
        let name = name.trim_start_matches('/');
        let file = self.zip.by_name(name).map_err(|e| format!("the part {}: {e}", crate::error::quoted(name)))?;
        let left = self.budget.saturating_sub(self.inflated);
        let mut bytes = Vec::new();
        file.take(left.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(|e| format!("the part {}: {e}", crate::error::quoted(name)))?;
        self.inflated += bytes.len() as u64;
        if bytes.len() as u64 > left {
            return Err(format!(
                "its parts inflate to over {} bytes, the file budget (raise it with --max-file-size)",
                self.budget
            ));
        }
        Ok(bytes)
    }

    /// The part at `name`, parsed once.
    fn part(&mut self, name: &str) -> std::result::Result<&Part, String> {
        if !self.parts.contains_key(name) {
            let xml = self.read(name)?;
            let part = parse_part(&xml).map_err(|m| format!("{}: {m}", name.trim_start_matches('/')))?;
            self.parts.insert(name.to_owned(), part);
        }
        Ok(&self.parts[name])
    }
}

/// The root model part's name, from the package's relationships.
fn root_part(package: &mut Package<'_>) -> String {
    let fallback = "3D/3dmodel.model".to_owned();
    let Ok(rels) = package.read("_rels/.rels") else { return fallback };
    let mut reader = quick_xml::Reader::from_reader(rels.as_slice());
    let mut buf = Vec::new();
    while let Ok(event) = reader.read_event_into(&mut buf) {
        match event {
            Event::Start(e) | Event::Empty(e) if e.local_name().as_ref() == b"Relationship" => {
                if let Ok(a) = attributes(&e) {
                    if a.get("Type").is_some_and(|t| t.ends_with("/3dmodel")) {
                        if let Some(target) = a.get("Target") {
                            return target.trim_start_matches('/').to_owned();
                        }
                    }
                }
            }
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    fallback
}

pub(crate) fn parse_3mf(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<Mesh> {
    let bad = |message: String| Error::Mesh { path: path.to_owned(), line: None, message };
    let zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| bad(format!("not a readable ZIP (3MF) file: {e}")))?;
    let mut package = Package { zip, parts: HashMap::new(), inflated: 0, budget: options.max_file_bytes() };
    let root = root_part(&mut package);
    let (build, root_unit) = {
        let part = package.part(&root).map_err(&bad)?;
        (part.build.clone(), part.unit)
    };
    if build.is_empty() {
        return Err(bad(format!("{root}: a build with no items: nothing to show")));
    }
    let (mut positions, mut triangles) = (Vec::new(), Vec::new());
    // Each triangle's corners' colours, once any object has colours (white before it).
    let mut corner_colors: Vec<[Vec3; 3]> = Vec::new();
    let (mut instances, max_instances, max_triangles) = (0u64, options.max_instances(), options.max_triangles());
    // Depth-first through the components: (part, object id, transform, depth).
    let mut stack: Vec<(String, String, Mat4, usize)> =
        build.into_iter().rev().map(|(id, m, p)| (p.unwrap_or_else(|| root.clone()), id, m, 0)).collect();
    while let Some((part_name, id, world, depth)) = stack.pop() {
        instances += 1;
        if instances > max_instances {
            return Err(bad(format!(
                "more than {max_instances} object instances, over the instance budget (raise it with --max-instances)"
            )));
        }
        if depth > MAX_DEPTH {
            return Err(bad(format!("components nested over {MAX_DEPTH} deep (a cycle?)")));
        }
        let part_name = part_name.trim_start_matches('/').to_owned();
        let part = package.part(&part_name).map_err(&bad)?;
        // Transforms are in their part's unit; `world` is in the root part's.
        let scale = Mat4::from_scale(Vec3::splat(part.unit / root_unit));
        let object = part
            .objects
            .get(&id)
            .ok_or_else(|| bad(format!("{part_name}: object {} does not exist", crate::error::quoted(&id))))?;
        if let Some(&[a, b, c]) =
            object.triangles.iter().find(|t| t.iter().any(|&i| i as usize >= object.positions.len()))
        {
            return Err(bad(format!(
                "{part_name}: object {}: triangle ({a}, {b}, {c}) past its {} vertices",
                crate::error::quoted(&id),
                object.positions.len()
            )));
        }
        if triangles.len() as u64 + object.triangles.len() as u64 > max_triangles {
            return Err(bad(format!("over {max_triangles} triangles after instancing, over the triangle budget (raise it with --max-triangles)")));
        }
        let base = positions.len() as u32;
        let to_mm = Mat4::from_scale(Vec3::splat(root_unit)) * world * scale;
        positions.extend(object.positions.iter().map(|&p| to_mm.transform_point3(p)));
        triangles.extend(object.triangles.iter().map(|t| t.map(|i| i + base)));
        if !options.ignore_file_materials {
            let colors = object_colors(part, object)
                .map_err(|e| bad(format!("{part_name}: object {}: {e}", crate::error::quoted(&id))))?;
            match colors {
                Some(c) => {
                    corner_colors.resize(triangles.len() - c.len(), [Vec3::ONE; 3]);
                    corner_colors.extend(c);
                }
                None if !corner_colors.is_empty() => corner_colors.resize(triangles.len(), [Vec3::ONE; 3]),
                None => {}
            }
        }
        for (child, m, p) in object.components.iter().rev() {
            // A component's path is its own part's, or else the part of the object holding it.
            stack.push((
                p.clone().unwrap_or_else(|| part_name.clone()),
                child.clone(),
                world * scale * *m * scale.inverse(),
                depth + 1,
            ));
        }
    }
    if corner_colors.is_empty() {
        return Mesh::from_soup(path, positions, triangles, options);
    }
    // A vertex per (position, colour); the vertices keep the file's, not welded by position.
    let (positions, colors, triangles) = super::split_by_corner_colors(&positions, &triangles, &corner_colors);
    Mesh::from_welded_colored(path, positions, colors, triangles, options)
}

/// The colours of `object`'s triangles' corners, from the property groups of its part, or
/// none if neither it nor its triangles name a colour group (a group that is not a colour
/// group, such as a texture's, gives none).
fn object_colors(part: &Part, object: &Object) -> std::result::Result<Option<Vec<[Vec3; 3]>>, String> {
    if object.property.is_none() && object.properties.is_empty() {
        return Ok(None);
    }
    let lookup = |pid: &str, i: u32| -> std::result::Result<Option<Vec3>, String> {
        let Some(colors) = part.colors.get(pid) else { return Ok(None) };
        colors.get(i as usize).copied().map(Some).ok_or_else(|| {
            format!("property {i} of group {} past its {} colours", crate::error::quoted(pid), colors.len())
        })
    };
    let default = object.property.as_ref();
    let mut any = false;
    let mut out = Vec::with_capacity(object.triangles.len());
    for t in 0..object.triangles.len() {
        let (g, corners) = object.properties.get(t).copied().unwrap_or((NO_GROUP, [None; 3]));
        let pid = match g {
            NO_GROUP => default.map(|(pid, _)| pid.as_str()),
            g => Some(object.groups[g as usize].as_str()),
        };
        let fallback = default.map_or(0, |&(_, i)| i);
        let mut c = [Vec3::ONE; 3];
        if let Some(pid) = pid {
            for (k, slot) in c.iter_mut().enumerate() {
                if let Some(color) = lookup(pid, corners[k].unwrap_or(fallback))? {
                    (*slot, any) = (color, true);
                }
            }
        }
        out.push(c);
    }
    Ok(any.then_some(out))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::io::Write;

    /// A 3MF package of `parts` (name, XML), with the relationship to `3D/3dmodel.model`.
    pub(crate) fn package(parts: &[(&str, String)]) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        let mut zip = zip::ZipWriter::new(&mut out);
        let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        zip.start_file("_rels/.rels", options).unwrap();
        zip.write_all(br#"<?xml version="1.0"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>"#).unwrap();
        for (name, xml) in parts {
            zip.start_file(*name, options).unwrap();
            zip.write_all(xml.as_bytes()).unwrap();
        }
        zip.finish().unwrap();
        out.into_inner()
    }

    /// A tetrahedron object with id `id`, in a part's resources.
    pub(crate) fn tetra(id: u32) -> String {
        format!(
            r#"<object id="{id}" type="model"><mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/><vertex x="0" y="0" z="1"/></vertices><triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/><triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/></triangles></mesh></object>"#
        )
    }

    fn model(unit: &str, resources: &str, build: &str) -> String {
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?><model unit="{unit}" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" xmlns:p="http://schemas.microsoft.com/3dmanufacturing/production/2015/06"><resources>{resources}</resources><build>{build}</build></model>"#
        )
    }

    fn read(bytes: &[u8]) -> Result<Mesh> {
        parse_3mf(bytes, Path::new("t.3mf"), &LoadOptions::default())
    }

    /// Items, components (here and in another part), transforms and units: each tetrahedron
    /// lands where its transforms put it, in millimetres.
    #[test]
    fn every_item_and_component_is_placed_in_millimetres() {
        let other = model("millimeter", &tetra(7), "");
        let resources = format!(
            r#"{}<object id="2" type="model"><components><component objectid="1" transform="1 0 0 0 1 0 0 0 1 10 0 0"/><component objectid="7" p:path="/3D/Objects/other.model"/></components></object>"#,
            tetra(1)
        );
        let root = model(
            "centimeter",
            &resources,
            r#"<item objectid="2" transform="1 0 0 0 1 0 0 0 1 0 0 5"/><item objectid="1"/>"#,
        );
        let m = read(&package(&[("3D/3dmodel.model", root), ("3D/Objects/other.model", other)])).unwrap();
        // Three tetrahedra of 4 triangles: the component of 1 cm moved 10 cm along x and the
        // item's 5 cm along z; the other part's (in mm) moved 5 cm; the plain item.
        assert_eq!(m.triangles.len(), 12);
        assert!(m.positions.contains(&Vec3::new(110.0, 0.0, 50.0)), "{:?}", m.positions);
        assert!(m.positions.contains(&Vec3::new(1.0, 0.0, 50.0)), "{:?}", m.positions);
        assert!(m.positions.contains(&Vec3::new(0.0, 0.0, 10.0)), "{:?}", m.positions);
    }

    #[test]
    fn broken_packages_are_errors() {
        let cycle = model(
            "millimeter",
            r#"<object id="1"><components><component objectid="1"/></components></object>"#,
            r#"<item objectid="1"/>"#,
        );
        let e = read(&package(&[("3D/3dmodel.model", cycle)])).unwrap_err().to_string();
        assert!(e.contains("nested over 32 deep"), "{e}");
        let bad_index = model("millimeter", &tetra(1).replace(r#"v3="3""#, r#"v3="9""#), r#"<item objectid="1"/>"#);
        let e = read(&package(&[("3D/3dmodel.model", bad_index)])).unwrap_err().to_string();
        assert!(e.contains("past its 4 vertices"), "{e}");
        let e = read(&package(&[("3D/3dmodel.model", model("parsec", &tetra(1), ""))])).unwrap_err().to_string();
        assert!(e.contains("not a 3MF unit"), "{e}");
        // A part that inflates past the file budget is cut off there.
        let big =
            model("millimeter", &format!("{}<!--{}-->", tetra(1), " ".repeat(1 << 20)), r#"<item objectid="1"/>"#);
        let tight = LoadOptions { max_file_bytes: Some(100_000), ..LoadOptions::default() };
        let e = parse_3mf(&package(&[("3D/3dmodel.model", big)]), Path::new("b.3mf"), &tight).unwrap_err().to_string();
        assert!(e.contains("--max-file-size"), "{e}");
    }

    /// Colours from `basematerials` (the object's default `pid`/`pindex`, and a triangle's
    /// own `pid` and `p1`) and from a `colorgroup` per corner (`p1 p2 p3`); a triangle with
    /// none is white. A property past its group is an error naming it.
    #[test]
    fn base_materials_and_colour_groups_colour_the_corners() {
        let resources = r##"<basematerials id="5"><base name="red" displaycolor="#FF0000"/><base name="blue" displaycolor="#0000FFFF"/></basematerials><m:colorgroup id="6" xmlns:m="http://schemas.microsoft.com/3dmanufacturing/material/2015/02"><m:color color="#00FF00"/><m:color color="#808080"/></m:colorgroup><object id="1" type="model" pid="5" pindex="1"><mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/><vertex x="0" y="0" z="1"/></vertices><triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3" pid="5" p1="0"/><triangle v1="0" v2="3" v3="2" pid="6" p1="0" p2="1" p3="0"/><triangle v1="1" v2="2" v3="3"/></triangles></mesh></object>"##;
        let bytes = package(&[("3D/3dmodel.model", model("millimeter", resources, r#"<item objectid="1"/>"#))]);
        let m = read(&bytes).unwrap();
        let color_at = |t: usize, k: usize| m.colors[m.triangles[t][k] as usize];
        let grey = Vec3::splat(128.0 / 255.0);
        // The object's default (blue), the red base, the colour group by corner, the default.
        assert_eq!([0, 1, 2].map(|k| color_at(0, k)), [Vec3::Z; 3]);
        assert_eq!([0, 1, 2].map(|k| color_at(1, k)), [Vec3::X; 3]);
        assert_eq!([0, 1, 2].map(|k| color_at(2, k)), [Vec3::Y, grey, Vec3::Y]);
        assert_eq!(m.colors.len(), m.positions.len());
        let past = resources.replace(r#"p1="0"/>"#, r#"p1="9"/>"#);
        let bytes = package(&[("3D/3dmodel.model", model("millimeter", &past, r#"<item objectid="1"/>"#))]);
        let e = read(&bytes).unwrap_err().to_string();
        assert!(e.contains("property 9") && e.contains("past its 2 colours"), "{e}");
        let bad = resources.replace("#FF0000", "#FF00");
        let bytes = package(&[("3D/3dmodel.model", model("millimeter", &bad, r#"<item objectid="1"/>"#))]);
        assert!(read(&bytes).unwrap_err().to_string().contains("not #RRGGBB"));
        let plain = package(&[("3D/3dmodel.model", model("millimeter", &tetra(1), r#"<item objectid="1"/>"#))]);
        assert!(read(&plain).unwrap().colors.is_empty());
    }
}
