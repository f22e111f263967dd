//! Recurrent PPO: its gradient, its memory, its checkpoints, and that it learns what a
//! memoryless learner cannot.

use microbot_rl::recurrent::{Backprop, RecurrentParams, RecurrentPpo, RecurrentRollout};
use microbot_rl::{Ppo, PpoParams, RolloutBuffer, StepBatch, VecEnv};

/// Recall a cue: an episode of `len` steps shows a cue ±1 at its first step and zeros after; the
/// reward at every later step is −(a − cue)². A memoryless policy can do no better than a = 0
/// (reward −1 per step); one that remembers earns 0. Cues come from a fixed LCG stream.
struct Cue {
    len: usize,
    t: Vec<usize>,
    cue: Vec<f32>,
    k: u64,
}

impl Cue {
    fn new(envs: usize, len: usize) -> Self {
        let mut c = Self { len, t: vec![0; envs], cue: vec![0.0; envs], k: 7 };
        for e in 0..envs {
            c.cue[e] = c.draw();
        }
        c
    }
    fn draw(&mut self) -> f32 {
        self.k = self.k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        if (self.k >> 33) & 1 == 0 { 1.0 } else { -1.0 }
    }
}

impl VecEnv for Cue {
    fn num_envs(&self) -> usize {
        self.t.len()
    }
    fn obs_dim(&self) -> usize {
        1
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, obs: &mut [f32]) {
        self.t.fill(0);
        obs.copy_from_slice(&self.cue);
    }
    fn step(&mut self, a: &[f32], out: &mut StepBatch) {
        for e in 0..self.t.len() {
            out.rewards[e] = if self.t[e] == 0 { 0.0 } else { -(a[e].clamp(-2.0, 2.0) - self.cue[e]).powi(2) };
            self.t[e] += 1;
            out.terminated[e] = false;
            out.truncated[e] = self.t[e] == self.len;
            out.final_obs[e] = 0.0;
            out.obs[e] = 0.0;
            if out.truncated[e] {
                self.t[e] = 0;
                self.cue[e] = self.draw();
                out.obs[e] = self.cue[e];
            }
        }
    }
}

fn params(shared_torso: bool, seed: u64) -> RecurrentParams {
    RecurrentParams {
        ppo: PpoParams {
            actor_hidden: vec![16],
            critic_hidden: vec![16],
            minibatch_size: 64,
            learning_rate: 3e-3,
            anneal_lr: false,
            seed,
            ..PpoParams::default()
        },
        gru_hidden: 12,
        bptt_len: 8,
        shared_torso,
    }
}

/// The written-out gradient is burn autodiff's, for both torsos, on a minibatch whose chunks
/// hold episode starts, start from carried hidden states and end short of `bptt_len` (a
/// rollout of 21 steps cut into chunks of 8).
#[test]
fn the_host_gradient_is_the_autodiff_gradient() {
    for shared in [false, true] {
        let mut ppo = RecurrentPpo::new(params(shared, 3).check().unwrap(), 1, 1).unwrap();
        let mut env = Cue::new(3, 5);
        let mut rollout = RecurrentRollout::new(3, 1, 1);
        ppo.collect(&mut env, 21, &mut rollout).unwrap();
        ppo.collect(&mut env, 21, &mut rollout).unwrap(); // chunks now start from non-zero states
        assert_eq!(rollout.chunks(), 9);
        let n = ppo.parameters().len();
        let (mut host, mut reference) = (vec![0.0f32; n], vec![0.0f32; n]);
        let l1 = ppo.gradient(&rollout, 0..9, Backprop::Host, &mut host).unwrap();
        let l2 = ppo.gradient(&rollout, 0..9, Backprop::Autodiff, &mut reference).unwrap();
        approx::assert_abs_diff_eq!(l1, l2, epsilon = 1e-6);
        let scale = reference.iter().fold(0.0f32, |m, g| m.max(g.abs()));
        for (a, b) in host.iter().zip(&reference) {
            approx::assert_abs_diff_eq!(a, b, epsilon = 1e-5 * scale + 1e-4 * b.abs());
        }
        assert!(host.iter().filter(|g| **g != 0.0).count() > n * 9 / 10, "shared = {shared}");
    }
}

/// The same seed gives the same bits, and a learner restored from its checkpoint mid-way —
/// hidden states of the unfinished episodes included — continues exactly as the original.
#[test]
fn a_restored_learner_continues_bit_identically() {
    let run = |restore: bool| {
        let mut ppo = RecurrentPpo::new(params(false, 11).check().unwrap(), 1, 1).unwrap();
        let mut env = Cue::new(4, 6);
        let mut rollout = RecurrentRollout::new(4, 1, 1);
        ppo.collect(&mut env, 17, &mut rollout).unwrap();
        ppo.update(&rollout).unwrap();
        if restore {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("learner.json");
            ppo.save(&path).unwrap();
            ppo = RecurrentPpo::load(&path).unwrap();
        }
        ppo.collect(&mut env, 17, &mut rollout).unwrap();
        ppo.update(&rollout).unwrap();
        (ppo.parameters().to_vec(), ppo.rollout_memory().unwrap().actor().to_vec())
    };
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (a, b, c) = (run(false), run(false), run(true));
    assert_eq!(bits(&a.0), bits(&b.0));
    assert_eq!(bits(&a.0), bits(&c.0));
    assert_eq!(bits(&a.1), bits(&c.1));
    assert!(a.1.iter().any(|h| *h != 0.0), "the learner remembers across rollouts");
}

/// Mean reward per step of the deterministic policy over 64 episodes of the cue task.
fn recurrent_score(ppo: &mut RecurrentPpo) -> f64 {
    let mut env = Cue::new(8, 6);
    let mut obs = vec![0.0; 8];
    env.reset(&mut obs);
    let mut memory = ppo.memory(8);
    let mut starts = vec![true; 8];
    let mut out = StepBatch::new(8, 1);
    let mut total = 0.0;
    for _ in 0..48 {
        let acted = ppo.act(&obs, &mut memory, &starts, true);
        env.step(&acted.actions, &mut out);
        total += out.rewards.iter().map(|r| *r as f64).sum::<f64>();
        starts.copy_from_slice(&out.truncated);
        obs.copy_from_slice(&out.obs);
    }
    total / (8.0 * 48.0)
}

/// The point of memory: on the cue task a recurrent learner ends within 0.1 of the perfect
/// reward per step (0), while the feed-forward learner with the same budget cannot do better
/// than the memoryless optimum −5/6 (reward −1 on 5 of every 6 steps).
#[test]
fn a_recurrent_learner_remembers_what_a_feed_forward_one_cannot() {
    let (envs, steps, updates) = (8, 48, 60);
    let mut ppo = RecurrentPpo::new(params(false, 5).check().unwrap(), 1, 1).unwrap();
    let mut env = Cue::new(envs, 6);
    let mut rollout = RecurrentRollout::new(envs, 1, 1);
    for _ in 0..updates {
        ppo.collect(&mut env, steps, &mut rollout).unwrap();
        ppo.update(&rollout).unwrap();
    }
    let remembered = recurrent_score(&mut ppo);
    assert!(remembered > -0.1, "recurrent: {remembered}");

    let ff = params(false, 5).ppo;
    let mut ppo = Ppo::new(PpoParams { actor_hidden: vec![16, 16], ..ff }.check().unwrap(), 1, 1).unwrap();
    let mut env = Cue::new(envs, 6);
    let mut buf = RolloutBuffer::new(envs, 1, 1);
    for _ in 0..updates {
        ppo.collect(&mut env, steps, &mut buf).unwrap();
        ppo.update(&buf).unwrap();
    }
    let mut env = Cue::new(8, 6);
    let mut obs = vec![0.0; 8];
    env.reset(&mut obs);
    let mut out = StepBatch::new(8, 1);
    let mut total = 0.0;
    for _ in 0..48 {
        env.step(&ppo.mean_action(&obs, 8), &mut out);
        total += out.rewards.iter().map(|r| *r as f64).sum::<f64>();
        obs.copy_from_slice(&out.obs);
    }
    let memoryless = total / (8.0 * 48.0);
    assert!(memoryless < -5.0 / 6.0 + 0.05, "feed-forward: {memoryless}");
}

/// Settings are checked by name.
#[test]
fn settings_are_checked_by_name() {
    for (p, name) in [
        (RecurrentParams { gru_hidden: 0, ..RecurrentParams::default() }, "gru_hidden"),
        (RecurrentParams { bptt_len: 0, ..RecurrentParams::default() }, "bptt_len"),
        (
            RecurrentParams { ppo: PpoParams { gamma: 2.0, ..PpoParams::default() }, ..RecurrentParams::default() },
            "gamma",
        ),
    ] {
        let err = p.check().unwrap_err().to_string();
        assert!(err.contains(&format!("`{name}`")), "{err}");
    }
    let p: RecurrentParams =
        serde_json::from_str(r#"{"gru_hidden": 32, "bptt_len": 16, "ppo": {"gamma": 0.9}}"#).unwrap();
    assert_eq!((p.gru_hidden, p.bptt_len, p.ppo.gamma), (32, 16, 0.9));
    let typo = serde_json::from_str::<RecurrentParams>(r#"{"gru_hiden": 32}"#).unwrap_err();
    assert!(typo.to_string().contains("gru_hiden"), "{typo}");
}

/// Learning transition by transition ([`Online`]) is learning from a collected rollout: one
/// stream stepped by hand through the same environment gives the same parameters, bit for bit,
/// as `collect` + `update` with the same number of steps per update.
#[test]
fn online_learning_is_collect_and_update() {
    use microbot_rl::recurrent::Online;
    let (steps, updates) = (20, 3);
    let mut batch = RecurrentPpo::new(params(false, 9).check().unwrap(), 1, 1).unwrap();
    let mut env = Cue::new(1, 7);
    let mut rollout = RecurrentRollout::new(1, 1, 1);
    for _ in 0..updates {
        batch.collect(&mut env, steps, &mut rollout).unwrap();
        batch.update(&rollout).unwrap();
    }
    let mut online = Online::new(RecurrentPpo::new(params(false, 9).check().unwrap(), 1, 1).unwrap());
    let mut env = Cue::new(1, 7);
    let mut obs = vec![0.0f32];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, 1);
    let mut done = 0;
    for _ in 0..steps * updates {
        let acted = online.act(&obs, false);
        env.step(&acted.actions, &mut out);
        let next = if out.truncated[0] { out.final_obs.clone() } else { out.obs.clone() };
        let stats = online.observe(&acted, out.rewards[0], false, out.truncated[0], &next, &out.obs, steps).unwrap();
        done += usize::from(stats.is_some());
        obs.copy_from_slice(&out.obs);
    }
    assert_eq!(done, updates);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(online.learner().parameters()), bits(batch.parameters()));
}
