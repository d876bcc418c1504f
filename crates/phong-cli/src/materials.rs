//! `phong materials`: the material library as a table, or as a sheet of spheres.

use crate::args::{self, MaterialsArgs};
use crate::output::{print_out, secs, set_threads, write_image};
use crate::sheet;
use anyhow::Result;
use std::time::Instant;

/// `phong materials`.
pub fn run(m: &MaterialsArgs) -> Result<()> {
    match &m.sheet {
        None => print_out(&args::materials_table(m.lecture)),
        Some(path) => {
            set_threads(m.threads)?;
            let start = Instant::now();
            let image = sheet::materials_sheet(m.lecture, m.lang, m.cell, m.aa, m.dark)?;
            write_image(&image, path)?;
            eprintln!("phong: wrote {} ({}x{}) in {:.2} s", path.display(), image.width, image.height, secs(start));
            Ok(())
        }
    }
}
