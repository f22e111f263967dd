//! # experiments — the paper's experiments and the `microbot` program
//!
//! The only crate that wires the others together. So far it holds the physicist's entry
//! point, [`simulate`]: run a sphere chain through a CSV of arm rates.

pub mod csvio;
pub mod simulate;
