//! The energy E = E_g + E_S of step noise (see [`super`], "Energy") as an
//! [`optim::Objective`] on the points of T².

use super::low_freq::LowFreq;
use super::pairs::{Neighbours, Pairs};
use super::rdf::Rdf;
use crate::domain::torus::wrap;
use crate::optim;

/// The energy E = E_g + E_S and what its gradient needs.
pub(super) struct Objective {
    pub(super) rdf: Rdf,
    pub(super) low: LowFreq,
    pub(super) nb: Neighbours,
    pub(super) evaluations: usize,
}

/// What an evaluation of E leaves for its gradient.
#[derive(Default)]
pub(super) struct State {
    pub(super) pairs: Pairs,
    pub(super) g: Vec<f64>,
    pub(super) s: Vec<(f64, f64)>,
    pub(super) e_rdf: f64,
    pub(super) energy: f64,
}

impl Objective {
    pub(super) fn eval(&mut self, pts: &[[f64; 2]], state: &mut State) {
        self.evaluations += 1;
        self.nb
            .pairs(pts, self.rdf.delta, self.rdf.nodes, &mut state.pairs);
        let (g, e_rdf) = self.rdf.evaluate(&state.pairs);
        let e_low = self.low.evaluate(pts, &mut state.s);
        state.g = g;
        state.e_rdf = e_rdf;
        state.energy = e_rdf + e_low;
    }

    /// ∂E/∂x_i at `pts`, whose [`eval`](Self::eval) filled `state`.
    pub(super) fn gradient(&mut self, pts: &[[f64; 2]], state: &State, grad: &mut [[f64; 2]]) {
        for v in grad.iter_mut() {
            *v = [0.0, 0.0];
        }
        self.rdf.gradient(&state.pairs, &state.g, grad);
        self.low.gradient(pts, &state.s, grad);
    }
}

impl optim::Objective<2> for Objective {
    type State = State;
    fn value(&mut self, pts: &[[f64; 2]], state: &mut State) -> f64 {
        self.eval(pts, state);
        state.energy
    }
    fn gradient(&mut self, pts: &[[f64; 2]], state: &State, grad: &mut [[f64; 2]]) {
        Objective::gradient(self, pts, state, grad);
    }
    /// Points move on the torus: modulo 1.
    fn retract(&self, p: [f64; 2]) -> [f64; 2] {
        [wrap(p[0]), wrap(p[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::lbfgs::max_norm;
    use crate::sampler::torus::step::{DEFAULT_ALPHA, TUNING, white};

    fn objective(pts: &[[f64; 2]]) -> Objective {
        let n = pts.len();
        let s = 1.0 / (n as f64).sqrt();
        let rdf = Rdf::new(DEFAULT_ALPHA, n, &TUNING);
        Objective {
            low: LowFreq::new(n, (0.1 * (n as f64).sqrt()).max(1.0), 1.0),
            nb: Neighbours::new(pts, rdf.pair_cutoff, TUNING.skin * s),
            rdf,
            evaluations: 0,
        }
    }

    #[test]
    fn gradient_matches_central_differences() {
        // Both pair searches: all pairs (N = 64) and the Verlet list (N = 512).
        for n in [64usize, 512] {
            let pts = white(n, 3);
            let mut obj = objective(&pts);
            assert_eq!(obj.nb.verlet, n == 512);
            let mut st = State::default();
            obj.eval(&pts, &mut st);
            let mut grad = vec![[0.0; 2]; n];
            obj.gradient(&pts, &st, &mut grad);
            let scale = max_norm(&grad);
            let h = 1e-8;
            for i in (0..n).step_by(n / 16) {
                for c in 0..2 {
                    let mut p = pts.clone();
                    p[i][c] = wrap(pts[i][c] + h);
                    obj.eval(&p, &mut st);
                    let up = st.energy;
                    p[i][c] = wrap(pts[i][c] - h);
                    obj.eval(&p, &mut st);
                    let down = st.energy;
                    let fd = (up - down) / (2.0 * h);
                    assert!(
                        (fd - grad[i][c]).abs() < 1e-4 * scale,
                        "N = {n}, point {i}, axis {c}: {fd} vs {}",
                        grad[i][c]
                    );
                }
            }
        }
    }
}
