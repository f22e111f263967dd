//! Small CSV helpers shared by the subcommands: read a header and numeric rows with errors that
//! name the line and column, and format floats in their shortest round-trip form.
//!
//! [`read_table`] parses every column as a number (an actions table, where every column is used);
//! [`read_columns`] parses only the columns a command uses, carries one text column (a date, an
//! identifier) through untouched, and either refuses or skips ([`BadCells`]) a row whose used cell
//! is blank or not a number — what a real measurement file needs.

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
    /// A column the command uses is not in the header.
    #[error("{source_name}: header: no column `{name}` ({header})")]
    UnknownColumn {
        /// File name or `standard input`.
        source_name: String,
        /// The column asked for.
        name: String,
        /// The header, comma-separated.
        header: String,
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
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names: every column in file order ([`read_table`]), or the columns asked for, in
    /// the order asked ([`read_columns`]).
    pub header: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
    /// 1-based line number of each row (for later error messages).
    pub lines: Vec<u64>,
    /// 1-based number of each row among the input's data rows (the header not counted), skipped
    /// rows included: the row of the input each output row stands for.
    pub numbers: Vec<u64>,
    /// The text of the label column in each row (empty without one).
    pub labels: Vec<String>,
    /// Lines of the rows skipped for a blank or non-numeric used cell ([`BadCells::Skip`]).
    pub skipped: Vec<u64>,
}

/// What [`read_columns`] does with a row whose used cell is blank or not a finite number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BadCells {
    /// Refuse the input, naming the line and column.
    Refuse,
    /// Leave the row out and count it in [`Table::skipped`].
    Skip,
}

impl Table {
    /// Index of the column called `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// Read all of `path` (`-` for standard input) as a CSV table of finite numbers.
pub fn read_table(path: &str) -> Result<Table, CsvError> {
    let (bytes, source_name) = read_all(path)?;
    parse_bytes(&bytes, &source_name)
}

/// All the bytes of `path` (`-`: standard input) and the name errors give it.
fn read_all(path: &str) -> Result<(Vec<u8>, String), CsvError> {
    let source_name = if path == "-" { "standard input".to_string() } else { path.to_string() };
    let mut bytes = Vec::new();
    let io = |e: std::io::Error| CsvError::Io { source_name: source_name.clone(), message: e.to_string() };
    if path == "-" {
        std::io::stdin().read_to_end(&mut bytes).map_err(io)?;
    } else {
        std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes)).map_err(io)?;
    }
    Ok((bytes, source_name))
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
    parse(text, source_name, None, None, BadCells::Refuse)
}

/// Read `path` (`-` for standard input) and parse only the columns `numeric`, in that order, as
/// finite numbers, and `label` as text (see [`parse_columns`]).
pub fn read_columns(path: &str, numeric: &[String], label: Option<&str>, bad: BadCells) -> Result<Table, CsvError> {
    let (bytes, source_name) = read_all(path)?;
    parse(&bytes, &source_name, Some(numeric), label, bad)
}

/// Parse only the columns `numeric` of CSV text, in that order, and carry the column `label`
/// through as text. Columns not named are not parsed (a date, a comment, a blank cell there is
/// no error) and may even be unnamed; a used column must be named exactly once.
///
/// ```
/// use microbot_cli::csvio::{parse_columns, BadCells};
/// let text = "date,u,note\n2026-01-01,1.5,ok\n2026-01-02,,gap\n2026-01-03,2.5,\n";
/// let cols = ["u".to_string()];
/// // A blank used cell is refused, naming its line and column ...
/// let e = parse_columns(text, "example", &cols, Some("date"), BadCells::Refuse).unwrap_err();
/// assert_eq!(e.to_string(), "example: line 3, column `u`: `` is not a finite number");
/// // ... or its row is skipped and counted; the row numbers say which input rows remain.
/// let t = parse_columns(text, "example", &cols, Some("date"), BadCells::Skip).unwrap();
/// assert_eq!(t.rows, vec![vec![1.5], vec![2.5]]);
/// assert_eq!((t.numbers, t.skipped), (vec![1, 3], vec![3]));
/// assert_eq!(t.labels, vec!["2026-01-01", "2026-01-03"]);
/// ```
pub fn parse_columns(
    text: &str,
    source_name: &str,
    numeric: &[String],
    label: Option<&str>,
    bad: BadCells,
) -> Result<Table, CsvError> {
    parse(text.as_bytes(), source_name, Some(numeric), label, bad)
}

/// The one parser: every column numeric (`numeric = None`) or the named ones.
fn parse(
    text: &[u8],
    source_name: &str,
    numeric: Option<&[String]>,
    label: Option<&str>,
    bad: BadCells,
) -> Result<Table, CsvError> {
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
    // With every column used, every column must be named, and named once; with some, those.
    let used = |name: &str| numeric.is_none_or(|n| n.iter().any(|c| c == name)) || label == Some(name);
    let mut seen = std::collections::HashMap::with_capacity(header.len());
    for (i, name) in header.iter().enumerate() {
        if name.is_empty() && numeric.is_none() {
            return Err(header_error(format!("column {} has no name", i + 1)));
        }
        if let Some(j) = seen.insert(name.as_str(), i)
            && used(name)
        {
            return Err(header_error(format!(
                "column `{}` is named twice (columns {} and {})",
                abbreviated(name),
                j + 1,
                i + 1
            )));
        }
    }
    let find = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| CsvError::UnknownColumn {
            source_name: source_name.to_string(),
            name: abbreviated(name),
            header: abbreviated(&header.join(",")),
        })
    };
    let picked: Vec<usize> = match numeric {
        None => (0..header.len()).collect(),
        Some(names) => names.iter().map(|n| find(n)).collect::<Result<_, _>>()?,
    };
    let label = label.map(find).transpose()?;
    let mut table = Table { header: picked.iter().map(|&c| header[c].clone()).collect(), ..Table::default() };
    'rows: for (k, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(malformed)?;
        let line = rec.position().map_or(0, |p| p.line());
        let mut row = Vec::with_capacity(picked.len());
        for &c in &picked {
            let cell = &rec[c];
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                _ if bad == BadCells::Skip => {
                    table.skipped.push(line);
                    continue 'rows;
                }
                _ => {
                    return Err(CsvError::NotANumber {
                        source_name: source_name.to_string(),
                        line,
                        column: abbreviated(&header[c]),
                        cell: abbreviated(cell),
                    });
                }
            }
        }
        table.rows.push(row);
        table.lines.push(line);
        table.numbers.push(k as u64 + 1);
        if let Some(c) = label {
            table.labels.push(rec[c].to_string());
        }
    }
    Ok(table)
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
