//! Shipped profiles and `extends`: a configuration that says only what differs.
//!
//! A configuration may start with `extends = "paper"` (or a list, `extends = ["paper", "x"]`)
//! and then give only the keys it changes. Resolution is a fold of TOML tables, bases first:
//!
//! * a table is laid over the base's table key by key, recursively (`[ppo]\ngamma = 0.9` keeps
//!   every other PPO setting of the base);
//! * any other value replaces the base's whole: a number, a string, and an array, including an
//!   array of tables (`[[media]]`, `[[evaluation.tests]]` list every medium or test again);
//! * a table whose `kind` changes is replaced whole: it is another alternative of a tagged choice
//!   (`[study]`, `[detection.partial_model]`), and the base's other keys belong to the old one;
//! * bases resolve first, so a base may extend another; a name met twice on one chain is a
//!   cycle and refused.
//!
//! A name is a shipped profile ([`SHIPPED`], the files of `configs/` embedded in the program), or
//! — for a configuration read with [`ExperimentConfig::from_file`] — a path ending in `.toml`,
//! relative to the file that names it. The resolved configuration has no `extends`: a run
//! folder's `config.toml` holds every key ([`ExperimentConfig::to_toml`]), so a result reproduces
//! from it alone.

use std::path::{Path, PathBuf};

use super::ExperimentConfig;
use crate::ExperimentError;
use crate::text::abbreviated;

/// The profiles shipped in `configs/`, by name: `microbot reproduce --profile NAME`. Generated
/// by the build script from the files of `configs/` (`paper` and `quick` first, then the others
/// by name): a new profile is one file there.
pub const SHIPPED: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/profiles.rs"));

/// The planar studies shipped in `configs/planar/`, by name (`microbot reproduce --profile NAME`
/// runs them; they are [`crate::planar::PlanarStudyConfig`]s, not experiments on the line).
pub const PLANAR: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/planar_profiles.rs"));

/// Every shipped profile's name and text: the experiments of [`SHIPPED`], then the planar
/// studies of [`PLANAR`] (what `--profile` takes).
///
/// ```
/// use experiments::config::profiles::all;
/// assert!(all().any(|(n, _)| n == "paper") && all().any(|(n, _)| n == "study-planar"));
/// ```
pub fn all() -> impl Iterator<Item = (&'static str, &'static str)> {
    SHIPPED.iter().chain(PLANAR).copied()
}

/// The text of the shipped planar study `name`.
///
/// ```
/// use experiments::config::profiles::planar;
/// assert!(planar("study-planar").unwrap().contains("[planar]"));
/// assert!(planar("paper").is_none());
/// ```
pub fn planar(name: &str) -> Option<&'static str> {
    PLANAR.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

/// The title of a shipped profile: the first sentence of its leading comment.
///
/// ```
/// use experiments::config::profiles::title;
/// assert_eq!(title("quick").unwrap(), "SMOKE RUN: a quick check of the whole pipeline (1 seed, 3000 episodes), not the paper's scale.");
/// assert_eq!(title("paper").unwrap(), "The paper's experiment (Zou et al. 2023), every knob written out.");
/// assert_eq!(title("no-such-profile"), None);
/// ```
pub fn title(name: &str) -> Option<String> {
    let comment: Vec<&str> =
        shipped(name).or_else(|| planar(name))?.lines().map_while(|l| l.strip_prefix('#')).map(str::trim).collect();
    let text = comment.join(" ");
    // The first full stop that ends a sentence ("et al." does not).
    let end = text.match_indices(". ").map(|(i, _)| i).find(|&i| !text[..i].ends_with(" al"));
    Some(end.map_or(text.clone(), |end| text[..=end].to_string()))
}

/// The shipped profile whose name is closest to `name` (fewest single-character edits; `None`
/// when even the closest differs in more than half of its characters).
///
/// ```
/// use experiments::config::profiles::closest;
/// assert_eq!(closest("study-nosie"), Some("study-noise"));
/// assert_eq!(closest("papr"), Some("paper"));
/// assert_eq!(closest("zzzzzzzzzzzzzzzzzzzzzzzzzzzz"), None);
/// ```
pub fn closest(name: &str) -> Option<&'static str> {
    let (best, distance) = all().map(|(n, _)| (n, edits(name, n))).min_by_key(|&(_, d)| d)?;
    (2 * distance <= best.chars().count().max(name.chars().count())).then_some(best)
}

/// Levenshtein distance of two strings, in characters.
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diagonal + usize::from(ca != cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The text of the shipped profile `name`, as written (its `extends` unresolved).
///
/// ```
/// use experiments::config::profiles::shipped;
/// assert!(shipped("paper").unwrap().contains("[training]"));
/// assert!(shipped("no-such-profile").is_none());
/// ```
pub fn shipped(name: &str) -> Option<&'static str> {
    SHIPPED.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

/// Where the names of `extends` are looked up.
#[derive(Debug, Clone)]
enum Origin {
    /// A shipped profile or an in-memory text: only shipped names.
    Shipped,
    /// A file: shipped names, and `.toml` paths relative to its folder.
    File(PathBuf),
}

/// `text` resolved: its bases laid under it, `extends` removed. `chain` holds the names being
/// resolved (for cycles and for messages).
fn resolve_table(text: &str, origin: &Origin, chain: &mut Vec<String>) -> Result<toml::Table, ExperimentError> {
    let mut table: toml::Table = toml::from_str(text)
        .map_err(|e| ExperimentError::Toml(e.message().to_string() + &super::span_hint(text, &e)))?;
    let Some(extends) = table.remove("extends") else { return Ok(table) };
    let names: Vec<String> = match extends {
        toml::Value::String(s) => vec![s],
        toml::Value::Array(items) => items
            .into_iter()
            .map(|v| match v {
                toml::Value::String(s) => Ok(s),
                other => Err(bad_extends(format!("a list of profile names, found {}", other.type_str()))),
            })
            .collect::<Result<_, _>>()?,
        other => Err(bad_extends(format!("a profile name or a list of them, found {}", other.type_str())))?,
    };
    let mut base = toml::Table::new();
    for name in names {
        let (text, origin, id) = load(&name, origin)?;
        if chain.contains(&id) {
            let mut cycle = chain.clone();
            cycle.push(id);
            return Err(ExperimentError::ExtendsCycle { chain: cycle });
        }
        chain.push(id);
        let resolved = resolve_table(&text, &origin, chain)?;
        chain.pop();
        lay_over(&mut base, resolved);
    }
    lay_over(&mut base, table);
    Ok(base)
}

fn bad_extends(reason: String) -> ExperimentError {
    ExperimentError::config("extends", reason)
}

/// The text, origin and identity (the profile's name, or the file's path) of the base `name`.
fn load(name: &str, origin: &Origin) -> Result<(String, Origin, String), ExperimentError> {
    if let Some(text) = shipped(name) {
        return Ok((text.to_string(), Origin::Shipped, name.to_string()));
    }
    match origin {
        Origin::File(file) if name.ends_with(".toml") => {
            let path = file.parent().unwrap_or(Path::new(".")).join(name);
            let text =
                std::fs::read_to_string(&path).map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
            let id = file_id(&path);
            Ok((text, Origin::File(path), id))
        }
        _ if planar(name).is_some() => Err(ExperimentError::config(
            "profile",
            format!(
                "`{name}` is a planar study, not an experiment on the line: `microbot reproduce --profile {name}` runs it"
            ),
        )),
        _ => {
            Err(ExperimentError::UnknownProfile { name: abbreviated(name), closest: closest(name).map(str::to_string) })
        }
    }
}

/// A file's identity on a chain: its canonical path (as given, when it has none).
fn file_id(path: &Path) -> String {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.into()).display().to_string()
}

/// Lays `top` over `base` (the rules of the module's documentation): the one merge rule of
/// configurations, for `extends` and for a section over its defaults.
pub(super) fn lay_over(base: &mut toml::Table, top: toml::Table) {
    for (key, value) in top {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(below)), toml::Value::Table(above)) if same_kind(below, &above) => {
                lay_over(below, above)
            }
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// Whether `above` keeps `below`'s alternative: it names no `kind`, or the same one.
fn same_kind(below: &toml::Table, above: &toml::Table) -> bool {
    above.get("kind").is_none_or(|k| below.get("kind") == Some(k))
}

impl ExperimentConfig {
    /// Parse TOML, resolving `extends` against the shipped profiles ([`profiles`](self)). Unknown
    /// keys are errors naming the key (and its line, for a text without `extends`).
    ///
    /// ```
    /// use experiments::config::ExperimentConfig;
    /// let paper = ExperimentConfig::profile("paper").unwrap();
    /// let cfg = ExperimentConfig::from_toml("extends = \"paper\"\n[run]\nseeds = 2\n").unwrap();
    /// assert_eq!(cfg.run.seeds, 2);
    /// assert_eq!(cfg.ppo, paper.ppo);
    /// let err = ExperimentConfig::from_toml("[training]\nepisodez = 3\n").unwrap_err();
    /// assert!(err.to_string().contains("episodez"));
    /// ```
    pub fn from_toml(text: &str) -> Result<Self, ExperimentError> {
        Self::resolve(text, &Origin::Shipped, &mut Vec::new())
    }

    /// Read a configuration file; `extends` may name shipped profiles or `.toml` files relative
    /// to it. Errors name the file.
    pub fn from_file(path: &Path) -> Result<Self, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|source| ExperimentError::Io { path: path.into(), source })?;
        Self::resolve(&text, &Origin::File(path.into()), &mut vec![file_id(path)])
    }

    /// The shipped profile `name`, resolved ([`SHIPPED`]).
    ///
    /// ```
    /// use experiments::config::ExperimentConfig;
    /// assert_eq!(ExperimentConfig::profile("quick").unwrap().run.label, "quick");
    /// assert!(ExperimentConfig::profile("qiuck").unwrap_err().to_string().contains("quick"));
    /// ```
    pub fn profile(name: &str) -> Result<Self, ExperimentError> {
        let (text, origin, id) = load(name, &Origin::Shipped)?;
        Self::resolve(&text, &origin, &mut vec![id])
    }

    fn resolve(text: &str, origin: &Origin, chain: &mut Vec<String>) -> Result<Self, ExperimentError> {
        // Without `extends`, parse the text itself: serde's errors then point at its lines.
        let extends = toml::from_str::<toml::Table>(text).map(|t| t.contains_key("extends")).unwrap_or(false);
        if !extends {
            return toml::from_str(text)
                .map_err(|e| ExperimentError::Toml(e.message().to_string() + &super::span_hint(text, &e)));
        }
        let table = resolve_table(text, origin, chain)?;
        toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| ExperimentError::Toml(e.message().into()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn a_table_is_laid_over_key_by_key_and_other_values_replace() {
        let mut base = table("a = 1\nlist = [1, 2]\n[t]\nx = 1\ny = 2\n");
        lay_over(&mut base, table("list = [3]\n[t]\ny = 5\n"));
        assert_eq!(base, table("a = 1\nlist = [3]\n[t]\nx = 1\ny = 5\n"));
    }

    #[test]
    fn a_table_whose_kind_changes_is_replaced_whole() {
        let mut base = table("[study]\nkind = \"noise\"\nkt = [0.0]\n");
        lay_over(&mut base, table("[study]\nkind = \"similar\"\nsteps = 3\n"));
        assert_eq!(base, table("[study]\nkind = \"similar\"\nsteps = 3\n"));
        let mut base = table("[study]\nkind = \"noise\"\nkt = [0.0]\n");
        lay_over(&mut base, table("[study]\nkind = \"noise\"\ntest = \"fig4b\"\n"));
        assert_eq!(base, table("[study]\nkind = \"noise\"\nkt = [0.0]\ntest = \"fig4b\"\n"));
    }

    #[test]
    fn every_shipped_profile_resolves_and_checks() {
        for (name, _) in SHIPPED {
            let cfg = ExperimentConfig::profile(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            cfg.check().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }

    #[test]
    fn the_default_configuration_is_the_papers() {
        assert_eq!(ExperimentConfig::default(), ExperimentConfig::profile("paper").unwrap());
    }

    #[test]
    fn an_unknown_base_is_refused_with_the_shipped_names() {
        let err = ExperimentConfig::from_toml("extends = \"papr\"\n").unwrap_err();
        assert!(
            matches!(&err, ExperimentError::UnknownProfile { name, closest } if name == "papr" && closest.as_deref() == Some("paper"))
        );
        let err = ExperimentConfig::from_toml("extends = 3\n").unwrap_err();
        assert!(matches!(&err, ExperimentError::Config { key, .. } if key == "extends"));
    }

    #[test]
    fn a_cycle_of_files_is_refused_and_names_its_chain() {
        let dir = std::env::temp_dir().join(format!("microbot-extends-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.toml"), "extends = \"b.toml\"\n").unwrap();
        std::fs::write(dir.join("b.toml"), "extends = [\"paper\", \"a.toml\"]\n").unwrap();
        let err = ExperimentConfig::from_file(&dir.join("b.toml")).unwrap_err();
        assert!(
            matches!(&err, ExperimentError::ExtendsCycle { chain } if chain.len() == 3 && chain[0] == chain[2]),
            "{err}"
        );
        std::fs::write(dir.join("a.toml"), "extends = \"paper\"\n[run]\nseeds = 7\n").unwrap();
        std::fs::write(dir.join("b.toml"), "extends = \"a.toml\"\n[run]\nlabel = \"b\"\n").unwrap();
        let cfg = ExperimentConfig::from_file(&dir.join("b.toml")).unwrap();
        assert_eq!((cfg.run.seeds, cfg.run.label.as_str()), (7, "b"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unknown_key_of_an_extending_text_is_named() {
        let err = ExperimentConfig::from_toml("extends = \"paper\"\n[training]\nepisodez = 3\n").unwrap_err();
        assert!(err.to_string().contains("episodez"), "{err}");
    }
}
