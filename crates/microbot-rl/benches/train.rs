//! Training throughput of the PPO learner (`cargo bench -p microbot-rl [--features flex]`).
//!
//! The paper's schedule: 20 environments × 100 steps per update (2000 samples), 10 epochs,
//! 64-64 networks (tanh and ReLU), on a trivial environment (2-d observation, 2-d action,
//! constant cost) so that the learner's own cost is what is measured. Reports environment steps
//! per second of full training (rollout + update), the rollout's share, the µs per minibatch
//! step, a fingerprint of the trained parameters (the same bits for the same seed: how an
//! optimisation is checked to change no result), and for comparison the same two networks as
//! burn `Linear` modules: one training step with burn's Adam, and forward + backward alone.
//! `benches/compare_sb3.sh` runs this bench and Stable-Baselines3 on the same task side by side.
//!
//! Environment variables: `PPO_BENCH_UPDATES` (timed updates, default 5),
//! `PPO_BENCH_MINIBATCH` (one minibatch size instead of 64 and 500), `PPO_BENCH_ONLY` (words the
//! device and activation label must contain, e.g. `"Flex Relu"`).
//!
//! Timed by hand, not with criterion: each measurement is a whole training run of seconds
//! (rollouts and updates interleaved, the learner's state moving on), reported as environment
//! steps per second of training — a throughput of a long, stateful process rather than the
//! repeated short routine criterion's sampling is built for.

// The allocator of the `microbot` program (see crates/experiments/src/bin/microbot.rs): burn
// allocates a tensor per operation, and glibc's malloc made the step 25 % slower.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::time::{Duration, Instant};

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};
use microbot_rl::{Activation, Backend, Ppo, PpoParams, RolloutBuffer, StepBatch, VecEnv};

/// A plain burn 64-64 tanh MLP (burn's `Linear` modules), the baseline the learner is compared to.
#[derive(Module, Debug)]
struct Mlp {
    l1: Linear,
    l2: Linear,
    l3: Linear,
}

/// Actor and critic as one module, so one backward and one optimiser serve both.
#[derive(Module, Debug)]
struct Pair {
    actor: Mlp,
    critic: Mlp,
}

impl Mlp {
    fn new(out: usize, device: &Device) -> Self {
        Self {
            l1: LinearConfig::new(2, 64).init(device),
            l2: LinearConfig::new(64, 64).init(device),
            l3: LinearConfig::new(64, out).init(device),
        }
    }
    fn forward(&self, x: Tensor<2>, act: Activation) -> Tensor<2> {
        let f = |h: Tensor<2>| match act {
            Activation::Tanh => h.tanh(),
            Activation::Relu => burn::tensor::activation::relu(h),
        };
        self.l3.forward(f(self.l2.forward(f(self.l1.forward(x)))))
    }
}

/// Raw burn train step for the same two networks (actor 2→64→64→2 and critic 2→64→64→1):
/// forward, an MSE loss, backward and burn's own Adam, per minibatch.
fn raw_burn(backend: Backend, act: Activation, batch: usize, steps: usize) {
    let Ok(device) = burn_flat::device(backend) else { return };
    let mut pair = Pair { actor: Mlp::new(2, &device), critic: Mlp::new(1, &device) };
    let mut optim = AdamConfig::new().init();
    let x = Tensor::<2>::from_data(TensorData::new(vec![0.7f32; batch * 2], [batch, 2]), &device);
    let ya = Tensor::<2>::from_data(TensorData::new(vec![0.1f32; batch * 2], [batch, 2]), &device);
    let yc = Tensor::<2>::from_data(TensorData::new(vec![0.3f32; batch], [batch, 1]), &device);
    let t0 = Instant::now();
    for _ in 0..steps {
        let la = (pair.actor.forward(x.clone(), act) - ya.clone()).square().mean();
        let lc = (pair.critic.forward(x.clone(), act) - yc.clone()).square().mean();
        let grads = GradientsParams::from_grads((la + lc).backward(), &pair);
        pair = optim.step(3e-4, pair, grads);
    }
    println!(
        "{backend:?} {act:?} minibatch {batch:>4}: {:>8.0} µs per raw burn train step (two Linear MLPs, MSE, burn Adam)",
        1e6 * t0.elapsed().as_secs_f64() / steps as f64
    );
    // The floor of any burn autodiff program for these networks: forward and backward only.
    let t0 = Instant::now();
    for _ in 0..steps {
        let la = (pair.actor.forward(x.clone(), act) - ya.clone()).square().mean();
        let lc = (pair.critic.forward(x.clone(), act) - yc.clone()).square().mean();
        let grads = (la + lc).backward();
        std::hint::black_box(pair.actor.l1.weight.grad(&grads));
    }
    println!(
        "{backend:?} {act:?} minibatch {batch:>4}: {:>8.0} µs per raw burn forward + backward (no optimiser step)",
        1e6 * t0.elapsed().as_secs_f64() / steps as f64
    );
}

struct Trivial {
    n: usize,
    t: u64,
}

impl VecEnv for Trivial {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        2
    }
    fn act_dim(&self) -> usize {
        2
    }
    fn reset(&mut self, obs: &mut [f32]) {
        obs.iter_mut().for_each(|o| *o = 0.8);
    }
    fn step(&mut self, a: &[f32], out: &mut StepBatch) {
        self.t += 1;
        for e in 0..self.n {
            out.rewards[e] = -(a[2 * e] * a[2 * e] + a[2 * e + 1] * a[2 * e + 1]) * 0.01;
            out.truncated[e] = self.t.is_multiple_of(100);
            out.terminated[e] = false;
            out.obs[2 * e] = 0.6 + 0.4 * ((self.t + e as u64) % 7) as f32 / 7.0;
            out.obs[2 * e + 1] = 0.6 + 0.4 * ((self.t * 3 + e as u64) % 5) as f32 / 5.0;
            out.final_obs[2 * e..2 * e + 2].copy_from_slice(&[0.7, 0.7]);
        }
    }
}

fn measure(backend: Backend, activation: Activation, minibatch: usize, updates: usize) {
    let cfg = PpoParams {
        backend,
        activation,
        minibatch_size: minibatch,
        total_updates: updates as u64 + 1,
        ..PpoParams::default()
    };
    let mut ppo = Ppo::new(cfg.check().unwrap(), 2, 2).unwrap();
    let mut env = Trivial { n: 20, t: 0 };
    let mut buf = RolloutBuffer::new(20, 2, 2);
    // Warm-up update (allocations, lazy initialisation).
    ppo.collect(&mut env, 100, &mut buf).unwrap();
    ppo.update(&buf).unwrap();
    let (mut t_roll, mut t_upd) = (Duration::ZERO, Duration::ZERO);
    for _ in 0..updates {
        let t0 = Instant::now();
        ppo.collect(&mut env, 100, &mut buf).unwrap();
        let t1 = Instant::now();
        ppo.update(&buf).unwrap();
        t_roll += t1 - t0;
        t_upd += t1.elapsed();
    }
    let total = (t_roll + t_upd).as_secs_f64();
    let steps = (updates * 2000) as f64;
    println!(
        "{backend:?} {activation:?} minibatch {minibatch:>4}: {:>8.0} env steps/s of full training; rollout {:.1} % of the time, update {:.1} ms",
        steps / total,
        100.0 * t_roll.as_secs_f64() / total,
        1e3 * t_upd.as_secs_f64() / updates as f64
    );
    // The parameters' fingerprint: the same seed and schedule must give the same bits (an
    // optimisation of the learner that changes it changed the arithmetic).
    let fnv = ppo
        .parameters()
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, p| (h ^ u64::from(p.to_bits())).wrapping_mul(0x0100_0000_01b3));
    println!("{backend:?} {activation:?} minibatch {minibatch:>4}: parameters after {updates} updates: fnv {fnv:016x}");
    // Raw train-step rate: one update's minibatch steps over its duration.
    let mb_steps = 10 * 2000usize.div_ceil(minibatch);
    println!(
        "{backend:?} {activation:?} minibatch {minibatch:>4}: {:>8.0} µs per train step (forward + backward + Adam), {:.0} samples/s",
        1e6 * t_upd.as_secs_f64() / (updates * mb_steps) as f64,
        (updates * 10 * 2000) as f64 / t_upd.as_secs_f64()
    );
}

fn main() {
    // `cargo bench` passes `--bench`; any other argument filters nothing here.
    let updates = std::env::var("PPO_BENCH_UPDATES").ok().and_then(|v| v.parse().ok()).unwrap_or(5);
    let mut backends = vec![Backend::Ndarray];
    if cfg!(feature = "flex") {
        backends.push(Backend::Flex);
    }
    // PPO_BENCH_MINIBATCH=64 (say) measures one minibatch size only.
    let sizes: Vec<usize> = match std::env::var("PPO_BENCH_MINIBATCH").ok().and_then(|v| v.parse().ok()) {
        Some(mb) => vec![mb],
        None => vec![64, 500],
    };
    // PPO_BENCH_ONLY="Flex Relu" (say) measures the lines whose label contains the words.
    let only = std::env::var("PPO_BENCH_ONLY").unwrap_or_default();
    for b in backends {
        for act in [Activation::Tanh, Activation::Relu] {
            if !only.split_whitespace().all(|w| format!("{b:?} {act:?}").contains(w)) {
                continue;
            }
            for &mb in &sizes {
                measure(b, act, mb, updates);
                raw_burn(b, act, mb, 300);
            }
        }
    }
}
