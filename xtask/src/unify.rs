//! Feature unification between the tests' build and the Python package's build.
//!
//! `cargo test --workspace` resolves one feature set per dependency over every member and its
//! dev-dependencies; `maturin develop` builds `microbot-py` alone. A dependency that the second
//! build sees with fewer features gets a different hash and is compiled again, and with it every
//! crate above it (burn, so nearly all of them). `microbot-py`'s manifest therefore names the
//! features the workspace adds; this check says when that list has gone stale.
//!
//! Both sides are read with `cargo tree -f '{p}|{f}'`: the workspace with normal, build and dev
//! edges, the package with normal and build edges, as the two builds resolve them.

use std::collections::{BTreeMap, BTreeSet};

/// For each package (`name vX.Y.Z`), the union of the features `cargo tree` printed for it.
pub type Features = BTreeMap<String, BTreeSet<String>>;

/// Reads `cargo tree --prefix none -f '{p}|{f}'` output.
pub fn parse(text: &str) -> Features {
    let mut out = Features::new();
    for line in text.lines() {
        let line = line.trim().trim_end_matches(" (*)");
        let Some((package, features)) = line.split_once('|') else { continue };
        // `{p}` is "name vX.Y.Z" with " (path)" for local packages: keep name and version.
        let package: String = package.split_whitespace().take(2).collect::<Vec<_>>().join(" ");
        let entry = out.entry(package).or_default();
        entry.extend(features.split(',').map(str::trim).filter(|f| !f.is_empty()).map(String::from));
    }
    out
}

/// The packages of `alone` whose features differ from `workspace`'s, as
/// `(package, missing in alone, extra in alone)`.
pub fn mismatches(workspace: &Features, alone: &Features) -> Vec<(String, Vec<String>, Vec<String>)> {
    let mut out = Vec::new();
    for (package, features) in alone {
        let Some(theirs) = workspace.get(package) else { continue };
        let missing: Vec<String> = theirs.difference(features).cloned().collect();
        let extra: Vec<String> = features.difference(theirs).cloned().collect();
        if !missing.is_empty() || !extra.is_empty() {
            out.push((package.clone(), missing, extra));
        }
    }
    out
}

fn tree(args: &[&str]) -> Result<Features, String> {
    let output = crate::cargo()
        .args(["tree", "--prefix", "none", "-f", "{p}|{f}"])
        .args(args)
        .output()
        .map_err(|e| format!("cannot run cargo tree: {e}"))?;
    if !output.status.success() {
        return Err(format!("cargo tree failed: {}", String::from_utf8_lossy(&output.stderr).trim()));
    }
    Ok(parse(&String::from_utf8_lossy(&output.stdout)))
}

/// Compares the two builds; each line of the result is one package to fix.
pub fn run(package: &str) -> Result<Vec<String>, String> {
    let workspace = tree(&["--workspace", "-e", "normal,build,dev"])?;
    let alone = tree(&["-p", package, "-e", "normal,build"])?;
    Ok(mismatches(&workspace, &alone)
        .into_iter()
        .map(|(p, missing, extra)| {
            let mut line = format!("{p}: `cargo test --workspace` enables");
            line += &if missing.is_empty() { " nothing more".into() } else { format!(" {missing:?}") };
            if !extra.is_empty() {
                line += &format!(", `-p {package}` alone adds {extra:?}");
            }
            line + &format!(" (name the features in crates/{package}/Cargo.toml)")
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const WORKSPACE: &str = "\
regex v1.13.2|perf,std,unicode
log v0.4.35|std
experiments v0.1.0 (crates/experiments)|
regex v1.13.2|perf,std,unicode (*)
";

    #[test]
    fn a_package_built_with_fewer_features_is_named_with_what_it_lacks() {
        let alone = parse("regex v1.13.2|perf,unicode\nlog v0.4.35|std\n");
        let found = mismatches(&parse(WORKSPACE), &alone);
        assert_eq!(found, vec![("regex v1.13.2".to_string(), vec!["std".to_string()], vec![])]);
    }

    #[test]
    fn identical_features_and_packages_only_one_side_has_are_no_mismatch() {
        let alone = parse("regex v1.13.2|std,perf,unicode\npyo3 v0.30.1|abi3\n");
        assert!(mismatches(&parse(WORKSPACE), &alone).is_empty());
    }

    #[test]
    fn local_packages_are_keyed_by_name_and_version_without_their_path() {
        let parsed = parse(WORKSPACE);
        assert!(parsed.contains_key("experiments v0.1.0"));
        assert_eq!(parsed["regex v1.13.2"].len(), 3);
    }
}
