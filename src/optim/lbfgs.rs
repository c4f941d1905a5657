//! Limited-memory BFGS (Nocedal & Wright, *Numerical Optimization*, 2nd ed.,
//! §7.2): the two-loop recursion for the search direction (Alg. 7.4) inside
//! the minimization loop (Alg. 7.5), with a backtracking Armijo line search
//! ([`backtrack`], Alg. 3.1).
//!
//! With the last m curvature pairs s_k = x_{k+1} − x_k, y_k = ∇f_{k+1} − ∇f_k
//! and ρ_k = 1/(y_k·s_k), the direction is p = −H∇f, H the BFGS update of
//! the initial H⁰ = γI, γ = s·y/(y·y) of the newest pair (7.20). A pair
//! enters the memory only if s·y > 10⁻¹²·|s||y| (the curvature condition
//! with a margin for rounding), which keeps H positive definite.
//!
//! [`minimize`] adds what the optimizing samplers need around it:
//! - every step is capped so that no block moves more than `max_move`;
//! - the first direction, any direction that is not downhill, and the
//!   direction after a failed line search are steepest descent, scaled so
//!   that the fastest block moves `descent_fraction`·`max_move`; a failed
//!   line search forgets the curvature pairs;
//! - it stops when f fell by less than `stop.tol`·f over the last
//!   `stop.window` iterations, when ∇f = 0, or when no decrease exists even
//!   along −∇f (converged to rounding); or when the iteration budget runs out.
//!
//! Cost per iteration: one gradient, at least one evaluation (one per line
//! search trial) and O(m·n·D) for the recursion. Every sum runs in a fixed
//! order: the result is a function of the start and the objective alone.

use super::line_search::{Armijo, backtrack};
use std::collections::VecDeque;

/// A smooth function of n blocks of D coordinates, with its gradient.
pub trait Objective<const D: usize> {
    /// What an evaluation leaves for the gradient at the same point.
    type State: Default;
    /// f(x); fills `state` for [`gradient`](Self::gradient) at the same x.
    fn value(&mut self, x: &[[f64; D]], state: &mut Self::State) -> f64;
    /// ∇f(x) into `grad`, x the point whose [`value`](Self::value) filled `state`.
    fn gradient(&mut self, x: &[[f64; D]], state: &Self::State, grad: &mut [[f64; D]]);
    /// Maps a moved block back into the domain (the identity in Rⁿ; modulo 1
    /// on a torus).
    fn retract(&self, block: [f64; D]) -> [f64; D] {
        block
    }
}

/// When [`minimize`] has converged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Converged when f fell by at most `tol`·f over `window` iterations.
    pub tol: f64,
    /// See `tol`.
    pub window: usize,
}

/// The settings of [`minimize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The memory m: curvature pairs kept.
    pub memory: usize,
    /// The largest move of one block in one iteration (Euclidean norm).
    pub max_move: f64,
    /// A steepest-descent step moves the fastest block this fraction of `max_move`.
    pub descent_fraction: f64,
    /// The convergence test.
    pub stop: Stop,
    /// The line search.
    pub armijo: Armijo,
    /// The most iterations.
    pub budget: usize,
}

/// How [`minimize`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The decrease over the last `stop.window` iterations was below `stop.tol`.
    Converged,
    /// ∇f = 0 exactly.
    Stationary,
    /// No Armijo step even along −∇f: converged to rounding.
    NoDescent,
    /// The budget ran out first.
    BudgetExhausted,
}

/// What [`minimize`] reached.
#[derive(Debug)]
pub struct Minimum<S> {
    /// How it ended.
    pub status: Status,
    /// Iterations run (failed line searches included).
    pub iterations: usize,
    /// f at the start.
    pub initial_value: f64,
    /// f at the returned point.
    pub value: f64,
    /// The objective's state at the returned point.
    pub state: S,
}

/// A curvature pair: step s_k, gradient change y_k, ρ_k = 1/(s_k·y_k).
type Curvature<const D: usize> = (Vec<[f64; D]>, Vec<[f64; D]>, f64);

/// The L-BFGS memory: the last m curvature pairs, oldest first.
#[derive(Debug, Clone)]
pub struct Lbfgs<const D: usize> {
    memory: usize,
    history: VecDeque<Curvature<D>>,
}

impl<const D: usize> Lbfgs<D> {
    /// An empty memory of at most `memory` pairs (H = I until the first pair).
    pub fn new(memory: usize) -> Self {
        Lbfgs {
            memory,
            history: VecDeque::new(),
        }
    }

    /// True when no pair is stored.
    pub fn is_empty(&self) -> bool {
        self.history.is_empty()
    }

    /// Forgets every pair.
    pub fn clear(&mut self) {
        self.history.clear();
    }

    /// The two-loop recursion (Alg. 7.4): `dir` = −H·`grad`.
    pub fn direction(&self, grad: &[[f64; D]], dir: &mut [[f64; D]]) {
        dir.copy_from_slice(grad);
        let mut a = Vec::with_capacity(self.history.len());
        for (sv, yv, rho) in self.history.iter().rev() {
            let ai = rho * dot(sv, dir);
            for (d, y) in dir.iter_mut().zip(yv) {
                for c in 0..D {
                    d[c] -= ai * y[c];
                }
            }
            a.push(ai);
        }
        if let Some((_, yv, rho)) = self.history.back() {
            // H⁰ = γI, γ = s·y/(y·y) (7.20).
            let gamma = 1.0 / (rho * dot(yv, yv));
            for d in dir.iter_mut() {
                for v in d.iter_mut() {
                    *v *= gamma;
                }
            }
        }
        for ((sv, yv, rho), ai) in self.history.iter().zip(a.iter().rev()) {
            let b = rho * dot(yv, dir);
            for (d, x) in dir.iter_mut().zip(sv) {
                for c in 0..D {
                    d[c] += (ai - b) * x[c];
                }
            }
        }
        for d in dir.iter_mut() {
            for v in d.iter_mut() {
                *v = -*v;
            }
        }
    }

    /// Stores the pair (s, y) if it satisfies s·y > 10⁻¹²·|s||y|, dropping
    /// the oldest when the memory is full; returns whether it was stored.
    pub fn update(&mut self, s: Vec<[f64; D]>, y: Vec<[f64; D]>) -> bool {
        let sy = dot(&s, &y);
        if sy > 1e-12 * (dot(&s, &s) * dot(&y, &y)).sqrt() {
            if self.history.len() == self.memory {
                self.history.pop_front();
            }
            self.history.push_back((s, y, 1.0 / sy));
            true
        } else {
            false
        }
    }
}

/// Minimizes `f` from `x` (Alg. 7.5 with the safeguards of the module
/// documentation); `x` is left at the returned point.
pub fn minimize<const D: usize, O: Objective<D>>(
    f: &mut O,
    x: &mut Vec<[f64; D]>,
    opts: &Options,
) -> Minimum<O::State> {
    let n = x.len();
    let mut state = O::State::default();
    let mut value = f.value(x, &mut state);
    let initial_value = value;
    let mut grad = vec![[0.0f64; D]; n];
    f.gradient(x, &state, &mut grad);
    let mut memory = Lbfgs::new(opts.memory);
    let mut values = vec![value];
    let mut dir = vec![[0.0f64; D]; n];
    let mut trial = x.clone();
    let mut trial_state = O::State::default();
    let mut new_grad = vec![[0.0f64; D]; n];
    let mut iter = 0;
    let status = loop {
        let e = value;
        if values.len() > opts.stop.window {
            let old = values[values.len() - 1 - opts.stop.window];
            if old - e <= opts.stop.tol * e {
                break Status::Converged;
            }
        }
        if iter == opts.budget {
            break Status::BudgetExhausted;
        }
        iter += 1;
        memory.direction(&grad, &mut dir);
        let mut slope = dot(&dir, &grad);
        if memory.is_empty() || slope >= 0.0 {
            // Steepest descent, the fastest block moving descent_fraction·max_move.
            memory.clear();
            let gmax = max_norm(&grad);
            if gmax == 0.0 {
                break Status::Stationary;
            }
            let c = opts.descent_fraction * opts.max_move / gmax;
            for (d, g) in dir.iter_mut().zip(&grad) {
                for k in 0..D {
                    d[k] = -c * g[k];
                }
            }
            slope = dot(&dir, &grad);
        }
        let dmax = max_norm(&dir);
        let initial = (opts.max_move / dmax).min(1.0);
        let mut trial_value = e;
        let accepted = backtrack(
            |step| {
                for ((t, p), d) in trial.iter_mut().zip(x.iter()).zip(&dir) {
                    let mut q = [0.0; D];
                    for k in 0..D {
                        q[k] = p[k] + step * d[k];
                    }
                    *t = f.retract(q);
                }
                trial_value = f.value(&trial, &mut trial_state);
                trial_value
            },
            e,
            slope,
            initial,
            &opts.armijo,
        );
        let Some(step) = accepted else {
            if memory.is_empty() {
                break Status::NoDescent;
            }
            // Forget the curvature pairs and retry along −∇f.
            memory.clear();
            continue;
        };
        // The last trial was at `step`: `trial`, `trial_state` and
        // `trial_value` are its.
        f.gradient(&trial, &trial_state, &mut new_grad);
        let sv: Vec<[f64; D]> = dir.iter().map(|d| d.map(|v| step * v)).collect();
        let yv: Vec<[f64; D]> = new_grad
            .iter()
            .zip(&grad)
            .map(|(a, b)| std::array::from_fn(|k| a[k] - b[k]))
            .collect();
        memory.update(sv, yv);
        std::mem::swap(x, &mut trial);
        std::mem::swap(&mut state, &mut trial_state);
        std::mem::swap(&mut grad, &mut new_grad);
        value = trial_value;
        values.push(value);
    };
    Minimum {
        status,
        iterations: iter,
        initial_value,
        value,
        state,
    }
}

/// Σ_i a_i·b_i over the blocks in order, each block's products added in order.
pub fn dot<const D: usize>(a: &[[f64; D]], b: &[[f64; D]]) -> f64 {
    a.iter().zip(b).map(|(x, y)| block_dot(x, y)).sum()
}

/// The largest Euclidean norm of a block.
pub fn max_norm<const D: usize>(v: &[[f64; D]]) -> f64 {
    v.iter()
        .map(|x| block_dot(x, x))
        .fold(0.0f64, f64::max)
        .sqrt()
}

#[inline]
fn block_dot<const D: usize>(x: &[f64; D], y: &[f64; D]) -> f64 {
    (1..D).fold(x[0] * y[0], |s, c| s + x[c] * y[c])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(budget: usize) -> Options {
        Options {
            memory: 8,
            max_move: 1.0,
            descent_fraction: 0.25,
            stop: Stop {
                tol: 0.0,
                window: 10,
            },
            armijo: Armijo::default(),
            budget,
        }
    }

    /// f(x) = 1 + ½ Σ_i (x_i − b_i)ᵀ A (x_i − b_i), A = [[3, 1], [1, 2]].
    struct Quadratic {
        b: Vec<[f64; 2]>,
    }

    impl Objective<2> for Quadratic {
        type State = ();
        fn value(&mut self, x: &[[f64; 2]], _: &mut ()) -> f64 {
            let mut f = 1.0;
            for (p, b) in x.iter().zip(&self.b) {
                let (u, v) = (p[0] - b[0], p[1] - b[1]);
                f += 0.5 * (3.0 * u * u + 2.0 * u * v + 2.0 * v * v);
            }
            f
        }
        fn gradient(&mut self, x: &[[f64; 2]], _: &(), grad: &mut [[f64; 2]]) {
            for ((g, p), b) in grad.iter_mut().zip(x).zip(&self.b) {
                let (u, v) = (p[0] - b[0], p[1] - b[1]);
                *g = [3.0 * u + v, u + 2.0 * v];
            }
        }
    }

    #[test]
    fn a_convex_quadratic_reaches_its_known_minimizer() {
        // Oracle: A is positive definite (det 5), so the minimizer is x_i = b_i
        // and the minimum 1, by construction.
        let b: Vec<[f64; 2]> = (0..12)
            .map(|i| [0.1 * i as f64 - 0.4, 0.3 - 0.05 * i as f64])
            .collect();
        let mut x = vec![[2.0, -1.0]; 12];
        let min = minimize(&mut Quadratic { b: b.clone() }, &mut x, &options(200));
        assert_ne!(min.status, Status::BudgetExhausted);
        assert!((min.value - 1.0).abs() < 1e-14, "{}", min.value);
        for (p, q) in x.iter().zip(&b) {
            assert!((p[0] - q[0]).abs() < 1e-7 && (p[1] - q[1]).abs() < 1e-7);
        }
    }

    /// Rosenbrock's function f(x, y) = (1 − x)² + 100(y − x²)².
    struct Rosenbrock;

    impl Objective<2> for Rosenbrock {
        type State = ();
        fn value(&mut self, x: &[[f64; 2]], _: &mut ()) -> f64 {
            let [a, b] = x[0];
            (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
        }
        fn gradient(&mut self, x: &[[f64; 2]], _: &(), grad: &mut [[f64; 2]]) {
            let [a, b] = x[0];
            grad[0] = [
                -2.0 * (1.0 - a) - 400.0 * a * (b - a * a),
                200.0 * (b - a * a),
            ];
        }
    }

    #[test]
    fn rosenbrock_reaches_its_minimum_at_one_one() {
        // Oracle: f ≥ 0 with equality only at (1, 1) (both squares vanish);
        // the classic start (−1.2, 1) of Nocedal & Wright's exercises.
        let mut x = vec![[-1.2, 1.0]];
        let min = minimize(&mut Rosenbrock, &mut x, &options(2000));
        assert_ne!(min.status, Status::BudgetExhausted);
        assert!(min.initial_value > 24.0 && min.value < 1e-14, "{min:?}");
        assert!((x[0][0] - 1.0).abs() < 1e-6 && (x[0][1] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_budget_is_reported_when_it_runs_out() {
        let mut x = vec![[-1.2, 1.0]];
        let min = minimize(&mut Rosenbrock, &mut x, &options(3));
        assert_eq!((min.status, min.iterations), (Status::BudgetExhausted, 3));
        assert!(min.value < min.initial_value);
    }

    #[test]
    fn the_two_loop_recursion_is_the_bfgs_inverse_update() {
        // Oracle: with one pair, H = (I − ρsyᵀ) γI (I − ρysᵀ) + ρssᵀ, γ = sᵀy/yᵀy
        // (Nocedal & Wright, (7.19) with H⁰ = γI), formed as a dense 3 × 3 matrix.
        let s = vec![[0.3], [-0.2], [0.5]];
        let y = vec![[0.9], [-0.1], [0.4]];
        let g = vec![[1.0], [2.0], [-0.5]];
        let mut lb = Lbfgs::<1>::new(4);
        assert!(lb.update(s.clone(), y.clone()));
        let mut dir = vec![[0.0]; 3];
        lb.direction(&g, &mut dir);
        let (s, y, g): (Vec<f64>, Vec<f64>, Vec<f64>) = (
            s.iter().map(|v| v[0]).collect(),
            y.iter().map(|v| v[0]).collect(),
            g.iter().map(|v| v[0]).collect(),
        );
        let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
        let yy: f64 = y.iter().map(|a| a * a).sum();
        let (rho, gamma) = (1.0 / sy, sy / yy);
        let id = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        let left = |i: usize, j: usize| id(i, j) - rho * s[i] * y[j];
        for i in 0..3 {
            let mut hg = 0.0;
            for j in 0..3 {
                let mut h = rho * s[i] * s[j];
                for k in 0..3 {
                    h += gamma * left(i, k) * left(j, k);
                }
                hg += h * g[j];
            }
            assert!(
                (dir[i][0] + hg).abs() < 1e-14,
                "{i}: {} vs {}",
                dir[i][0],
                -hg
            );
        }
    }

    #[test]
    fn pairs_without_positive_curvature_are_refused() {
        let mut lb = Lbfgs::<1>::new(2);
        assert!(!lb.update(vec![[1.0]], vec![[-1.0]]));
        assert!(lb.is_empty());
        // The memory keeps the newest `memory` pairs.
        for k in 1..=3 {
            assert!(lb.update(vec![[k as f64]], vec![[1.0]]));
        }
        assert_eq!(lb.history.len(), 2);
        assert_eq!(lb.history[0].0, vec![[2.0]]);
    }
}
