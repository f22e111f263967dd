//! The parsers of user input never panic, whatever they are fed: random text as a configuration
//! file, a job name, a model label or a shard; and random
//! configurations — the paper's file with random values put in random places — through parsing
//! *and* validation. What they accept satisfies the documented bounds.

use experiments::config::{ExperimentConfig, limits};
use experiments::jobs::Job;
use experiments::reproduce::Shard;
use experiments::world::PartialModelKind;
use proptest::prelude::*;

const PAPER: &str = include_str!("../../../configs/paper.toml");

/// Every leaf of the paper's configuration, as (table path, key).
fn leaves() -> Vec<(Vec<String>, String)> {
    fn walk(t: &toml::Table, path: &mut Vec<String>, out: &mut Vec<(Vec<String>, String)>) {
        for (k, v) in t {
            match v {
                toml::Value::Table(sub) => {
                    path.push(k.clone());
                    walk(sub, path, out);
                    path.pop();
                }
                _ => out.push((path.clone(), k.clone())),
            }
        }
    }
    let mut out = vec![];
    walk(&PAPER.parse::<toml::Table>().unwrap(), &mut vec![], &mut out);
    out
}

/// A hostile TOML value: huge, negative, non-finite, of the wrong type, or empty.
fn value() -> impl Strategy<Value = toml::Value> {
    prop_oneof![
        any::<i64>().prop_map(toml::Value::Integer),
        prop::sample::select(vec![0i64, 1, 2, -1, 1 << 20, 1 << 40, i64::MAX]).prop_map(toml::Value::Integer),
        any::<f64>().prop_map(toml::Value::Float),
        prop::sample::select(vec![f64::NAN, f64::INFINITY, -0.0, 1e300, -1e-300]).prop_map(toml::Value::Float),
        "[a-z0-9_]{0,12}".prop_map(toml::Value::String),
        any::<bool>().prop_map(toml::Value::Boolean),
        prop::collection::vec(any::<i64>().prop_map(toml::Value::Integer), 0..20).prop_map(toml::Value::Array),
        prop::collection::vec(0i64..100_000, 0..4)
            .prop_map(|v| toml::Value::Array(v.into_iter().map(toml::Value::Integer).collect())),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Any text as a configuration file, then validation: no panic.
    #[test]
    fn configuration_of_random_text(text in "(\\[[a-z.]{0,12}\\]\n|[a-z_]{1,10} = [-0-9.a-z\"\\[\\], ]{0,12}\n){0,8}") {
        if let Ok(cfg) = ExperimentConfig::from_toml(&text) {
            let _ = cfg.check();
        }
    }

    /// The paper's file with 1–4 leaves given hostile values: parsed and validated without a
    /// panic; what validation accepts is within the documented limits.
    #[test]
    fn configuration_with_random_values(
        picks in prop::collection::vec((any::<prop::sample::Index>(), value()), 1..5)
    ) {
        let leaves = leaves();
        let mut doc: toml::Table = PAPER.parse().unwrap();
        for (i, v) in picks {
            let (path, key) = &leaves[i.index(leaves.len())];
            let mut t = &mut doc;
            for p in path {
                t = t.get_mut(p).unwrap().as_table_mut().unwrap();
            }
            t.insert(key.clone(), v);
        }
        let text = toml::to_string(&doc).unwrap();
        if let Ok(cfg) = ExperimentConfig::from_toml(&text)
            && let Ok(exp) = cfg.check()
        {
            let c = exp.config();
            prop_assert!((1..=limits::SEEDS as usize).contains(&c.run.seeds));
            prop_assert!(c.run.threads as u64 <= limits::THREADS);
            prop_assert!(c.training.episodes <= limits::EPISODES);
            prop_assert!(c.evaluation.score_states as u64 <= limits::SCORE_STATES);
            prop_assert!(c.ppo.actor_hidden.iter().chain(&c.ppo.critic_hidden).all(|&w| w <= microbot_rl::params::MAX_WIDTH));
        }
    }

    /// Any text as a job name, model label or shard: parsed or refused.
    #[test]
    fn names_and_lists_of_random_text(text in "\\PC{0,40}") {
        if let Some(job) = Job::from_name(&text) {
            prop_assert_eq!(Job::from_name(&job.name()), Some(job), "a parsed name round-trips");
        }
        if let Some(m) = PartialModelKind::from_label(&text) {
            prop_assert_eq!(PartialModelKind::from_label(&m.label()), Some(m));
        }
        if let Ok(s) = text.parse::<Shard>() {
            prop_assert!(1 <= s.index && s.index <= s.count);
        }
    }
}
