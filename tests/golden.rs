//! Golden snapshot of the quick recipe (`mcvar reproduce --quick`): slopes and
//! predicted/measured ratios of every torus sampler on every integrand,
//! rounded to 3 decimals, with the recipe written into the snapshot.
//!
//! The snapshot lives in golden/. It changes only on purpose: regenerate with
//! `INSTA_UPDATE=always cargo test --test golden` (or `cargo insta review`),
//! and say in the commit message why the new numbers are right.
//!
//! What makes the numbers right is checked elsewhere (tests/variance.rs and
//! tests/spectra_statistics.rs); here the test also checks the snapshot's
//! content against theory, so a snapshot can never pin nonsense: every slope
//! is within 0.1 of §7's rate, and every ratio within 4 standard errors of 1.

use mcvar::experiment::Progress;
use mcvar::experiment::reproduce::{golden_summary, quick_recipe, run_all};

#[test]
fn quick_recipe_slopes_and_ratios() {
    let recipe = quick_recipe();
    let studies = run_all(&recipe, &Progress::new(false), |_| Ok(())).unwrap();
    for s in &studies {
        if let (Some(slope), Some(rate)) = (s.slope, s.theory.and_then(|t| t.exponent())) {
            assert!(
                (slope.value - rate).abs() < 0.1,
                "{} on {}: slope {} vs theory {rate}",
                s.sampler,
                s.integrand,
                slope.value
            );
        }
        for r in s.rows.iter().filter(|r| !r.measured.resolution_limited) {
            let z = r.z.unwrap();
            assert!(
                z.abs() < 4.0,
                "{} on {} at N = {}: z = {z}",
                s.sampler,
                s.integrand,
                r.measured.n
            );
        }
    }
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path("../golden");
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| insta::assert_snapshot!("quick_recipe", golden_summary(&recipe, &studies)));
}
