//! `microbot reproduce --workers processes|threads`: each job in a worker process of its own
//! (`microbot job`, hidden) or on threads of one process — the same bytes either way, and a
//! worker's failure is reported.

mod common;
use common::microbot;

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("microbot-workers-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The tiny run with two worker processes and with two threads: every CSV, `summary.json`,
/// figure and movie is the same file; no job is counted as resumed.
#[test]
fn worker_processes_and_threads_write_the_same_bytes() {
    let config = scratch("config").join("tiny.toml");
    std::fs::write(&config, include_str!("../../experiments/tests/data/tiny.toml")).unwrap();
    let (p, t) = (scratch("processes"), scratch("threads"));
    for (dir, workers) in [(&p, "processes"), (&t, "threads")] {
        let args = ["reproduce", "--config", config.to_str().unwrap(), "--threads", "2", "--workers", workers];
        let (code, _, err) = microbot(&[&args[..], &["--out", dir.to_str().unwrap()]].concat(), "");
        assert_eq!(code, 0, "{workers}: {err}");
        assert!(err.contains("8 jobs (0 resumed)"), "{workers}: {err}");
    }
    for f in [
        "fig3a.csv",
        "fig3b.csv",
        "fig4a.csv",
        "fig4b.csv",
        "fig5.csv",
        "summary.json",
        "fig3a.svg",
        "fig4b.svg",
        "movie3.svg",
    ] {
        assert!(std::fs::read(p.join(f)).unwrap() == std::fs::read(t.join(f)).unwrap(), "{f} differs");
    }
    assert!(p.join("jobs/oracle-s0/ctx1.json").is_file(), "the worker saved the agent");
    // `figures --movies` films the movies again from the saved agent: the same bytes.
    std::fs::remove_file(p.join("movie3.svg")).unwrap();
    let (code, _, err) = microbot(&["figures", "--out", p.to_str().unwrap(), "--movies"], "");
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(p.join("movie3.svg")).unwrap() == std::fs::read(t.join("movie3.svg")).unwrap());

    // The baselines a worker saved replay and film like any agent: the oracle is told each
    // test segment's medium, so its context follows the schedule with zero delay.
    let run = p.to_str().unwrap();
    let (code, out, err) = microbot(&["evaluate", "--run", run, "--job", "oracle-s0", "--test", "fig4b"], "");
    assert_eq!(code, 0, "{err}");
    let mut context_of = std::collections::BTreeMap::new();
    for row in out.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        let (medium, context) = (cells[1].to_string(), cells[3].to_string());
        assert_eq!(context_of.entry(medium).or_insert(context.clone()), &context, "{row}");
    }
    assert_eq!(context_of.len(), 2, "both media met, each acted in by its own context: {context_of:?}");
    let contexts: std::collections::BTreeSet<_> = context_of.values().collect();
    assert_eq!(contexts.len(), 2, "{context_of:?}");
    // `--transitions` adds what the detector saw to the same trace: the first five columns are
    // the plain trace's, the displacement is the running sum of the rewards, and the stream is
    // one `microbot detect` reads as it is.
    let plain = microbot(&["evaluate", "--run", run, "--job", "cd-s0", "--test", "fig4b"], "").1;
    let (code, out, err) =
        microbot(&["evaluate", "--run", run, "--job", "cd-s0", "--test", "fig4b", "--transitions"], "");
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().next(), Some("step,medium,displacement,context,event,L1,L2,a1,a2,reward"));
    let (mut sum, mut rows) = (0.0f64, 0);
    for (row, plain_row) in out.lines().zip(plain.lines()).skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[..5].join(","), plain_row);
        sum += cells[9].parse::<f64>().unwrap();
        assert!((cells[2].parse::<f64>().unwrap() - sum).abs() < 1e-4, "{row}");
        let rates: Vec<f64> = cells[7..9].iter().map(|c| c.parse().unwrap()).collect();
        assert!(rates.iter().all(|r| r.abs() <= 1.0), "applied rates are clipped: {row}");
        rows += 1;
    }
    assert_eq!(rows, plain.lines().count() - 1);
    let (code, detected, err) =
        microbot(&["detect", "--input", "-", "--x", "L1,L2,a1,a2", "--y", "reward", "--preset", "mbcd"], &out);
    assert_eq!(code, 0, "{err}");
    assert_eq!(detected.lines().count(), out.lines().count());
    let movie = p.join("single.svg");
    let args = ["animate", "--run", run, "--job", "single-s0", "--test", "fig4b", "--steps", "20"];
    let (code, _, err) = microbot(&[&args[..], &["--out", movie.to_str().unwrap()]].concat(), "");
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&movie).unwrap().contains("<animate"), "a movie of the single policy");
    // The policy with a memory replays and films too: a row per test step, the same bits twice
    // (its window starts empty at every deployment).
    let history = ["evaluate", "--run", run, "--job", "history-s0", "--test", "fig4b"];
    let (code, first, err) = microbot(&history, "");
    assert_eq!(code, 0, "{err}");
    assert_eq!(first.lines().count(), 1 + 300);
    assert_eq!(microbot(&history, "").1, first);
    let movie = p.join("history.svg");
    let args = ["animate", "--run", run, "--job", "history-s0", "--test", "fig4b", "--steps", "20"];
    let (code, _, err) = microbot(&[&args[..], &["--out", movie.to_str().unwrap()]].concat(), "");
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&movie).unwrap().contains("<animate"), "a movie of the policy with memory");
    for dir in [config.parent().unwrap(), p.as_path(), t.as_path()] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// `microbot job` refuses a job its run folder does not have, on one line.
#[test]
fn a_worker_names_a_job_the_run_does_not_have() {
    let dir = scratch("job");
    std::fs::write(dir.join("config.toml"), include_str!("../../experiments/tests/data/tiny.toml")).unwrap();
    let (code, out, err) = microbot(&["job", "--run", dir.to_str().unwrap(), "--job", "cd-s7"], "");
    assert_ne!(code, 0);
    assert!(out.is_empty() && err.trim_end().lines().count() == 1, "{err}");
    assert!(err.contains("cd-s7") && err.contains("not a job"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

/// More seeds reuse the jobs of fewer: a job (kind, seed index) does not depend on how many seeds
/// the run has, so the tiny run with `run.seeds = 2` in the folder of a one-seed run trains only
/// the second seed's jobs, and writes the same bytes as a two-seed run from scratch.
#[test]
fn a_run_with_more_seeds_reuses_the_finished_ones() {
    let dir = scratch("more-seeds");
    let tiny = include_str!("../../experiments/tests/data/tiny.toml");
    let (one, two) = (dir.join("one.toml"), dir.join("two.toml"));
    std::fs::write(&one, tiny).unwrap();
    std::fs::write(&two, tiny.replace("seeds = 1", "seeds = 2")).unwrap();
    let (grown, fresh) = (dir.join("grown"), dir.join("fresh"));
    let run = |config: &std::path::Path, out: &std::path::Path| {
        let args =
            ["reproduce", "--config", config.to_str().unwrap(), "--threads", "2", "--out", out.to_str().unwrap()];
        let (code, _, err) = microbot(&args, "");
        assert_eq!(code, 0, "{err}");
        err
    };
    assert!(run(&one, &grown).contains("8 jobs (0 resumed)"));
    let err = run(&two, &grown);
    assert!(err.contains("16 jobs (8 resumed)"), "{err}");
    assert!(run(&two, &fresh).contains("16 jobs (0 resumed)"));
    for f in ["summary.json", "fig3a.csv", "fig4b.csv", "fig5.csv"] {
        assert!(std::fs::read(grown.join(f)).unwrap() == std::fs::read(fresh.join(f)).unwrap(), "{f} differs");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
