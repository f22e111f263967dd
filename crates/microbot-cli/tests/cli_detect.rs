//! `microbot detect` end to end: a robot stream that switches medium, and bad input.

mod common;
use common::microbot;

use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};

/// A three-sphere robot driven by fixed pseudo-random rates swims for 3000 steps, crawls for
/// 2000, swims again: the reward as a function of (L1, L2, a1, a2) tells the media apart, the
/// first change creates context 1 within a few steps, the second returns to context 0. The
/// return is slower (tens of steps): a cubic fit of the non-smooth friction reward (a weighted
/// median) leaves a residual spread of the order of the small viscous rewards, so many random
/// actions give viscous rewards the friction model still finds plausible.
#[test]
fn detect_finds_medium_changes_in_a_robot_stream() {
    let p = RobotValidParams::default();
    let mut visc = Simulator::new(p, Medium::Viscous, 3).unwrap();
    let mut fric = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap();
    let mut chain = Chain::from_arms(0.0, &[0.8, 0.8], &p).unwrap();
    let mut csv = String::from("L1,L2,a1,a2,reward\n");
    let mut s = 99u64;
    let mut rnd = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    for t in 0..6000 {
        let a = [rnd(), rnd()];
        let (l1, l2) = (chain.arms()[0], chain.arms()[1]);
        let sim = if (3000..5000).contains(&t) { &mut fric } else { &mut visc };
        let rep = sim.step(&mut chain, &a).unwrap();
        csv.push_str(&format!("{l1},{l2},{},{},{}\n", rep.rates[0], rep.rates[1], rep.reward));
    }
    let (code, out, err) = microbot(
        &[
            "detect",
            "--input",
            "-",
            "--x",
            "L1,L2,a1,a2",
            "--y",
            "reward",
            "--preset",
            "mbcd",
            "--min-samples",
            "1000",
            "--degree",
            "3",
        ],
        &csv,
    );
    assert_eq!(code, 0, "{err}");
    let rows: Vec<Vec<String>> = out.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect();
    assert_eq!(rows.len(), 6000);
    let events: Vec<(usize, &str, &str)> =
        rows.iter().filter(|r| r[2] != "none").map(|r| (r[0].parse().unwrap(), r[1].as_str(), r[2].as_str())).collect();
    println!("{events:?}");
    assert_eq!(events.len(), 2, "{events:?}");
    assert_eq!((events[0].1, events[0].2), ("1", "new"));
    assert_eq!((events[1].1, events[1].2), ("0", "switch"));
    assert!((3001..=3010).contains(&events[0].0), "{events:?}");
    assert!((5001..=5040).contains(&events[1].0), "{events:?}");
}

/// A stream without inputs (no `--x`): a level that steps from 0 to 1 at row 801 and back at row
/// 1601, noise 0.2 (a 5 σ shift). Each context's model is a Gaussian of the target; the first
/// change opens context 1 within a few rows, the return re-selects context 0.
#[test]
fn detect_segments_a_stream_without_inputs() {
    let mut csv = String::from("level\n");
    let mut s = 7u64;
    let mut uniform = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    for t in 0..2400 {
        // A sum of 12 uniforms less 6 is close to a standard normal.
        let z: f64 = (0..12).map(|_| uniform()).sum::<f64>() - 6.0;
        let level = if (800..1600).contains(&t) { 1.0 } else { 0.0 };
        csv.push_str(&format!("{}\n", level + 0.2 * z));
    }
    let args = ["detect", "--input", "-", "--y", "level", "--min-samples", "200", "--threshold", "20"];
    let (code, out, err) = microbot(&args, &csv);
    assert_eq!(code, 0, "{err}");
    let events: Vec<Vec<String>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .filter(|r| r[2] != "none")
        .collect();
    assert_eq!(events.len(), 2, "{events:?}");
    let step = |i: usize| events[i][0].parse::<usize>().unwrap();
    assert_eq!((events[0][1].as_str(), events[0][2].as_str()), ("1", "new"), "{events:?}");
    assert_eq!((events[1][1].as_str(), events[1][2].as_str()), ("0", "switch"), "{events:?}");
    assert!((801..=810).contains(&step(0)) && (1601..=1610).contains(&step(1)), "{events:?}");
    // `--x` given but naming nothing is a mistake, not a stream without inputs.
    let (code, _, err) = microbot(&["detect", "--input", "-", "--x", " ", "--y", "level"], &csv);
    assert_ne!(code, 0);
    assert!(err.contains("omit --x"), "{err}");
}

/// The defaults suit a short stream one knows nothing about: six segments of 40 rows that
/// alternate between two phases A (level 0) and B (level 3), noise 0.5 (a 6 σ shift), in the
/// units of a sensor reading around 1000 (the detector is scale-free). Every change is found
/// within a few rows, the estimated start (`change_at`) within 2 rows of the truth, and the phases
/// are recognised when they recur: contexts 0, 1, 0, 1, 0, 1 — no third context.
#[test]
fn detect_defaults_segment_a_short_recurring_stream() {
    let mut csv = String::from("reading\n");
    let mut s = 11u64;
    let mut uniform = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    for t in 0..240 {
        let z: f64 = (0..12).map(|_| uniform()).sum::<f64>() - 6.0;
        let level = if (t / 40) % 2 == 1 { 3.0 } else { 0.0 };
        csv.push_str(&format!("{}\n", 1000.0 + 50.0 * (level + 0.5 * z)));
    }
    let (code, out, err) = microbot(&["detect", "--input", "-", "--y", "reading"], &csv);
    assert_eq!(code, 0, "{err}");
    let events: Vec<Vec<String>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .filter(|r| r[2] != "none")
        .collect();
    let contexts: Vec<&str> = events.iter().map(|r| r[1].as_str()).collect();
    assert_eq!(contexts, ["1", "0", "1", "0", "1"], "{events:?}");
    for (k, e) in events.iter().enumerate() {
        let truth = 40 * (k + 1) + 1; // rows count from 1
        let (step, start): (usize, usize) = (e[0].parse().unwrap(), e[4].parse().unwrap());
        assert!((truth..truth + 6).contains(&step), "{events:?}");
        assert!(start.abs_diff(truth) <= 2, "{events:?}");
    }
    // A false-alarm budget sets h: 1e-3 per row is h = ln(1e3)/θ* ≈ 7.0, the same five changes.
    let (code, out, err) = microbot(&["detect", "--input", "-", "--y", "reading", "--false-alarm-rate", "1e-3"], &csv);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().filter(|l| l.contains(",new,") || l.contains(",switch,")).count(), 5, "{out}");
}

/// Unknown columns and bad options give one line on standard error and a non-zero exit.
#[test]
fn detect_bad_input_is_one_line() {
    let csv = "a,b\n1,2\n";
    for (args, needle) in [
        (vec!["detect", "--input", "-", "--x", "a", "--y", "c"], "column `c`"),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--threshold", "0"], "threshold"),
        // A negative value after its flag is read as the value and rejected for its range.
        (
            vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--threshold", "-5"],
            "threshold`: must be finite and > 0, got -5",
        ),
        (
            vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--kappa", "-2"],
            "kappa`: must be finite and > 0, got -2",
        ),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--likelihood-on", "a"], "--likelihood-on"),
        (vec!["detect", "--input", "/no/such.csv", "--x", "a", "--y", "b"], "/no/such.csv"),
    ] {
        let (code, out, err) = microbot(&args, csv);
        assert_ne!(code, 0);
        assert!(out.is_empty());
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "`{err}` lacks `{needle}`");
    }
}

/// A measurement file as one gets it: a date column, a free-text column with blanks, a column of
/// another instrument with a gap, and an unnamed trailing column. Only the named columns are
/// parsed, so it runs as is; `--time date` carries the date through after `step`; a blank cell in
/// the used column is refused with its line and column, or with `--skip-bad` its row is left out,
/// counted on standard error, and the output's `step` and `change_at` still count the input's
/// rows. The level steps from 0 to 1 at row 401.
#[test]
fn detect_reads_a_real_file_with_dates_gaps_and_skips() {
    let mut csv = String::from("date,level,note,other,\n");
    let mut s = 3u64;
    for t in 1..=800u64 {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let noise = ((s >> 11) as f64) / ((1u64 << 53) as f64) * 0.4 - 0.2;
        let level = if t > 400 { 1.0 + noise } else { noise };
        let note = if t % 7 == 0 { "\"calibrated, ok\"" } else { "" };
        let other = if t % 5 == 0 { String::new() } else { t.to_string() };
        let cell = if t == 100 { String::new() } else { level.to_string() };
        csv.push_str(&format!("2026-01-{:02}T{:02}:00,{cell},{note},{other},\n", 1 + t / 24, t % 24));
    }
    let base = ["detect", "--input", "-", "--y", "level", "--min-samples", "50", "--threshold", "20"];
    let (code, out, err) = microbot(&base, &csv);
    assert_ne!(code, 0);
    assert!(out.is_empty());
    assert_eq!(err.trim(), "error: standard input: line 101, column `level`: `` is not a finite number");

    let args: Vec<&str> = base.iter().copied().chain(["--time", "date", "--skip-bad"]).collect();
    let (code, out, err) = microbot(&args, &csv);
    assert_eq!(code, 0, "{err}");
    assert_eq!(err.trim(), "skipped 1 of 800 rows (a blank or non-numeric cell in a used column): lines 101");
    let rows: Vec<Vec<&str>> = out.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0], ["step", "date", "context", "event", "w_max", "change_at"]);
    assert_eq!(rows.len(), 1 + 799, "one output row per row kept");
    assert_eq!(&rows[99][..2], ["99", "2026-01-05T03:00"]);
    assert_eq!(&rows[100][..2], ["101", "2026-01-05T05:00"], "row 100 is skipped; step counts the input's rows");
    let new: Vec<&Vec<&str>> = rows.iter().filter(|r| r[3] == "new").collect();
    assert_eq!(new.len(), 1, "{new:?}");
    let (at, change_at): (u64, u64) = (new[0][0].parse().unwrap(), new[0][5].parse().unwrap());
    assert!((401..=410).contains(&at) && (395..=402).contains(&change_at), "{:?}", new[0]);
}

/// The new flags refuse what cannot work, naming the flag or the column.
#[test]
fn detect_time_and_skip_bad_refuse_bad_use() {
    let csv = "date,a,b\n2026-01-01,1,2\n";
    for (args, needle) in [
        (vec!["detect", "--input", "-", "--y", "b", "--time", "when"], "column `when` (from --time)"),
        (vec!["detect", "--input", "-", "--y", "b", "--time", " "], "--time must name a column"),
        (vec!["detect", "--input", "-", "--y", "date"], "line 2, column `date`: `2026-01-01` is not a finite number"),
    ] {
        let (code, out, err) = microbot(&args, csv);
        assert_ne!(code, 0, "{args:?}");
        assert!(out.is_empty());
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "`{err}` lacks `{needle}`");
    }
    // A used column named twice is ambiguous; an unused one named twice is not read at all.
    let (code, _, err) = microbot(&["detect", "--input", "-", "--y", "a"], "a,b,b\n1,2,3\n");
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = microbot(&["detect", "--input", "-", "--y", "b"], "a,b,b\n1,2,3\n");
    assert!(code != 0 && err.contains("`b` is named twice"), "{err}");
}
