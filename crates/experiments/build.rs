//! Embeds the shipped profiles: every `configs/*.toml` of the workspace becomes an entry of
//! `SHIPPED` (`config/profiles.rs`), `paper` and `quick` first, then the others by name, so that a
//! new profile is one file in `configs/`; every `configs/planar/*.toml`, a planar study, an entry
//! of `PLANAR`.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let configs = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it")).join("configs");
    embed(&configs, "profiles.rs");
    embed(&configs.join("planar"), "planar_profiles.rs");
}

/// Writes `OUT_DIR/target`: the list of `(name, text)` of the `.toml` files of `dir`.
fn embed(dir: &std::path::Path, target: &str) {
    println!("cargo::rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            (path.extension()? == "toml").then(|| path.file_stem()?.to_str().map(str::to_string))?
        })
        .collect();
    let rank = |n: &str| match n {
        "paper" => 0,
        "quick" => 1,
        _ => 2,
    };
    names.sort_by(|a, b| rank(a).cmp(&rank(b)).then_with(|| a.cmp(b)));
    let mut out = String::from("&[\n");
    for name in &names {
        let path = dir.join(format!("{name}.toml"));
        println!("cargo::rerun-if-changed={}", path.display());
        let _ = writeln!(out, "    ({name:?}, include_str!({:?})),", path.display().to_string());
    }
    out.push(']');
    let target = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join(target);
    std::fs::write(&target, out).unwrap_or_else(|e| panic!("{}: {e}", target.display()));
}
