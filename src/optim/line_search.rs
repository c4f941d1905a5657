//! Backtracking line search to Armijo's sufficient-decrease condition
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Alg. 3.1).
//!
//! Along a descent direction p from x, with φ(α) = f(x + αp) and slope
//! φ'(0) = ∇f(x)·p < 0, the first trial step α = α₀ρ^k (k = 0, 1, …) with
//!
//! (3.6a) φ(α) ≤ φ(0) + c₁ α φ'(0)
//!
//! is accepted. Cost: one evaluation of φ per trial, at most `max_trials`.

/// The constants of the backtracking search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Armijo {
    /// c₁ of the sufficient-decrease condition, 0 < c₁ < 1.
    pub c1: f64,
    /// The factor ρ ∈ (0, 1) by which a rejected step shrinks.
    pub shrink: f64,
    /// The most trial steps before giving up.
    pub max_trials: usize,
}

impl Default for Armijo {
    /// c₁ = 10⁻⁴ (Nocedal & Wright's suggestion), halving, 40 trials.
    fn default() -> Self {
        Armijo {
            c1: 1e-4,
            shrink: 0.5,
            max_trials: 40,
        }
    }
}

/// The first step α = `initial`·ρ^k that satisfies Armijo's condition
/// φ(α) ≤ `f0` + c₁·α·`slope` (3.6a), or `None` when `max_trials` steps all
/// fail. `phi(α)` evaluates the objective at step α; the last call is at the
/// returned step, so whatever `phi` leaves behind belongs to it.
pub fn backtrack(
    mut phi: impl FnMut(f64) -> f64,
    f0: f64,
    slope: f64,
    initial: f64,
    armijo: &Armijo,
) -> Option<f64> {
    let mut step = initial;
    for _ in 0..armijo.max_trials {
        if phi(step) <= f0 + armijo.c1 * step * slope {
            return Some(step);
        }
        step *= armijo.shrink;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepted_steps_satisfy_armijo_and_the_previous_trial_does_not() {
        // Oracle: f(x) = x⁴ − 3x with the derivative f'(x) = 4x³ − 3 written
        // out by hand, and the condition (3.6a) evaluated directly.
        let f = |x: f64| x.powi(4) - 3.0 * x;
        let df = |x: f64| 4.0 * x.powi(3) - 3.0;
        let armijo = Armijo::default();
        for x0 in [-2.0, -0.5, 0.0, 0.3, 1.5, 3.0] {
            let p = -df(x0);
            let slope = df(x0) * p;
            assert!(slope < 0.0);
            let initial = 4.0;
            let step = backtrack(|a| f(x0 + a * p), f(x0), slope, initial, &armijo)
                .expect("a descent direction has an Armijo step");
            assert!(f(x0 + step * p) <= f(x0) + armijo.c1 * step * slope);
            if step < initial {
                // Backtracking: the step twice as long was rejected.
                let prev = step / armijo.shrink;
                assert!(f(x0 + prev * p) > f(x0) + armijo.c1 * prev * slope);
            }
        }
    }

    #[test]
    fn the_full_step_is_taken_when_it_decreases_enough() {
        // Oracle: on f(x) = x², from x = 1 along p = −1 (slope −2), the
        // unit step lands on the minimizer 0: f = 0 ≤ 1 − 2c₁.
        let mut calls = 0;
        let step = backtrack(
            |a| {
                calls += 1;
                (1.0 - a) * (1.0 - a)
            },
            1.0,
            -2.0,
            1.0,
            &Armijo::default(),
        );
        assert_eq!((step, calls), (Some(1.0), 1));
    }

    #[test]
    fn an_ascent_direction_fails_after_max_trials() {
        // Oracle: along p = +1 from x = 1, f(x) = x² rises for every α > 0, so
        // no step satisfies (3.6a) with the (wrong-signed) slope +2.
        let armijo = Armijo {
            max_trials: 7,
            ..Armijo::default()
        };
        let mut calls = 0;
        let step = backtrack(
            |a| {
                calls += 1;
                (1.0 + a) * (1.0 + a)
            },
            1.0,
            2.0,
            1.0,
            &armijo,
        );
        assert_eq!((step, calls), (None, 7));
    }
}
