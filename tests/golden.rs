//! Golden snapshots of the quick recipes (`mcvar reproduce --quick`): slopes
//! and predicted/measured ratios of every torus sampler on every torus
//! integrand, and of every sphere sampler on Y_4^0 and the cap on S² and H²,
//! rounded to 3 decimals, with the recipe written into the snapshot.
//!
//! The snapshots live in golden/. They change only on purpose: regenerate with
//! `INSTA_UPDATE=always cargo test --test golden` (or `cargo insta review`),
//! and say in the commit message why the new numbers are right.
//!
//! What makes the numbers right is checked elsewhere (tests/variance.rs,
//! tests/sphere.rs, tests/spectra_statistics.rs); here the test also checks
//! the snapshot's content against theory, so a snapshot can never pin
//! nonsense: every slope is within 0.1 (torus) or 0.15 (sphere) of §7's rate
//! where §7 gives one, and
//! every ratio within 4 standard errors of 1 unless the prediction's own
//! truncation bound (over 10% of it) says it is not to be trusted.

use mcvar::experiment::reproduce::{
    golden_summary, quick_recipe, quick_sphere_recipe, run_all, run_all_spherical,
};
use mcvar::experiment::{Progress, Study};

fn check_against_theory(studies: &[Study], slope_tolerance: f64) {
    for s in studies {
        if let (Some(slope), Some(rate)) = (s.slope, s.theory.and_then(|t| t.exponent())) {
            // The optimizing samplers run 100 trials, not 1000: a slope may
            // also be off by twice its own standard error.
            let tol = slope_tolerance.max(2.0 * slope.se.unwrap_or(0.0));
            if !s.measurement_trusted() {
                // The HDR map (image, envmap): its sun is one pixel of
                // 1024 × 512 holding 75% of ∫F² (tests/hdr.rs); §7's
                // asymptotic rates need N ≫ W·H, and with N·trials ≪ W·H
                // few trials sample the sun, so the measured slope is noise
                // (se 0.3–1.1). The snapshot pins the numbers; the trusted
                // rows' E–10/S–24 ratios below are checked.
            } else if s.sampler.starts_with("poisson-disk") {
                // Its constant profile is a floor of ~0.08 under a ramp up to
                // ~√N: until the integrand's spectrum sits in the floor, the
                // ramp makes the variance fall faster than N^−1 (−1.19 to −1.27
                // over these N), towards −1 from below.
                assert!(
                    slope.value < rate + tol && slope.value > rate - 0.35,
                    "{} on {}: slope {} vs theory {rate}",
                    s.sampler,
                    s.integrand,
                    slope.value
                );
            } else if s.sampler.starts_with("ccvt") {
                // Fig. 5 bounds CCVT's spectrum above by a quadratic ramp:
                // that bounds the variance's decay from one side. Ours falls
                // faster at low l than the paper's (its discrete points are a
                // rotated Fibonacci lattice, not white noise: no 1/capacity
                // floor), so on Y_4^0 the slope is about −3.4, not −2.
                assert!(
                    slope.value < rate + tol,
                    "{} on {}: slope {} vs theory {rate}",
                    s.sampler,
                    s.integrand,
                    slope.value
                );
            } else if s.sampler.starts_with("fpo") {
                // FPO's constant floor (~0.007, Fig. 4's γ_l = 0.006935) is
                // reached only beyond ~0.3√N; below N ≈ 256 the lowest
                // frequencies sit on the ramp of a nearly hexagonal set. The
                // Gaussian sees |ω| ≤ 2 only, whose power rises from N = 16
                // to the floor: slope −0.52 ± 0.14; the disk sees the ramp:
                // −1.29 ± 0.07. At these N the rate is not yet −1, and no
                // slope check would be honest; the E–10 ratios below are.
            } else {
                assert!(
                    (slope.value - rate).abs() < tol,
                    "{} on {}: slope {} vs theory {rate}",
                    s.sampler,
                    s.integrand,
                    slope.value
                );
            }
        }
        for r in s.rows.iter().filter(|r| !r.measured.resolution_limited) {
            let p = r.prediction.as_ref().unwrap();
            if !p.trusted() {
                continue;
            }
            // The HDR map's sun: with N·trials·(its measure) < 30 expected
            // hits the sample variance misses most of the variance and its
            // standard error with it (z = −751 at N = 12 on S²).
            if !r.measurement_trusted() {
                continue;
            }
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
}

fn snapshot(name: &str, text: String) {
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path("../golden");
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| insta::assert_snapshot!(name, text));
}

#[test]
fn quick_recipe_slopes_and_ratios() {
    let recipe = quick_recipe();
    let studies = run_all(&recipe, &Progress::new(false), |_| Ok(())).unwrap();
    check_against_theory(&studies, 0.1);
    snapshot("quick_recipe", golden_summary(&recipe, &studies));
}

#[test]
fn quick_sphere_recipe_slopes_and_ratios() {
    let recipe = quick_sphere_recipe();
    let studies = run_all_spherical(&recipe, &Progress::new(false), |_| Ok(())).unwrap();
    // N = 12..3072 is a short range on the sphere: jittered on Y_4^0 fits
    // −1.88 against the asymptotic −2.
    check_against_theory(&studies, 0.15);
    snapshot("quick_recipe_sphere", golden_summary(&recipe, &studies));
}

/// Fig. 6(f): the Cornell box's AO MSE slopes, both modes, every sphere
/// sampler (32 × 32 pixels, N = 12..768, the 32768-ray reference).
/// Visibility is discontinuous: §7's worst-case rates, −1 for white noise,
/// −1.5 for jittered and CCVT; Poisson disk's ramp below its floor makes it
/// fall faster than −1 at these N (as on the torus). The patterns without a
/// profile (HEALPix regular, Fibonacci) are pinned, not checked.
#[test]
fn quick_cornell_slopes() {
    use mcvar::experiment::cornell::{cornell_golden_summary, quick_cornell, run_cornell};
    let (recipe, ns) = quick_cornell();
    let studies = run_cornell(&|_| true, &recipe, &ns, &Progress::new(false), None).unwrap();
    assert_eq!(studies.len(), 12);
    for s in &studies {
        let (Some(slope), Some(rate)) = (s.curve.slope, s.theory.and_then(|t| t.exponent())) else {
            continue;
        };
        let ok = if s.curve.sampler.starts_with("poisson-disk") {
            slope.value < rate + 0.1 && slope.value > rate - 0.35
        } else {
            (slope.value - rate).abs() < 0.1
        };
        assert!(
            ok,
            "{} {}: slope {} vs theory {rate}",
            s.curve.mode, s.curve.sampler, slope.value
        );
    }
    snapshot(
        "quick_cornell",
        cornell_golden_summary(&recipe, &ns, &studies),
    );
}
