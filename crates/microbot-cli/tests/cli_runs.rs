//! Bad input to the run commands (`evaluate`, `figures`, `merge`, `train`, `reproduce`) and to
//! the argument parser: one line on standard error that names the argument, key or file, a
//! non-zero exit, nothing on standard output.

mod common;
use common::microbot;

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("microbot-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn assert_one_line(args: &[&str], needles: &[&str]) {
    let (code, out, err) = microbot(args, "");
    assert_ne!(code, 0, "{args:?}");
    assert!(out.is_empty(), "{args:?} printed {out}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{err}` lacks `{n}`");
    }
    assert!(!err.contains("panicked"), "{err}");
}

/// A missing required argument is named on the one line (clap prints it on the next).
#[test]
fn a_missing_argument_is_named() {
    assert_one_line(&["simulate", "--medium", "viscous", "--actions", "-"], &["required", "--init"]);
    assert_one_line(&["train", "--profile", "quick"], &["required", "--kind"]);
}

/// A run folder whose `config.toml` is missing, empty or broken is reported with the file's name;
/// an empty one is not taken for the paper's defaults.
#[test]
fn a_bad_run_folder_config_names_the_file() {
    let dir = scratch("config");
    let d = dir.to_str().unwrap();
    let file = dir.join("config.toml");
    let f = file.to_str().unwrap();
    assert_one_line(&["evaluate", "--run", d, "--job", "cd-s0", "--test", "fig4a"], &[f, "No such file"]);
    std::fs::write(&file, "").unwrap();
    assert_one_line(&["evaluate", "--run", d, "--job", "cd-s0", "--test", "fig4a"], &[f, "empty"]);
    std::fs::write(&file, "[run\nseeds = 1\n").unwrap();
    assert_one_line(&["evaluate", "--run", d, "--job", "cd-s0", "--test", "fig4a"], &[f, "line 1"]);
    assert_one_line(&["merge", "--out", d, d], &[f, "line 1"]);
    let _ = std::fs::remove_dir_all(dir);
}

/// Sizes beyond the documented limits are refused before any work starts, naming the limit.
#[test]
fn sizes_beyond_the_limits_are_refused() {
    let out = scratch("limits");
    let o = out.to_str().unwrap();
    assert_one_line(&["reproduce", "--profile", "quick", "--threads", "100000", "--out", o], &["run.threads", "256"]);
    let cfg = out.join("big.toml");
    std::fs::write(&cfg, "[run]\nseeds = 100000000000000\n").unwrap();
    let c = cfg.to_str().unwrap();
    assert_one_line(&["train", "--config", c, "--kind", "cd", "--out", o], &["run.seeds", "1000"]);
    let arms = vec!["0.8"; 2000].join(",");
    assert_one_line(&["simulate", "--medium", "viscous", "--init", &arms, "--actions", "-"], &["at most 1024 spheres"]);
    let _ = std::fs::remove_dir_all(out);
}

/// Unknown job names and models are named.
#[test]
fn bad_job_names_are_named() {
    let dir = scratch("jobs");
    let d = dir.to_str().unwrap();
    std::fs::write(dir.join("config.toml"), include_str!("../../experiments/tests/data/tiny.toml")).unwrap();
    assert_one_line(&["evaluate", "--run", d, "--job", "cd-x", "--test", "fig4a"], &["--job cd-x"]);
    assert_one_line(
        &["train", "--profile", "quick", "--kind", "cd", "--model", "cubic", "--out", d],
        &["--model cubic"],
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// A job file of random bytes is reported as corrupt with its path, not as a missing shard.
#[test]
fn a_corrupt_job_file_is_named() {
    let dir = scratch("corrupt");
    std::fs::write(dir.join("config.toml"), include_str!("../../experiments/tests/data/tiny.toml")).unwrap();
    std::fs::create_dir_all(dir.join("jobs")).unwrap();
    let bytes: Vec<u8> = (0..300u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect();
    std::fs::write(dir.join("jobs/cd-s0.json"), bytes).unwrap();
    let out = dir.join("merged");
    let job = dir.join("jobs/cd-s0.json");
    assert_one_line(
        &["merge", "--out", out.to_str().unwrap(), dir.to_str().unwrap()],
        &[job.to_str().unwrap(), "not a job file"],
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// `microbot config` prints a profile resolved (every key, no `extends`): the text parses back
/// to the same configuration; a file extending it gets its keys; a bad base or key is one line
/// naming it.
#[test]
fn config_prints_the_resolved_profile() {
    let (code, out, err) = microbot(&["config", "--profile", "quick"], "");
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("extends"));
    let printed = experiments::ExperimentConfig::from_toml(&out).unwrap();
    assert_eq!(printed, experiments::ExperimentConfig::profile("quick").unwrap());
    let dir = scratch("config");
    let mine = dir.join("mine.toml");
    std::fs::write(&mine, "extends = \"quick\"\n[run]\nseeds = 2\n").unwrap();
    let (code, out, err) = microbot(&["config", "--config", mine.to_str().unwrap()], "");
    assert_eq!(code, 0, "{err}");
    let mine_cfg = experiments::ExperimentConfig::from_toml(&out).unwrap();
    assert_eq!((mine_cfg.run.seeds, mine_cfg.training.episodes), (2, 3000));
    std::fs::write(&mine, "extends = \"qiuck\"\n").unwrap();
    assert_one_line(&["config", "--config", mine.to_str().unwrap()], &["mine.toml", "extends", "qiuck"]);
    std::fs::write(&mine, "extends = \"quick\"\n[run]\nseedz = 2\n").unwrap();
    assert_one_line(&["config", "--config", mine.to_str().unwrap()], &["mine.toml", "seedz"]);
}

/// `microbot figures --report-only` rewrites REPORT.md from summary.json, config.toml and
/// timing.json alone: on a copy of the committed paper run it writes the committed REPORT.md
/// byte for byte, and touches no figure.
#[test]
fn report_only_rewrites_the_committed_report_from_its_summary() {
    let committed = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/paper");
    let dir = scratch("report-only");
    for f in ["summary.json", "config.toml", "timing.json"] {
        std::fs::copy(committed.join(f), dir.join(f)).unwrap();
    }
    let (code, out, err) = microbot(&["figures", "--out", dir.to_str().unwrap(), "--report-only"], "");
    assert_eq!(code, 0, "{err}");
    assert!(out.is_empty());
    let report = std::fs::read(dir.join("REPORT.md")).unwrap();
    assert!(report == std::fs::read(committed.join("REPORT.md")).unwrap(), "REPORT.md differs from the committed one");
    assert!(!dir.join("fig4a.svg").exists(), "no figure drawn");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The adaptive kind through the program: `train --kind adaptive` with a configuration that
/// has `[detection.adaptive]` (refused, by name, without), `evaluate` replays the test the job
/// ran (to the final displacement `train` printed), and `animate` films it.
#[test]
fn the_adaptive_kind_trains_evaluates_and_animates() {
    let dir = scratch("adaptive");
    let tiny = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/tests/data/tiny.toml");
    let config = dir.join("adaptive.toml");
    let text = std::fs::read_to_string(&tiny).unwrap() + "\n[detection.adaptive]\nprobe_steps = 20\n";
    std::fs::write(&config, text).unwrap();
    let (c, o) = (config.to_str().unwrap(), dir.join("run"));
    let out = o.to_str().unwrap();
    let t = tiny.to_str().unwrap();
    assert_one_line(&["train", "--config", t, "--kind", "adaptive", "--out", out], &["--kind adaptive", "cd"]);
    let (code, stdout, err) =
        microbot(&["train", "--config", c, "--kind", "adaptive", "--seed", "0", "--out", out], "");
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("job adaptive-s0") && stdout.contains("training detection delays"), "{stdout}");
    let (code, csv, err) = microbot(&["evaluate", "--run", out, "--job", "adaptive-s0", "--test", "fig4b"], "");
    assert_eq!(code, 0, "{err}");
    // `train` printed the test's final displacement to three decimals; the replay ends there.
    let printed = stdout.lines().find_map(|l| l.strip_prefix("fig4b: final displacement ")).unwrap();
    let last: f64 = csv.lines().last().unwrap().split(',').nth(2).unwrap().parse().unwrap();
    assert_eq!(format!("{last:.3}"), printed, "evaluate replays the job's test");
    let movie = dir.join("adaptive.svg");
    let args = ["animate", "--run", out, "--job", "adaptive-s0", "--test", "fig4b", "--steps", "40"];
    let (code, _, err) = microbot(&[&args[..], &["--out", movie.to_str().unwrap()]].concat(), "");
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&movie).unwrap().contains("adaptive-s0"));
    let _ = std::fs::remove_dir_all(&dir);
}
