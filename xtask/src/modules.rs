//! The module graph of every crate of the workspace, read from its sources: an edge `a → b`
//! when a file of top-level module `a` names `crate::b` (or, inside a module folder, when a file
//! names a sibling through `super::`). Comments are skipped, so intra-doc links do not count.
//!
//! Two rules are checked: no crate's graph (nor any folder's graph of sibling files) has a
//! circle; and where a crate root documents its layers as a table (`//! | N | [`room`], … |`,
//! as `experiments` does), every edge goes strictly down the layers.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Edges between the modules of one scope (a crate's top level, or one module folder).
pub type Graph = BTreeMap<String, BTreeSet<String>>;

/// The graphs of one crate: its top level, and each module folder's siblings.
#[derive(Debug, Default)]
pub struct CrateGraphs {
    /// The crate's name (its folder).
    pub name: String,
    /// Top-level modules and the ones they use.
    pub top: Graph,
    /// For each module folder, its files and the siblings they use.
    pub folders: BTreeMap<String, Graph>,
    /// The documented layer of each top-level module, when the root has a layer table.
    pub layers: BTreeMap<String, u32>,
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The identifiers following each `prefix` in the code of `text` (comments skipped).
fn names_after(text: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if !name.is_empty() {
                out.insert(name);
            }
        }
    }
    out
}

/// `{a, b}` groups after `use crate::{` expand too: `crate::{a, b::c}` names `a` and `b`.
fn grouped_after(text: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let code: String = text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
    let mut rest = code.as_str();
    while let Some(i) = rest.find(&format!("{prefix}{{")) {
        rest = &rest[i + prefix.len() + 1..];
        let end = rest.find('}').unwrap_or(rest.len());
        for part in rest[..end].split(',') {
            let name: String = part.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if !name.is_empty() && name != "self" {
                out.insert(name);
            }
        }
    }
    out
}

/// The layer table of a crate root: `//! | N | [`a`], [`b`] | …` rows.
fn layer_table(root: &str) -> BTreeMap<String, u32> {
    let mut out = BTreeMap::new();
    for line in root.lines() {
        let Some(row) = line.strip_prefix("//! | ") else { continue };
        let mut cells = row.split(" | ");
        let (Some(layer), Some(rooms)) = (cells.next(), cells.next()) else { continue };
        let Ok(layer) = layer.trim().parse::<u32>() else { continue };
        for room in rooms.split(',') {
            let name = room.trim().trim_start_matches("[`").trim_end_matches("`]");
            if !name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_') {
                out.insert(name.to_string(), layer);
            }
        }
    }
    out
}

/// The module graphs of the crate whose sources are in `src`.
pub fn crate_graphs(name: &str, src: &Path) -> CrateGraphs {
    let mut files = vec![];
    rust_files(src, &mut files);
    let mut g = CrateGraphs { name: name.to_string(), ..CrateGraphs::default() };
    for f in files {
        let rel = f.strip_prefix(src).expect("below src");
        let parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string()).collect();
        let text = std::fs::read_to_string(&f).unwrap_or_default();
        if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main") {
            if parts[0] == "lib" {
                g.layers = layer_table(&text);
            }
            continue;
        }
        if parts.first().is_some_and(|p| p == "bin") {
            continue;
        }
        let top = parts[0].clone();
        let used = names_after(&text, "crate::").into_iter().chain(grouped_after(&text, "crate::"));
        let entry = g.top.entry(top.clone()).or_default();
        entry.extend(used.filter(|u| *u != top));
        // Inside a folder: a file's uses of its siblings through `super::`.
        if parts.len() >= 2 && parts[parts.len() - 1] != "mod" {
            let folder = parts[..parts.len() - 1].join("/");
            let me = parts[parts.len() - 1].clone();
            let siblings = names_after(&text, "super::").into_iter().chain(grouped_after(&text, "super::"));
            let entry = g.folders.entry(folder).or_default().entry(me.clone()).or_default();
            entry.extend(siblings.filter(|s| *s != me));
        }
    }
    // Keep only edges to modules of the scope (not to items re-exported by the parent).
    let tops: BTreeSet<String> = g.top.keys().cloned().collect();
    for targets in g.top.values_mut() {
        targets.retain(|t| tops.contains(t));
    }
    for graph in g.folders.values_mut() {
        let files: BTreeSet<String> = graph.keys().cloned().collect();
        for targets in graph.values_mut() {
            targets.retain(|t| files.contains(t));
        }
    }
    g
}

/// A circle of `graph`, if it has one (as the list of its modules).
pub fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    fn visit(n: &str, g: &Graph, state: &mut BTreeMap<String, u8>, stack: &mut Vec<String>) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in g.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == m).expect("on the stack");
                    let mut c = stack[i..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0
            && let Some(c) = visit(n, graph, &mut state, &mut vec![])
        {
            return Some(c);
        }
    }
    None
}

/// Every violation of the two rules in the workspace rooted at `root` (empty: all is well).
pub fn violations(root: &Path) -> Vec<String> {
    let mut out = vec![];
    for g in workspace(root) {
        if let Some(c) = find_cycle(&g.top) {
            out.push(format!("{}: circle {}", g.name, c.join(" → ")));
        }
        for (folder, graph) in &g.folders {
            if let Some(c) = find_cycle(graph) {
                out.push(format!("{}/{folder}: circle {}", g.name, c.join(" → ")));
            }
        }
        if !g.layers.is_empty() {
            for (from, targets) in &g.top {
                let Some(&lf) = g.layers.get(from) else {
                    out.push(format!("{}: module `{from}` is missing from the layer table of lib.rs", g.name));
                    continue;
                };
                for to in targets {
                    if g.layers.get(to).is_none_or(|&lt| lt >= lf) {
                        out.push(format!(
                            "{}: `{from}` (layer {lf}) uses `{to}` (layer {:?}): imports must go down the layers",
                            g.name,
                            g.layers.get(to)
                        ));
                    }
                }
            }
        }
    }
    out
}

/// The graphs of every crate under `root/crates` and of `root/xtask`.
pub fn workspace(root: &Path) -> Vec<CrateGraphs> {
    let mut dirs: Vec<PathBuf> =
        std::fs::read_dir(root.join("crates")).into_iter().flatten().flatten().map(|e| e.path()).collect();
    dirs.sort();
    dirs.push(root.join("xtask"));
    dirs.iter()
        .filter(|d| d.join("src").is_dir())
        .map(|d| crate_graphs(&d.file_name().unwrap_or_default().to_string_lossy(), &d.join("src")))
        .collect()
}

/// The graphs as text: one line per module and the modules it uses.
pub fn render(graphs: &[CrateGraphs]) -> String {
    let mut s = String::new();
    for g in graphs {
        s.push_str(&format!("{}\n", g.name));
        for (m, to) in &g.top {
            let layer = g.layers.get(m).map_or(String::new(), |l| format!(" [layer {l}]"));
            s.push_str(&format!("  {m}{layer} → {}\n", to.iter().cloned().collect::<Vec<_>>().join(", ")));
        }
        for (folder, graph) in &g.folders {
            for (f, to) in graph.iter().filter(|(_, to)| !to.is_empty()) {
                s.push_str(&format!("    {folder}/{f} → {}\n", to.iter().cloned().collect::<Vec<_>>().join(", ")));
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(edges: &[(&str, &str)]) -> Graph {
        let mut g = Graph::new();
        for (a, b) in edges {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    }

    /// A circle is found and named; a layered graph has none.
    #[test]
    fn cycles_are_found() {
        assert_eq!(find_cycle(&graph(&[("a", "b"), ("b", "c")])), None);
        let c = find_cycle(&graph(&[("a", "b"), ("b", "c"), ("c", "a")])).unwrap();
        assert_eq!(c.first(), c.last());
        assert_eq!(c.len(), 4);
    }

    /// `crate::x` in code counts, in a comment not; `use crate::{a, b::c}` names both.
    #[test]
    fn references_are_read_from_code_only() {
        let text = "use crate::{alpha, beta::x};\n// crate::gamma\nlet v = crate::delta::f(); // crate::eps\n";
        let mut names = names_after(text, "crate::");
        names.extend(grouped_after(text, "crate::"));
        assert_eq!(names.into_iter().collect::<Vec<_>>(), ["alpha", "beta", "delta"]);
    }

    /// The module graph of every crate of this workspace has no circle, and `experiments`'
    /// imports go down the layers its lib.rs documents.
    #[test]
    fn module_layers() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace");
        let graphs = workspace(root);
        assert!(
            graphs.iter().any(|g| g.name == "experiments" && !g.layers.is_empty()),
            "experiments documents its layers"
        );
        let v = violations(root);
        assert!(v.is_empty(), "{}", v.join("\n"));
    }
}
