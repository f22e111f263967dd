//! The parsers of user input never panic, whatever they are fed: random text as a job name, a
//! model label or a shard; random configurations — the paper's file with random values put in
//! random places — through parsing *and* validation. What they accept satisfies the documented
//! bounds. A random *valid* configuration passes `check()`, and the same with one key spoiled is
//! refused with that key named. And the shipped profiles parse, validate and are what they say.

use experiments::config::{ExperimentConfig, limits};
use experiments::jobs::{AgentKind, Job};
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

/// The keys a valid random configuration varies, each with its valid range.
fn valid_changes() -> impl Strategy<Value = Vec<(Vec<&'static str>, toml::Value)>> {
    let int = |path: &'static [&'static str], r: std::ops::RangeInclusive<i64>| {
        r.prop_map(move |v| (path.to_vec(), toml::Value::Integer(v)))
    };
    let float = |path: &'static [&'static str], r: std::ops::Range<f64>| {
        r.prop_map(move |v| (path.to_vec(), toml::Value::Float(v)))
    };
    (
        int(&["run", "seeds"], 1..=8),
        int(&["run", "base_seed"], 0..=1 << 32),
        int(&["training", "episodes"], 1..=50_000),
        int(&["training", "episode_steps"], 1..=500),
        int(&["training", "switch_every_episodes"], 1..=1000),
        int(&["training", "update_every"], 64..=4096),
        float(&["ppo", "gamma"], 0.5..0.999),
        float(&["ppo", "learning_rate"], 1e-5..1e-2),
        float(&["detection", "detector", "threshold"], 1.0..1000.0),
        float(&["detection", "detector", "kappa"], 0.5..10.0),
        int(&["evaluation", "steps"], 1..=10_000),
        int(&["evaluation", "score_states"], 1..=200),
    )
        .prop_map(|t| vec![t.0, t.1, t.2, t.3, t.4, t.5, t.6, t.7, t.8, t.9, t.10, t.11])
}

/// One key spoiled, and what the refusal must name: (path, bad value, words of the message).
fn spoilers() -> Vec<(Vec<&'static str>, toml::Value, &'static [&'static str])> {
    use toml::Value::{Float, Integer};
    let text = |s: &str| toml::Value::Array(vec![toml::Value::String(s.into())]);
    vec![
        (vec!["spheres"], Integer(2), &["spheres"]),
        (vec!["run", "seeds"], Integer(0), &["run.seeds"]),
        (vec!["run", "seeds"], Integer(1 << 40), &["run.seeds"]),
        (vec!["training", "episodes"], Integer(0), &["training.episodes"]),
        (vec!["training", "update_every"], Integer(1), &["training.update_every"]),
        (vec!["training", "switch_every_episodes"], Integer(0), &["training.switch_every_episodes"]),
        (vec!["training", "cycle"], text("honey"), &["training.cycle[0]", "honey"]),
        (vec!["ppo", "gamma"], Float(1.5), &["ppo", "gamma"]),
        (vec!["ppo", "minibatch_size"], Integer(1 << 20), &["ppo.minibatch_size"]),
        (vec!["robot", "dt"], Float(0.0), &["robot", "dt"]),
        (vec!["detection", "detector", "threshold"], Float(-1.0), &["detection.detector", "threshold"]),
        (vec!["detection", "detector", "kappa"], Float(f64::NAN), &["detection.detector", "kappa"]),
        (vec!["detection", "ensemble", "members"], Integer(0), &["detection.ensemble", "members"]),
        (vec!["evaluation", "score_states"], Integer(0), &["evaluation.score_states"]),
        (vec!["evaluation", "steps"], Integer(0), &["evaluation.steps"]),
        (vec!["evaluation", "start_x"], Float(f64::INFINITY), &["evaluation.start_x"]),
    ]
}

/// `doc` with `value` at `path`.
fn set(doc: &mut toml::Table, path: &[&str], value: toml::Value) {
    let (key, tables) = path.split_last().unwrap();
    let mut t = doc;
    for p in tables {
        t = t.get_mut(*p).unwrap().as_table_mut().unwrap();
    }
    t.insert(key.to_string(), value);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// A random *valid* configuration — the paper's with a dozen keys drawn from their valid
    /// ranges — passes `check()`; the same with any one key spoiled (each of [`spoilers`] in
    /// turn) is refused, and the refusal names that key.
    #[test]
    fn a_spoiled_key_of_a_valid_configuration_is_named(changes in valid_changes()) {
        let mut doc: toml::Table = PAPER.parse().unwrap();
        for (path, v) in changes {
            set(&mut doc, &path, v);
        }
        let valid = ExperimentConfig::from_toml(&toml::to_string(&doc).unwrap()).unwrap();
        prop_assert!(valid.check().is_ok(), "{:?}", valid.check().err());
        for (path, bad, words) in spoilers() {
            let mut spoiled = doc.clone();
            set(&mut spoiled, &path, bad.clone());
            let refused = ExperimentConfig::from_toml(&toml::to_string(&spoiled).unwrap()).and_then(|c| c.check());
            let message = refused.expect_err("a spoiled key is refused").to_string();
            for w in words {
                prop_assert!(message.contains(w), "{path:?} = {bad}: {message}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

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
            let c = ExperimentConfig::from_toml(&exp.to_toml()).unwrap();
            prop_assert!((1..=limits::SEEDS as usize).contains(&exp.seeds()));
            prop_assert!(c.run.threads as u64 <= limits::THREADS);
            prop_assert!(exp.episodes() <= limits::EPISODES);
            prop_assert!(exp.score_states() as u64 <= limits::SCORE_STATES);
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

/// The shipped profiles parse, validate and say what they are.
#[test]
fn shipped_profiles_are_valid() {
    let paper = ExperimentConfig::from_toml(include_str!("../../../configs/paper.toml")).unwrap();
    paper.check().unwrap();
    let t = paper.training;
    // The paper's scale: 2·10⁴ episodes of 100 steps, switch every 100 episodes, an update
    // every 20 episodes, γ = 0.99; 10 seeds (the paper's 5, doubled), 5 of each ablation.
    assert_eq!(
        (paper.run.seeds, t.episodes, t.episode_steps, t.switch_every_episodes, t.update_every),
        (10, 20_000, 100, 100, 2000)
    );
    assert_eq!((paper.detection.ablation_seeds, t.history_steps, t.fresh_oracle), (5, 1, true));
    assert_eq!(paper.ppo.gamma, 0.99);
    assert!(!paper.run.smoke);
    let quick = ExperimentConfig::from_toml(include_str!("../../../configs/quick.toml")).unwrap();
    quick.check().unwrap();
    assert!(quick.run.smoke && quick.run.seeds == 1 && quick.training.episodes < 10_000);
    // The studies (docs/studies.md): valid, three media and three specialists in the first, a
    // study on the trained agents in the others.
    for (text, study) in [
        (include_str!("../../../configs/study-three-media.toml"), false),
        (include_str!("../../../configs/study-crossing.toml"), true),
        (include_str!("../../../configs/study-noise.toml"), true),
        (include_str!("../../../configs/study-similar.toml"), true),
        (include_str!("../../../configs/study-noise-learn.toml"), true),
        (include_str!("../../../configs/study-unseen-medium.toml"), true),
        (include_str!("../../../configs/study-constants.toml"), true),
        (include_str!("../../../configs/study-constants-noise.toml"), true),
        (include_str!("../../../configs/study-noise-eps1e-8.toml"), true),
        (include_str!("../../../configs/study-noise-eps1e-4.toml"), true),
        (include_str!("../../../configs/study-similar-kappa1.toml"), true),
        (include_str!("../../../configs/study-similar-kappa4.toml"), true),
        (include_str!("../../../configs/study-noise-kappa4.toml"), true),
        (include_str!("../../../configs/study-similar-eps1e-4.toml"), true),
        (include_str!("../../../configs/study-crossing-probe.toml"), true),
        (include_str!("../../../configs/study-noise-trained-0.toml"), true),
        (include_str!("../../../configs/study-noise-trained-2e-5.toml"), true),
        (include_str!("../../../configs/study-noise-trained-5e-5.toml"), true),
        (include_str!("../../../configs/study-noise-trained-1e-4.toml"), true),
        (include_str!("../../../configs/study-adaptive.toml"), true),
        (include_str!("../../../configs/study-adaptive-small.toml"), true),
        (include_str!("../../../configs/study-breakeven-adaptive.toml"), true),
        (include_str!("../../../configs/study-breakeven-noise-adaptive.toml"), true),
        (include_str!("../../../configs/study-mucus-detect.toml"), true),
        (include_str!("../../../configs/study-mucus-detect-kappa4.toml"), true),
        (include_str!("../../../configs/study-mucus-detect-eps1e-4.toml"), true),
        (include_str!("../../../configs/study-mucus-detect-eps1e-8.toml"), true),
        (include_str!("../../../configs/study-mucus-detect-kappa1.toml"), true),
        (include_str!("../../../configs/study-breakeven-memory.toml"), true),
        (include_str!("../../../configs/study-currents-detect.toml"), true),
        (include_str!("../../../configs/study-currents-detect-context.toml"), true),
        (include_str!("../../../configs/study-currents-gain.toml"), true),
        (include_str!("../../../configs/study-currents-gain-context.toml"), true),
    ] {
        let cfg = ExperimentConfig::from_toml(text).unwrap();
        let exp = cfg.check().unwrap_or_else(|e| panic!("{}: {e}", cfg.run.label));
        assert_eq!(cfg.study.is_some(), study, "{}", cfg.run.label);
        if !study {
            // cd, three specialists, single, oracle, history and oracle_fresh.
            assert_eq!(AgentKind::all(&exp).len(), 8);
        }
    }
    // The studies of the viscoelastic medium and the flows (docs/studies.md §9): their kinds.
    for (text, kinds) in [
        (include_str!("../../../configs/study-mucus-gaits.toml"), 14), // cd, 11 specialists, single, oracle
        (include_str!("../../../configs/study-currents.toml"), 5),     // cd, 2 specialists, single, oracle
        (include_str!("../../../configs/study-currents-trained.toml"), 5),
        (include_str!("../../../configs/study-mucus-cycle.toml"), 6), // cd, 3 specialists, single, oracle
        // cd, 2 specialists, single, oracle, history, recurrent
        (include_str!("../../../configs/study-memory.toml"), 7),
    ] {
        let cfg = ExperimentConfig::from_toml(text).unwrap();
        let exp = cfg.check().unwrap_or_else(|e| panic!("{}: {e}", cfg.run.label));
        assert!(cfg.study.is_none(), "{}", cfg.run.label);
        assert_eq!(AgentKind::all(&exp).len(), kinds, "{}", cfg.run.label);
    }
    // The held-out benchmark runs on study-memory's agents: every kind they share trains to the
    // same key, so --agents-from takes them; it adds `adaptive` and the interface oracle.
    let memory =
        ExperimentConfig::from_toml(include_str!("../../../configs/study-memory.toml")).unwrap().check().unwrap();
    let heldout =
        ExperimentConfig::from_toml(include_str!("../../../configs/study-heldout.toml")).unwrap().check().unwrap();
    let kinds = AgentKind::all(&heldout);
    assert_eq!(kinds.len(), 9);
    assert!(kinds.contains(&AgentKind::Adaptive) && kinds.contains(&AgentKind::OracleContact));
    for kind in AgentKind::all(&memory) {
        let job = experiments::jobs::Job::main(kind, 3);
        assert_eq!(job.training_key(&heldout).unwrap(), job.training_key(&memory).unwrap(), "{}", job.name());
    }
    // Its leave-one-rule-out arm takes every agent of the benchmark and adds four kinds.
    let rules = ExperimentConfig::from_toml(include_str!("../../../configs/study-heldout-rules.toml"))
        .unwrap()
        .check()
        .unwrap();
    assert_eq!(AgentKind::all(&rules).len(), 9 + 4);
    for kind in kinds {
        let job = experiments::jobs::Job::main(kind, 3);
        assert_eq!(job.training_key(&rules).unwrap(), job.training_key(&heldout).unwrap(), "{}", job.name());
    }
    // The map row with a third medium takes every agent of the benchmark.
    let map =
        ExperimentConfig::from_toml(include_str!("../../../configs/study-heldout-map.toml")).unwrap().check().unwrap();
    for kind in AgentKind::all(&heldout) {
        let job = experiments::jobs::Job::main(kind, 3);
        assert_eq!(job.training_key(&map).unwrap(), job.training_key(&heldout).unwrap(), "{}", job.name());
    }
    // The constants and break-even studies share the paper's jobs: the same configuration but
    // for their label, their study and (constants) the number of seeds — none of which a job
    // depends on —, so --agents-from finds the paper's agents.
    let strip = |mut c: ExperimentConfig| {
        c.run.label.clear();
        c.run.seeds = 10;
        c.study = None;
        c
    };
    for text in [
        include_str!("../../../configs/study-constants.toml"),
        include_str!("../../../configs/study-constants-noise.toml"),
        include_str!("../../../configs/study-breakeven.toml"),
        include_str!("../../../configs/study-breakeven-noise.toml"),
    ] {
        assert_eq!(strip(ExperimentConfig::from_toml(text).unwrap()), strip(paper_again()));
    }
    // The learning noise study trains the noise study's agents: the same but for the test's
    // `learn`.
    let (noise, mut learn) = (
        ExperimentConfig::from_toml(include_str!("../../../configs/study-noise.toml")).unwrap(),
        ExperimentConfig::from_toml(include_str!("../../../configs/study-noise-learn.toml")).unwrap(),
    );
    // The retuned noise and similar studies drive the agents of their base studies.
    for (text, base) in [
        (include_str!("../../../configs/study-noise-eps1e-8.toml"), include_str!("../../../configs/study-noise.toml")),
        (include_str!("../../../configs/study-noise-eps1e-4.toml"), include_str!("../../../configs/study-noise.toml")),
        (
            include_str!("../../../configs/study-similar-kappa1.toml"),
            include_str!("../../../configs/study-similar.toml"),
        ),
        (
            include_str!("../../../configs/study-similar-kappa4.toml"),
            include_str!("../../../configs/study-similar.toml"),
        ),
        (include_str!("../../../configs/study-noise-kappa4.toml"), include_str!("../../../configs/study-noise.toml")),
        (
            include_str!("../../../configs/study-similar-eps1e-4.toml"),
            include_str!("../../../configs/study-similar.toml"),
        ),
    ] {
        let (a, b) = (ExperimentConfig::from_toml(text).unwrap(), ExperimentConfig::from_toml(base).unwrap());
        assert_eq!(strip(a), strip(b));
    }
    assert_eq!(learn.evaluation.tests[0].learn, Some(true));
    learn.evaluation.tests[0].learn = None;
    assert_eq!(strip(learn), strip(noise));
}

fn paper_again() -> ExperimentConfig {
    ExperimentConfig::from_toml(include_str!("../../../configs/paper.toml")).unwrap()
}

/// Unknown keys and out-of-range values are rejected with the key named.
#[test]
fn bad_configurations_name_the_key() {
    let unknown = ExperimentConfig::from_toml("[evaluation]\nstepz = 3\n").unwrap_err().to_string();
    assert!(unknown.contains("stepz") && unknown.contains("line 2"), "{unknown}");
    // A medium's keys are its physics' (a tagged enum): another physics' key, or a missing one,
    // is refused as the text is read, at the line of its `[[media]]`.
    for (text, says) in [
        (
            "[run]\nseeds = 2\n[[media]]\nname = \"a\"\nkind = \"viscous\"\ncontacts = [\"fluid\"]\n",
            "unknown field `contacts`",
        ),
        ("[run]\nseeds = 2\n[[media]]\nname = \"a\"\nkind = \"mixed\"\n", "missing field `contacts`"),
    ] {
        let err = ExperimentConfig::from_toml(text).unwrap_err().to_string();
        assert!(err.contains(says) && err.contains("(line 3)"), "{text:?} → {err}");
    }
    let cases = [
        ("[run]\nseeds = 0\n", "run.seeds"),
        ("[training]\nupdate_every = 1\n", "training.update_every"),
        (
            "[[evaluation.tests]]\nname = \"t\"\ntitle = \"t\"\nschedule = { kind = \"cycle\", segments = [[\"honey\", 9]] }\n",
            "evaluation.tests[0].schedule.segments[0]: no medium named `honey`",
        ),
        ("[training]\ncycle = [\"viscous\", \"lava\"]\n", "training.cycle[1]: no medium named `lava`"),
        ("[[media]]\nname = \"a\"\nkind = \"friction\"\ncoefficients = [1.0, -2.0, 1.0]\n", "media[0] (a)"),
        ("[[media]]\nname = \"a b\"\nkind = \"viscous\"\n", "media[0].name"),
        (
            "[[media]]\nname = \"a\"\nkind = \"viscous\"\n[[media]]\nname = \"a\"\nkind = \"viscous\"\n",
            "media[1].name: `a` is defined twice",
        ),
        (
            "[[media]]\nname = \"s\"\nkind = \"interface\"\nboundaries = [1.0, 0.0]\nregions = [\"fluid\", \"substrate\", \"fluid\"]\n",
            "boundaries",
        ),
        ("[[media]]\nname = \"v\"\nkind = \"viscous\"\nkt = -1.0\n", "media[0].kt"),
        ("spheres = 2\n", "spheres: must be in 3..="),
        ("[ppo]\ngamma = 2.0\n", "gamma"),
        ("[robot]\ndt = -1.0\n", "dt"),
        ("[detection.detector]\nkappa = -1.0\n", "kappa"),
        // Sizes beyond the documented limits are refused before any work starts.
        ("[run]\nseeds = 100000000000000\n", "run.seeds: at most 1000"),
        ("[run]\nthreads = 100000\n", "run.threads: at most 256"),
        ("[evaluation]\nscore_states = 1000000000\n", "evaluation.score_states: at most 100000"),
        ("[ppo]\nactor_hidden = [1000000000]\n", "actor_hidden"),
        ("[detection.ensemble]\nmembers = 0\n", "detection.ensemble"),
        ("[detection.partial_model]\nkind = \"polynomial\"\ndegree = 9\n", "detection.partial_model.degree"),
        ("[detection]\nablation = [{ kind = \"ensemble\" }]\n", "detection.ablation[0]"),
    ];
    for (text, key) in cases {
        let err = ExperimentConfig::from_toml(text).unwrap().check().unwrap_err().to_string();
        assert!(err.contains(key), "{text:?} → {err}");
    }
}

/// Every shipped profile with a committed result resolves to the configuration that result ran
/// with (`docs/results/NAME/config.toml`, written fully resolved by the run): `extends` and the
/// paper's defaults reproduce every committed run's configuration key for key, and its text.
#[test]
fn shipped_profiles_resolve_to_their_committed_runs() {
    let results = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results");
    let mut compared = 0;
    for (name, _) in experiments::config::profiles::SHIPPED {
        let dir = results.join(name);
        if !dir.join("config.toml").is_file() {
            continue;
        }
        let ran = ExperimentConfig::from_run_folder(&dir).unwrap();
        assert_eq!(ExperimentConfig::profile(name).unwrap(), ran, "{name}");
        // … and writes that file again byte for byte (the text job keys are made of).
        let text = std::fs::read_to_string(dir.join("config.toml")).unwrap();
        assert_eq!(ran.to_toml(), text, "{name}");
        compared += 1;
    }
    assert_eq!(compared, experiments::config::profiles::SHIPPED.len() - 1, "every profile but quick has a run");
}

/// Every committed study reads back from its `summary.json` (a cell missing or of the wrong type
/// would be an error) and writes the same `study` object again.
#[test]
fn committed_studies_read_back_and_write_the_same_object() {
    let results = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results");
    let mut read = 0;
    for entry in std::fs::read_dir(&results).unwrap() {
        let dir = entry.unwrap().path();
        let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else { continue };
        let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
        if summary["study"].is_null() {
            continue;
        }
        let outcome = experiments::studies::StudyOutcome::from_run_folder(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        assert_eq!(outcome.to_json(), summary["study"], "{}", dir.display());
        read += 1;
    }
    assert!(read >= 16, "{read} committed studies");
}

/// REPORT.md's key numbers name their subject: written from the committed paper run's summary,
/// Fig 4a's verdicts read "detecting ahead of …", and where the paper's claim holds in sign the
/// report says so and gives the size (the friction ratio 1.11, where the paper has ≈ 2).
#[test]
fn the_report_names_the_subject_of_each_verdict_and_the_size_of_an_agreement() {
    let results = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/paper");
    let mut summary: experiments::outputs::Summary =
        serde_json::from_str(&std::fs::read_to_string(results.join("summary.json")).unwrap()).unwrap();
    let exp = ExperimentConfig::from_run_folder(&results).unwrap().check().unwrap();
    let dir = std::env::temp_dir().join(format!("microbot-report-words-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let report = |summary: &experiments::outputs::Summary| {
        experiments::outputs::report::write(&dir, summary, &exp, None).unwrap();
        std::fs::read_to_string(dir.join("REPORT.md")).unwrap()
    };
    let words = report(&summary);
    assert!(
        words.contains(
            "| detecting ahead of fluid specialist; tie with friction specialist; tie with single; tie with oracle; \
             tie with history; tie with oracle (fresh) |"
        ),
        "{words}"
    );
    assert!(words.contains("— not shown: a tie with the friction specialist."), "{words}");
    // Had the detecting agent been ahead of the friction specialist in Fig 4a too, the sign would
    // agree with the paper's and the size (the ratio of means, 1.11) would not.
    let c = summary.paired.iter_mut().find(|c| c.measure == "fig4a" && c.against == "friction_specialist").unwrap();
    c.paired.verdict = experiments::stats::Verdict::Ahead;
    let words = report(&summary);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(words.contains("— the sign agrees; the size is 1.11× the friction specialist's"), "{words}");
}
