//! The viscoelastic medium and background flows in experiment configurations: accepted, refused
//! by name, and reported.

use experiments::agent::{Agent, trace};
use experiments::config::ExperimentConfig;
use experiments::jobs::AgentKind;
use experiments::outputs::trace_csv;
use microbot_physics::{Flow, Medium};

const MEDIA: &str = "[[media]]\nname = \"viscous\"\nkind = \"viscous\"\n\
    [[media]]\nname = \"friction\"\nkind = \"friction\"\n";

fn with(extra: &str, evaluation: &str) -> Result<experiments::config::Experiment, String> {
    let text = format!(
        "{MEDIA}{extra}\n[evaluation]\nsteps = 30\n{evaluation}\n[[evaluation.tests]]\nname = \"t\"\ntitle = \"t\"\n\
         schedule = {{ kind = \"fixed\", medium = \"mucus\" }}\n"
    );
    ExperimentConfig::from_toml(&text).map_err(|e| e.to_string())?.check().map_err(|e| e.to_string())
}

/// `kind = "viscoelastic"` with `beta`, `relaxation_time` and a flow becomes the physics' medium
/// and flow.
#[test]
fn a_viscoelastic_medium_with_a_flow_is_accepted() {
    let exp = with(
        "[[media]]\nname = \"mucus\"\nkind = \"viscoelastic\"\nbeta = 0.5\nrelaxation_time = 2.0\n\
         flow = { kind = \"oscillatory\", amplitude = 0.02, period = 5.0 }\n",
        "",
    )
    .unwrap();
    let m = &exp.media()[2];
    assert_eq!(m.medium, Medium::Viscoelastic { beta: 0.5, relaxation_time: 2.0, substeps: 4 });
    assert_eq!(m.flow, Some(Flow::Oscillatory { mean: 0.0, amplitude: 0.02, period: 5.0, phase: 0.0 }));
    assert_eq!(m.description, "viscoelastic fluid");
}

/// Hostile media are refused with the key that is wrong: a key its physics lacks or does not
/// read when the text is read (at the line of its `[[media]]`), a value out of range when it is
/// checked.
#[test]
fn hostile_media_are_refused_by_name() {
    let cases = [
        ("kind = \"viscoelastic\"\nbeta = 1.5\nrelaxation_time = 1.0", "beta"),
        ("kind = \"viscoelastic\"\nbeta = 0.0\nrelaxation_time = 1.0", "beta"),
        ("kind = \"viscoelastic\"\nbeta = nan\nrelaxation_time = 1.0", "beta"),
        ("kind = \"viscoelastic\"\nbeta = 0.5\nrelaxation_time = -1.0", "relaxation_time"),
        ("kind = \"viscoelastic\"\nbeta = 0.5\nrelaxation_time = nan", "relaxation_time"),
        ("kind = \"viscoelastic\"\nbeta = 0.5", "missing field `relaxation_time` (line 7)"),
        ("kind = \"viscoelastic\"\nbeta = 0.5\nrelaxation_time = 1.0\nkt = 0.001", "kt"),
        ("kind = \"viscous\"\nbeta = 0.5", "unknown field `beta`"),
        ("kind = \"friction\"\nflow = { kind = \"constant\", speed = 0.1 }", "unknown field `flow`"),
        ("kind = \"viscous\"\nflow = { kind = \"constant\", speed = nan }", "media[2].flow"),
        ("kind = \"viscous\"\nflow = { kind = \"telegraph\", speed = 0.1, rate = -1.0, seed = 0 }", "rate"),
        ("kind = \"viscous\"\nflow = { kind = \"whirlpool\" }", "whirlpool"),
    ];
    for (medium, named) in cases {
        let err = with(&format!("[[media]]\nname = \"mucus\"\n{medium}\n"), "").unwrap_err();
        assert!(err.contains(named), "{medium}: {err}");
    }
}

/// With `relative_displacement`, a test in a constant flow records the displacement relative to
/// the flow beside the displacement over the ground: their difference is `U t`.
#[test]
fn the_relative_displacement_is_reported_beside_the_ground_one() {
    let exp = with(
        "[[media]]\nname = \"mucus\"\nkind = \"viscous\"\nflow = { kind = \"constant\", speed = 0.05 }\n",
        "relative_displacement = true",
    )
    .unwrap();
    let agent = Agent::new(AgentKind::Specialist("viscous".into()), &exp, 0).unwrap();
    let tr = trace(&agent, 0, &exp.tests()[0], &exp).unwrap();
    assert_eq!(tr.relative.len(), 30);
    for (k, (x, r)) in tr.displacement.iter().zip(&tr.relative).enumerate() {
        let carried = 0.05 * 0.1 * (k + 1) as f64;
        assert!((*x as f64 - *r as f64 - carried).abs() < 1e-5, "step {k}: {x} − {r} ≠ {carried}");
    }
    let csv = trace_csv(&tr, &exp);
    assert!(csv.starts_with("step,medium,displacement,context,event,relative\n"), "{}", &csv[..80]);
    // Without the setting nothing is recorded and the columns are the paper's.
    let plain =
        with("[[media]]\nname = \"mucus\"\nkind = \"viscous\"\nflow = { kind = \"constant\", speed = 0.05 }\n", "")
            .unwrap();
    let tr = trace(&agent, 0, &plain.tests()[0], &plain).unwrap();
    assert!(tr.relative.is_empty());
    assert!(trace_csv(&tr, &plain).starts_with("step,medium,displacement,context,event\n"));
}

/// A telegraph flow's flips differ between runs of different seeds and repeat for the same seed.
#[test]
fn each_run_seed_sees_its_own_telegraph_flips() {
    use experiments::world::{RobotEnv, Schedule};
    use microbot_rl::{StepBatch, VecEnv};
    let exp = with(
        "[[media]]\nname = \"mucus\"\nkind = \"viscous\"\nflow = { kind = \"telegraph\", speed = 0.05, rate = 1.0, seed = 3 }\n",
        "",
    )
    .unwrap();
    let run = |seed: u64| {
        let mut env = RobotEnv::new(exp.params(), exp.media(), 2, 1, 100, Schedule::Fixed { medium: 2 }, seed).unwrap();
        let mut obs = vec![0.0; 2];
        env.reset(&mut obs);
        let mut out = StepBatch::new(1, 2);
        (0..200)
            .map(|_| {
                env.step(&[0.0, 0.0], &mut out);
                env.last_advection(0)
            })
            .collect::<Vec<f64>>()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1), run(2));
    assert!(run(1).iter().any(|a| *a < 0.0) && run(1).iter().any(|a| *a > 0.0), "it flips");
}
