//! The variance of a point set under nested uniform scrambling, predicted
//! from its gain coefficients and the integrand's Walsh components: the
//! scrambled-net analogue of E–10 (Owen 1997, "Monte Carlo variance of
//! scrambled net quadrature", SIAM J. Numer. Anal. 34, Theorem 2):
//!
//!   Var(I_N) = (1/N) Σ_{u≠∅} Σ_κ Γ_{u,κ} σ²_{u,κ},
//!
//! with Γ the gains of the unscrambled set ([`crate::spectrum::gains`]) and
//! σ² the integrand's variance components ([`crate::integrand::walsh`]).
//! In the paper's terms Γ plays the sampling power spectrum P_S(ω) and
//! σ²_{u,κ} the integrand's power |F̂(ω)|² summed over the Walsh band
//! (u, κ); white noise has Γ ≡ 1 in expectation, as P_S ≡ 1.
//!
//! **Truncation.** σ² is summed for κ_j < D (all j ∈ u); what lies beyond,
//! the remainder R = Σ_{beyond} σ²_{u,κ} = ∫F² − ‖P_D F‖², is known exactly
//! ([`crate::integrand::walsh::WalshComponents::remainder`]), but not how
//! it splits over (u, κ). Its contribution Σ_{beyond} Γ σ² therefore lies
//! in [Γ_lo·R, Γ_hi·R], Γ_lo and Γ_hi the least and largest gain over the
//! region beyond D (every Γ ≥ 0: Γσ²/N is the variance of the scrambled
//! estimator of the pure component F_{u,κ}). The gains are computed to a
//! deeper level D_g ≥ D, where they cost little, so Γ is known exactly on
//! κ ∈ [0, D_g)^u; beyond D_g a pair contributes to Γ_{u,κ} only if it
//! shares κ_j ≥ D_g digits on some j, so 0 ≤ Γ ≤ max_j S_j/N with S_j the
//! ordered pairs sharing D_g digits on coordinate j
//! ([`crate::spectrum::gains::coincidences`]); when every coordinate's
//! D_g-digit prefixes are distinct only the diagonal survives and Γ = 1
//! exactly. The prediction takes the middle of the interval and its
//! half-width as the (rigorous) truncation bound, plus the rounding of σ²
//! ([`crate::integrand::walsh::WalshComponent::rounding`]) weighted by Γ.
//!
//! **Random unscrambled sets.** When the set that is scrambled is itself
//! random (PMJ02's stochastic construction, a file of several
//! realizations), Var = E_P[Var(I_N | P)], since a scrambled set's estimate
//! has mean ∫F whatever P: the prediction is the mean over the unscrambled
//! realizations used, with its standard error.

use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::integrand::walsh::WalshComponents;
use crate::spectrum::gains::{coincidences, gains, max_depth};
use crate::variance::Prediction;
use crate::variance::moments::Moments;

/// The most prefix sorts per set the gains may take: the deepest D_g with
/// Σ_{u} D_g^{|u|−1} ≤ this (32 levels in d ≤ 2, 20 in d = 3, 6 in d = 4).
const GAIN_SORTS: usize = 512;

/// The depth D_g to which a set's gains are computed in dimension `dim` and
/// base `base`: the deepest allowed ([`max_depth`]) within [`GAIN_SORTS`].
pub fn gain_depth(dim: usize, base: u64) -> usize {
    let sorts = |g: usize| -> usize {
        (1..=dim)
            .map(|k| binomial(dim, k) * g.pow(k as u32 - 1))
            .sum()
    };
    let mut g = max_depth(base);
    while g > 1 && sorts(g) > GAIN_SORTS {
        g -= 1;
    }
    g
}

fn binomial(n: usize, k: usize) -> usize {
    (0..k).fold(1, |acc, i| acc * (n - i) / (i + 1))
}

/// One unscrambled set's share of the prediction: N·Var = `sum` + the
/// remainder's contribution, which lies in [`lo`·R, `hi`·R].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetTerms {
    /// Σ Γ_{u,κ} σ²_{u,κ} over κ_j < D.
    pub sum: f64,
    /// The least gain beyond D.
    pub lo: f64,
    /// The largest gain (or bound on one) beyond D.
    pub hi: f64,
    /// Σ Γ × σ²'s rounding estimate over κ_j < D.
    pub rounding: f64,
}

/// The terms of one set of N = points.len()/dim points (module doc), the
/// gains taken to `gain_depth` ≥ the components' depth.
pub fn set_terms(
    points: &[f64],
    dim: usize,
    comps: &WalshComponents,
    gain_depth: usize,
) -> Result<SetTerms> {
    let (b, depth) = (comps.base, comps.depth);
    if comps.dim != dim {
        return Err(Error::param(
            Param::Dim,
            dim,
            format!("the integrand's Walsh components are in d = {}", comps.dim),
        ));
    }
    if gain_depth < depth {
        return Err(Error::param(
            Param::Other("gain depth".into()),
            gain_depth,
            format!("at least the Walsh depth {depth}"),
        ));
    }
    let g = gains(points, dim, b, gain_depth)?;
    // The components of subset mask m start at offset[m]: masks in
    // increasing order, depth^{|u|} each.
    let mut offset = vec![0usize; 1 << dim];
    for m in 1..(1usize << dim) {
        offset[m] = if m == 1 {
            0
        } else {
            offset[m - 1] + depth.pow((m - 1).count_ones())
        };
    }
    let mut sum = crate::special::sum::Sum::default();
    let (mut lo, mut hi, mut rounding) = (f64::INFINITY, 0.0f64, 0.0);
    for (si, u) in g.subsets.iter().enumerate() {
        let mask: usize = u.iter().map(|&j| 1 << j).sum();
        let den = g.denominator(si) as f64;
        for (ki, kappa) in g.kappas(u.len()).iter().enumerate() {
            let gain = g.numerators[si][ki] as f64 / den;
            if kappa.iter().all(|&k| k < depth) {
                let at = offset[mask] + kappa.iter().fold(0, |acc, &k| acc * depth + k);
                let c = &comps.components[at];
                debug_assert!(c.u == *u && c.kappa == *kappa);
                sum.add(gain * c.sigma2);
                rounding += gain * c.rounding;
            } else {
                lo = lo.min(gain);
                hi = hi.max(gain);
            }
        }
    }
    // Beyond the gains' depth: Γ = 1 when every coordinate separates the
    // points at D_g, else 0 ≤ Γ ≤ max_j S_j / N.
    let n = points.len() / dim;
    let s = coincidences(points, dim, b, gain_depth)?;
    let worst = s.iter().copied().max().unwrap_or(n as u64);
    if worst == n as u64 {
        lo = lo.min(1.0);
        hi = hi.max(1.0);
    } else {
        lo = 0.0;
        hi = hi.max(worst as f64 / n as f64);
    }
    Ok(SetTerms {
        sum: sum.value(),
        lo: lo.max(0.0),
        hi,
        rounding,
    })
}

/// The Walsh prediction at N from the unscrambled sets `sets` (one when
/// the unscrambled pattern is fixed): the mean of their predictions, the
/// mean of their truncation bounds, and the standard error of the mean when
/// there are several. `target_fraction` sets [`Prediction::target_met`].
pub fn predict_walsh(
    sets: &[PointSet],
    comps: &WalshComponents,
    gain_depth: usize,
    target_fraction: f64,
) -> Result<Prediction> {
    let first = sets
        .first()
        .ok_or_else(|| Error::param(Param::SpectrumRealizations, 0, "at least one set"))?;
    let (n, dim) = (first.len(), first.dim);
    let r = comps.remainder.max(0.0);
    // The remainder's own rounding: that of T(D, …, D) (module doc of
    // integrand::walsh), over d·b^D intervals.
    let r_err = 16.0
        * f64::EPSILON
        * dim as f64
        * (comps.base as f64).powi(comps.depth as i32)
        * comps.t_full.abs()
        + comps.remainder.min(0.0).abs();
    let mut values = Moments::default();
    let mut bound = 0.0;
    for p in sets {
        let t = set_terms(&p.coords, dim, comps, gain_depth)?;
        let mid = 0.5 * (t.lo + t.hi);
        values.push((t.sum + mid * r) / n as f64);
        bound += (0.5 * (t.hi - t.lo) * r + t.rounding + t.hi * r_err) / n as f64;
    }
    let variance = values.mean;
    let truncation_bound = bound / sets.len() as f64;
    Ok(Prediction {
        variance,
        max_freq: comps.depth as u64,
        truncation_bound,
        bound_rigorous: true,
        target_met: truncation_bound <= target_fraction * variance.abs(),
        model: format!(
            "walsh: nested uniform scrambling in base {}, σ² to depth {}, gains to depth {gain_depth}, {} unscrambled set{}",
            comps.base,
            comps.depth,
            sets.len(),
            if sets.len() == 1 { "" } else { "s" }
        ),
        variance_se: (sets.len() >= 2).then(|| values.mean_se()),
    })
}

/// The most box integrals [`components_for`] lets the Walsh components take.
const WALSH_WORK: f64 = 4e6;

/// The Walsh components of `f` in base `base` for the prediction, and the
/// gains' depth D_g: σ² to the deepest D ≤ D_g whose box integrals
/// ([`crate::integrand::walsh::walsh_work`]) fit [`WALSH_WORK`].
pub fn components_for(
    f: &dyn crate::integrand::TorusIntegrand,
    base: u64,
) -> Result<(WalshComponents, usize)> {
    let gain_depth = gain_depth(f.dim(), base);
    let mut depth = 1;
    while depth < gain_depth
        && crate::integrand::walsh::walsh_work(f, base, depth + 1) <= WALSH_WORK
    {
        depth += 1;
    }
    Ok((
        crate::integrand::walsh::walsh_components(f, base, depth)?,
        gain_depth,
    ))
}
