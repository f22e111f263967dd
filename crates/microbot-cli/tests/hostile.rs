//! Hostile input, subcommand by subcommand: every case is refused with exit status ≠ 0, one
//! line on standard error that names the offending argument, key, file or line, no panic,
//! nothing on standard output, no output file or folder left behind, and a bounded message
//! (a 50 MB cell or argument is not echoed back whole).
//!
//! The cases are tables, one per subcommand (configuration files through `train` and
//! `reproduce`); each test prints how many cases it ran (`--nocapture`).

mod common;
use common::{microbot, microbot_bytes};

use std::path::{Path, PathBuf};

/// Longest acceptable error line, in bytes.
const MAX_LINE: usize = 4096;

/// A fresh, empty scratch folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microbot-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names of everything under `dir`, sorted (to see that a refused command wrote nothing).
fn listing(dir: &Path) -> Vec<String> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            out.push(p.display().to_string());
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Run one hostile case inside `dir`: refused as the module doc says, `dir` unchanged.
fn refused(dir: &Path, args: &[&str], stdin: &str, needles: &[&str]) {
    let before = listing(dir);
    let (code, out, err) = microbot(args, stdin);
    let shown: Vec<String> = args.iter().map(|a| experiments::text::abbreviated(a)).collect();
    assert_ne!(code, 0, "{shown:?} succeeded");
    assert_ne!(code, 101, "{shown:?} panicked: {}", experiments::text::abbreviated(&err));
    assert!(out.is_empty(), "{shown:?} printed {}", experiments::text::abbreviated(&out));
    assert!(!err.contains("panicked"), "{shown:?}: {err}");
    assert!(err.len() <= MAX_LINE, "{shown:?}: a {}-byte message", err.len());
    assert_eq!(err.trim_end().lines().count(), 1, "{shown:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{shown:?}: `{err}` lacks `{n}`");
    }
    assert_eq!(listing(dir), before, "{shown:?} left files behind");
}

/// `microbot simulate`: options, the action table, sizes.
#[test]
fn simulate_refuses_hostile_input() {
    let dir = scratch("simulate");
    let d = dir.to_str().unwrap().to_string();
    let huge_cell = format!("a1,a2\n0,{}x\n", "9".repeat(50_000_000));
    let many_arms = vec!["0.8"; 2000].join(",");
    let long_value = "w".repeat(100_000);
    let base = ["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "-"];
    let with = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        v.extend(["--actions".into(), "-".into()]);
        v
    };
    let cases: Vec<(Vec<String>, String, Vec<&str>)> = vec![
        (
            with(&["simulate", "--medium", "viscous", "--radius", "-0.1", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["radius"],
        ),
        (
            with(&["simulate", "--medium", "viscous", "--radius", "NaN", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["radius"],
        ),
        (
            with(&["simulate", "--medium", "viscous", "--radius", "0.4", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["radius"],
        ),
        (with(&["simulate", "--medium", "viscous", "--radius", "big", "--init", "1,1"]), "".into(), vec!["--radius"]),
        (with(&["simulate", "--medium", "viscous", "--kt", "-1", "--init", "1,1"]), "a1,a2\n".into(), vec!["kt"]),
        (with(&["simulate", "--medium", "viscous", "--kt", "NaN", "--init", "1,1"]), "a1,a2\n".into(), vec!["kt"]),
        (with(&["simulate", "--medium", "viscous", "--kt", "1e400", "--init", "1,1"]), "a1,a2\n".into(), vec!["kt"]),
        (with(&["simulate", "--medium", "viscous", "--noise-seed", "3", "--init", "1,1"]), "".into(), vec!["--kt"]),
        (
            with(&["simulate", "--medium", "friction", "--friction", "-1,1,1", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["friction", "-1"],
        ),
        (
            with(&["simulate", "--medium", "friction", "--friction", "1,1", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["coefficients"],
        ),
        (
            with(&["simulate", "--medium", "friction", "--friction", "1,x,1", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["--friction", "`x`"],
        ),
        (
            with(&["simulate", "--medium", "viscous", "--friction", "1,1,1", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["--friction"],
        ),
        (with(&["simulate", "--medium", "water", "--init", "1,1"]), "".into(), vec!["water", "--medium"]),
        (with(&["simulate", "--medium", &long_value, "--init", "1,1"]), "".into(), vec!["--medium", "bytes"]),
        (with(&["simulate", "--medium", "mixed", "--init", "1,1"]), "a1,a2\n".into(), vec!["--contacts"]),
        (
            with(&["simulate", "--medium", "mixed", "--contacts", "f,q,s", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["--contacts", "`q`"],
        ),
        (
            with(&["simulate", "--medium", "viscous", "--contacts", "f,s,b", "--init", "1,1"]),
            "a1,a2\n".into(),
            vec!["--contacts"],
        ),
        (with(&["simulate", "--medium", "viscous", "--init", "1,1.3"]), "a1,a2\n".into(), vec!["arm 2 has length 1.3"]),
        (with(&["simulate", "--medium", "viscous", "--init", "1,x"]), "a1,a2\n".into(), vec!["--init", "`x`"]),
        (with(&["simulate", "--medium", "viscous", "--init", "1"]), "a1\n".into(), vec!["sphere"]),
        (
            {
                let mut v: Vec<String> = ["simulate", "--medium", "viscous", "--init"].map(String::from).to_vec();
                v.extend([many_arms.clone(), "--actions".into(), "-".into()]);
                v
            },
            "".into(),
            vec!["at most 1024 spheres"],
        ),
        (with(&["simulate", "--medium", "viscous"]), "".into(), vec!["required", "--init"]),
        (base.map(String::from).to_vec(), "a1\n0\n".into(), vec!["expected columns a1,a2"]),
        (base.map(String::from).to_vec(), "a1,a1\n0,0\n".into(), vec!["`a1` is named twice"]),
        (base.map(String::from).to_vec(), "a1,a2\n0,zero\n".into(), vec!["line 2, column `a2`"]),
        (base.map(String::from).to_vec(), "a1,a2\n0,inf\n".into(), vec!["line 2", "`inf`"]),
        (base.map(String::from).to_vec(), "a1,a2\n0,1\n0\n".into(), vec!["line 3"]),
        (base.map(String::from).to_vec(), "".into(), vec!["standard input", "header"]),
        (base.map(String::from).to_vec(), huge_cell, vec!["line 2, column `a2`", "(50000001 bytes)"]),
        (
            ["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "/no/such/file.csv"]
                .map(String::from)
                .to_vec(),
            "".into(),
            vec!["/no/such/file.csv"],
        ),
        (
            vec![
                "simulate".into(),
                "--medium".into(),
                "viscous".into(),
                "--init".into(),
                "1,1".into(),
                "--actions".into(),
                d.clone(),
            ],
            "".into(),
            vec![d.as_str()],
        ),
    ];
    for (args, stdin, needles) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&dir, &args, stdin, needles);
    }
    println!("simulate: {} cases", cases.len() + 1);
    // Input that is not UTF-8 is named with its line.
    let (code, out, err) = microbot_bytes(&base, b"a1,a2\n0,\xff\xfe\n");
    assert!(code != 0 && code != 101 && out.is_empty() && err.contains("line 2"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

/// `microbot detect`: columns, detector parameters, the size of the feature map.
#[test]
fn detect_refuses_hostile_input() {
    let dir = scratch("detect");
    let csv = "a,b\n1,2\n";
    let wide_x = (0..300).map(|i| format!("c{i}")).collect::<Vec<_>>().join(",");
    let wide_csv = format!("{wide_x},y\n");
    let cases: Vec<(Vec<&str>, &str, Vec<&str>)> = vec![
        (vec!["detect", "--input", "-", "--x", "a", "--y", "c"], csv, vec!["column `c`", "--y"]),
        (vec!["detect", "--input", "-", "--x", "z", "--y", "b"], csv, vec!["column `z`", "--x"]),
        (vec!["detect", "--input", "-", "--x", "a,a", "--y", "b"], csv, vec!["--x", "`a` is named twice"]),
        (vec!["detect", "--input", "-", "--x", "", "--y", "b"], csv, vec!["--x and --y"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--threshold", "0"], csv, vec!["threshold"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--threshold", "-5"], csv, vec!["threshold", "-5"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--threshold", "NaN"], csv, vec!["threshold"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--kappa", "-2"], csv, vec!["kappa", "-2"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--sigma-max", "-1"], csv, vec!["sigma_max", "-1"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--min-samples", "-1"], csv, vec!["--min-samples"]),
        (vec!["detect", "--input", "-", "--y", "b", "--false-alarm-rate", "0"], csv, vec!["--false-alarm-rate"]),
        (vec!["detect", "--input", "-", "--y", "b", "--false-alarm-rate", "2"], csv, vec!["--false-alarm-rate"]),
        (vec!["detect", "--input", "-", "--y", "b", "--false-alarm-rate", "NaN"], csv, vec!["--false-alarm-rate"]),
        (
            vec!["detect", "--input", "-", "--y", "b", "--false-alarm-rate", "1e-3", "--kappa", "0.5"],
            csv,
            vec!["kappa", "0.5"],
        ),
        (
            vec!["detect", "--input", "-", "--y", "b", "--false-alarm-rate", "1e-3", "--threshold", "5"],
            csv,
            vec!["--threshold"],
        ),
        (vec!["detect", "--input", "-", "--y", "b", "--preset", "robot"], csv, vec!["--preset"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--likelihood-on", "a"], csv, vec!["--likelihood-on"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b", "--degree", "9"], csv, vec!["--degree", "8"]),
        (vec!["detect", "--input", "-", "--x", &wide_x, "--y", "y", "--degree", "3"], &wide_csv, vec!["2048"]),
        (vec!["detect", "--input", "/no/such.csv", "--x", "a", "--y", "b"], "", vec!["/no/such.csv"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b"], "a,b,a\n1,2,3\n", vec!["`a` is named twice"]),
        (vec!["detect", "--input", "-", "--x", "a", "--y", "b"], "a,b\n1,nan\n", vec!["line 2, column `b`"]),
        // --x may be left out (a stream without inputs); --y may not.
        (vec!["detect", "--input", "-", "--x", "a"], csv, vec!["required", "--y"]),
        (vec!["detect", "--input", "-", "--y", "c"], csv, vec!["column `c`", "--y"]),
        // --time and --skip-bad: a column that is not there, a blank name, a column already used
        // as data, a malformed row (never skipped: a broken file, not a bad cell), a flag value.
        (vec!["detect", "--input", "-", "--y", "b", "--time", "when"], csv, vec!["column `when`", "--time"]),
        (vec!["detect", "--input", "-", "--y", "b", "--time", ""], csv, vec!["--time must name a column"]),
        (vec!["detect", "--input", "-", "--y", "b", "--time", "b"], csv, vec!["--time"]),
        (vec!["detect", "--input", "-", "--y", "b", "--skip-bad"], "a,b\n1,2,3\n", vec!["line 2", "3 fields"]),
        (vec!["detect", "--input", "-", "--y", "b", "--skip-bad=yes"], csv, vec!["--skip-bad"]),
    ];
    for (args, stdin, needles) in &cases {
        refused(&dir, args, stdin, needles);
    }
    println!("detect: {} cases", cases.len());
    let _ = std::fs::remove_dir_all(dir);
}

/// A configuration file with one hostile value, run through `train` and `reproduce`: refused
/// before any work starts, the key named.
#[test]
fn configurations_with_hostile_values_are_refused() {
    let dir = scratch("toml");
    let cfg = dir.join("bad.toml");
    let c = cfg.to_str().unwrap().to_string();
    let out = dir.join("out");
    let o = out.to_str().unwrap().to_string();
    let long_key = format!("[run]\n{} = 1\n", "k".repeat(100_000));
    let cases: Vec<(String, Vec<&str>)> = vec![
        ("[run]\ncolour = 1\n".into(), vec!["colour", "line 2"]),
        ("[runs]\nseeds = 1\n".into(), vec!["runs"]),
        ("[run]\nseeds = -1\n".into(), vec!["line 2"]),
        ("[run]\nseeds = \"five\"\n".into(), vec!["line 2"]),
        ("[run]\nseeds = 0\n".into(), vec!["run.seeds"]),
        ("[run]\nseeds = 100000000000000\n".into(), vec!["run.seeds", "1000"]),
        ("[run]\nthreads = 100000\n".into(), vec!["run.threads", "256"]),
        ("[training]\nepisodes = 0\n".into(), vec!["training.episodes"]),
        ("[training]\nepisodes = 1000000000000\n".into(), vec!["training.episodes", "at most"]),
        ("[training]\nepisode_steps = 1000000000000\n".into(), vec!["training.episode_steps", "at most"]),
        ("[training]\nupdate_every = 1\n".into(), vec!["training.update_every"]),
        ("[training]\ncycle = [\"honey\"]\n".into(), vec!["training.cycle[0]", "honey"]),
        ("[training]\ncycle = []\n".into(), vec!["training.cycle"]),
        ("[training]\nfirst_medium = \"viscous\"\n".into(), vec!["first_medium"]),
        ("media = []\n".into(), vec!["media"]),
        ("spheres = 1000000\n".into(), vec!["spheres"]),
        (format!("[[media]]\nname = \"v\"\nkind = \"viscous\"\n{}", "[[media]]\nname = \"w\"\nkind = \"viscous\"\n".repeat(64)), vec!["media", "at most 64"]),
        ("[[media]]\nname = \"x\"\nkind = \"plasma\"\n".into(), vec!["plasma"]),
        ("[[media]]\nname = \"x\"\nkind = \"interface\"\nboundaries = [0.0]\nregions = [\"fluid\"]\n".into(), vec!["media[0]", "regions"]),
        (format!("[[media]]\nname = \"x\"\nkind = \"interface\"\nboundaries = [{}]\nregions = [\"fluid\"]\n", (0..2000).map(|i| i.to_string()).collect::<Vec<_>>().join(",")), vec!["media[0]", "boundaries", "at most"]),
        ("[[media]]\nname = \"x\"\nkind = \"friction\"\ncoefficients = [1.0]\n".into(), vec!["media[0]", "coefficients"]),
        ("[ppo]\nactor_hidden = [1000000000]\n".into(), vec!["actor_hidden", "4096"]),
        ("[ppo]\ncritic_hidden = [0]\n".into(), vec!["critic_hidden"]),
        (
            "[ppo]\ncritic_hidden = [64, 64, 64, 64, 64, 64, 64, 64, 64, 64, 64, 64, 64, 64, 64, 64, 64]\n".into(),
            vec!["critic_hidden", "16"],
        ),
        ("[ppo]\nepochs = 1000000000\n".into(), vec!["epochs", "1000"]),
        ("[ppo]\nlearning_rate = nan\n".into(), vec!["learning_rate"]),
        ("[ppo]\nminibatch_size = 100000\n".into(), vec!["ppo.minibatch_size"]),
        ("[ppo]\nbackend = \"cuda\"\n".into(), vec!["cuda"]),
        ("[ppo]\nactivation = \"sigmoid\"\n".into(), vec!["sigmoid"]),
        ("[robot]\nradius = 0.5\n".into(), vec!["radius"]),
        ("[robot]\nquadrature_nodes = 1000\n".into(), vec!["quadrature_nodes"]),
        ("[robot]\ndt = inf\n".into(), vec!["dt"]),
        ("[detection.detector]\nthreshold = -1.0\n".into(), vec!["threshold"]),
        ("[detection.ensemble]\nmembers = 1000\n".into(), vec!["detection.ensemble", "members"]),
        ("[detection.ensemble]\nhidden = [1000000]\n".into(), vec!["detection.ensemble", "hidden"]),
        ("[detection.ensemble]\ncapacity = 1000000000000\n".into(), vec!["detection.ensemble", "capacity"]),
        ("[detection.ensemble]\nmemory = \"oldest\"\n".into(), vec!["oldest"]),
        (
            "[detection.partial_model]\nkind = \"polynomial\"\ndegree = 40\n".into(),
            vec!["detection.partial_model.degree"],
        ),
        ("[detection.partial_model]\nkind = \"oracle\"\n".into(), vec!["oracle"]),
        ("[detection]\nablation = [{ kind = \"ensemble\" }]\n".into(), vec!["detection.ablation[0]"]),
        ("[detection]\nnew_context_policy = \"clone\"\n".into(), vec!["clone"]),
        ("[evaluation]\nscore_states = 1000000000\n".into(), vec!["evaluation.score_states", "100000"]),
        ("[evaluation]\nsteps = 1000000000000\n".into(), vec!["evaluation.steps", "at most"]),
        (
            "[[evaluation.tests]]\nname = \"t\"\ntitle = \"t\"\nschedule = { kind = \"cycle\", segments = [[\"viscous\", 0]] }\n".into(),
            vec!["evaluation.tests[0].schedule.segments"],
        ),
        (
            "[[evaluation.tests]]\nname = \"t\"\ntitle = \"t\"\nschedule = { kind = \"random\", media = [\"viscous\"], seed = 1, min_segment = 10, max_segment = 5 }\n".into(),
            vec!["evaluation.tests[0].schedule", "min_segment"],
        ),
        (
            "[[evaluation.tests]]\nname = \"t\"\ntitle = \"t\"\nschedule = { kind = \"random\", media = [\"viscous\"], seed = 1, min_segment = 1, max_segment = 5 }\n[evaluation]\nsteps = 100000000\n".into(),
            vec!["min_segment", "at most"],
        ),
        (
            "[[evaluation.tests]]\nname = \"fig3b\"\ntitle = \"t\"\nschedule = { kind = \"fixed\", medium = \"viscous\" }\n".into(),
            vec!["evaluation.tests[0].name", "taken"],
        ),
        (
            "[[evaluation.tests]]\nname = \"../x\"\ntitle = \"t\"\nschedule = { kind = \"fixed\", medium = \"viscous\" }\n".into(),
            vec!["evaluation.tests[0].name"],
        ),
        ("[evaluation]\nstart_x = 1e300\n".into(), vec!["evaluation.start_x"]),
        ("[run\nseeds = 1\n".into(), vec!["line 1"]),
        (long_key, vec!["bytes", "line 2"]),
    ];
    for (text, needles) in &cases {
        std::fs::write(&cfg, text).unwrap();
        let needles: Vec<&str> = needles.iter().copied().chain([c.as_str()]).collect();
        let needles = &needles;
        refused(&dir, &["train", "--config", &c, "--kind", "cd", "--out", &o], "", needles);
        refused(&dir, &["reproduce", "--config", &c, "--out", &o], "", needles);
    }
    println!("configuration files: {} cases (each through train and reproduce)", 2 * cases.len());
    let _ = std::fs::remove_dir_all(dir);
}

/// `microbot reproduce` and `microbot train`: options, files, the output folder.
#[test]
fn reproduce_and_train_refuse_hostile_options() {
    let dir = scratch("runs");
    let o = dir.join("out");
    let o = o.to_str().unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let f = file.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["reproduce", "--profile", "quick", "--threads", "100000", "--out", o], vec!["run.threads", "256"]),
        (vec!["reproduce", "--profile", "quick", "--threads", "-1", "--out", o], vec!["--threads"]),
        (vec!["reproduce", "--profile", "fast", "--out", o], vec!["fast", "--profile"]),
        (vec!["reproduce", "--profile", "quick", "--config", "x.toml", "--out", o], vec!["--config"]),
        (vec!["reproduce", "--config", "/no/such.toml", "--out", o], vec!["/no/such.toml"]),
        (vec!["reproduce", "--profile", "quick", "--shard", "0/5", "--out", o], vec!["shard"]),
        (vec!["reproduce", "--profile", "quick", "--shard", "3/2", "--out", o], vec!["shard"]),
        (vec!["reproduce", "--profile", "quick", "--shard", "1/0", "--out", o], vec!["shard"]),
        (vec!["reproduce", "--profile", "quick", "--shard", "half", "--out", o], vec!["half"]),
        (vec!["reproduce", "--profile", "quick", "--out", f], vec![f]),
        (vec!["train", "--profile", "quick", "--out", o], vec!["required", "--kind"]),
        (vec!["train", "--profile", "quick", "--kind", "robot", "--out", o], vec!["robot", "--kind"]),
        (vec!["train", "--profile", "quick", "--kind", "cd", "--seed", "5", "--out", o], vec!["--seed 5", "run.seeds"]),
        (vec!["train", "--profile", "quick", "--kind", "cd", "--seed", "-1", "--out", o], vec!["--seed"]),
        (vec!["train", "--profile", "quick", "--kind", "cd", "--model", "cubic", "--out", o], vec!["--model cubic"]),
        (vec!["train", "--profile", "quick", "--kind", "cd", "--model", "polynomial99", "--out", o], vec!["degree"]),
        (
            vec!["train", "--profile", "quick", "--kind", "viscous_specialist", "--model", "ensemble", "--out", o],
            vec!["--model"],
        ),
        (vec!["train", "--profile", "quick", "--kind", "cd", "--out", f], vec![f]),
        (vec!["frobnicate"], vec!["frobnicate"]),
    ];
    for (args, needles) in &cases {
        refused(&dir, args, "", needles);
    }
    println!("reproduce and train: {} cases", cases.len());
    let _ = std::fs::remove_dir_all(dir);
}

/// `microbot evaluate`, `figures` and `merge` on folders that are missing, empty, broken or
/// hold something else.
#[test]
fn evaluate_figures_and_merge_refuse_bad_folders() {
    let dir = scratch("folders");
    let run = dir.join("run");
    std::fs::create_dir_all(run.join("jobs")).unwrap();
    std::fs::write(run.join("config.toml"), include_str!("../../experiments/tests/data/tiny.toml")).unwrap();
    let r = run.to_str().unwrap();
    let job_dir = run.join("jobs/cd-s0");
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = empty.to_str().unwrap();
    let broken = dir.join("broken");
    std::fs::create_dir_all(&broken).unwrap();
    std::fs::write(broken.join("config.toml"), "[run\nseeds = 1\n").unwrap();
    let b = broken.to_str().unwrap();
    let other = dir.join("other");
    std::fs::create_dir_all(other.join("jobs")).unwrap();
    std::fs::write(
        other.join("config.toml"),
        include_str!("../../experiments/tests/data/tiny.toml").replace("seeds = 1", "seeds = 2"),
    )
    .unwrap();
    let ot = other.to_str().unwrap();
    let merged = dir.join("merged");
    let m = merged.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<String>)> = vec![
        (vec!["evaluate", "--run", "/no/such/run", "--job", "cd-s0"], vec!["/no/such/run/config.toml".into()]),
        (vec!["evaluate", "--run", e, "--job", "cd-s0"], vec![format!("{e}/config.toml")]),
        (vec!["evaluate", "--run", b, "--job", "cd-s0"], vec![format!("{b}/config.toml"), "line 1".into()]),
        (vec!["evaluate", "--run", r, "--job", "cd-x"], vec!["--job cd-x".into()]),
        (vec!["evaluate", "--run", r, "--job", "../../etc/passwd"], vec!["--job ../../etc/passwd".into()]),
        (vec!["evaluate", "--run", r, "--job", "cd-s0"], vec![job_dir.display().to_string()]),
        (vec!["evaluate", "--run", r, "--job", "cd-s0", "--test", "fig9"], vec!["fig9".into(), "--test".into()]),
        (vec!["evaluate", "--run", r, "--job", "cd-s0", "--steps", "0"], vec!["evaluation.steps".into()]),
        (
            vec!["evaluate", "--run", r, "--job", "cd-s0", "--steps", "1000000000000"],
            vec!["evaluation.steps".into(), "at most".into()],
        ),
        (vec!["figures", "--out", "/no/such/run"], vec!["/no/such/run".into()]),
        (vec!["figures", "--out", e], vec![e.into()]),
        (vec!["figures", "--out", b], vec![format!("{b}/config.toml")]),
        (vec!["merge", "--out", m], vec!["required".into()]),
        (vec!["merge", "--out", m, "/no/such/shard"], vec!["/no/such/shard".into()]),
        (vec!["merge", "--out", m, b], vec![format!("{b}/config.toml"), "line 1".into()]),
        (vec!["merge", "--out", m, r, ot], vec![ot.into()]),
        (vec!["merge", "--out", m, r], vec!["shard".into()]),
    ];
    for (args, needles) in &cases {
        let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
        refused(&dir, args, "", &needles);
    }
    println!("evaluate, figures, merge: {} cases", cases.len());
    let _ = std::fs::remove_dir_all(dir);
}

/// `animate` of a prescribed gait on friction, from standard input, with `extra` options.
fn g<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["animate", "--medium", "friction", "--init", "1,1", "--actions", "-"];
    v.extend_from_slice(extra);
    v
}

/// `microbot animate`: a gait or an agent, and the movie's options.
#[test]
fn animate_refuses_hostile_input() {
    let dir = scratch("animate");
    let run = dir.join("run");
    std::fs::create_dir_all(run.join("jobs")).unwrap();
    std::fs::write(run.join("config.toml"), include_str!("../../experiments/tests/data/tiny.toml")).unwrap();
    let r = run.to_str().unwrap();
    let svg = dir.join("never.svg");
    let o = svg.to_str().unwrap();
    let gait = "a1,a2\n-1,0\n1,-1\n";
    let cases: Vec<(Vec<&str>, &str, Vec<&str>)> = vec![
        (vec!["animate", "--out", o], "", vec!["--actions", "--run"]),
        (vec!["animate", "--actions", "-", "--out", o], gait, vec!["--init"]),
        (vec!["animate", "--actions", "-", "--init", "1,1", "--out", o], gait, vec!["--medium"]),
        (vec!["animate", "--run", r, "--out", o], "", vec!["--job"]),
        (vec!["animate", "--job", "cd-s0", "--out", o], "", vec!["--run"]),
        (vec!["animate", "--run", r, "--job", "cd-s0", "--out", o], "", vec!["--test or --medium"]),
        (
            vec!["animate", "--run", r, "--job", "cd-s0", "--test", "fig4a", "--medium", "viscous", "--out", o],
            "",
            vec!["--test", "--medium"],
        ),
        (vec!["animate", "--run", r, "--job", "cd-s0", "--medium", "mixed", "--out", o], "", vec!["--medium mixed"]),
        (vec!["animate", "--run", r, "--job", "cd-q", "--medium", "viscous", "--out", o], "", vec!["--job cd-q"]),
        (vec!["animate", "--run", r, "--job", "cd-s0", "--medium", "viscous", "--out", o], "", vec!["jobs/cd-s0"]),
        (
            vec!["animate", "--run", r, "--job", "cd-s0", "--medium", "viscous", "--steps", "0", "--out", o],
            "",
            vec!["--steps"],
        ),
        (
            vec!["animate", "--run", r, "--job", "cd-s0", "--medium", "viscous", "--steps", "100000000", "--out", o],
            "",
            vec!["--steps", "20000"],
        ),
        (
            vec!["animate", "--run", r, "--job", "cd-s0", "--medium", "viscous", "--init", "1,1", "--out", o],
            "",
            vec!["--init"],
        ),
        (g(&["--frames-per-step", "0", "--out", o]), gait, vec!["frames_per_step"]),
        (g(&["--frames-per-step", "-3", "--out", o]), gait, vec!["--frames-per-step"]),
        (g(&["--zoom", "-1", "--out", o]), gait, vec!["zoom"]),
        (g(&["--zoom", "NaN", "--out", o]), gait, vec!["zoom"]),
        (g(&["--seconds-per-step", "0", "--out", o]), gait, vec!["seconds_per_step"]),
        (g(&["--width", "5", "--out", o]), gait, vec!["width"]),
        (g(&["--frame", "9", "--out", o]), gait, vec!["--frame 9", "0 to 8"]),
        (g(&["--out", o]), "a1,a2\n", vec!["empty"]),
        (g(&["--out", o]), "a1,a2\n0,x\n", vec!["line 2, column `a2`"]),
        (g(&["--out", "/no/such/folder/m.svg"]), gait, vec!["/no/such/folder/m.svg"]),
    ];
    for (args, stdin, needles) in &cases {
        refused(&dir, args, stdin, needles);
    }
    println!("animate: {} cases", cases.len());
    let _ = std::fs::remove_dir_all(dir);
}

/// A reader that stops early closes the pipe: the program stops quietly (exit 0, no panic, no
/// error), as `head` expects.
#[test]
fn a_closed_pipe_is_not_an_error() {
    use std::io::{BufRead, BufReader, Write};
    use std::process::{Command, Stdio};
    let actions: String = std::iter::once("a1,a2\n".to_string())
        .chain((0..200_000).map(|k| format!("{},0\n", if k % 2 == 0 { 1 } else { -1 })))
        .collect();
    let mut child = Command::new(env!("CARGO_BIN_EXE_microbot"))
        .args(["simulate", "--medium", "viscous", "--init", "0.8,0.8", "--actions", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(actions.as_bytes()).unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap(); // then dropped: the pipe closes
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(first, "step,x1,x2,x3,L1,L2,reward\n");
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
}
