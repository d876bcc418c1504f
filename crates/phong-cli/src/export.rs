//! `phong export`: a mesh written as OBJ, STL, PLY, glTF or GLB, chosen by the extension.

use crate::args::ExportArgs;
use anyhow::{Context, Result};

/// `phong export`.
pub fn run(e: &ExportArgs) -> Result<()> {
    let mesh = phong::Mesh::load_with(&e.input, &e.limits.load_options())?;
    let ext = e.output.extension().and_then(|x| x.to_str()).unwrap_or("obj").to_ascii_lowercase();
    let write = |out: &mut dyn std::io::Write| -> std::io::Result<()> {
        match ext.as_str() {
            "stl" => mesh.write_stl(out),
            "ply" => mesh.write_ply(out),
            "gltf" => out.write_all(mesh.to_gltf().as_bytes()),
            "glb" => out.write_all(&mesh.to_glb()),
            _ => mesh.write_obj(out),
        }
    };
    if !["obj", "stl", "ply", "gltf", "glb"].contains(&ext.as_str()) && e.output.as_os_str() != "-" {
        anyhow::bail!("{}: cannot write .{ext}; use .obj, .stl, .ply, .gltf or .glb", e.output.display());
    }
    if e.output.as_os_str() == "-" {
        write(&mut std::io::BufWriter::new(std::io::stdout().lock())).context("writing to standard output")?;
    } else {
        phong::write_atomically(&e.output, write)?;
    }
    Ok(())
}
