//! Bayesian online change-point detection (Adams & MacKay 2007), the reference of the online-cost
//! bench and of tests/online_memory.rs: a Normal-Gamma prior (μ₀ = 0, κ₀ = 1, α₀ = 1, β₀ = 1,
//! the `changepoint` package's `NormalGamma()` defaults), a constant hazard 1/λ, and the full
//! run-length distribution p(r_t | x_{1:t}), r = 0 … t, as the `changepoint` package keeps it:
//!
//! ```text
//! π_r    = Student-t_{2α_r}(x_t; μ_r, β_r(κ_r + 1)/(α_r κ_r))            predictive of run r
//! p(r+1) ∝ p(r) π_r (1 − 1/λ),     p(0) ∝ Σ_r p(r) π_r / λ               growth and change
//! μ ← (κμ + x)/(κ + 1), κ ← κ + 1, α ← α + ½, β ← β + κ(x − μ)²/(2(κ + 1))
//! ```
//!
//! A step costs O(t) and the state holds O(t) numbers (the log-gamma ratios, which depend on r
//! alone, are cached; the run-length distribution is not pruned).

use statrs::function::gamma::ln_gamma;

/// Bayesian online change-point detection with the full run-length distribution.
#[derive(Clone)]
pub struct Bocpd {
    log_hazard: f64,
    log_survive: f64,
    /// log p(r | x_{1:t}) for r = 0 … t
    log_p: Vec<f64>,
    mu: Vec<f64>,
    kappa: Vec<f64>,
    beta: Vec<f64>,
    /// ln Γ(α_r + ½) − ln Γ(α_r), α_r = α₀ + r/2
    gamma_ratio: Vec<f64>,
    scratch: Vec<f64>,
}

const ALPHA0: f64 = 1.0;

impl Bocpd {
    pub fn new(lambda: f64) -> Self {
        Bocpd {
            log_hazard: -lambda.ln(),
            log_survive: (1.0 - 1.0 / lambda).ln(),
            log_p: vec![0.0],
            mu: vec![0.0],
            kappa: vec![1.0],
            beta: vec![1.0],
            gamma_ratio: vec![ln_gamma(ALPHA0 + 0.5) - ln_gamma(ALPHA0)],
            scratch: Vec::new(),
        }
    }

    /// One observation; returns the MAP run length.
    pub fn observe(&mut self, x: f64) -> usize {
        let n = self.log_p.len();
        if self.gamma_ratio.len() < n + 1 {
            let a = ALPHA0 + 0.5 * n as f64;
            self.gamma_ratio.push(ln_gamma(a + 0.5) - ln_gamma(a));
        }
        self.scratch.clear();
        let mut change = f64::NEG_INFINITY;
        for r in 0..n {
            let alpha = ALPHA0 + 0.5 * r as f64;
            let (mu, kappa, beta) = (self.mu[r], self.kappa[r], self.beta[r]);
            let nu = 2.0 * alpha;
            let scale2 = beta * (kappa + 1.0) / (alpha * kappa);
            let z2 = (x - mu) * (x - mu) / scale2;
            let log_pred = self.gamma_ratio[r]
                - 0.5 * (nu * std::f64::consts::PI * scale2).ln()
                - 0.5 * (nu + 1.0) * (z2 / nu).ln_1p();
            let joint = self.log_p[r] + log_pred;
            self.scratch.push(joint + self.log_survive);
            change = log_add(change, joint + self.log_hazard);
        }
        // new distribution: r = 0 (a change), then every run grown by one
        self.log_p.clear();
        self.log_p.push(change);
        self.log_p.extend_from_slice(&self.scratch);
        let total = self.log_p.iter().fold(f64::NEG_INFINITY, |a, &b| log_add(a, b));
        let mut best = (0, f64::NEG_INFINITY);
        for (r, lp) in self.log_p.iter_mut().enumerate() {
            *lp -= total;
            if *lp > best.1 {
                best = (r, *lp);
            }
        }
        // the statistics of the runs, grown by x, behind the prior for r = 0
        for r in 0..n {
            let (mu, kappa) = (self.mu[r], self.kappa[r]);
            self.beta[r] += kappa * (x - mu) * (x - mu) / (2.0 * (kappa + 1.0));
            self.mu[r] = (kappa * mu + x) / (kappa + 1.0);
            self.kappa[r] = kappa + 1.0;
        }
        self.mu.insert(0, 0.0);
        self.kappa.insert(0, 1.0);
        self.beta.insert(0, 1.0);
        best.0
    }
}

fn log_add(a: f64, b: f64) -> f64 {
    if a == f64::NEG_INFINITY {
        return b;
    }
    let (hi, lo) = if a > b { (a, b) } else { (b, a) };
    hi + (lo - hi).exp().ln_1p()
}
