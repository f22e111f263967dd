//! A study on another run's trained agents (`--agents-from`): a job whose training was the same
//! but whose media, tests and evaluation differ has its saved agent taken over and evaluated
//! here, and what that writes is what training it here would have written.

use std::path::{Path, PathBuf};

use experiments::config::{Experiment, ExperimentConfig};
use experiments::reproduce;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("microbot-adopt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn tiny() -> ExperimentConfig {
    ExperimentConfig::from_toml(include_str!("data/tiny.toml")).unwrap()
}

/// The tiny run as a study would extend it: two media after the paper's (a shoreline and a
/// lubricated substrate with a specialist of its own), other tests — one across the shore, one
/// learning — and more scoring states.
fn study() -> Experiment {
    let extra = ExperimentConfig::from_toml(
        r#"
[[media]]
name = "viscous"
kind = "viscous"
[[media]]
name = "friction"
kind = "friction"
[[media]]
name = "shore"
kind = "interface"
boundaries = [2.3]
regions = ["fluid", "substrate"]
coefficients = [1.0, 1.0, 1.0]
[[media]]
name = "lubricated"
kind = "mixed"
contacts = ["both", "both", "both"]
coefficients = [0.3, 0.3, 0.3]
[[evaluation.tests]]
name = "shore"
title = "Across the shore"
schedule = { kind = "fixed", medium = "shore" }
[[evaluation.tests]]
name = "fig4b-learn"
title = "Fig 4b, learning"
schedule = { kind = "cycle", segments = [["viscous", 50], ["friction", 50]] }
learn = true
"#,
    )
    .unwrap();
    let mut cfg = tiny();
    cfg.media = extra.media;
    cfg.evaluation.tests = extra.evaluation.tests;
    cfg.evaluation.score_states += 2;
    cfg.training.specialists = vec!["lubricated".into()];
    cfg.check().unwrap()
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

#[test]
fn a_study_on_adopted_agents_writes_what_training_them_again_would() {
    let paper = scratch("paper");
    reproduce::reproduce(&tiny().check().unwrap(), &paper, None).unwrap();
    let study = study();

    // On the tiny run's agents: every job of the tiny run is the study's but for its tests and
    // media, so its agent is evaluated here; the lubricated specialist is new and is trained.
    let adopting = scratch("adopting");
    let timing =
        reproduce::reproduce_with(&study, &adopting, None, &reproduce::Workers::Threads, Some(&paper)).unwrap();
    let adopted = timing.adopted.as_ref().expect("the timing says what was taken");
    assert_eq!((adopted.copied, adopted.evaluated), (0, 8));
    assert_eq!(timing.resumed.len(), 8, "eight jobs loaded, not trained");
    assert_eq!(timing.jobs.len(), 9);
    let report = String::from_utf8(read(&adopting, "REPORT.md")).unwrap();
    assert!(report.contains("8 evaluated here"), "REPORT.md says which agents were taken");

    // From scratch: every job trained in the study's configuration.
    let fresh = scratch("fresh");
    reproduce::reproduce(&study, &fresh, None).unwrap();
    for name in ["cd-s0", "cd+kinematic1-s0", "oracle-s0", "history-s0", "single-s0", "friction_specialist-s0"] {
        // The job file but for what the training's wall clock measured.
        let job = |dir: &Path| {
            let v: serde_json::Value = serde_json::from_slice(&read(dir, &format!("jobs/{name}.json"))).unwrap();
            (v["config"].clone(), v["result"].clone())
        };
        let ((ka, ra), (kf, rf)) = (job(&adopting), job(&fresh));
        assert_eq!(ka, kf, "{name}: keyed by the study's configuration");
        for (field, value) in ra.as_object().unwrap() {
            assert!(*value == rf[field], "{name}: the adopted job's {field} is not the trained one's");
        }
        assert_eq!(read(&adopting, &format!("jobs/{name}/ctx0.json")), read(&fresh, &format!("jobs/{name}/ctx0.json")));
    }
    for f in ["summary.json", "shore.csv", "fig4b-learn.csv"] {
        assert!(read(&adopting, f) == read(&fresh, f), "{f} differs between the adopted and the trained agents");
    }
    let summary: serde_json::Value = serde_json::from_slice(&read(&adopting, "summary.json")).unwrap();
    assert!(summary.to_string().contains("lubricated_specialist"));

    // A run whose training differs takes nothing.
    let mut longer = tiny();
    longer.training.episodes += 1;
    let none = scratch("none");
    assert!(reproduce::adopt_jobs(&longer.check().unwrap(), &paper, &none).unwrap().is_empty());
    for d in [paper, adopting, fresh, none] {
        let _ = std::fs::remove_dir_all(d);
    }
}
