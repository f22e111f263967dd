//! Regression tests for four bugs found by a user's trial (each test names the fact it checks).

use microbot_rl::{Ppo, PpoParams, RlError, RolloutBuffer, StepBatch, VecEnv};

/// Episodes of exactly `len` steps on a line (observation 0.5 + t/10); the episode ends by termination or by truncation;
/// `final_nan` poisons the final observation.
struct Line {
    n: usize,
    len: u32,
    t: Vec<u32>,
    terminate: bool,
    final_nan: bool,
}

impl Line {
    fn new(n: usize, len: u32, terminate: bool) -> Self {
        Self { n, len, t: vec![0; n], terminate, final_nan: false }
    }
}

impl VecEnv for Line {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        1
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, obs: &mut [f32]) {
        self.t.iter_mut().for_each(|t| *t = 0);
        obs.iter_mut().for_each(|o| *o = 0.5);
    }
    fn step(&mut self, _a: &[f32], out: &mut StepBatch) {
        for e in 0..self.n {
            self.t[e] += 1;
            out.rewards[e] = 1.0;
            let end = self.t[e] == self.len;
            out.terminated[e] = end && self.terminate;
            out.truncated[e] = end && !self.terminate;
            out.final_obs[e] = if self.final_nan { f32::NAN } else { 0.5 + self.t[e] as f32 / 10.0 };
            if end {
                self.t[e] = 0;
            }
            out.obs[e] = 0.5 + self.t[e] as f32 / 10.0;
        }
    }
}

fn cfg() -> PpoParams {
    PpoParams { actor_hidden: vec![8], critic_hidden: vec![8], minibatch_size: 4, seed: 5, ..PpoParams::default() }
}

/// Bug 1: an episode that ends on the rollout's last step keeps its own bootstrap — 0 after a
/// termination (the last advantage is `r − V(s)`), `V(final_obs)` after a truncation — instead
/// of `V` of the next episode's first state.
#[test]
fn an_episode_ending_on_the_last_step_keeps_its_bootstrap() {
    for terminate in [true, false] {
        let mut ppo = Ppo::new(cfg().check().unwrap(), 1, 1).unwrap();
        let mut env = Line::new(1, 4, terminate);
        let mut buf = RolloutBuffer::new(1, 1, 1);
        ppo.collect(&mut env, 4, &mut buf).unwrap();
        let (gamma, lambda) = (0.9, 1.0);
        let (adv, _) = buf.advantages(gamma, lambda).unwrap();
        let (obs, _, _, values) = buf.flat();
        assert_eq!(obs.len(), 4);
        let v_end = if terminate { 0.0 } else { ppo.value(&[0.9], 1)[0] };
        let expected = 1.0 + gamma as f32 * v_end - values[3];
        approx::assert_abs_diff_eq!(adv[3], expected, epsilon = 1e-6);
        // The bug's value would have been V(first state of the next episode) = V(0).
        let wrong = 1.0 + gamma as f32 * ppo.value(&[0.5], 1)[0] - values[3];
        assert!((adv[3] - wrong).abs() > 1e-6, "terminate = {terminate}: the next episode's value leaked in");
    }
}

/// Bug 2: a non-finite final observation is an error, not a silent NaN in every parameter.
#[test]
fn a_nan_final_observation_is_an_error() {
    let mut ppo = Ppo::new(cfg().check().unwrap(), 1, 1).unwrap();
    let mut env = Line { final_nan: true, ..Line::new(2, 3, false) };
    let mut buf = RolloutBuffer::new(2, 1, 1);
    let err = ppo.collect(&mut env, 6, &mut buf).unwrap_err();
    assert!(matches!(err, RlError::NonFinite { what: "final observation" }), "{err}");
    assert!(ppo.parameters().iter().all(|p| p.is_finite()));
}

/// Bug 3: a rollout buffer with fewer streams than environments is an error, not a panic.
#[test]
fn a_buffer_with_too_few_streams_is_an_error() {
    let mut ppo = Ppo::new(cfg().check().unwrap(), 1, 1).unwrap();
    let mut env = Line::new(3, 5, true);
    let mut buf = RolloutBuffer::new(2, 1, 1);
    let err = ppo.collect(&mut env, 4, &mut buf).unwrap_err();
    assert!(err.to_string().contains("2 streams") && err.to_string().contains("3 environments"), "{err}");
}

/// Bug 4: a checkpoint whose observation normaliser has the wrong dimension is refused.
#[test]
fn a_checkpoint_with_a_mismatched_normaliser_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ppo.json");
    let mut ppo = Ppo::new(PpoParams { normalize_obs: true, ..cfg() }.check().unwrap(), 2, 1).unwrap();
    ppo.observe_raw(&[0.5, 1.0], 1);
    ppo.save(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    for field in ["mean", "var"] {
        json["state"]["norm"][field].as_array_mut().unwrap().pop();
    }
    // Rewrite only the normaliser (serde_json::Value cannot hold the u128 RNG state).
    let norm = serde_json::to_string(&json["state"]["norm"]).unwrap();
    let start = text.find("\"norm\":").unwrap() + "\"norm\":".len();
    let end = start + text[start..].find('}').unwrap() + 1;
    std::fs::write(&path, format!("{}{norm}{}", &text[..start], &text[end..])).unwrap();
    let err = Ppo::load(&path).unwrap_err().to_string();
    assert!(err.contains("normaliser has dimension 1"), "{err}");
}
