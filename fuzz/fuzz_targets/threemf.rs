//! Fuzzes the 3MF reader (a ZIP of XML; scripts/fuzz-all.sh seeds it with a package): any
//! bytes must give a mesh or an error, never a panic, a hang or an allocation the input
//! cannot justify. `cargo fuzz run threemf`
#![no_main]

use libfuzzer_sys::fuzz_target;
use phong::mesh::{Format, LoadOptions};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let options = LoadOptions { max_triangles: Some(1 << 20), ..LoadOptions::default() };
    if let Ok(mesh) = phong::Mesh::from_bytes_as(Format::ThreeMf, data, Path::new("fuzz.3mf"), &options) {
        mesh.validate().expect("a loaded mesh is drawable");
    }
});
