//! `microbot detect`: the context detector on the columns of any CSV file.
//!
//! Each row is one transition: the `--x` columns are the model inputs, the `--y` columns the
//! targets; one [`LinearGaussian`] partial model (polynomial features of degree `--degree`) per
//! context. Without `--x` the stream has no inputs and each context's model is a Gaussian of
//! the targets ([`LinearGaussian::gaussian`]: mean and per-target variance learned online, the
//! mean's prior flat, [`GAUSSIAN_PRIOR_PRECISION`]).
//! Output: CSV `step,context,event,w_max,change_at`, one row per input row (`step` counts the
//! input's data rows from 1), `event` ∈ {`none`, `switch`, `new`}, `context` the active context
//! after that row (the first is 0), `w_max` the largest CUSUM statistic after it, and on an event
//! `change_at`, the row (counted as `step` is) where the detector estimates the new segment began
//! (empty otherwise). With `--time COL` the column `COL` (a date, a time stamp: any text) is
//! carried through after `step`.
//!
//! Only the columns named by `--x`, `--y` and `--time` are read: other columns may hold anything.
//! A blank or non-numeric cell in a used column is refused with its line and column, or, with
//! `--skip-bad`, its row is left out (no output row; `step` keeps counting the input's rows) and
//! the rows skipped are counted on standard error.
//!
//! The detector's values not given on the command line come from `--preset`: `any`
//! (`DetectorParams::default()`, for a stream one knows nothing about) or `mbcd` (Alegre et al.'s).

use std::fmt::Write as _;

use context_detect::{
    DetectError, Detector, DetectorParams, Event, Features, GAUSSIAN_PRIOR_PRECISION, LinearGaussian, LinearParams,
    LinearValidParams,
};
use experiments::text::abbreviated;
use thiserror::Error;

use crate::csvio::{self, BadCells, CsvError, Table};

/// The arguments of `microbot detect`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// CSV file with a header, or `-` for standard input.
    #[arg(long)]
    input: String,
    /// Input columns, comma-separated (e.g. L1,L2,a1,a2). Omit it for a stream without inputs:
    /// each context's model is then a Gaussian of the --y columns.
    #[arg(long)]
    x: Option<String>,
    /// Target columns, comma-separated (e.g. reward).
    #[arg(long)]
    y: String,
    /// Target columns that enter the likelihood (default: all of --y).
    #[arg(long)]
    likelihood_on: Option<String>,
    /// Where the detector's values not given below come from: `any` (for a stream one knows
    /// nothing about: scale-free, a 10-sample gate, at most one false alarm per 10⁸ rows) or `mbcd`
    /// (Alegre et al.'s: h = 100, a 5000-sample gate, absolute units).
    #[arg(long, value_enum, default_value_t = Preset::Any)]
    preset: Preset,
    /// Threshold h on the CUSUM statistics [any: ≈ 18.8; mbcd: 100].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "false_alarm_rate")]
    threshold: Option<f64>,
    /// The threshold from a false-alarm budget: at most this many false alarms per row on a
    /// stream the current model explains (h = ln(1/rate)/θ*, context_detect::tradeoff).
    #[arg(long, allow_hyphen_values = true)]
    false_alarm_rate: Option<f64>,
    /// Sensitivity of the new-context hypothesis, in standard deviations [2].
    #[arg(long, allow_hyphen_values = true)]
    kappa: Option<f64>,
    /// Samples a context's model needs before its statistics move [any: 10; mbcd: 5000].
    #[arg(long, allow_hyphen_values = true)]
    min_samples: Option<u64>,
    /// Largest epistemic uncertainty of a trusted model [any: no limit; mbcd: 0.5].
    #[arg(long, allow_hyphen_values = true)]
    sigma_max: Option<f64>,
    /// Degree of the polynomial features.
    #[arg(long, default_value_t = 2, allow_hyphen_values = true)]
    degree: usize,
    /// A column carried through to the output after `step` as text (a date or time stamp).
    #[arg(long)]
    time: Option<String>,
    /// Leave out a row with a blank or non-numeric cell in a used column (counted on standard
    /// error) instead of refusing the input.
    #[arg(long)]
    skip_bad: bool,
}

/// The detector's built-in values (`--preset`).
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// `DetectorParams::default()`: for any stream.
    Any,
    /// `DetectorParams::mbcd()`: Alegre et al.'s.
    Mbcd,
}

/// The comma-separated names of `list` (blank entries dropped).
fn names(list: &str) -> Vec<String> {
    list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()
}

/// `microbot detect`: bad options and sizes are reported before the input is read.
pub fn run(args: Args) -> anyhow::Result<()> {
    let Args {
        input,
        x,
        y,
        likelihood_on,
        preset,
        threshold,
        false_alarm_rate,
        kappa,
        min_samples,
        sigma_max,
        degree,
        time,
        skip_bad,
    } = args;
    let mut params = match preset {
        Preset::Any => DetectorParams::default(),
        Preset::Mbcd => DetectorParams::mbcd(),
    };
    params.kappa = kappa.unwrap_or(params.kappa);
    params.min_samples = min_samples.unwrap_or(params.min_samples);
    params.sigma_max = sigma_max.unwrap_or(params.sigma_max);
    params.threshold = threshold.unwrap_or(params.threshold);
    if let Some(rate) = false_alarm_rate {
        if !(rate > 0.0 && rate < 1.0) {
            anyhow::bail!("--false-alarm-rate must be in (0, 1) false alarms per row, got {rate}");
        }
        let dims = likelihood_on.as_deref().map_or_else(|| names(&y).len(), |l| names(l).len()).max(1);
        params.threshold =
            context_detect::tradeoff::Tradeoff::gaussian(params.kappa, dims)?.threshold_for_arl(1.0 / rate);
    }
    let x = match x.as_deref().map(names) {
        Some(list) if list.is_empty() => {
            anyhow::bail!("--x and --y must each name at least one column (omit --x for a stream without inputs)")
        }
        Some(list) => list,
        None => vec![],
    };
    params.check()?;
    if degree > 8 {
        anyhow::bail!("--degree must be at most 8, got {degree}");
    }
    let time = time.map(|t| t.trim().to_string());
    match time.as_deref() {
        Some("") => anyhow::bail!("--time must name a column"),
        Some(t) if x.iter().chain(&names(&y)).any(|c| c == t) => {
            anyhow::bail!("--time {}: the column is already read as --x or --y data", abbreviated(t))
        }
        _ => {}
    }
    let spec = DetectSpec { x, y: names(&y), likelihood_on: likelihood_on.map(|l| names(&l)), degree, params, time };
    spec.detector()?;
    let bad = if skip_bad { BadCells::Skip } else { BadCells::Refuse };
    let table = csvio::read_columns(&input, &spec.columns(), spec.time.as_deref(), bad).map_err(|e| spec.located(e))?;
    let out = events_csv(&spec, &table)?;
    if skip_bad {
        eprintln!("{}", skipped_note(&table));
    }
    crate::print_stdout(&out)
}

/// The line `--skip-bad` writes to standard error: how many rows were left out, and the first
/// lines.
///
/// ```
/// let table = microbot_cli::csvio::Table { rows: vec![vec![1.0]], skipped: vec![3, 7], ..Default::default() };
/// assert_eq!(microbot_cli::detect::skipped_note(&table), "skipped 2 of 3 rows (a blank or non-numeric cell in a used column): lines 3, 7");
/// ```
pub fn skipped_note(table: &Table) -> String {
    let n = table.skipped.len();
    let mut note =
        format!("skipped {n} of {} rows (a blank or non-numeric cell in a used column)", n + table.rows.len());
    if n > 0 {
        let shown: Vec<String> = table.skipped.iter().take(10).map(u64::to_string).collect();
        let _ = write!(note, ": lines {}{}", shown.join(", "), if n > 10 { ", …" } else { "" });
    }
    note
}

/// Options of `microbot detect` (the detector's own are in [`DetectorParams`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DetectSpec {
    /// Input column names (none: a stream without inputs, each context's model a Gaussian of
    /// the targets).
    pub x: Vec<String>,
    /// Target column names.
    pub y: Vec<String>,
    /// Target columns that enter the likelihood (default: all of `y`).
    pub likelihood_on: Option<Vec<String>>,
    /// Polynomial degree of the features (no effect without inputs).
    pub degree: usize,
    /// Detector parameters (`likelihood_on` is filled from the column names).
    pub params: DetectorParams,
    /// A text column carried through to the output after `step` (`--time`).
    pub time: Option<String>,
}

/// Why detection could not run.
#[derive(Debug, Error)]
pub enum DetectCliError {
    /// A column named on the command line is not in the header.
    #[error("column `{name}` (from {flag}) is not in the header ({header})")]
    UnknownColumn {
        /// The flag that named it.
        flag: &'static str,
        /// The column.
        name: String,
        /// The header, comma-separated.
        header: String,
    },
    /// An option is inconsistent.
    #[error("{0}")]
    Usage(String),
    /// The detector rejected a parameter.
    #[error(transparent)]
    Detector(#[from] DetectError),
    /// An observation was rejected (the line of the input is named).
    #[error("line {line}: {error}")]
    Row {
        /// 1-based line.
        line: u64,
        /// The detector's error.
        error: DetectError,
    },
}

fn columns(table: &Table, flag: &'static str, names: &[String]) -> Result<Vec<usize>, DetectCliError> {
    names
        .iter()
        .map(|n| {
            table.column(n).ok_or_else(|| DetectCliError::UnknownColumn {
                flag,
                name: abbreviated(n),
                header: abbreviated(&table.header.join(",")),
            })
        })
        .collect()
}

impl DetectSpec {
    /// The numeric columns the detector reads: `x`, then `y`.
    pub fn columns(&self) -> Vec<String> {
        self.x.iter().chain(&self.y).cloned().collect()
    }

    /// A reading error with the flag that named a missing column.
    fn located(&self, e: CsvError) -> anyhow::Error {
        match e {
            CsvError::UnknownColumn { name, header, .. } => {
                let flag = if self.time.as_deref().is_some_and(|t| abbreviated(t) == name) {
                    "--time"
                } else if self.x.iter().any(|n| abbreviated(n) == name) {
                    "--x"
                } else {
                    "--y"
                };
                DetectCliError::UnknownColumn { flag, name, header }.into()
            }
            e => e.into(),
        }
    }

    /// The detector this spec describes, before any row is read: `y` names at least one column,
    /// neither list names a column twice, `likelihood_on` names `y` columns, and the feature map's size
    /// is within [`context_detect::MAX_FEATURES`] (counted, not allocated).
    ///
    /// ```
    /// use microbot_cli::detect::DetectSpec;
    /// let spec = DetectSpec {
    ///     x: vec!["u".into(), "u".into()],
    ///     y: vec!["r".into()],
    ///     likelihood_on: None,
    ///     degree: 2,
    ///     params: context_detect::DetectorParams::default(),
    ///     time: None,
    /// };
    /// assert_eq!(spec.detector().unwrap_err().to_string(), "--x: column `u` is named twice (items 1 and 2)");
    /// ```
    pub fn detector(&self) -> Result<Detector<LinearGaussian>, DetectCliError> {
        if self.y.is_empty() {
            return Err(DetectCliError::Usage("--y must name at least one column".into()));
        }
        let mut y_index = std::collections::HashMap::new();
        for (flag, names) in [("--x", &self.x), ("--y", &self.y)] {
            let mut seen = std::collections::HashMap::with_capacity(names.len());
            for (i, n) in names.iter().enumerate() {
                if let Some(j) = seen.insert(n.as_str(), i) {
                    return Err(DetectCliError::Usage(format!(
                        "{flag}: column `{}` is named twice (items {} and {})",
                        abbreviated(n),
                        j + 1,
                        i + 1
                    )));
                }
            }
            y_index = seen;
        }
        let mut params = self.params.clone();
        if let Some(names) = &self.likelihood_on {
            let dims = names
                .iter()
                .map(|n| {
                    y_index.get(n.as_str()).copied().ok_or_else(|| {
                        DetectCliError::Usage(format!(
                            "--likelihood-on: `{}` is not one of the --y columns",
                            abbreviated(n)
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            params.likelihood_on = Some(dims);
        }
        let proto = if self.x.is_empty() {
            let prior = LinearParams { prior_precision: GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
            LinearGaussian::gaussian(self.y.len(), prior.check()?)?
        } else {
            let features = Features::Polynomial { degree: self.degree };
            LinearGaussian::new(self.x.len(), self.y.len(), features, LinearValidParams::default())?
        };
        Ok(Detector::new(params.check()?, proto)?)
    }
}

/// Run the detector over every row and return the output CSV.
///
/// ```
/// use microbot_cli::detect::{events_csv, DetectSpec};
/// use context_detect::DetectorParams;
/// let mut csv = String::from("u,r\n");
/// for t in 0..600 {
///     let u = ((t * 37) % 100) as f64 / 50.0 - 1.0;
///     let r = if t < 300 { u } else { 2.0 - u };
///     csv.push_str(&format!("{u},{r}\n"));
/// }
/// let table = microbot_cli::csvio::parse_table(&csv, "example").unwrap();
/// let params = DetectorParams { min_samples: 100, threshold: 20.0, ..DetectorParams::mbcd() };
/// let spec = DetectSpec { x: vec!["u".into()], y: vec!["r".into()], likelihood_on: None, degree: 1, params, time: None };
/// let out = events_csv(&spec, &table).unwrap();
/// let new_rows: Vec<&str> = out.lines().filter(|l| l.contains(",new,")).collect();
/// assert_eq!(new_rows.len(), 1);
/// assert!(new_rows[0].starts_with("30")); // detected within a few rows of row 301
/// ```
pub fn events_csv(spec: &DetectSpec, table: &Table) -> Result<String, DetectCliError> {
    let mut det = spec.detector()?;
    let xi = columns(table, "--x", &spec.x)?;
    let yi = columns(table, "--y", &spec.y)?;
    let (mut x, mut y) = (vec![0.0; xi.len()], vec![0.0; yi.len()]);
    let step_of = |k: usize| table.numbers.get(k).copied().unwrap_or(k as u64 + 1);
    let mut out = match &spec.time {
        Some(t) => format!("step,{},context,event,w_max,change_at\n", csv_text(t)),
        None => String::from("step,context,event,w_max,change_at\n"),
    };
    for (k, (row, &line)) in table.rows.iter().zip(&table.lines).enumerate() {
        for (v, &c) in x.iter_mut().zip(&xi) {
            *v = row[c];
        }
        for (v, &c) in y.iter_mut().zip(&yi) {
            *v = row[c];
        }
        let e = det.observe(&x, &y).map_err(|error| DetectCliError::Row { line, error })?;
        let change_at = match e {
            Event::Stay => String::new(),
            Event::Switched { change_at, .. } | Event::Created { change_at, .. } => {
                step_of(change_at as usize).to_string()
            }
        };
        let _ = write!(out, "{}", step_of(k));
        if spec.time.is_some() {
            let _ = write!(out, ",{}", csv_text(table.labels.get(k).map_or("", String::as_str)));
        }
        let _ = writeln!(out, ",{},{},{},{change_at}", det.current(), e.name(), det.statistics().w_max());
    }
    Ok(out)
}

/// A text cell as CSV writes it: quoted (quotes doubled) when it holds a comma, a quote or a
/// line break.
fn csv_text(cell: &str) -> std::borrow::Cow<'_, str> {
    if cell.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", cell.replace('"', "\"\"")).into()
    } else {
        cell.into()
    }
}
