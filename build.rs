//! Embeds the arms of `robots/`: every `robots/NAME.toml` becomes the built-in robot `NAME`
//! (`--robot NAME`), so adding an arm is adding its data file.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut arms: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("robots/ holds the built-in arms")
        .filter_map(|entry| {
            let path = entry.expect("robots/ is readable").path();
            let name = path.file_stem()?.to_str()?.to_owned();
            (path.extension()? == "toml").then(|| (name, path.display().to_string()))
        })
        .collect();
    arms.sort();
    let mut out = String::from("/// The built-in arms: (name, TOML text), by name.\npub(crate) const BUILTIN: &[(&str, &str)] = &[\n");
    for (name, path) in &arms {
        println!("cargo:rerun-if-changed={path}");
        writeln!(out, "    ({name:?}, include_str!({path:?})),").unwrap();
    }
    out.push_str("];\n");
    let target = Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("robots.rs");
    std::fs::write(target, out).expect("OUT_DIR is writable");
}
