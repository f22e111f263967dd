//! Text that echoes user input back in messages, bounded in length.

/// Longest text echoed back in a message, in characters.
pub const SHOWN_CHARS: usize = 60;

/// `text` as an error message shows it: whole when short, else its first [`SHOWN_CHARS`]
/// characters and its length, so that a 50 MB cell does not become a 50 MB message.
///
/// ```
/// use experiments::text::abbreviated;
/// assert_eq!(abbreviated("0.5x"), "0.5x");
/// assert_eq!(abbreviated(&"9".repeat(1000)), format!("{}… (1000 bytes)", "9".repeat(60)));
/// ```
pub fn abbreviated(text: &str) -> String {
    match text.char_indices().nth(SHOWN_CHARS) {
        None => text.to_string(),
        Some((cut, _)) => format!("{}… ({} bytes)", &text[..cut], text.len()),
    }
}
