//! # microbot-rl
//!
//! Will hold a generic PPO learner for continuous control on burn (ndarray backend by default),
//! generic over a batched environment trait. Not implemented yet: see the project's issue tracker.
