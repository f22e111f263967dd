//! Numbers in the docs come from the runs that printed them, never retyped: a block of a
//! Markdown file
//!
//! ```text
//! <!-- excerpt: docs/results/paper/REPORT.md, table "| model |" -->
//! …
//! <!-- /excerpt -->
//! ```
//!
//! holds exactly the text its selector picks out of the named file (a path from the workspace
//! root), so a rerun's numbers reach the docs with `cargo xtask docs`, and
//! `cargo xtask docs --check` (a test of this crate, so part of `cargo test --workspace`) fails
//! while any block differs from its source. Selectors:
//!
//! * `line "PREFIX"` — the first line that starts with `PREFIX`;
//! * `table "PREFIX"` — the Markdown table whose header line starts with `PREFIX`, every `|` line
//!   of it;
//! * `section "HEADING"` — the body of the section `## HEADING` (to the next heading of the same
//!   or a higher level), blank lines at its ends trimmed.
//!
//! Where a table is the docs' own arrangement of a run's numbers (the studies' tables, with more
//! digits than the report prints), a block
//!
//! ```text
//! <!-- numbers-from: docs/results/study-noise/summary.json docs/results/study-noise/REPORT.md -->
//! …
//! <!-- /numbers-from -->
//! ```
//!
//! is checked instead of copied: every decimal number in it (`0.016370`, `+72.0`, `−3.1`, `99.92 %`)
//! must be one of the sources' numbers, or its magnitude, rounded to the digits shown (a
//! percentage: a fraction of them times 100). Integers (counts, seeds), numbers in scientific notation and numbers in code
//! spans (`` `ε / 0.047` ``: a formula, not a result) are not checked. It is a check, not a proof:
//! a number of few digits may also be some other value of the sources.

use std::path::{Path, PathBuf};

const OPEN: &str = "<!-- excerpt: ";
const CLOSE: &str = "<!-- /excerpt -->";
const NUMBERS_OPEN: &str = "<!-- numbers-from: ";
const NUMBERS_CLOSE: &str = "<!-- /numbers-from -->";

/// Every number in `text` (JSON or Markdown), as written.
pub fn numbers_in(text: &str) -> Vec<f64> {
    let b = text.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if !starts || (i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.')) {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        while j < b.len()
            && (b[j].is_ascii_digit()
                || b[j] == b'.'
                || b[j] == b'e'
                || b[j] == b'E'
                || ((b[j] == b'-' || b[j] == b'+') && matches!(b[j - 1], b'e' | b'E')))
        {
            j += 1;
        }
        let token = text[i..j].trim_end_matches('.');
        if let Ok(v) = token.parse::<f64>() {
            out.push(v);
        }
        i = j;
    }
    out
}

/// The decimal numbers of a doc block to check: `(value, decimals, is a percentage, as written)`;
/// integers, mantissas of scientific notation (`1.8·10⁶`) and numbers in code spans (a formula's
/// constant, a command's argument) are left out.
pub fn decimals_in(text: &str) -> Vec<(f64, usize, bool, String)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = vec![];
    let mut i = 0;
    let mut code = false;
    while i < chars.len() {
        if chars[i] == '`' {
            code = !code;
        }
        if code
            || !chars[i].is_ascii_digit()
            || (i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '.' || chars[i - 1] == '_'))
        {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
            j += 1;
        }
        let token: String = chars[i..j].iter().collect::<String>().trim_end_matches('.').to_string();
        let after: String = chars[j..chars.len().min(j + 3)].iter().collect();
        let (Some(dot), Ok(v)) = (token.find('.'), token.parse::<f64>()) else {
            i = j;
            continue;
        };
        if after.starts_with('·') || after.starts_with('×') || chars.get(j).is_some_and(|c| c.is_alphabetic()) {
            i = j;
            continue;
        }
        let negative = i > 0 && matches!(chars[i - 1], '-' | '−');
        let percent = after.trim_start().starts_with('%');
        let decimals = token.len() - dot - 1;
        let written = format!("{}{token}", if negative { "−" } else { "" });
        out.push((if negative { -v } else { v }, decimals, percent, written));
        i = j;
    }
    out
}

/// The numbers of `block` that no source number rounds to (see the module documentation).
pub fn unmatched(block: &str, sources: &[f64]) -> Vec<String> {
    decimals_in(block)
        .into_iter()
        .filter(|(v, decimals, percent, _)| {
            let half = 0.5 * 10f64.powi(-(*decimals as i32)) * (1.0 + 1e-9);
            let close = |s: f64| (s - v).abs() <= half;
            // A difference may be written as a magnitude ("ahead by 2.3" for −2.303).
            !sources.iter().any(|&s| close(s) || close(-s) || (*percent && (close(100.0 * s) || close(-100.0 * s))))
        })
        .map(|(_, _, _, written)| written)
        .collect()
}

/// What a block asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Excerpt {
    /// The source file, from the workspace root.
    pub source: String,
    /// `line`, `table` or `section`.
    pub selector: String,
    /// The selector's argument.
    pub key: String,
}

/// Parse the opening comment's text after `<!-- excerpt: ` (`PATH, SELECTOR "KEY" -->`).
pub fn parse_open(rest: &str) -> Result<Excerpt, String> {
    let rest = rest.trim_end().strip_suffix("-->").ok_or("the comment does not end with -->")?.trim();
    let (source, sel) = rest.split_once(',').ok_or("expected `PATH, SELECTOR \"KEY\"`")?;
    let sel = sel.trim();
    let (selector, key) = sel.split_once(' ').ok_or("expected `SELECTOR \"KEY\"`")?;
    let key =
        key.trim().strip_prefix('"').and_then(|k| k.strip_suffix('"')).ok_or("the key must be in double quotes")?;
    if !["line", "table", "section"].contains(&selector) {
        return Err(format!("unknown selector `{selector}` (line, table or section)"));
    }
    Ok(Excerpt { source: source.trim().to_string(), selector: selector.to_string(), key: key.to_string() })
}

/// The text `e` selects from `text` (without a final newline).
pub fn select(e: &Excerpt, text: &str) -> Result<String, String> {
    let lines: Vec<&str> = text.lines().collect();
    let missing = || format!("{}: no {} \"{}\"", e.source, e.selector, e.key);
    match e.selector.as_str() {
        "line" => lines.iter().find(|l| l.starts_with(&e.key)).map(|l| l.to_string()).ok_or_else(missing),
        "table" => {
            let start = lines.iter().position(|l| l.starts_with(&e.key) && l.starts_with('|')).ok_or_else(missing)?;
            let end = lines[start..].iter().position(|l| !l.starts_with('|')).map_or(lines.len(), |n| start + n);
            Ok(lines[start..end].join("\n"))
        }
        _ => {
            let heading = |l: &str| l.chars().take_while(|&c| c == '#').count();
            let start = lines
                .iter()
                .position(|l| heading(l) > 0 && l.trim_start_matches('#').trim() == e.key)
                .ok_or_else(missing)?;
            let level = heading(lines[start]);
            let end = lines[start + 1..]
                .iter()
                .position(|l| (1..=level).contains(&heading(l)))
                .map_or(lines.len(), |n| start + 1 + n);
            let body: Vec<&str> = lines[start + 1..end].to_vec();
            let first = body.iter().position(|l| !l.trim().is_empty()).unwrap_or(body.len());
            let last = body.iter().rposition(|l| !l.trim().is_empty()).map_or(first, |n| n + 1);
            Ok(body[first..last].join("\n"))
        }
    }
}

/// The lines of a block opened at line index `open`, up to its closing comment `close`.
fn body<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    close: &str,
    open: usize,
    what: &str,
) -> Result<Vec<&'a str>, String> {
    let mut block = vec![];
    loop {
        match lines.next() {
            Some((_, l)) if l.trim() == close => return Ok(block),
            Some((_, l)) => block.push(l),
            None => return Err(format!("line {}: the {what} is not closed by {close}", open + 1)),
        }
    }
}

/// `doc` with every block's content replaced by what its source gives (`read` reads a source
/// path); the list of blocks whose content changed, by their opening line number.
pub fn refresh(
    doc: &str,
    mut read: impl FnMut(&str) -> Result<String, String>,
) -> Result<(String, Vec<usize>), String> {
    let mut out = String::with_capacity(doc.len());
    let mut changed = vec![];
    let mut problems = vec![];
    let mut lines = doc.lines().enumerate();
    while let Some((i, line)) = lines.next() {
        out.push_str(line);
        out.push('\n');
        if let Some(rest) = line.trim_start().strip_prefix(NUMBERS_OPEN) {
            let paths = rest
                .trim_end()
                .strip_suffix("-->")
                .ok_or_else(|| format!("line {}: the comment does not end with -->", i + 1))?;
            let mut sources = vec![];
            for path in paths.split_whitespace() {
                sources.extend(numbers_in(&read(path)?));
            }
            let block = body(&mut lines, NUMBERS_CLOSE, i, "block")?;
            let bad = unmatched(&block.join("\n"), &sources);
            if !bad.is_empty() {
                problems.push(format!("line {}: not in its sources: {}", i + 1, bad.join(", ")));
            }
            for l in block {
                out.push_str(l);
                out.push('\n');
            }
            out.push_str(NUMBERS_CLOSE);
            out.push('\n');
            continue;
        }
        let Some(rest) = line.trim_start().strip_prefix(OPEN) else { continue };
        let e = parse_open(rest).map_err(|m| format!("line {}: {m}", i + 1))?;
        let old = body(&mut lines, CLOSE, i, "excerpt")?;
        let new = select(&e, &read(&e.source)?).map_err(|m| format!("line {}: {m}", i + 1))?;
        if old.join("\n") != new {
            changed.push(i + 1);
        }
        out.push_str(&new);
        out.push('\n');
        out.push_str(CLOSE);
        out.push('\n');
    }
    if !doc.ends_with('\n') {
        out.pop();
    }
    if !problems.is_empty() {
        return Err(problems.join("; "));
    }
    Ok((out, changed))
}

/// The Markdown files whose blocks are kept: the README and every `docs/*.md`.
pub fn documents(root: &Path) -> Vec<PathBuf> {
    let mut docs = vec![root.join("README.md")];
    if let Ok(entries) = std::fs::read_dir(root.join("docs")) {
        let mut md: Vec<PathBuf> =
            entries.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "md")).collect();
        md.sort();
        docs.extend(md);
    }
    docs
}

/// Refresh every document under `root` (`write`: rewrite the stale ones); one line per stale
/// block or problem, empty when the docs agree with their sources.
pub fn run(root: &Path, write: bool) -> Vec<String> {
    let mut report = vec![];
    for doc in documents(root) {
        let name = doc.strip_prefix(root).unwrap_or(&doc).display().to_string();
        let text = match std::fs::read_to_string(&doc) {
            Ok(t) => t,
            Err(e) => {
                report.push(format!("{name}: {e}"));
                continue;
            }
        };
        let read = |src: &str| std::fs::read_to_string(root.join(src)).map_err(|e| format!("{src}: {e}"));
        match refresh(&text, read) {
            Err(m) => report.push(format!("{name}: {m}")),
            Ok((_, changed)) if changed.is_empty() => {}
            Ok((new, changed)) => {
                for line in &changed {
                    report.push(format!("{name}:{line}: the excerpt differs from its source"));
                }
                if write && let Err(e) = std::fs::write(&doc, new) {
                    report.push(format!("{name}: {e}"));
                }
            }
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = "# Report\n\n**Wall time**: 15.8 min\n\n## Key numbers\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\ntext\n\n### Sub\n\nmore\n\n## Next\n";

    fn read(_: &str) -> Result<String, String> {
        Ok(SOURCE.to_string())
    }

    /// Each selector picks exactly its text: a line by prefix, a whole table by its header, a
    /// section's body down to the next heading of its level (its subsections included).
    #[test]
    fn selectors_pick_a_line_a_table_and_a_section() {
        let e =
            |selector: &str, key: &str| Excerpt { source: "r.md".into(), selector: selector.into(), key: key.into() };
        assert_eq!(select(&e("line", "**Wall time**"), SOURCE).unwrap(), "**Wall time**: 15.8 min");
        assert_eq!(select(&e("table", "| a |"), SOURCE).unwrap(), "| a | b |\n|---|---|\n| 1 | 2 |");
        assert_eq!(
            select(&e("section", "Key numbers"), SOURCE).unwrap(),
            "| a | b |\n|---|---|\n| 1 | 2 |\n\ntext\n\n### Sub\n\nmore"
        );
        assert_eq!(select(&e("line", "nothing"), SOURCE).unwrap_err(), "r.md: no line \"nothing\"");
    }

    /// A stale block is rewritten from its source and reported by its line; a fresh one is left
    /// as it is and not reported; the text around the blocks is untouched.
    #[test]
    fn a_stale_block_is_refreshed_and_reported() {
        let doc =
            "intro\n<!-- excerpt: r.md, line \"**Wall time**\" -->\n**Wall time**: 99 min\n<!-- /excerpt -->\nend\n";
        let (new, changed) = refresh(doc, read).unwrap();
        assert_eq!(new, doc.replace("99 min", "15.8 min"));
        assert_eq!(changed, vec![2]);
        let (again, changed) = refresh(&new, read).unwrap();
        assert_eq!((again.as_str(), changed), (new.as_str(), vec![]));
    }

    /// A malformed block is refused with its line, never silently passed over.
    #[test]
    fn malformed_blocks_are_refused_by_line() {
        let unclosed = "<!-- excerpt: r.md, line \"x\" -->\nstuff\n";
        assert!(refresh(unclosed, read).unwrap_err().starts_with("line 1: the excerpt is not closed"));
        let bad = "a\n<!-- excerpt: r.md, word \"x\" -->\n<!-- /excerpt -->\n";
        assert_eq!(refresh(bad, read).unwrap_err(), "line 2: unknown selector `word` (line, table or section)");
        let unquoted = "<!-- excerpt: r.md, line x -->\n<!-- /excerpt -->\n";
        assert!(refresh(unquoted, read).unwrap_err().contains("double quotes"));
    }

    /// A checked block passes when every decimal it shows is a source number rounded to its
    /// digits (a percentage: a fraction times 100), and names the ones that are not; integers and
    /// scientific notation are not checked.
    #[test]
    fn a_numbers_block_is_checked_against_its_source() {
        let json = r#"{"a": 0.0163695, "b": -0.00088963, "purity": 0.99921, "n": 30, "x": 1.23e-3}"#;
        let src = |_: &str| Ok(json.to_string());
        let good = "x\n<!-- numbers-from: s.json -->\n| 0.016370 | −0.000890 | 99.92 % | 30 | 1.8·10⁶ | 0.00123 | `ε / 0.047` |\n<!-- /numbers-from -->\n";
        assert_eq!(refresh(good, src).unwrap(), (good.to_string(), vec![]));
        let bad = good.replace("0.016370", "0.016371").replace("99.92 %", "99.93 %");
        assert_eq!(refresh(&bad, src).unwrap_err(), "line 2: not in its sources: 0.016371, 99.93");
        assert_eq!(numbers_in(json), vec![0.0163695, -0.00088963, 0.99921, 30.0, 1.23e-3]);
    }

    /// The committed docs agree with the committed results: every excerpt block of the README
    /// and of docs/*.md is what its source holds (`cargo xtask docs` refreshes them).
    #[test]
    fn the_committed_docs_agree_with_the_committed_results() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace");
        let report = run(root, false);
        assert!(report.is_empty(), "run `cargo xtask docs`:\n{}", report.join("\n"));
    }
}
