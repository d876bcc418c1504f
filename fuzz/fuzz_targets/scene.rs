//! Fuzzes the TOML scene reader (built-in shapes only, small images): any text must give a
//! scene or an error, never a panic. `cargo fuzz run scene`
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("phong-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("scene.toml");
    if std::fs::write(&path, data).is_ok() {
        let _ = phong::Scene::load_toml(&path);
    }
});
