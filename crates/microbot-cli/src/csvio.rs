//! Small CSV helpers shared by the subcommands: read a header and numeric rows with errors that
//! name the line and column, and format floats in their shortest round-trip form.

use std::io::Read;

use experiments::text::abbreviated;
use thiserror::Error;

/// A CSV input problem, located by line (1-based, the header is line 1) and column name.
#[derive(Debug, Error)]
pub enum CsvError {
    /// The input could not be opened or read.
    #[error("cannot read {source_name}: {message}")]
    Io {
        /// File name or `standard input`.
        source_name: String,
        /// The operating system's message.
        message: String,
    },
    /// The CSV is malformed (unequal row lengths, bad quoting, invalid UTF-8).
    #[error("{source_name}: line {line}: {message}")]
    Malformed {
        /// File name or `standard input`.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// The parser's message.
        message: String,
    },
    /// The header does not have the expected columns.
    #[error("{source_name}: header: {message}")]
    Header {
        /// File name or `standard input`.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// A cell is not a finite number.
    #[error("{source_name}: line {line}, column `{column}`: `{cell}` is not a finite number")]
    NotANumber {
        /// File name or `standard input`.
        source_name: String,
        /// 1-based line.
        line: u64,
        /// Column name.
        column: String,
        /// The cell's text.
        cell: String,
    },
}

/// A numeric table: column names and rows (each row as long as the header).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names, in file order.
    pub header: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
    /// 1-based line number of each row (for later error messages).
    pub lines: Vec<u64>,
}

impl Table {
    /// Index of the column called `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// Read all of `path` (`-` for standard input) as a CSV table of finite numbers.
pub fn read_table(path: &str) -> Result<Table, CsvError> {
    let source_name = if path == "-" { "standard input".to_string() } else { path.to_string() };
    let mut bytes = Vec::new();
    let io = |e: std::io::Error| CsvError::Io { source_name: source_name.clone(), message: e.to_string() };
    if path == "-" {
        std::io::stdin().read_to_end(&mut bytes).map_err(io)?;
    } else {
        std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes)).map_err(io)?;
    }
    parse_bytes(&bytes, &source_name)
}

/// Parse CSV text (see [`read_table`]).
///
/// ```
/// let t = microbot_cli::csvio::parse_table("a1,a2\n1,-0.5\n", "example").unwrap();
/// assert_eq!(t.rows, vec![vec![1.0, -0.5]]);
/// let e = microbot_cli::csvio::parse_table("a1,a2\n1,x\n", "example").unwrap_err();
/// assert_eq!(e.to_string(), "example: line 2, column `a2`: `x` is not a finite number");
/// // A header that names a column twice is refused: which of the two would `a1` mean?
/// let e = microbot_cli::csvio::parse_table("a1,a1\n1,2\n", "example").unwrap_err();
/// assert_eq!(e.to_string(), "example: header: column `a1` is named twice (columns 1 and 2)");
/// ```
pub fn parse_table(text: &str, source_name: &str) -> Result<Table, CsvError> {
    parse_bytes(text.as_bytes(), source_name)
}

/// Parse CSV bytes (see [`read_table`]): text that is not UTF-8 is an error naming its line.
///
/// ```
/// let e = microbot_cli::csvio::parse_bytes(b"a1\n0\n\xff\n", "example").unwrap_err();
/// assert_eq!(e.to_string(), "example: line 3: invalid UTF-8 in field 1");
/// ```
pub fn parse_bytes(text: &[u8], source_name: &str) -> Result<Table, CsvError> {
    let mut rdr = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(text);
    let malformed = |e: csv::Error| CsvError::Malformed {
        source_name: source_name.to_string(),
        line: e.position().map_or(0, |p| p.line()),
        message: match e.kind() {
            csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
                format!("{len} fields where the header has {expected_len}")
            }
            csv::ErrorKind::Utf8 { err, .. } => format!("invalid UTF-8 in field {}", err.field() + 1),
            _ => e.to_string(),
        },
    };
    let header: Vec<String> = rdr.headers().map_err(malformed)?.iter().map(str::to_string).collect();
    let header_error = |message: String| CsvError::Header { source_name: source_name.to_string(), message };
    if header.is_empty() || header.iter().all(|h| h.is_empty()) {
        return Err(header_error("missing header line".into()));
    }
    let mut seen = std::collections::HashMap::with_capacity(header.len());
    for (i, name) in header.iter().enumerate() {
        if name.is_empty() {
            return Err(header_error(format!("column {} has no name", i + 1)));
        }
        if let Some(j) = seen.insert(name.as_str(), i) {
            return Err(header_error(format!(
                "column `{}` is named twice (columns {} and {})",
                abbreviated(name),
                j + 1,
                i + 1
            )));
        }
    }
    let mut rows = vec![];
    let mut lines = vec![];
    for rec in rdr.records() {
        let rec = rec.map_err(malformed)?;
        let line = rec.position().map_or(0, |p| p.line());
        let mut row = Vec::with_capacity(rec.len());
        for (cell, name) in rec.iter().zip(&header) {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                _ => {
                    return Err(CsvError::NotANumber {
                        source_name: source_name.to_string(),
                        line,
                        column: abbreviated(name),
                        cell: abbreviated(cell),
                    });
                }
            }
        }
        rows.push(row);
        lines.push(line);
    }
    Ok(Table { header, rows, lines })
}

/// Parse a comma-separated list of finite numbers (command-line values such as `0.8,0.7`).
///
/// ```
/// assert_eq!(microbot_cli::csvio::parse_list("--init", "1, 0.6").unwrap(), vec![1.0, 0.6]);
/// assert!(microbot_cli::csvio::parse_list("--init", "1,,2").is_err());
/// ```
pub fn parse_list(flag: &str, text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|s| match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("{flag}: `{}` is not a finite number", abbreviated(s.trim()))),
        })
        .collect()
}
