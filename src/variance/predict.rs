//! Predicted variance from spectra, E–10:
//! Var(I_N) = (µ(T^d)²/N) Σ_{ω ∈ Z^d \ {0}} ⟨P_S(ω)⟩ |F̂(ω)|², µ(T^d) = 1.
//!
//! The sum is truncated to ‖ω‖∞ ≤ K. K starts small and doubles until a
//! rigorous bound on the omitted part, sup_{‖ω‖∞>K}|term| × (lattice tail of
//! the integrand's envelope, [`Envelope::lattice_tail`]) / N, is at most
//! `target_fraction` of the prediction, or the term budget is spent; the
//! bound reached is reported either way. Models in [`Form::OneMinus`] are
//! summed as (1/N)[∫|F|² − (∫F)² − Σ G|F̂|²], whose truncated part decays with
//! G; [`Form::Direct`] models on a lattice sZ^d are summed on the lattice only.
//!
//! [`Envelope::lattice_tail`]: crate::integrand::Envelope::lattice_tail

use crate::error::{Error, Param, Result};
use crate::integrand::TorusIntegrand;
use crate::integrand::envelope::tail_rho_min_in;
use crate::spectrum::{Form, SpectrumModel};
use rayon::prelude::*;
use serde::Serialize;

/// How far to sum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PredictionOptions {
    /// Stop when the truncation bound is at most this fraction of the prediction.
    pub target_fraction: f64,
    /// The most lattice frequencies to sum before giving up on the target.
    pub max_terms: u64,
}

impl Default for PredictionOptions {
    fn default() -> Self {
        PredictionOptions {
            target_fraction: 1e-3,
            max_terms: 16_000_000,
        }
    }
}

/// The largest truncation bound, as a fraction of the prediction, at which a
/// prediction is compared with measurement and fitted (see [`Prediction::trusted`]).
pub const TRUSTED_FRACTION: f64 = 0.1;

/// A predicted variance with its truncation.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Prediction {
    /// The predicted Var(I_N).
    pub variance: f64,
    /// The truncation ‖ω‖∞ ≤ K used (the K summed to); on S² and H² the lmax.
    pub max_freq: u64,
    /// An upper bound on |true − predicted| from truncation.
    pub truncation_bound: f64,
    /// True when the bound is proven; false when it rests on an assumption
    /// about a measured spectrum beyond its grid.
    pub bound_rigorous: bool,
    /// True when truncation_bound ≤ target_fraction × variance.
    pub target_met: bool,
    /// The spectrum model used.
    pub model: String,
    /// The standard error of the prediction itself, when it rests on a
    /// spectrum measured from random realizations (S² and H²); None when exact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub variance_se: Option<f64>,
}

impl Prediction {
    /// True when the truncation bound is at most [`TRUSTED_FRACTION`] of
    /// the prediction: the tables mark the others `*`, the golden test does
    /// not compare them, and predicted slopes leave them out.
    pub fn trusted(&self) -> bool {
        self.truncation_bound <= TRUSTED_FRACTION * self.variance.abs()
    }
}

/// Neumaier-compensated sum.
#[derive(Default, Clone, Copy)]
struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }
    fn value(&self) -> f64 {
        self.s + self.c
    }
}

/// Σ term(s·m)·|F̂(s·m)|² over m ∈ Z^d with m_prev < ‖m‖∞ ≤ m_max, in
/// dimension d = `model.dim()`: in d = 2 [`shell_sum_2d`]; otherwise slabs
/// of the first coordinate in parallel, each summing the other d − 1
/// coordinates in lexicographic order, the slabs summed in order (so the
/// result does not depend on the thread count).
fn shell_sum(
    model: &dyn SpectrumModel,
    f: &dyn TorusIntegrand,
    s: i64,
    m_prev: i64,
    m_max: i64,
    track_plain: bool,
) -> (Sum, Sum) {
    let d = model.dim();
    if d == 2 {
        return shell_sum_2d(model, f, s, m_prev, m_max, track_plain);
    }
    let side = (2 * m_max + 1) as usize;
    let inner = side.pow(d as u32 - 1);
    let rows: Vec<(Sum, Sum)> = (-m_max..=m_max)
        .into_par_iter()
        .map(|m0| {
            let mut acc = Sum::default();
            let mut plain = Sum::default();
            let mut w = vec![0i64; d];
            w[0] = s * m0;
            for idx in 0..inner {
                let mut r = idx;
                let mut far = m0.abs() > m_prev;
                for wi in w.iter_mut().skip(1) {
                    let m = (r % side) as i64 - m_max;
                    r /= side;
                    far |= m.abs() > m_prev;
                    *wi = s * m;
                }
                if !far {
                    continue;
                }
                let t = model.term(&w);
                if t != 0.0 || track_plain {
                    let p = f.power(&w);
                    acc.add(t * p);
                    plain.add(p);
                }
            }
            (acc, plain)
        })
        .collect();
    let (mut total, mut total_plain) = (Sum::default(), Sum::default());
    for (r, q) in &rows {
        total.add(r.s);
        total.add(r.c);
        total_plain.add(q.s);
        total_plain.add(q.c);
    }
    (total, total_plain)
}

/// [`shell_sum`] on Z²: rows in parallel, summed in order.
fn shell_sum_2d(
    model: &dyn SpectrumModel,
    f: &dyn TorusIntegrand,
    s: i64,
    m_prev: i64,
    m_max: i64,
    track_plain: bool,
) -> (Sum, Sum) {
    let rows: Vec<(Sum, Sum)> = (-m_max..=m_max)
        .into_par_iter()
        .map(|mx| {
            let mut acc = Sum::default();
            let mut plain = Sum::default();
            let mut add = |my: i64| {
                let w = [s * mx, s * my];
                let t = model.term(&w);
                if t != 0.0 || track_plain {
                    let p = f.power(&w);
                    acc.add(t * p);
                    plain.add(p);
                }
            };
            if mx.abs() > m_prev {
                (-m_max..=m_max).for_each(&mut add);
            } else {
                (m_prev + 1..=m_max).for_each(&mut add);
                (-m_max..=-(m_prev + 1)).for_each(&mut add);
            }
            (acc, plain)
        })
        .collect();
    let (mut total, mut total_plain) = (Sum::default(), Sum::default());
    for (r, q) in &rows {
        total.add(r.s);
        total.add(r.c);
        total_plain.add(q.s);
        total_plain.add(q.c);
    }
    (total, total_plain)
}

/// The largest d of [`predict`]: the frequency box (2K + 1)^d grows fast,
/// and the integrands on T^d stop at d = 4.
pub const MAX_PREDICT_DIM: usize = 4;

/// Predicts Var(I_N) by E–10 for the mean spectrum `model` at N = `n`, on
/// T^d with d = 1…[`MAX_PREDICT_DIM`] (the model's and the integrand's).
/// In d = 2 the lattice tail is that of the module doc; in d dimensions
/// [`Envelope::lattice_tail_in`](crate::integrand::Envelope::lattice_tail_in).
pub fn predict(
    model: &dyn SpectrumModel,
    f: &dyn TorusIntegrand,
    n: usize,
    opts: PredictionOptions,
) -> Result<Prediction> {
    let dim = model.dim();
    if !(1..=MAX_PREDICT_DIM).contains(&dim) || f.dim() != dim {
        return Err(Error::param(
            Param::Dim,
            dim,
            format!(
                "predictions are implemented on T^d for d = 1 to {MAX_PREDICT_DIM}, \
                 with the integrand in the sampler's d (the integrand {} lives in d = {})",
                f.spec(),
                f.dim()
            ),
        ));
    }
    if n == 0 {
        return Err(Error::param(Param::N, 0, "N must be at least 1"));
    }
    let inv_n = 1.0 / n as f64;
    let s = match model.form() {
        Form::Direct => model.lattice_spacing().max(1),
        Form::OneMinus => 1,
    };
    let base = match model.form() {
        Form::Direct => 0.0,
        Form::OneMinus => f.l2_norm_sq() - f.integral().powi(2),
    };
    let k_cap = model.max_freq().unwrap_or(u64::MAX);
    let mut k = (8 * s).min(k_cap);
    let mut m_prev = 0i64;
    let mut sum = Sum::default();
    // Σ|F̂|² over the summed frequencies, for a model with a plateau ≠ 1.
    let mut plain = Sum::default();
    let plateau = model.plateau();
    let track_plain = plateau != 1.0;
    loop {
        let m_max = (k / s) as i64;
        let (shell, shell_plain) = shell_sum(model, f, s as i64, m_prev, m_max, track_plain);
        sum.add(shell.s);
        sum.add(shell.c);
        plain.add(shell_plain.s);
        plain.add(shell_plain.c);
        m_prev = m_max;
        // Beyond the summed frequencies ⟨P_S⟩ is taken at the plateau p̄: the
        // rest of Σ G|F̂|² is (1 − p̄)·(Σ_{ω≠0}|F̂|² − Σ_summed |F̂|²).
        let beyond = if track_plain {
            (1.0 - plateau) * (base - plain.value()).max(0.0)
        } else {
            0.0
        };
        let variance = match model.form() {
            Form::Direct => sum.value() * inv_n,
            Form::OneMinus => (base - sum.value() - beyond) * inv_n,
        };
        let term_bound = model.term_bound_beyond(k);
        let bound = if term_bound == 0.0 {
            0.0
        } else {
            term_bound
                * f.envelope(tail_rho_min_in(dim, s, k))
                    .lattice_tail_in(dim, s, k)
                * inv_n
        };
        let met = bound <= opts.target_fraction * variance.abs();
        let next_terms = (2 * (2 * k / s) + 1).saturating_pow(dim as u32);
        if met || k >= k_cap || next_terms > opts.max_terms {
            return Ok(Prediction {
                variance,
                max_freq: k,
                truncation_bound: bound,
                bound_rigorous: model.bound_is_rigorous(),
                target_met: met,
                model: model.describe(),
                variance_se: None,
            });
        }
        k = (2 * k).min(k_cap);
    }
}
