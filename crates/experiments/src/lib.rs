//! # experiments — the paper's experiments and the `microbot` program
//!
//! The only crate that wires the others together. So far it holds the physicist's entry
//! point, [`simulate`] (run a sphere chain through a CSV of arm rates), and [`detect`] (the
//! change-point detector of `context-detect` on any CSV), and [`env`]: the robot as a batched
//! PPO environment under the paper's schedules of media (groundwork for the experiments).

pub mod csvio;
pub mod detect;
pub mod env;
pub mod simulate;
