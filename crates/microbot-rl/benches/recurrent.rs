//! Recurrent PPO's costs (`cargo bench -p microbot-rl --bench recurrent`): one minibatch
//! gradient by the written-out host pass against burn's autodiff of the same forward pass
//! (the choice the crate made), and one whole update cycle (rollout + update) as environment
//! steps per second.
//!
//! The shapes are sb3-contrib `RecurrentPPO`'s defaults where they apply to a Pendulum-sized
//! task: 3 observations, 1 action, heads 64-64 above a 64-unit GRU per head, 8 environments ×
//! 128 steps per rollout, sequences of 32 steps; minibatches of 128 steps (4 sequences) and 512
//! (16). The environment is a cheap deterministic oscillator, so the learner's own cost is what
//! is measured.

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use microbot_rl::recurrent::{Backprop, RecurrentParams, RecurrentPpo, RecurrentRollout};
use microbot_rl::{PpoParams, StepBatch, VecEnv};
use std::hint::black_box;

/// `s ← rotate(s) + 0.1 a`, reward `−‖s‖²`, episodes of 200 steps: 3 observations, 1 action.
struct Spin {
    s: Vec<[f32; 3]>,
    t: Vec<usize>,
}

impl VecEnv for Spin {
    fn num_envs(&self) -> usize {
        self.s.len()
    }
    fn obs_dim(&self) -> usize {
        3
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, obs: &mut [f32]) {
        for (e, s) in self.s.iter_mut().enumerate() {
            *s = [1.0, 0.0, 0.1 * e as f32];
            obs[3 * e..3 * e + 3].copy_from_slice(s);
        }
    }
    fn step(&mut self, a: &[f32], out: &mut StepBatch) {
        for e in 0..self.s.len() {
            let [x, y, z] = self.s[e];
            let u = a[e].clamp(-2.0, 2.0);
            self.s[e] = [0.995 * x - 0.0998 * y, 0.0998 * x + 0.995 * y + 0.1 * u, 0.9 * z];
            out.rewards[e] = -(x * x + y * y + z * z);
            self.t[e] += 1;
            out.terminated[e] = false;
            out.truncated[e] = self.t[e] == 200;
            out.final_obs[3 * e..3 * e + 3].copy_from_slice(&self.s[e]);
            if out.truncated[e] {
                self.t[e] = 0;
                self.s[e] = [1.0, 0.0, 0.0];
            }
            out.obs[3 * e..3 * e + 3].copy_from_slice(&self.s[e]);
        }
    }
}

fn learner(minibatch_size: usize) -> RecurrentPpo {
    let ppo = PpoParams { minibatch_size, ..PpoParams::default() };
    let cfg = RecurrentParams { ppo, gru_hidden: 64, bptt_len: 32, shared_torso: false };
    RecurrentPpo::new(cfg.check().expect("valid settings"), 3, 1).expect("a learner")
}

fn bench(c: &mut Criterion) {
    let envs = 8;
    let mut env = Spin { s: vec![[0.0; 3]; envs], t: vec![0; envs] };
    let mut ppo = learner(128);
    let mut rollout = RecurrentRollout::new(envs, 3, 1);
    ppo.collect(&mut env, 128, &mut rollout).expect("a rollout");
    let n = ppo.parameters().len();
    let mut group = c.benchmark_group("recurrent_minibatch_gradient");
    for chunks in [4usize, 16] {
        group.throughput(Throughput::Elements((chunks * 32) as u64));
        for (name, how) in [("host", Backprop::Host), ("autodiff", Backprop::Autodiff)] {
            let mut grad = vec![0.0f32; n];
            group.bench_function(format!("{name}_{}_steps", chunks * 32), |b| {
                b.iter(|| black_box(ppo.gradient(&rollout, 0..chunks, how, &mut grad).expect("a gradient")))
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("recurrent_update_cycle");
    group.sample_size(10);
    group.throughput(Throughput::Elements((envs * 128) as u64));
    group.bench_function("collect_and_update_1024_steps_10_epochs", |b| {
        b.iter(|| {
            ppo.collect(&mut env, 128, &mut rollout).expect("a rollout");
            black_box(ppo.update(&rollout).expect("an update"))
        })
    });
    group.finish();
}

criterion_group!(
    name = benches;
    config = Criterion::default()
        .measurement_time(std::time::Duration::from_secs(4))
        .warm_up_time(std::time::Duration::from_secs(1));
    targets = bench
);
criterion_main!(benches);
