//! `phong materials`: the material library as a table, or as a sheet of spheres.

use crate::args::MaterialsArgs;
use crate::output::{print_out, secs, set_threads, write_image};
use crate::sheet;
use anyhow::Result;
use glam::Vec3;
use std::time::Instant;

/// `phong materials`.
pub fn run(m: &MaterialsArgs) -> Result<()> {
    match &m.sheet {
        None => print_out(&materials_table(m.lecture)),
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

/// The material library as an aligned table.
pub fn materials_table(lecture_only: bool) -> String {
    let v = |c: Vec3| format!("{:.6},{:.6},{:.6}", c.x, c.y, c.z);
    let mut out = format!("{:<16} {:<18} {:<27} {:<27} {:<27} {}\n", "name", "aliases", "Ka", "Kd", "Ks", "shininess");
    for row in phong::material::LIBRARY.iter().filter(|r| r.in_lecture || !lecture_only) {
        let m = row.material;
        out += &format!(
            "{:<16} {:<18} {:<27} {:<27} {:<27} {}\n",
            row.name,
            row.aliases.join(","),
            v(m.ka),
            v(m.kd),
            v(m.ks),
            m.shininess
        );
    }
    out
}
