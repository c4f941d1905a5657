//! The S–24 truncation estimate of a measured angular spectrum
//! ([`MeasuredAngular`]) against a second computation: the prediction summed
//! to a degree several times higher, from the same realizations, moves by no
//! more than the estimates at both degrees, and the estimate at the study's
//! degree is at most 10% of the variance (trusted) for the fixed patterns
//! on the cap. Oracle: the spectrum to L_big (fast estimator, Fourier sums
//! within 1e-12·N, so its own error is negligible beside these).

use mcvar::experiment::study::{Recipe, sphere_lmax};
use mcvar::integrand::sphere::sphere_integrand;
use mcvar::sampler::sphere::{SphereDomain, sphere_sampler};
use mcvar::spectrum::angular::AngularEstimator;
use mcvar::spectrum::angular_mean::mean_angular_spectrum;
use mcvar::spectrum::angular_model::MeasuredAngular;
use mcvar::variance::predict_sphere;

const FAST: AngularEstimator = AngularEstimator::Fast { tolerance: 1e-12 };

/// (sampler, N, realizations, integrand, domain, L_big, whether the
/// estimate at the study's degree must be trusted).
type Case = (
    &'static str,
    usize,
    usize,
    &'static str,
    SphereDomain,
    usize,
    bool,
);

fn check(cases: &[Case]) {
    let recipe = Recipe::default();
    for &(s, n, m, f, domain, big, trusted) in cases {
        let hemi = domain == SphereDomain::Hemisphere;
        let sampler = sphere_sampler(s, true, hemi).unwrap();
        let f = sphere_integrand(f, domain).unwrap();
        let l = sphere_lmax(&recipe, n, sampler.deterministic_spectrum());
        let coarse_spec = mean_angular_spectrum(sampler.as_ref(), n, m, 7, l, FAST).unwrap();
        let fine_spec = mean_angular_spectrum(sampler.as_ref(), n, m, 7, big, FAST).unwrap();
        let coarse = predict_sphere(&MeasuredAngular::new(coarse_spec), f.as_ref(), n, l).unwrap();
        let fine = predict_sphere(&MeasuredAngular::new(fine_spec), f.as_ref(), n, big).unwrap();
        let moved = (coarse.variance - fine.variance).abs();
        let what = format!("{s} N = {n} on {} ({domain:?}), L = {l} vs {big}", f.spec());
        assert!(
            moved <= coarse.truncation_bound + fine.truncation_bound,
            "{what}: moved {moved:e}, estimates {:e} + {:e}",
            coarse.truncation_bound,
            fine.truncation_bound
        );
        // Not so loose that nothing could trip it: the estimate stays within
        // 50× of the error it covers where that error is resolved.
        if moved > 4.0 * fine.truncation_bound {
            assert!(
                coarse.truncation_bound <= 50.0 * moved,
                "{what}: estimate {:e} for an error of {moved:e}",
                coarse.truncation_bound
            );
        }
        if trusted {
            assert!(
                coarse.truncation_bound <= 0.1 * coarse.variance,
                "{what}: estimate {:e} of {:e}",
                coarse.truncation_bound,
                coarse.variance
            );
        }
    }
}

#[test]
fn fixed_patterns_on_the_cap_are_trusted_and_covered() {
    use SphereDomain::{Hemisphere, Sphere};
    check(&[
        ("fibonacci", 192, 1, "cap:theta=60", Sphere, 1024, true),
        ("fibonacci", 768, 1, "cap:theta=60", Sphere, 1024, true),
        (
            "healpix-regular",
            192,
            1,
            "cap:theta=60",
            Sphere,
            1024,
            true,
        ),
        (
            "healpix-regular",
            768,
            1,
            "cap:theta=60",
            Sphere,
            1024,
            true,
        ),
        ("fibonacci", 768, 1, "cap:theta=45", Hemisphere, 1024, true),
        (
            "healpix-regular",
            768,
            1,
            "cap:theta=60",
            Hemisphere,
            1024,
            true,
        ),
    ]);
}

#[test]
fn random_patterns_and_the_environment_map_are_covered() {
    use SphereDomain::{Hemisphere, Sphere};
    let env = "envmap:path=builtin:venice_sunset_1k.hdr";
    check(&[
        ("fibonacci", 768, 1, env, Sphere, 1024, false),
        ("healpix-regular", 768, 1, env, Hemisphere, 1024, false),
        (
            "healpix-jittered",
            192,
            8,
            "cap:theta=60",
            Sphere,
            512,
            false,
        ),
        ("poisson-disk", 192, 8, "cap:theta=30", Sphere, 512, false),
        ("poisson-disk", 192, 8, env, Sphere, 512, false),
    ]);
}

/// The study doubles the degree once where the estimate at its own degree is
/// not trusted, and only then: Poisson disk at N = 192 on the environment
/// map (8 realizations) is 15% at L = 72; its row is the prediction from
/// the same realizations to L = 144, and a recipe that fixes the degree
/// keeps L = 72.
#[test]
fn an_untrusted_estimate_doubles_the_degree_once() {
    use mcvar::experiment::study::run_sphere_study;
    use mcvar::experiment::{PredictMode, Progress};
    let env = "envmap:path=builtin:venice_sunset_1k.hdr";
    let recipe = Recipe {
        n: vec![192],
        trials: 20,
        predict: PredictMode::Measured,
        spectrum_realizations: 8,
        ..Recipe::default()
    };
    let f = sphere_integrand(env, SphereDomain::Sphere).unwrap();
    let sampler = sphere_sampler("poisson-disk", true, false).unwrap();
    let (n, l) = (192, sphere_lmax(&recipe, 192, false));
    assert_eq!(l, 72);
    let at = |l| {
        let s = mean_angular_spectrum(
            sampler.as_ref(),
            n,
            8,
            recipe.spectrum_seed,
            l,
            AngularEstimator::Auto,
        )
        .unwrap();
        predict_sphere(&MeasuredAngular::new(s), f.as_ref(), n, l).unwrap()
    };
    let first = at(l);
    assert!(!first.trusted(), "{first:?}");
    let quiet = Progress::new(false);
    let study =
        run_sphere_study("poisson-disk", env, SphereDomain::Sphere, &recipe, &quiet).unwrap();
    let row = study.rows[0].prediction.clone().unwrap();
    assert_eq!(row, at(2 * l));
    assert!(row.trusted(), "{row:?}");
    let fixed = Recipe {
        spectrum_lmax: Some(l),
        ..recipe
    };
    let study =
        run_sphere_study("poisson-disk", env, SphereDomain::Sphere, &fixed, &quiet).unwrap();
    assert_eq!(study.rows[0].prediction.as_ref().unwrap(), &first);
}
