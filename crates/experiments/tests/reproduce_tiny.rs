//! The whole reproduction pipeline at a tiny scale (`tests/data/tiny.toml`): every output of
//! the contract is written; the outputs do not depend on the thread count, on an interruption
//! and resumption, or on running in shards; the figures are redrawn from the saved files alone;
//! a saved agent evaluated again acts and detects exactly as in the reproduction.

use std::path::{Path, PathBuf};

use experiments::agent::{self, Agent};
use experiments::config::{Experiment, ExperimentConfig};
use experiments::jobs::{AgentKind, Job};
use experiments::outputs::{EpisodeRow, GaitRow, TraceRow};
use experiments::reproduce::{self, Shard};

const DATA: [&str; 7] = ["fig3a.csv", "fig3b.csv", "fig3c.csv", "fig4a.csv", "fig4b.csv", "fig5.csv", "summary.json"];
const SVGS: [&str; 6] = ["fig3a.svg", "fig3b.svg", "fig3c.svg", "fig4a.svg", "fig4b.svg", "fig5.svg"];
/// Made from the saved agent, not from the CSV/JSON.
const MOVIES: [&str; 3] = ["movie1.svg", "movie2.svg", "movie3.svg"];

/// The baselines, which came after tests/data/tiny-expected was written.
const BASELINES: [&str; 4] = ["single", "oracle", "history", "oracle_fresh"];

fn tiny(threads: usize) -> Experiment {
    let mut cfg = ExperimentConfig::from_toml(include_str!("data/tiny.toml")).unwrap();
    cfg.run.threads = threads;
    cfg.check().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microbot-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

fn assert_same_outputs(a: &Path, b: &Path) {
    for f in DATA.iter().chain(&SVGS).chain(&MOVIES) {
        assert!(read(a, f) == read(b, f), "{f} differs between {} and {}", a.display(), b.display());
    }
}

#[test]
fn tiny_reproduction_is_complete_deterministic_resumable_and_shardable() {
    let serial = scratch("serial");
    let timing = reproduce::reproduce(&tiny(1), &serial, None).unwrap();
    // Three agents, the four baselines (single, oracle, history, oracle_fresh) and one ablation
    // of the detecting agent (kinematic partial model).
    assert_eq!((timing.jobs.len(), timing.resumed.len()), (8, 0));
    assert!(serial.join("jobs/cd+kinematic1-s0.json").is_file());
    // Every detecting job's detector cost is recorded.
    assert_eq!(timing.detectors.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(), ["cd+kinematic1-s0", "cd-s0"]);
    for f in DATA.iter().chain(&SVGS).chain(&MOVIES).chain(&["REPORT.md", "config.toml", "timing.json"]) {
        assert!(serial.join(f).is_file(), "{f} missing");
    }
    let report = String::from_utf8(read(&serial, "REPORT.md")).unwrap();
    for m in MOVIES {
        assert!(report.contains(&format!("]({m})")), "REPORT.md shows {m}");
        roxmltree::Document::parse(&String::from_utf8(read(&serial, m)).unwrap()).expect("well-formed SVG");
    }
    assert!(report.contains("SMOKE RUN"), "a smoke run is labelled as such");
    // Regression: the output contract is byte for byte what the code wrote before the media
    // and schedules came from configuration (tests/data/tiny-expected, written by the two-media
    // code at commit 25b87bf): the baselines added rows of their own and changed no other
    // kind's bit (the oracle's rows changed when its learners began as copies).
    let expected = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny-expected");
    for f in DATA.iter().filter(|f| f.ends_with(".csv")) {
        let text = String::from_utf8(read(&serial, f)).unwrap();
        let baseline = |l: &&str| BASELINES.iter().any(|b| l.starts_with(&format!("{b},")));
        let others: String = text.lines().filter(|l| !baseline(l)).map(|l| format!("{l}\n")).collect();
        assert!(others.as_bytes() == read(&expected, f), "{f} differs from tests/data/tiny-expected/{f}");
        for kind in BASELINES {
            assert!(text.lines().any(|l| l.starts_with(&format!("{kind},"))), "{f} has rows of {kind}");
        }
    }
    // summary.json: every number of the earlier summary is unchanged; the baselines and the
    // paired comparisons are new keys.
    let mut now: serde_json::Value = serde_json::from_slice(&read(&serial, "summary.json")).unwrap();
    assert!(now["paired"].as_array().is_some_and(|p| !p.is_empty()), "paired comparisons");
    now.as_object_mut().unwrap().remove("paired");
    // Failed seeds, a new key: the seeds below half the specialist's median in a trained medium
    // whose specialist earns a positive reward (tiny agents barely learn: most fail).
    let failed = now.as_object_mut().unwrap().remove("failed_seeds").expect("failed_seeds");
    let reward = |k: &str| now["episode_reward"][k]["per_seed"][0].as_f64().unwrap();
    for m in ["viscous", "friction"] {
        let reference = reward(&format!("{m}_specialist"));
        for k in std::iter::once("cd").chain(BASELINES) {
            let key = format!("{k}_in_{m}");
            let fails = reference > 0.0 && reward(&key) < 0.5 * reference;
            assert_eq!(failed.get(&key).is_some(), fails, "{key}: {failed}");
        }
    }
    for map in ["episode_reward", "final_training_reward"] {
        now[map].as_object_mut().unwrap().retain(|k, _| !BASELINES.iter().any(|b| k.starts_with(&format!("{b}_"))));
    }
    for test in ["fig4a", "fig4b", "fig5"] {
        let t = now[test].as_object_mut().unwrap();
        assert!(BASELINES.iter().all(|b| t.remove(*b).is_some()), "{test} has the baselines");
        // Each test's own false alarms came later than the regression file.
        let fa = t.remove("false_alarms").expect("each test has its false alarms");
        assert!(fa["stationary_steps"].as_u64().unwrap() > 0, "{test}: {fa}");
    }
    let before: serde_json::Value = serde_json::from_slice(&read(&expected, "summary.json")).unwrap();
    assert_eq!(now, before, "summary.json's earlier numbers are unchanged");

    // The summary carries the fields other tools read.
    let s: serde_json::Value = serde_json::from_slice(&read(&serial, "summary.json")).unwrap();
    for k in ["viscous_specialist", "friction_specialist", "cd_in_viscous", "cd_in_friction"] {
        for f in ["mean", "std", "per_seed"] {
            assert!(!s["episode_reward"][k][f].is_null(), "episode_reward.{k}.{f}");
        }
    }
    assert_eq!(s["contexts_created"].as_array().unwrap().len(), 1);
    for f in ["median", "p95", "max", "all"] {
        assert!(s["detection_delay_steps"].get(f).is_some(), "detection_delay_steps.{f}");
    }
    assert!(s["false_alarms"]["count"].is_u64() && s["false_alarms"]["stationary_steps"].is_u64());
    // One row of the partial-model table per model, the configured (learned) one first.
    let models: Vec<&str> =
        s["partial_models"].as_array().unwrap().iter().map(|m| m["model"].as_str().unwrap()).collect();
    assert_eq!(models, ["ensemble", "kinematic1"]);
    assert!(report.contains("## Partial models") && report.contains("`kinematic1`"));
    for fig in ["fig4a", "fig4b", "fig5"] {
        for k in ["cd", "viscous_specialist", "friction_specialist"].into_iter().chain(BASELINES) {
            assert!(s[fig][k]["mean"].is_f64() && s[fig][k]["per_seed"].is_array(), "{fig}.{k}");
        }
    }
    // The detecting agent against each other kind in each test and each medium's reward.
    let paired = s["paired"].as_array().unwrap();
    assert_eq!(paired.len(), (3 + 2) * 6);
    assert!(paired.iter().all(|c| c["verdict"] == "undetermined"), "one seed: no interval, no verdict");
    assert!(report.contains("## Does detection pay? Paired comparisons"));
    // fig3a: one row per training episode of each of the seven agents.
    let fig3a = String::from_utf8(read(&serial, "fig3a.csv")).unwrap();
    assert_eq!(fig3a.lines().count(), 1 + 7 * 40);
    // Every CSV reads back into its row type of the output contract (the one definition of
    // its columns), with the header the type declares.
    fn rows<T: serde::de::DeserializeOwned>(dir: &Path, file: &str, header: &str) -> Vec<T> {
        let mut rd = csv::Reader::from_path(dir.join(file)).unwrap();
        assert_eq!(rd.headers().unwrap().iter().collect::<Vec<_>>().join(","), header, "{file}");
        rd.deserialize().collect::<Result<Vec<T>, _>>().unwrap()
    }
    let episodes: Vec<EpisodeRow> = rows(&serial, "fig3a.csv", EpisodeRow::HEADER);
    assert_eq!(episodes.len(), 7 * 40);
    assert!(episodes.iter().all(|r| r.medium == "viscous" || r.medium == "friction"));
    let gait = GaitRow::read(&serial.join("fig3b.csv")).unwrap();
    assert_eq!(gait.len(), 7 * 11); // gait_steps = 10, plus the initial state
    assert!(gait.iter().all(|g| g.arms.len() == 2));
    for f in ["fig4a.csv", "fig4b.csv", "fig5.csv"] {
        let trace: Vec<TraceRow> = rows(&serial, f, &TraceRow::header());
        assert_eq!(trace.len(), 7 * 300, "{f}");
    }

    // A second run into a folder that a run holds is refused, naming the reason.
    {
        let _held = experiments::fsio::lock_folder(&serial).unwrap();
        let err = reproduce::reproduce(&tiny(1), &serial, None).unwrap_err().to_string();
        assert!(err.contains("another microbot run"), "{err}");
    }

    // Two worker threads: bit-identical outputs.
    let parallel = scratch("parallel");
    reproduce::reproduce(&tiny(2), &parallel, None).unwrap();
    assert_same_outputs(&serial, &parallel);

    // Interrupted after two jobs (the third job's file is gone, a killed writer's temporaries
    // are left behind): the rerun trains only that job, removes the temporaries and the outputs
    // are identical.
    std::fs::remove_file(serial.join("jobs/friction_specialist-s0.json")).unwrap();
    let stale = [serial.join("fig4a.svg.tmp3272-0"), serial.join("jobs/cd-s0/ctx0.json.tmp3272-5")];
    for f in &stale {
        std::fs::write(f, "half a file").unwrap();
    }
    for f in DATA.iter().chain(&SVGS).chain(&MOVIES) {
        std::fs::remove_file(serial.join(f)).unwrap();
    }
    let timing = reproduce::reproduce(&tiny(1), &serial, None).unwrap();
    assert_eq!(timing.resumed.len(), 7);
    assert!(stale.iter().all(|f| !f.exists()), "stale temporaries are removed");
    assert_same_outputs(&serial, &parallel);

    // Shards 1/2 and 2/2, merged.
    let (s1, s2, merged) = (scratch("shard1"), scratch("shard2"), scratch("merged"));
    reproduce::reproduce(&tiny(1), &s1, Some(Shard { index: 1, count: 2 })).unwrap();
    reproduce::reproduce(&tiny(1), &s2, Some(Shard { index: 2, count: 2 })).unwrap();
    assert!(!s1.join("fig3a.csv").exists(), "a shard writes only its jobs");
    let missing = reproduce::merge(std::slice::from_ref(&s1), &merged);
    assert!(missing.unwrap_err().to_string().contains("shard"), "a missing shard is named");
    reproduce::merge(&[s1.clone(), s2.clone()], &merged).unwrap();
    assert_same_outputs(&serial, &merged);

    // Figures and report redrawn from the CSV/JSON files alone.
    for f in SVGS.iter().chain(&["REPORT.md"]) {
        std::fs::remove_file(merged.join(f)).unwrap();
    }
    std::fs::remove_dir_all(merged.join("jobs")).unwrap();
    experiments::outputs::render_folder(&merged).unwrap();
    assert_same_outputs(&serial, &merged);

    // The saved detecting agent (its learned models included), evaluated again, gives the
    // reproduction's Fig 4a rows.
    let exp = tiny(1);
    assert!(agent_models_were_fitted(&exp, &serial.join("jobs/cd-s0")));
    let agent = Agent::load(&Job::main(AgentKind::ContextDetecting, 0), &exp, &serial.join("jobs/cd-s0")).unwrap();
    let trace = agent::trace(&agent, exp.medium_index("viscous").unwrap(), &exp.tests()[0], &exp).unwrap();
    let again: Vec<String> =
        experiments::outputs::trace_csv(&trace, &exp).lines().skip(1).map(|l| format!("cd,0,{l}")).collect();
    let fig4a = String::from_utf8(read(&serial, "fig4a.csv")).unwrap();
    let saved: Vec<String> = fig4a.lines().filter(|l| l.starts_with("cd,0,")).map(String::from).collect();
    assert_eq!(again, saved);

    for d in [serial, parallel, s1, s2, merged] {
        let _ = std::fs::remove_dir_all(d);
    }
}

fn agent_models_were_fitted(exp: &Experiment, dir: &Path) -> bool {
    let agent = Agent::load(&Job::main(AgentKind::ContextDetecting, 0), exp, dir).unwrap();
    let det = agent.detector().unwrap();
    matches!(det.model(0), experiments::world::AnyModel::Ensemble(e) if e.fits() > 0)
}

/// Three media — fluid, dry friction and a lubricated substrate (every sphere in the fluid and on
/// the substrate) — from configuration: three specialists, the detecting agent cycling through all
/// three, a test visiting each; every file of the contract is written, one gait per medium, and
/// the detecting agent has opened contexts.
#[test]
fn a_three_medium_tiny_run_writes_every_file() {
    let mut text = include_str!("data/tiny.toml").to_string();
    let i = text.find("[training]").unwrap();
    text.insert_str(
        i,
        "[[media]]\nname = \"viscous\"\nkind = \"viscous\"\n\n[[media]]\nname = \"friction\"\nkind = \"friction\"\n\n\
         [[media]]\nname = \"lubricated\"\nkind = \"mixed\"\ncontacts = [\"both\", \"both\", \"both\"]\n\
         coefficients = [0.3, 0.3, 0.3]\ndescription = \"lubricated substrate\"\n\n",
    );
    let text = text.replace("[training]\n", "[training]\ncycle = [\"viscous\", \"friction\", \"lubricated\"]\n");
    let mut cfg = ExperimentConfig::from_toml(&text).unwrap();
    cfg.detection.ablation.clear();
    cfg.evaluation.tests.push(experiments::config::TestConfig {
        name: "three".into(),
        title: "three media".into(),
        schedule: experiments::config::ScheduleConfig::Cycle {
            segments: vec![("viscous".into(), 50), ("friction".into(), 50), ("lubricated".into(), 50)],
        },
        steps: None,
        learn: None,
        learn_contexts: None,
    });
    let exp = cfg.check().unwrap();
    assert_eq!(AgentKind::all(&exp).len(), 8);
    let dir = scratch("three");
    let timing = reproduce::reproduce(&exp, &dir, None).unwrap();
    assert_eq!(timing.jobs.len(), 8);
    for f in [
        "fig3a.csv",
        "fig3b.csv",
        "fig3c.csv",
        "fig3d.csv",
        "fig4a.csv",
        "fig4b.csv",
        "fig5.csv",
        "three.csv",
        "summary.json",
        "fig3d.svg",
        "three.svg",
        "movie1.svg",
        "movie2.svg",
        "movie3.svg",
        "movie4.svg",
        "REPORT.md",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let s: serde_json::Value = serde_json::from_slice(&read(&dir, "summary.json")).unwrap();
    assert!(s["contexts_created"][0].as_u64().unwrap() >= 1);
    for k in ["lubricated_specialist", "cd_in_lubricated", "lubricated_specialist_in_viscous"] {
        assert!(s["episode_reward"][k]["mean"].is_f64(), "episode_reward.{k}");
    }
    assert!(s["three"]["lubricated_specialist"]["mean"].is_f64() && s["three"]["cd_over_lubricated"].is_number());
    let three = String::from_utf8(read(&dir, "three.csv")).unwrap();
    assert!(three.lines().any(|l| l.contains(",lubricated,")));
    let report = String::from_utf8(read(&dir, "REPORT.md")).unwrap();
    assert!(report.contains("`lubricated_specialist`") && report.contains("three media"), "generic report");
    let _ = std::fs::remove_dir_all(dir);
}

/// The study kinds at the tiny scale: each writes `study.csv`, its figure, the `study` object of
/// `summary.json` and its REPORT section; the noise study's zero-noise row is the plain test (the
/// same final displacements as `fig4b.csv`); a crossing study records each crossing; the
/// adaptation study pairs a learning test with its frozen twin; the constants study sweeps the
/// detector's threshold and gate; a study naming an unknown test or medium is refused with its
/// key.
#[test]
fn studies_run_on_the_tiny_agents() {
    let with = |extra: &str| {
        let mut text = include_str!("data/tiny.toml").to_string();
        let i = text.find("[training]").unwrap();
        text.insert_str(
            i,
            "[[media]]\nname = \"viscous\"\nkind = \"viscous\"\n\n[[media]]\nname = \"friction\"\nkind = \"friction\"\n\n\
             [[media]]\nname = \"shore\"\nkind = \"interface\"\nboundaries = [2.1]\nregions = [\"fluid\", \"substrate\"]\n\n\
             [[media]]\nname = \"lub\"\nkind = \"mixed\"\ncontacts = [\"both\", \"both\", \"both\"]\ncoefficients = [0.1, 0.1, 0.1]\n\n",
        );
        text.push_str(
            "\n[[evaluation.tests]]\nname = \"shore\"\ntitle = \"shore\"\nschedule = { kind = \"fixed\", medium = \"shore\" }\n",
        );
        text.push_str(extra);
        let mut cfg = ExperimentConfig::from_toml(&text).unwrap();
        cfg.detection.ablation.clear();
        cfg
    };
    for (name, extra) in [
        ("noise", "\n[study]\nkind = \"noise\"\ntest = \"fig4b\"\nkt = [0.0, 1e-3]\n"),
        ("crossing", "\n[study]\nkind = \"crossing\"\ntests = [\"shore\"]\n"),
        (
            "adaptation",
            "\n[[evaluation.tests]]\nname = \"lub\"\ntitle = \"lub\"\nschedule = { kind = \"fixed\", medium = \"lub\" }\nsteps = 400\n\
             \n[[evaluation.tests]]\nname = \"lub-learn\"\ntitle = \"lub, learning\"\nschedule = { kind = \"fixed\", medium = \"lub\" }\n\
             steps = 400\nlearn = true\n\n[study]\nkind = \"adaptation\"\nwindow = 50\n\n[[study.cases]]\ntests = [\"lub\", \"lub-learn\"]\n\
             reference = \"friction\"\nmedium = \"friction\"\n",
        ),
        (
            "constants",
            "\n[study]\nkind = \"constants\"\ntest = \"fig4b\"\nthreshold = [5.0, 100.0]\nmin_samples = [50]\n",
        ),
        (
            "breakeven",
            "\n[study]\nkind = \"breakeven\"\nshare = [0.25, 0.75]\nsegment_steps = [10, 50]\nschedules = 2\nsteps = 200\n",
        ),
        (
            "heldout",
            "\n[study]\nkind = \"heldout\"\nstarts = 3\nseed = 4\n\
             [[study.conditions]]\ntest = \"shore\"\ndistance = [0.2, 1.0]\n\n[[study.conditions]]\ntest = \"fig4b\"\n\n\
             [[study.claims]]\nname = \"cd ahead of single\"\na = \"cd\"\nb = \"single\"\nmeasure = \"efficiency\"\n\
             over = \"pooled\"\ntest = \"ahead\"\n\n\
             [[study.claims]]\nname = \"cd no worse than single\"\na = \"cd\"\nb = \"single\"\nmeasure = \"displacement\"\n\
             over = \"every\"\ntest = \"noninferior\"\nmargin = 0.05\n",
        ),
        (
            "similar",
            "\n[study]\nkind = \"similar\"\nbase = \"viscous\"\nvariants = [\"lub\", \"friction\"]\nparameter = [0.1, 1.0]\n\
             parameter_name = \"Fc\"\nbefore = 20\nafter = 30\nrepeats = 2\n",
        ),
    ] {
        let exp = with(extra).check().unwrap();
        let dir = scratch(&format!("study-{name}"));
        reproduce::reproduce(&exp, &dir, None).unwrap();
        for f in ["study.csv", "REPORT.md"] {
            assert!(dir.join(f).is_file(), "{name}: {f} missing");
        }
        assert_eq!(
            dir.join("study.svg").is_file(),
            name != "constants",
            "{name}: study.svg (constants: one per constant)"
        );
        let s: serde_json::Value = serde_json::from_slice(&read(&dir, "summary.json")).unwrap();
        assert_eq!(s["study"]["kind"], name);
        let rows = s["study"]["rows"].as_array().unwrap();
        let report = String::from_utf8(read(&dir, "REPORT.md")).unwrap();
        assert!(report.contains(&format!("## Study — {name}")), "{name}: REPORT section");
        match name {
            "noise" => {
                assert_eq!(rows.len(), 2);
                // kt = 0 is the noiseless test: the detecting agent's reward per step is its
                // final displacement in fig4b.csv over the steps.
                let fig4b = String::from_utf8(read(&dir, "fig4b.csv")).unwrap();
                let last = fig4b.lines().rfind(|l| l.starts_with("cd,0,")).unwrap();
                let x: f64 = last.split(',').nth(4).unwrap().parse().unwrap();
                let per_step = rows[0]["reward_per_step_cd"].as_f64().unwrap();
                approx::assert_abs_diff_eq!(per_step, x / 300.0, epsilon = 1e-9);
                // Read back from the folder, and drawn beside another run's sweep (here the same
                // one, as if trained at 10⁻⁵): a CSV line per run and test k_BT.
                let Ok(experiments::studies::StudyOutcome::Noise(back)) =
                    experiments::studies::StudyOutcome::from_run_folder(&dir)
                else {
                    panic!("the noise study reads back")
                };
                experiments::studies::compare_noise(&dir, &[(0.0, back.clone()), (1e-5, back)]).unwrap();
                let csv = String::from_utf8(read(&dir, "noise-trained.csv")).unwrap();
                assert_eq!(csv.lines().count(), 1 + 2 * 2);
                assert!(csv.lines().nth(3).unwrap().starts_with("0.00001,0,"), "{csv}");
                assert!(dir.join("noise-trained.svg").is_file());
            }
            "breakeven" => {
                // Four cells against each of the six other kinds; one seed: no interval, and
                // the difference is the two agents' values.
                assert_eq!(rows.len(), 4 * 6);
                for r in rows {
                    assert_eq!(
                        (r["seeds"].as_u64(), r["displacement_verdict"].as_str()),
                        (Some(1), Some("undetermined"))
                    );
                    let (cd, other) =
                        (r["cd_displacement"].as_f64().unwrap(), r["other_displacement"].as_f64().unwrap());
                    approx::assert_abs_diff_eq!(r["displacement_diff"].as_f64().unwrap(), cd - other, epsilon = 1e-12);
                    let p = r["share"].as_f64().unwrap();
                    assert!((r["realised_share"].as_f64().unwrap() - p).abs() < 0.2, "{r}");
                }
                // The same bits on two threads (every agent is driven by one of them).
                let before = read(&dir, "study.csv");
                let mut two = with(extra);
                two.run.threads = 2;
                let timing = reproduce::reproduce(&two.check().unwrap(), &dir, None).unwrap();
                assert_eq!(timing.resumed.len(), timing.jobs.len(), "no job trains again");
                assert!(read(&dir, "study.csv") == before, "study.csv differs on two threads");
                // The map along the minority segment; the study's outputs redrawn from
                // summary.json alone are the same bytes.
                assert!(dir.join("study-minority.svg").is_file());
                let svg = read(&dir, "study-minority.svg");
                std::fs::remove_file(dir.join("study.csv")).unwrap();
                experiments::outputs::study_folder(&dir).unwrap();
                assert!(read(&dir, "study.csv") == before && read(&dir, "study-minority.svg") == svg);
            }
            "heldout" => {
                // Two claims, then per condition (2) the one pair's two measures.
                assert_eq!(rows.len(), 2 + 2 * 2);
                assert_eq!((rows[0]["part"].as_str(), rows[0]["condition"].as_str()), (Some("claim"), Some("pooled")));
                assert!(rows[1]["condition"].as_str().unwrap().starts_with("every (worst: "), "{}", rows[1]);
                for r in &rows[..2] {
                    // One seed: one difference, whose one-sided signed-rank p is ½ or 1; Holm over two.
                    let (p, q) = (r["p"].as_f64().unwrap(), r["p_holm"].as_f64().unwrap());
                    assert!(
                        (p == 0.5 || p == 1.0)
                            && q >= p
                            && ["holds", "fails"].contains(&r["verdict"].as_str().unwrap())
                    );
                }
                for r in &rows[2..] {
                    assert!(r["p_holm"].is_null() && r["part"] == "condition");
                    let (a, b) = (r["a_mean"].as_f64().unwrap(), r["b_mean"].as_f64().unwrap());
                    approx::assert_abs_diff_eq!(r["diff"].as_f64().unwrap(), a - b, epsilon = 1e-12);
                }
                let seeds = String::from_utf8(read(&dir, "study-seeds.csv")).unwrap();
                let starts = String::from_utf8(read(&dir, "study-starts.csv")).unwrap();
                let per_condition = seeds.lines().filter(|l| l.starts_with("shore,")).count();
                assert_eq!(seeds.lines().count(), 1 + 2 * per_condition);
                assert_eq!(starts.lines().count(), 1 + 2 * per_condition * 3, "three starts each");
                // The same bits on two threads.
                let before = read(&dir, "study-starts.csv");
                let mut two = with(extra);
                two.run.threads = 2;
                reproduce::reproduce(&two.check().unwrap(), &dir, None).unwrap();
                assert!(read(&dir, "study-starts.csv") == before, "study-starts.csv differs on two threads");
            }
            "crossing" => {
                assert_eq!(rows.len(), 1);
                assert_eq!(rows[0]["direction"], "fluid→substrate");
                // Every step of the detecting agent, with its contacts (all in the fluid at first).
                let steps = String::from_utf8(read(&dir, "crossing.csv")).unwrap();
                assert_eq!(steps.lines().count(), 1 + 300);
                assert!(steps.lines().nth(1).unwrap().ends_with(",0"));
            }
            "adaptation" => {
                // Seven kinds, one seed, two tests; the learning test's agents updated, the
                // frozen ones did not; every rate is measured against the friction specialist's.
                assert_eq!(rows.len(), 2 * 7);
                for r in rows {
                    let learning = r["learning"] == "all";
                    assert_eq!(r["updates"].as_u64().unwrap() > 0, learning, "{r}");
                    assert!(r["reference_rate"].as_f64().unwrap() > 0.0);
                }
                assert!(dir.join("adaptation.csv").is_file());
                assert!(report.contains("learning − frozen"), "the paired table");
            }
            "constants" => {
                // Two thresholds and one gate; Lorden's bound falls with h as e^(−h).
                assert_eq!(rows.len(), 3);
                let parameters: Vec<&str> = rows.iter().map(|r| r["parameter"].as_str().unwrap()).collect();
                assert_eq!(parameters, ["threshold", "threshold", "min_samples"]);
                let lorden = |i: usize| rows[i]["lorden_alarms_per_1e4"].as_f64().unwrap();
                approx::assert_relative_eq!(lorden(0) / lorden(1), (95.0f64).exp(), max_relative = 1e-9);
                // Every row meets the same true switches of fig4b.
                assert!(rows.iter().all(|r| r["switches"] == rows[0]["switches"] && r["switches"].as_u64() > Some(0)));
                for p in ["threshold", "min_samples"] {
                    assert!(dir.join(format!("study-{p}.svg")).is_file(), "study-{p}.svg");
                }
            }
            _ => {
                assert_eq!(rows.len(), 2);
                assert_eq!(rows[0]["switches"], 2);
            }
        }
        let _ = std::fs::remove_dir_all(dir);
    }
    for (extra, key) in [
        ("\n[study]\nkind = \"noise\"\ntest = \"fig9\"\nkt = [0.0]\n", "study.test"),
        ("\n[study]\nkind = \"noise\"\ntest = \"fig4b\"\nkt = [-1.0]\n", "study.kt"),
        ("\n[study]\nkind = \"crossing\"\ntests = [\"x\"]\n", "study.tests[0]"),
        ("\n[study]\nkind = \"constants\"\ntest = \"fig4b\"\nkappa = [-1.0]\n", "study.kappa"),
        ("\n[study]\nkind = \"constants\"\ntest = \"fig4b\"\nmin_samples = [2.5]\n", "study.min_samples"),
        (
            "\n[study]\nkind = \"adaptation\"\n[[study.cases]]\ntests = [\"fig4b\"]\nreference = \"honey\"\nmedium = \"friction\"\n",
            "study.cases[0].reference",
        ),
        (
            "\n[study]\nkind = \"similar\"\nbase = \"viscous\"\nvariants = [\"honey\"]\nparameter = [1.0]\n\
             parameter_name = \"Fc\"\nbefore = 20\nafter = 30\nrepeats = 2\n",
            "study.variants[0]",
        ),
    ] {
        let err = with(extra).check().unwrap_err().to_string();
        assert!(err.contains(key), "{extra} → {err}");
    }
}

/// A robot of four spheres (three arms) from `spheres = 4`: every agent observes and drives three
/// arms, the gait files have columns l1, l2, l3, and the run completes; the kinematic partial
/// model (written for three spheres) is refused for it, naming the key.
#[test]
fn a_four_sphere_tiny_run() {
    let mut cfg = ExperimentConfig::from_toml(&format!("spheres = 4\n{}", include_str!("data/tiny.toml"))).unwrap();
    let err = cfg.check().unwrap_err().to_string();
    assert!(err.contains("detection.kinematic") && err.contains("three-sphere"), "{err}");
    cfg.detection.ablation.clear();
    let exp = cfg.check().unwrap();
    assert_eq!(exp.arms(), 3);
    let dir = scratch("four");
    reproduce::reproduce(&exp, &dir, None).unwrap();
    let gait = GaitRow::read(&dir.join("fig3b.csv")).unwrap();
    assert!(gait.iter().all(|g| g.arms.len() == 3));
    assert!(String::from_utf8(read(&dir, "fig3b.csv")).unwrap().starts_with("kind,seed,step,l1,l2,l3,displacement\n"));
    let _ = std::fs::remove_dir_all(dir);
}

/// A test with `learn = true` at the tiny scale, in a medium the agents never trained in (`grip`,
/// dry friction whose middle sphere grips six times harder; its specialist is what
/// `training.specialists` adds): the detecting agent opens a context for it,
/// the context earns trust (the gate opens after `min_samples` of its transitions) and its
/// learner updates (every context learns and samples its actions: a policy trained this briefly
/// barely moves with its mean action); the specialists, with no context to open, learn in
/// theirs. The outputs do not depend on the thread
/// count, and a run killed after the jobs and resumed gives the same bytes.
#[test]
fn a_learning_test_is_deterministic_resumable_and_trusts_what_it_opens() {
    let mut text = include_str!("data/tiny.toml").to_string();
    let i = text.find("[training]").unwrap();
    text.insert_str(
        i,
        "[[media]]\nname = \"viscous\"\nkind = \"viscous\"\n\n[[media]]\nname = \"friction\"\nkind = \"friction\"\n\n\
         [[media]]\nname = \"grip\"\nkind = \"friction\"\ncoefficients = [0.5, 3.0, 0.5]\n\n",
    );
    let text = text.replace("[training]\n", "[training]\nspecialists = [\"grip\"]\n");
    let text = text
        + "\n[[evaluation.tests]]\nname = \"grip-learn\"\ntitle = \"grip, learning\"\n\
           schedule = { kind = \"cycle\", segments = [[\"viscous\", 100], [\"grip\", 1100]] }\n\
           steps = 1200\nlearn = true\n";
    let mut cfg = ExperimentConfig::from_toml(&text).unwrap();
    cfg.detection.ablation.clear();
    let exp = cfg.check().unwrap();
    let names: Vec<String> = AgentKind::all(&exp).iter().map(AgentKind::name).collect();
    assert_eq!(
        names,
        [
            "cd",
            "viscous_specialist",
            "friction_specialist",
            "single",
            "oracle",
            "grip_specialist",
            "history",
            "oracle_fresh"
        ]
    );
    let test = exp.tests().iter().find(|t| t.name == "grip-learn").unwrap();
    assert_eq!((test.steps, test.learning), (1200, Some(experiments::config::LearnContexts::All)));

    let (a, b) = (scratch("learn-a"), scratch("learn-b"));
    reproduce::reproduce(&exp, &a, None).unwrap();
    let job = |dir: &Path, name: &str| -> experiments::jobs::JobResult {
        let v: serde_json::Value = serde_json::from_slice(&read(dir, &format!("jobs/{name}.json"))).unwrap();
        serde_json::from_value(v["result"].clone()).unwrap()
    };
    let cd = job(&a, "cd-s0");
    let tr = &cd.tests.iter().find(|t| t.0 == "grip-learn").unwrap().1;
    assert_eq!(tr.displacement.len(), 1200);
    let known = cd.training.updates.len();
    let first = tr.opened.first().unwrap_or_else(|| panic!("no context opened: {:?}", tr.detection.detections));
    let trusted = first.trusted_at.expect("the context opened is trusted within the test");
    let gate = exp.detector().params().min_samples;
    assert!(trusted >= first.step + gate, "trusted at {trusted}, opened at {}: the gate is {gate} samples", first.step);
    let id = first.context as usize;
    assert!(id >= known && tr.updates.len() > id && tr.updates[id] > 0, "the opened context updated: {:?}", tr.updates);
    for name in ["friction_specialist-s0", "grip_specialist-s0"] {
        let r = job(&a, name);
        let tr = &r.tests.iter().find(|t| t.0 == "grip-learn").unwrap().1;
        assert!(tr.updates.len() == 1 && tr.updates[0] > 0, "{name} learns in its one context");
        assert!(tr.opened.is_empty());
    }
    let frozen = &cd.tests.iter().find(|t| t.0 == "fig4b").unwrap().1;
    assert!(frozen.updates.is_empty(), "a frozen test records no learning");

    // Two threads: the same bytes.
    // A variant: the experiment's configuration written out, changed, checked again.
    let raw = || ExperimentConfig::from_toml(&exp.to_toml()).unwrap();
    let mut two = raw();
    two.run.threads = 2;
    reproduce::reproduce(&two.check().unwrap(), &b, None).unwrap();
    let files = ["grip-learn.csv", "fig4b.csv", "summary.json", "jobs/cd-s0.json"];
    let same = |x: &Path, y: &Path| {
        for f in files {
            if f.starts_with("jobs/") {
                let r = |d: &Path| serde_json::to_string(&job(d, "cd-s0")).unwrap();
                assert_eq!(r(x), r(y), "{f}");
            } else {
                assert!(read(x, f) == read(y, f), "{f} differs between {} and {}", x.display(), y.display());
            }
        }
    };
    same(&a, &b);
    // Killed after the jobs: the detecting job's file and the outputs gone; resumed, the same.
    std::fs::remove_file(a.join("jobs/cd-s0.json")).unwrap();
    for f in ["grip-learn.csv", "fig4b.csv", "summary.json"] {
        std::fs::remove_file(a.join(f)).unwrap();
    }
    let timing = reproduce::reproduce(&exp, &a, None).unwrap();
    assert_eq!(timing.resumed.len(), names.len() - 1);
    same(&a, &b);

    // A study on this run's agents from another folder: every finished job is taken over (the
    // study is not part of what a job is keyed by), none is trained again.
    let c = scratch("learn-c");
    let mut study = raw();
    study.study =
        Some(experiments::config::StudyConfig::Constants(experiments::config::study::constants::ConstantsConfig {
            test: "fig4b".into(),
            threshold: vec![5.0],
            kappa: vec![],
            variance_epsilon: vec![],
            min_samples: vec![],
            kt: None,
        }));
    let study = study.check().unwrap();
    let adopted = reproduce::adopt_jobs(&study, &a, &c).unwrap();
    assert_eq!(adopted.len(), names.len());
    let timing = reproduce::reproduce(&study, &c, None).unwrap();
    assert_eq!(timing.resumed.len(), names.len(), "no job trained again");
    assert!(c.join("study-threshold.svg").is_file());
    assert_eq!(read(&a, "jobs/cd-s0/ctx0.json"), read(&c, "jobs/cd-s0/ctx0.json"));
    // Another configuration's jobs are not taken.
    let mut other = raw();
    other.training.episodes += 1;
    assert!(reproduce::adopt_jobs(&other.check().unwrap(), &a, &scratch("learn-d")).unwrap().is_empty());
    for d in [a, b, c, scratch("learn-d")] {
        let _ = std::fs::remove_dir_all(d);
    }
}
