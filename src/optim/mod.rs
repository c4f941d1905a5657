//! Unconstrained minimization of smooth energies: L-BFGS with a backtracking
//! Armijo line search, for the optimizing samplers.
//!
//! The variables are n blocks of D coordinates (`[[f64; D]]`; D = 2 for the
//! points of T², D = 1 for a plain vector): dot products add the blocks in
//! order, and step lengths are limited by the largest move of one block.
//! The objective comes in through the [`Objective`] trait, which also maps a
//! moved block back into its domain (e.g. modulo 1 on the torus); the
//! optimizer knows nothing else about what the variables are.
//!
//! - [`lbfgs`]: the two-loop recursion and the minimization loop
//!   (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Alg. 7.4 and 7.5).
//! - [`line_search`]: backtracking to Armijo's sufficient decrease
//!   (Nocedal & Wright, Alg. 3.1).

pub mod lbfgs;
pub mod line_search;

pub use lbfgs::{Lbfgs, Minimum, Objective, Options, Status, Stop, minimize};
pub use line_search::{Armijo, backtrack};
