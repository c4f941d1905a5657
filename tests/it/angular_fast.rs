//! The fast angular spectrum (src/spectrum/angular_fast.rs) against the direct
//! SH sum (src/spectrum/angular.rs, an independent algorithm: the column
//! recurrence of P̄_l^m at every point) and against the addition theorem: its
//! stated worst-case bounds F4 (on S̃_lm) and F5 (on P̃_S(l)) must hold over a
//! matrix of hard cases, and be within a few orders of the error they bound.

// Index loops over l address several arrays at once.
#![allow(clippy::needless_range_loop)]

use mcvar::domain::PointSet;
use mcvar::rng::stream;
use mcvar::sampler::sphere::sphere_sampler;
use mcvar::special::legendre::column_offset;
use mcvar::special::sph_harm::ylm;
use mcvar::spectrum::angular::{AngularEstimator, addition, angular_spectrum, direct};
use mcvar::spectrum::angular_fast::{FAST_TOLERANCE, fast, harmonic_sums};
use std::f64::consts::PI;

fn white(n: usize, seed: u64) -> PointSet {
    sphere_sampler("white", false, false)
        .unwrap()
        .sample(n, &mut stream(seed, "angular-fast-test", n as u64, 0))
        .unwrap()
}

fn from_angles(angles: &[(f64, f64)]) -> PointSet {
    PointSet::from_points(
        angles
            .iter()
            .map(|&(t, p)| [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()])
            .collect(),
    )
}

/// N points in a cap of angular radius `r` around (θ0, φ0), from white noise.
fn clustered(n: usize, theta0: f64, phi0: f64, r: f64) -> PointSet {
    let w = white(n, 5);
    let angles: Vec<(f64, f64)> = w
        .points()
        .map(|p| {
            // Map the white point's (z, φ) into the cap: θ = θ0 + r·(z+1)/2·cos φ, …
            let u = 0.5 * (p[2] + 1.0);
            let a = p[1].atan2(p[0]);
            (
                (theta0 + r * u * a.cos()).clamp(0.0, PI),
                phi0 + r * u * a.sin(),
            )
        })
        .collect();
    from_angles(&angles)
}

/// Checks F5 against the direct sum; returns the largest error/bound ratio.
fn check(name: &str, pts: &PointSet, lmax: usize, tol: f64) -> f64 {
    let f = fast(pts, lmax, tol).unwrap();
    let d = direct(pts, lmax);
    let mut worst: f64 = 0.0;
    for l in 0..=lmax {
        let err = (f.power[l] - d[l]).abs();
        // The direct sum's own rounding (about 1e-14 relative, tests/it/angular.rs)
        // is allowed beside the bound.
        let allowed = f.bound[l] + 1e-13 * d[l].abs();
        assert!(
            err <= allowed,
            "{name}, N = {}, L = {lmax}, ε = {tol:e}, l = {l}: |{} − {}| = {err:e} > {allowed:e}",
            pts.len(),
            f.power[l],
            d[l]
        );
        if f.bound[l] > 0.0 {
            worst = worst.max(err / f.bound[l]);
        }
    }
    eprintln!(
        "{name}: N = {}, L = {lmax}, ε = {tol:e}: max error/bound {worst:.2e}",
        pts.len()
    );
    worst
}

#[test]
fn bound_holds_for_white_noise_over_n_and_l() {
    for (n, lmax) in [
        (1usize, 40usize),
        (2, 7),
        (100, 64),
        (4096, 128),
        (65536, 16),
    ] {
        check("white", &white(n, 1), lmax, FAST_TOLERANCE);
    }
    // Coarser tolerances: the bound follows ε.
    for tol in [1e-3, 1e-6, 1e-9] {
        let r = check("white", &white(2000, 2), 96, tol);
        // The bound is a worst case but not a vacuous one: the error reaches
        // at least 1e-6 of it (N coincident points would reach it).
        assert!(r > 1e-6, "ε = {tol:e}: error/bound {r:e}");
    }
    // Where the plan at σ = 1.5 is the cheaper (N = 4096 at L = 128 and 272,
    // ε = 1e-10 and 1e-6: 0.7 to 0.98 of σ = 2's cost by the model), the bound
    // holds the same; clustered points too.
    for (n, lmax, tol) in [(4096, 128, 1e-10), (4096, 272, 1e-10), (4096, 128, 1e-6)] {
        check("white, σ = 1.5", &white(n, 3), lmax, tol);
    }
    check(
        "clustered, σ = 1.5",
        &clustered(3000, 1.1, 0.4, 1e-3),
        128,
        1e-10,
    );
}

#[test]
fn bound_holds_at_and_near_the_poles() {
    let mut angles = vec![(0.0, 0.0), (PI, 0.0), (1e-12, 0.3), (PI - 1e-12, 2.0)];
    angles.extend((0..60).map(|k| (1e-9 * k as f64, 0.1 * k as f64)));
    angles.extend((0..60).map(|k| (PI - 1e-7 * k as f64, -0.2 * k as f64)));
    angles.extend((0..60).map(|k| (0.05 * k as f64, 0.37 * k as f64)));
    check("poles", &from_angles(&angles), 200, FAST_TOLERANCE);
    check(
        "north pole only",
        &from_angles(&[(0.0, 0.0)]),
        300,
        FAST_TOLERANCE,
    );
}

#[test]
fn bound_holds_for_clustered_and_coincident_points() {
    check(
        "cluster",
        &clustered(3000, 1.1, 0.4, 1e-3),
        150,
        FAST_TOLERANCE,
    );
    check(
        "polar cluster",
        &clustered(3000, 0.0, 0.0, 1e-2),
        150,
        FAST_TOLERANCE,
    );
    // N coincident points: every error adds coherently (the NUFFT's worst case).
    let same = from_angles(&vec![(0.9, 2.5); 5000]);
    let r = check("coincident", &same, 100, 1e-6);
    assert!(r > 1e-3, "coincident points reach the bound's order: {r:e}");
    check("coincident", &same, 100, FAST_TOLERANCE);
}

#[test]
fn bound_holds_at_high_degree() {
    // L = 2048: the edge column of Δ^l underflows past l ≈ 1020 without the
    // extended exponent, and the rows near m = l start below 2^-512.
    let mut angles: Vec<(f64, f64)> = (0..5)
        .map(|k| (0.3 + 0.6 * k as f64, 1.7 * k as f64))
        .collect();
    angles.push((1e-12, 1.0));
    angles.push((PI / 2.0, 0.0));
    check("few points", &from_angles(&angles), 2048, FAST_TOLERANCE);
    check("white", &white(64, 3), 1100, FAST_TOLERANCE);
}

// F4 on each S_lm against the sums of complex Y_l^m (special::sph_harm::ylm,
// by the one-off recurrence pbar): S_lm = Σ_k conj(Y_l^m(s_k)).
#[test]
fn harmonic_sums_are_within_their_bound() {
    let pts = white(300, 4);
    let lmax = 48;
    let s = harmonic_sums(&pts, lmax, FAST_TOLERANCE).unwrap();
    for l in 0..=lmax {
        for m in 0..=l {
            let (mut re, mut im) = (0.0, 0.0);
            for p in pts.points() {
                let (a, b) = ylm(l, m as i64, p);
                re += a;
                im -= b;
            }
            let i = column_offset(lmax, m) + l - m;
            let err = ((s.re[i] - re).powi(2) + (s.im[i] - im).powi(2)).sqrt();
            assert!(
                err <= s.bound[l] + 1e-12,
                "l {l} m {m}: ({}, {}) vs ({re}, {im}), err {err:e} > {:e}",
                s.re[i],
                s.im[i],
                s.bound[l]
            );
        }
    }
}

#[test]
fn fast_estimator_agrees_with_the_addition_theorem() {
    // A third algorithm (pair sums of P_l), on a small set.
    let pts = white(500, 8);
    let a = addition(&pts, 60);
    let f = fast(&pts, 60, FAST_TOLERANCE).unwrap();
    for l in 1..=60 {
        assert!(
            (a[l] - f.power[l]).abs() <= f.bound[l] + 1e-12,
            "l {l}: {} vs {}",
            a[l],
            f.power[l]
        );
    }
    // And through the enum, with the thread count irrelevant (one thread).
    let e = angular_spectrum(&pts, 60, AngularEstimator::Fast { tolerance: 1e-12 });
    assert_eq!(e, f.power);
}

#[test]
fn empty_set_and_bad_tolerance() {
    let empty = PointSet::with_capacity(3, 0);
    let f = fast(&empty, 8, 1e-9).unwrap();
    assert!(f.power.iter().all(|&p| p == 0.0));
    let e = fast(&white(4, 1), 8, 1e-14).unwrap_err();
    assert!(e.to_string().contains("tolerance"), "{e}");
}

fn mcvar(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_mcvar"))
        .args(args)
        .output()
        .unwrap()
}

fn csv_columns(out: &[u8]) -> Vec<Vec<f64>> {
    let text = String::from_utf8(out.to_vec()).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').skip(1).map(|v| v.parse().unwrap()).collect())
        .collect()
}

// The CLI's fast estimator against its direct one on the same realizations:
// every |fast − direct| within the printed bound (plus the direct sum's
// rounding), on S² and on H² (odd l exactly 0 there).
#[test]
fn cli_fast_is_within_its_printed_bound() {
    for domain in ["sphere", "hemisphere"] {
        let base = [
            "spectrum",
            "--domain",
            domain,
            "--sampler",
            "white",
            "--n",
            "300",
            "--realizations",
            "3",
            "--lmax",
            "40",
            "--format",
            "csv",
            "--quiet",
        ];
        let d = mcvar(&[&base[..], &["--estimator", "direct"]].concat());
        let f = mcvar(&[&base[..], &["--estimator", "fast", "--tolerance", "1e-9"]].concat());
        assert!(d.status.success() && f.status.success());
        assert!(String::from_utf8_lossy(&f.stdout).starts_with("l,power,bound\n"));
        let (d, f) = (csv_columns(&d.stdout), csv_columns(&f.stdout));
        for (l, (dv, fv)) in d.iter().zip(&f).enumerate() {
            assert!(
                (dv[0] - fv[0]).abs() <= fv[1] + 1e-13 * dv[0].abs(),
                "{domain} l {l}: {dv:?} vs {fv:?}"
            );
            if domain == "hemisphere" && l % 2 == 1 {
                assert_eq!((fv[0], fv[1]), (0.0, 0.0));
            }
        }
    }
}

#[test]
fn cli_refuses_bad_sphere_estimators() {
    let base = [
        "spectrum",
        "--domain",
        "sphere",
        "--sampler",
        "white",
        "--n",
        "10",
        "--lmax",
        "4",
    ];
    for (extra, needle) in [
        (&["--estimator", "nufft"][..], "--estimator"),
        (&["--tolerance", "1e-6"][..], "--tolerance"),
        (
            &["--estimator", "fast", "--tolerance", "1e-20"][..],
            "--tolerance",
        ),
        (
            &["--estimator", "fast", "--tolerance", "x"][..],
            "--tolerance",
        ),
    ] {
        let o = mcvar(&[&base[..], extra].concat());
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(needle) && err.lines().count() == 1,
            "{extra:?}: {err}"
        );
    }
}

/// `auto` keeps the exact sums wherever they are cheap (at most 10^7 terms:
/// N ≤ 768 with L = 4⌈√N⌉ + 16, N ≤ 192 with 8⌈√N⌉ + 16) and where the fast
/// estimator's grid is the dear part, and takes the fast one from N = 3072
/// (768 with 8⌈√N⌉ + 16); at N = 12288 its result lies within the fast
/// estimator's own bound of the direct sum.
#[test]
fn auto_takes_the_fast_estimator_only_where_the_exact_sum_is_dear() {
    use mcvar::spectrum::angular::choose;
    let lmax = |n: usize, c: usize| c * (n as f64).sqrt().ceil() as usize + 16;
    let is_fast = |n: usize, l: usize| matches!(choose(n, l), AngularEstimator::Fast { .. });
    // Exact where the exact sum is cheap: at most 10^7 terms (N = 768,
    // L = 128 has 6.4·10^6).
    for n in [12, 48, 192, 768] {
        assert!(!is_fast(n, lmax(n, 4)), "N = {n}, L = {}", lmax(n, 4));
    }
    for n in [12, 48, 192] {
        assert!(!is_fast(n, lmax(n, 8)), "N = {n}, L = {}", lmax(n, 8));
    }
    // Fast where the exact sum is dear and the fast one is cheaper.
    assert!(is_fast(768, lmax(768, 8)));
    for n in [3072, 12288, 49152] {
        assert!(is_fast(n, lmax(n, 4)), "N = {n}");
    }
    // Exact where the fast one's grid is the dear part: few points at a
    // high degree (N = 100, L = 2048: 10^7 pair terms by the addition
    // theorem against a 8194² grid).
    assert!(!is_fast(100, 2048));
    // At N = 12288, L = 460 (white noise): auto against the direct sum.
    let pts = white(12288, 7);
    let (exact, auto) = (
        angular_spectrum(&pts, 460, AngularEstimator::Direct),
        angular_spectrum(&pts, 460, AngularEstimator::Auto),
    );
    let bound = fast(&pts, 460, FAST_TOLERANCE).unwrap().bound;
    for l in 0..=460 {
        assert!((auto[l] - exact[l]).abs() <= bound[l], "l = {l}");
    }
}
