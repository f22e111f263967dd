//! The PPO learner: probability facts, determinism, checkpoints and learning.

use microbot_rl::{Ppo, PpoParams, RolloutBuffer, StepBatch, VecEnv};
use statrs::distribution::{Continuous, Normal};
use statrs::statistics::Distribution;

/// One-step episodes with reward −‖a − f(s)‖², f(s) = (0.8 s₁ − 0.5 s₂, 0.3 + 0.4 s₂): the best
/// deterministic policy earns 0.
struct Target {
    s: Vec<f32>,
    k: u64,
}

impl Target {
    fn new(n: usize) -> Self {
        let mut t = Self { s: vec![0.0; 2 * n], k: 0 };
        for e in 0..n {
            t.draw(e);
        }
        t
    }
    fn draw(&mut self, e: usize) {
        for j in 0..2 {
            self.k = self.k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            self.s[2 * e + j] = ((self.k >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0;
        }
    }
    fn f(s: &[f32]) -> [f32; 2] {
        [0.8 * s[0] - 0.5 * s[1], 0.3 + 0.4 * s[1]]
    }
}

impl VecEnv for Target {
    fn num_envs(&self) -> usize {
        self.s.len() / 2
    }
    fn obs_dim(&self) -> usize {
        2
    }
    fn act_dim(&self) -> usize {
        2
    }
    fn reset(&mut self, obs: &mut [f32]) {
        obs.copy_from_slice(&self.s);
    }
    fn step(&mut self, a: &[f32], out: &mut StepBatch) {
        for e in 0..self.num_envs() {
            let f = Self::f(&self.s[2 * e..2 * e + 2]);
            out.rewards[e] = -((a[2 * e] - f[0]).powi(2) + (a[2 * e + 1] - f[1]).powi(2));
            out.terminated[e] = true;
            out.truncated[e] = false;
            out.final_obs[2 * e..2 * e + 2].copy_from_slice(&self.s[2 * e..2 * e + 2]);
            self.draw(e);
            out.obs[2 * e..2 * e + 2].copy_from_slice(&self.s[2 * e..2 * e + 2]);
        }
    }
}

/// Mean squared error of the deterministic policy on a fixed grid of states.
fn policy_error(ppo: &Ppo) -> f64 {
    let mut err = 0.0;
    let mut n = 0;
    for i in 0..11 {
        for j in 0..11 {
            let s = [i as f32 / 5.0 - 1.0, j as f32 / 5.0 - 1.0];
            let a = ppo.mean_action(&s, 1);
            let f = Target::f(&s);
            err += ((a[0] - f[0]).powi(2) + (a[1] - f[1]).powi(2)) as f64;
            n += 1;
        }
    }
    err / n as f64
}

fn train(ppo: &mut Ppo, env: &mut Target, updates: usize, steps: usize) {
    let mut buf = RolloutBuffer::new(env.num_envs(), 2, 2);
    for _ in 0..updates {
        ppo.collect(env, steps, &mut buf).unwrap();
        ppo.update(&buf).unwrap();
    }
}

/// The log-probability of a sampled action and the policy entropy are those of the diagonal
/// Gaussian N(μ, σ²) (statrs), σ = e^{log σ}.
#[test]
fn gaussian_log_prob_and_entropy_match_statrs() {
    let cfg = PpoParams { init_log_std: -0.7, seed: 3, ..PpoParams::default() };
    let mut ppo = Ppo::new(cfg.check().unwrap(), 2, 2).unwrap();
    let obs = [0.3f32, -0.2];
    let mean = ppo.mean_action(&obs, 1);
    let acted = ppo.act(&obs, 1, false);
    let sigma = (-0.7f64).exp();
    let closed: f64 = (0..2).map(|j| Normal::new(mean[j] as f64, sigma).unwrap().ln_pdf(acted.actions[j] as f64)).sum();
    approx::assert_abs_diff_eq!(acted.logp[0] as f64, closed, epsilon = 1e-5);
    // Entropy reported by an update equals 2 × the entropy of N(·, σ²) (log σ unchanged at the
    // first minibatch; the mean over minibatches moves by at most a few lr steps).
    let mut env = Target::new(4);
    let mut buf = RolloutBuffer::new(4, 2, 2);
    ppo.collect(&mut env, 16, &mut buf).unwrap();
    let stats = ppo.update(&buf).unwrap();
    let h = 2.0 * Normal::new(0.0, sigma).unwrap().entropy().unwrap();
    approx::assert_abs_diff_eq!(stats.entropy, h, epsilon = 0.01);
}

/// Same seed → bit-identical parameters after several updates; another seed differs.
#[test]
fn same_seed_gives_bit_identical_parameters() {
    let run = |seed| {
        let mut ppo =
            Ppo::new(PpoParams { seed, total_updates: 3, ..PpoParams::default() }.check().unwrap(), 2, 2).unwrap();
        let mut env = Target::new(8);
        train(&mut ppo, &mut env, 3, 16);
        ppo.parameters().to_vec()
    };
    let (a, b, c) = (run(5), run(5), run(6));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert_ne!(a, c);
}

/// A run checkpointed after one update and resumed is bit-identical to the uninterrupted run
/// (weights, Adam moments, RNG, counters and the open episodes all restored).
#[test]
fn checkpoint_resume_is_bit_identical() {
    let cfg = PpoParams { seed: 9, total_updates: 3, normalize_obs: true, ..PpoParams::default() };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ppo.json");

    let mut straight = Ppo::new(cfg.clone().check().unwrap(), 2, 2).unwrap();
    let mut env_a = Target::new(8);
    train(&mut straight, &mut env_a, 3, 16);

    let mut first = Ppo::new(cfg.check().unwrap(), 2, 2).unwrap();
    let mut env_b = Target::new(8);
    train(&mut first, &mut env_b, 1, 16);
    first.save(&path).unwrap();
    drop(first);
    let mut resumed = Ppo::load(&path).unwrap();
    train(&mut resumed, &mut env_b, 2, 16);
    assert_eq!(resumed.updates(), 3);
    assert!(straight.parameters().iter().zip(resumed.parameters()).all(|(x, y)| x.to_bits() == y.to_bits()));
}

/// Corrupt or mismatched checkpoints are errors that say what is wrong.
#[test]
fn bad_checkpoints_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ppo.json");
    let ppo = Ppo::new(PpoParams::default().check().unwrap(), 2, 2).unwrap();
    ppo.save(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();

    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let e = Ppo::load(&path).unwrap_err().to_string();
    assert!(e.contains("corrupt file"), "{e}");

    std::fs::write(&path, text.replace("\"obs_dim\":2", "\"obs_dim\":3")).unwrap();
    let e = Ppo::load(&path).unwrap_err().to_string();
    assert!(e.contains("`theta` has"), "{e}");

    let e = Ppo::load(&dir.path().join("missing.json")).unwrap_err().to_string();
    assert!(e.contains("missing.json"), "{e}");
}

/// PPO learns the optimal deterministic policy of the target task: the mean policy's squared
/// error falls by ≥ 90 % of the way from the initial policy's to the optimum (0).
#[test]
fn ppo_learns_a_known_optimum() {
    let cfg = PpoParams { seed: 1, total_updates: 40, ..PpoParams::default() };
    let mut ppo = Ppo::new(cfg.check().unwrap(), 2, 2).unwrap();
    let before = policy_error(&ppo);
    let mut env = Target::new(32);
    train(&mut ppo, &mut env, 40, 16);
    let after = policy_error(&ppo);
    println!("policy error {before:.4} → {after:.4}");
    assert!(after <= 0.1 * before, "{before} → {after}");
}

/// Invalid configurations are rejected with the field named.
#[test]
fn invalid_config_names_the_field() {
    for (cfg, field) in [
        (PpoParams { gamma: 0.0, ..PpoParams::default() }, "gamma"),
        (PpoParams { minibatch_size: 0, ..PpoParams::default() }, "minibatch_size"),
        (PpoParams { actor_hidden: vec![64, 0], ..PpoParams::default() }, "actor_hidden"),
        (PpoParams { max_grad_norm: -1.0, ..PpoParams::default() }, "max_grad_norm"),
    ] {
        let e = cfg.check().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
