//! A kind that trains as another ([`AgentKind::trains_as`]) is finished from that kind's trained
//! agent: what the run writes is what training it would have written.

use std::path::Path;
use std::time::Instant;

use super::cache::finish_from_twin;
use super::train_save;
use crate::agent::train_and_evaluate;
use crate::config::{AdaptiveConfig, ExperimentConfig};
use crate::jobs::Job;
use crate::kinds::AgentKind;

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    out.sort();
    out
}

/// `adaptive_no_learn_opened` finished from `adaptive`'s agent, and `oracle_contact` from the
/// oracle's, equal — result and saved files, bit for bit — the same jobs trained.
#[test]
fn a_kind_finished_from_its_twin_is_the_kind_trained() {
    let mut cfg = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
    cfg.detection.adaptive = Some(AdaptiveConfig { leave_one_out: true, ..AdaptiveConfig::default() });
    cfg.training.contact_oracle = true;
    let exp = cfg.check().unwrap();
    let dir = std::env::temp_dir().join(format!("microbot-twins-unit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("jobs")).unwrap();
    for (kind, twin) in
        [(AgentKind::AdaptiveNoLearnOpened, AgentKind::Adaptive), (AgentKind::OracleContact, AgentKind::Oracle)]
    {
        let (job, twin) = (Job::main(kind, 0), Job::main(twin, 0));
        assert!(finish_from_twin(&exp, &dir, &job, Instant::now()).unwrap().is_none(), "no twin trained yet");
        train_save(&exp, &dir, &twin, &|_| {}, Instant::now()).unwrap();
        let (finished, _, _) =
            finish_from_twin(&exp, &dir, &job, Instant::now()).unwrap().expect("its twin is trained");
        let (agent, trained) = train_and_evaluate(job.clone(), &exp, &|_| {}).unwrap();
        let json = |r: &crate::jobs::JobResult| serde_json::to_string(r).unwrap();
        assert_eq!(json(&finished), json(&trained), "{}", job.name());
        let saved = dir.join("trained").join(job.name());
        agent.save(&saved).unwrap();
        assert_eq!(files(&dir.join("jobs").join(job.name())), files(&saved), "{}", job.name());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
