//! Experiments: a recipe is plain data; running it is separate; the recipe is
//! written next to its results.

pub mod cells;
pub mod cornell;
pub mod efficiency;
pub mod estimators;
pub mod figures;
pub mod gain_figure;
pub mod paper_figures;
pub mod progress;
pub mod qmc;
pub mod qmc_report;
pub mod report;
pub mod reproduce;
pub mod shard;
pub mod speed_accuracy;
pub mod study;
pub mod with;

pub use progress::Progress;
pub use study::{HeldTrials, PredictMode, Recipe, Row, Schedule, Study, run_study};
