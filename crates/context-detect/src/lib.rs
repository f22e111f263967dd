//! # context-detect
//!
//! Will hold a reusable high-confidence MCUSUM change-point detector with partial models
//! (Alegre, Bazzan & da Silva, AAMAS 2021), independent of any learner or simulator.
//! Not implemented yet: see the project's issue tracker.
