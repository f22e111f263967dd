//! The named random streams: every random number of a reproduction comes from `run.base_seed`
//! (or, for the evaluation's fixed initial states, `evaluation.state_seed`) through one of the
//! streams below, each a splitmix64 derivation (`context_ppo::derive_seed`) with its own index.
//! Nothing else derives a seed, so this table is the whole seeding of the experiments:
//!
//! | stream | from | index | feeds |
//! |---|---|---|---|
//! | [`Stream::Kind`] | `run.base_seed` | the kind's fixed seed slot ([`crate::kinds`]: `AgentKind::seed_slot`) | the seeds of that kind |
//! | [`Stream::SeedIndex`] | the kind's seed | seed index `0..run.seeds` | a job's root seed |
//! | [`Stream::FirstLearner`] | a job's root seed | 1 | the first context's PPO learner |
//! | [`Stream::TrainingEnv`] | a job's root seed | 2 | training episodes' initial states and noise |
//! | [`Stream::PartialModel`] | a job's root seed | 3 | the detector's partial models |
//! | [`Stream::TestStart`] | `evaluation.state_seed` | 3 | the tests' initial state and noise |
//! | [`Stream::StudyStart`] | `evaluation.state_seed`; the held-out benchmark's `seed` | 100 + r | repeat `r` of the similar-environments study; schedule `r` of the break-even map; start `r` of the held-out benchmark (initial state and noise) |
//! | [`Stream::MapSchedule`] | the break-even map's `seed` | 10 000 + r | schedule `r`'s segment lengths (the same draws in every cell) |
//! | [`Stream::StartPlace`] | the held-out benchmark's `seed` | 1 000 000 + j | start `j`'s distance to a course's line |
//! | [`Stream::MediumNoise`] | an environment's seed | 1000 + i | the Brownian noise of medium `i` |
//! | [`Stream::MediumFlow`] | an environment's seed | 5000 + i | the flips of medium `i`'s telegraph flow (mixed with the flow's own `seed`) |
//!
//! The learners of contexts opened later are seeded by `context-ppo` from the job's root seed
//! (`context_ppo::context_learner_seed`). Two streams with one index (`PartialModel`,
//! `TestStart`) never meet: they derive from different roots.
//!
//! ```
//! use experiments::seeds::{Stream, derive};
//! let job = derive(derive(2023, Stream::Kind(0)), Stream::SeedIndex(0));
//! assert_ne!(derive(job, Stream::FirstLearner), derive(job, Stream::TrainingEnv));
//! assert_eq!(derive(job, Stream::PartialModel), derive(job, Stream::PartialModel));
//! ```

/// A named random stream (see the module documentation for what each feeds).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// The seeds of the agent kind of this seed slot (`AgentKind::seed_slot`).
    Kind(u64),
    /// A job's root seed: this seed index of its kind.
    SeedIndex(u64),
    /// The first context's PPO learner.
    FirstLearner,
    /// The training environment (initial states, Brownian noise).
    TrainingEnv,
    /// The detector's partial models.
    PartialModel,
    /// The test schedules' initial state and noise.
    TestStart,
    /// Repeat `r` of the similar-environments study.
    StudyStart(u64),
    /// The segment lengths of schedule `r` of the break-even map.
    MapSchedule(u64),
    /// Where start `j` of a held-out course stands (its distance to the line).
    StartPlace(u64),
    /// The Brownian noise of the medium with this index.
    MediumNoise(usize),
    /// The telegraph flow's flips of the medium with this index.
    MediumFlow(usize),
}

impl Stream {
    /// The stream's index in the derivation.
    pub const fn index(self) -> u64 {
        match self {
            Stream::Kind(k) | Stream::SeedIndex(k) => k,
            Stream::FirstLearner => 1,
            Stream::TrainingEnv => 2,
            Stream::PartialModel | Stream::TestStart => 3,
            Stream::StudyStart(r) => 100 + r,
            Stream::MapSchedule(r) => 10_000 + r,
            Stream::StartPlace(j) => 1_000_000 + j,
            Stream::MediumNoise(i) => 1000 + i as u64,
            Stream::MediumFlow(i) => 5000 + i as u64,
        }
    }
}

/// The seed of `stream` under `seed`.
pub fn derive(seed: u64, stream: Stream) -> u64 {
    context_ppo::derive_seed(seed, stream.index())
}
