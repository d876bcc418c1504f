//! Fuzzes the Off reader: any bytes must give a mesh or an error, never a panic, a hang or
//! an allocation the input cannot justify. `cargo fuzz run off`
#![no_main]

use libfuzzer_sys::fuzz_target;
use phong::mesh::{Format, LoadOptions};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions { max_triangles: Some(1 << 20), ..LoadOptions::default() };
    if let Ok(mesh) = phong::Mesh::from_bytes_as(Format::Off, data, Path::new("fuzz.off"), &options) {
        mesh.validate().expect("a loaded mesh is drawable");
    }
});
