//! The program's parsers of user input never panic, whatever they are fed: random bytes as a CSV
//! table, CSV-looking text, random text as a number list. What they accept satisfies the
//! documented bounds (rectangular, finite, columns named once).

use microbot_cli::csvio;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Any bytes as a CSV table: a table or an error, never a panic; a table is rectangular and
    /// finite.
    #[test]
    fn csv_of_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        if let Ok(t) = csvio::parse_bytes(&bytes, "fuzz") {
            prop_assert!(t.rows.iter().all(|r| r.len() == t.header.len() && r.iter().all(|v| v.is_finite())));
        }
    }

    /// CSV-looking text (digits, separators, quotes, names): same.
    #[test]
    fn csv_of_random_text(text in "[a-c0-9.,\\-\"\n eE]{0,200}") {
        if let Ok(t) = csvio::parse_table(&text, "fuzz") {
            prop_assert!(t.rows.iter().all(|r| r.len() == t.header.len()));
            let mut names = t.header.clone();
            names.sort();
            names.dedup();
            prop_assert_eq!(names.len(), t.header.len(), "no column is named twice");
        }
    }

    /// Any text as a number list (`--init`, `--friction`): parsed into finite numbers or refused.
    #[test]
    fn number_lists_of_random_text(text in "\\PC{0,40}") {
        if let Ok(v) = csvio::parse_list("--init", &text) {
            prop_assert!(v.iter().all(|x| x.is_finite()));
        }
    }
}
