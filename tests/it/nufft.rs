//! The NUFFT periodogram against the direct sums: its documented guarantee
//! max_ω |S̃(ω) − S(ω)| ≤ ε·N holds for every (d, N, K, ε) tried, including the
//! worst case of coincident points and the edges of the torus; results are
//! deterministic and independent of the thread count.
//!
//! Run with `--nocapture` to see the achieved errors.

use mcvar::domain::PointSet;
use mcvar::rng::stream;
use mcvar::sampler::torus_sampler;
use mcvar::spectrum::estimator::{Estimator, PeriodogramPlan, choose};
use mcvar::spectrum::mean::{mean_periodogram, mean_periodogram_est};
use mcvar::spectrum::nufft::Nufft;
use mcvar::spectrum::periodogram::{Periodogram, frac_product};
use mcvar::spectrum::{SpectrumGrid, naive::periodogram_naive};
use mcvar::{Error, Param};

/// The parameter and the allowed values of an invalid-parameter error; any
/// other error fails the test.
fn invalid(e: Error) -> (Param, String) {
    match e {
        Error::InvalidParameter { param, allowed, .. } => (param, allowed),
        other => panic!("not an invalid parameter: {other:?}"),
    }
}
use std::f64::consts::TAU;

const TOLERANCES: [f64; 4] = [1e-3, 1e-6, 1e-9, 1e-12];

/// S(ω) = Σ_j e^{−2πiω·x_j} on the grid, each phase reduced mod 1 exactly
/// (FMA) before the sine: the oracle for the complex sums, ~1e-15·N.
fn sums_naive(points: &PointSet, k: u64) -> Vec<[f64; 2]> {
    let g = SpectrumGrid::zeros(points.dim, k, points.len());
    let mut omega = vec![0i64; points.dim];
    (0..g.power.len())
        .map(|idx| {
            g.omega(idx, &mut omega);
            let (mut re, mut im) = (0.0, 0.0);
            for p in points.points() {
                let ph: f64 = omega
                    .iter()
                    .zip(p)
                    .map(|(&w, &x)| frac_product(w as f64, x))
                    .sum();
                let (s, c) = (TAU * ph).sin_cos();
                re += c;
                im -= s;
            }
            [re, im]
        })
        .collect()
}

/// max_ω |S̃ − S| / N.
fn sums_error(a: &[[f64; 2]], b: &[[f64; 2]], n: usize) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
        .fold(0.0, f64::max)
        / n as f64
}

/// max_ω |√P̃ − √P| / √N ≤ max_ω |S̃ − S| / N: what a periodogram alone shows
/// of the sums' error (DC excluded: it is set to N exactly).
fn power_error(a: &SpectrumGrid, b: &SpectrumGrid) -> f64 {
    let dc = a.power.len() / 2;
    a.power
        .iter()
        .zip(&b.power)
        .enumerate()
        .filter(|(i, _)| *i != dc)
        .map(|(_, (x, y))| (x.sqrt() - y.sqrt()).abs())
        .fold(0.0, f64::max)
        / (a.n as f64).sqrt()
}

fn white(dim: usize, n: usize) -> PointSet {
    torus_sampler("white", dim)
        .unwrap()
        .sample(n, &mut stream(3, "nufft-test", n as u64, dim as u64))
        .unwrap()
}

/// The (d, N, K) matrix: everything for d ≤ 2, d = 3 small where costly.
/// `naive` says whether the complex sums are checked against the direct sum
/// (else the periodogram against the exact kernel).
fn cases() -> Vec<(usize, usize, u64, bool)> {
    let mut out = Vec::new();
    for d in 1..=3usize {
        for n in [1usize, 10, 1000, 16384] {
            for k in [1u64, 8, 64, 128] {
                let terms = n as f64 * ((2 * k + 1) as f64).powi(d as i32);
                if d == 3 && (k == 128 || (k == 64 && n > 1000)) {
                    continue; // the exact kernel alone would take seconds
                }
                out.push((d, n, k, terms <= 2e7));
            }
        }
    }
    out
}

#[test]
fn the_sums_are_within_tolerance_times_n_in_every_case() {
    let mut worst = [0.0f64; 4];
    for (d, n, k, naive) in cases() {
        let pts = white(d, n);
        let reference = if naive {
            Err(sums_naive(&pts, k))
        } else {
            Ok(Periodogram::new(d, k).compute(&pts))
        };
        let mut line = format!(
            "d={d} N={n:5} K={k:3} vs {:5}:",
            if naive { "naive" } else { "exact" }
        );
        for (i, &tol) in TOLERANCES.iter().enumerate() {
            let mut plan = Nufft::new(d, k, tol).unwrap();
            let err = match &reference {
                Err(s) => sums_error(&plan.fourier_sums(&pts), s, n),
                Ok(p) => power_error(&plan.compute(&pts), p),
            };
            line += &format!(" {tol:e}: {err:.1e} (w={})", plan.width());
            assert!(err <= tol, "d={d} N={n} K={k} ε={tol:e}: error {err:e}");
            worst[i] = worst[i].max(err / tol);
        }
        println!("{line}");
    }
    println!("largest error/ε per tolerance {TOLERANCES:?}: {worst:.2?}");
}

#[test]
fn the_periodogram_follows_from_the_sums() {
    // P̃ = |S̃|²/N exactly as computed, mirrored, DC = N; and against the
    // naive periodogram the implied bound |√P̃ − √P| ≤ ε√N holds.
    for d in 1..=3 {
        let pts = white(d, 37);
        let mut plan = Nufft::new(d, 5, 1e-9).unwrap();
        let s = plan.fourier_sums(&pts);
        let p = plan.compute(&pts);
        let dc = p.power.len() / 2;
        for (i, (v, z)) in p.power.iter().zip(&s).enumerate() {
            let want = if i == dc {
                37.0
            } else {
                (z[0] * z[0] + z[1] * z[1]) / 37.0
            };
            assert!(
                (v - want).abs() <= 1e-12 * want.max(1.0),
                "{i}: {v} vs {want}"
            );
        }
        let naive = periodogram_naive(&pts, 5);
        assert!(power_error(&p, &naive) <= 1e-9);
        assert_eq!(p.realizations, 1);
        assert_eq!((p.dim, p.k, p.n), (d, 5, 37));
    }
}

/// N copies of one point: every point's error adds in phase, the worst case.
#[test]
fn coincident_points_the_worst_case_stay_within_tolerance() {
    for (d, n, k) in [
        (1usize, 16384usize, 128u64),
        (2, 16384, 128),
        (2, 1000, 64),
        (3, 1000, 8),
    ] {
        for x in [0.123456789, 0.0, 1.0 - f64::EPSILON / 2.0, 0.5] {
            let pts = PointSet {
                dim: d,
                coords: vec![x; n * d],
            };
            let exact = sums_naive(
                &PointSet {
                    dim: d,
                    coords: vec![x; d],
                },
                k,
            );
            let exact: Vec<[f64; 2]> = exact
                .iter()
                .map(|s| [s[0] * n as f64, s[1] * n as f64])
                .collect();
            let mut line = format!("coincident d={d} N={n} K={k} x={x}:");
            for tol in TOLERANCES {
                let mut plan = Nufft::new(d, k, tol).unwrap();
                let err = sums_error(&plan.fourier_sums(&pts), &exact, n);
                line += &format!(" {tol:e}: {err:.1e}");
                assert!(err <= tol, "{line}");
            }
            println!("{line}");
        }
    }
}

#[test]
fn edges_clusters_and_wrapped_coordinates() {
    let top = 1.0 - f64::EPSILON / 2.0; // 1 − 2^-53, the largest double below 1
    let cluster: Vec<f64> = (0..200)
        .flat_map(|j| [0.3 + 1e-9 * j as f64, 0.7 - 1e-10 * j as f64])
        .collect();
    let sets = [
        vec![0.0, 0.0],
        vec![top, top],
        vec![0.0, top, top, 0.0, 0.0, 0.0, top, top],
        cluster,
        // Coordinates outside [0, 1) are taken mod 1, as the exact kernel does.
        vec![-0.25, 1.75, 2.5, -3.0],
    ];
    for coords in sets {
        let pts = PointSet { dim: 2, coords };
        let n = pts.len();
        let oracle = sums_naive(&pts, 24);
        for tol in TOLERANCES {
            let err = sums_error(
                &Nufft::new(2, 24, tol).unwrap().fourier_sums(&pts),
                &oracle,
                n,
            );
            assert!(err <= tol, "{:?} ε={tol:e}: {err:e}", &pts.coords[..4]);
        }
    }
    // −0.25 ≡ 0.75 and 1.75 ≡ 0.75: the same periodogram as (0.75, 0.75), (0.5, 0).
    let mut plan = Nufft::new(2, 6, 1e-9).unwrap();
    let a = plan.compute(&PointSet {
        dim: 2,
        coords: vec![-0.25, 1.75, 2.5, -3.0],
    });
    let b = plan.compute(&PointSet {
        dim: 2,
        coords: vec![0.75, 0.75, 0.5, 0.0],
    });
    assert!(power_error(&a, &b) < 1e-12);
}

#[test]
fn empty_sets_give_a_zero_grid_and_count_a_realization() {
    for d in 1..=3 {
        let mut plan = Nufft::new(d, 4, 1e-6).unwrap();
        let g = plan.compute(&PointSet {
            dim: d,
            coords: vec![],
        });
        assert_eq!(g, {
            let mut z = SpectrumGrid::zeros(d, 4, 0);
            z.realizations = 1;
            z
        });
        assert!(
            plan.fourier_sums(&PointSet {
                dim: d,
                coords: vec![]
            })
            .iter()
            .all(|s| *s == [0.0, 0.0])
        );
    }
}

#[test]
fn identical_bits_across_calls_plans_and_thread_counts() {
    let pts = white(2, 5000);
    let mut plan = Nufft::new(2, 40, 1e-9).unwrap();
    let a = plan.compute(&pts);
    let b = plan.compute(&pts);
    let c = Nufft::new(2, 40, 1e-9).unwrap().compute(&pts);
    let d = plan.clone().compute(&pts);
    for g in [&b, &c, &d] {
        assert!(
            a.power
                .iter()
                .zip(&g.power)
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
    }
    // accumulate adds to a grid and counts.
    let mut acc = a.clone();
    plan.accumulate(&pts, &mut acc);
    assert_eq!(acc.realizations, 2);
    assert!(acc.power.iter().zip(&a.power).all(|(s, x)| *s == 2.0 * x));

    let s = torus_sampler("jittered", 2).unwrap();
    let run = |threads: usize, est: Estimator| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| mean_periodogram_est(s.as_ref(), 4096, 20, 5, 64, est).unwrap())
    };
    for est in [
        Estimator::Nufft { tolerance: 1e-6 },
        Estimator::Auto { tolerance: 1e-9 },
    ] {
        let (one, two) = (run(1, est), run(2, est));
        assert!(
            one.power
                .iter()
                .zip(&two.power)
                .all(|(x, y)| x.to_bits() == y.to_bits()),
            "{est:?}"
        );
    }
}

#[test]
fn mean_periodograms_by_either_estimator() {
    let s = torus_sampler("jittered", 2).unwrap();
    let exact = mean_periodogram(s.as_ref(), 1024, 12, 7, 48).unwrap();
    // Exact through the new entry point is the old function, bit for bit.
    let same = mean_periodogram_est(s.as_ref(), 1024, 12, 7, 48, Estimator::Exact).unwrap();
    assert_eq!(exact, same);
    // Each realization is within ε·√N in √P, so the mean P is within
    // 2ε√(N·P) + ε²N of the exact mean.
    let tol = 1e-6;
    let nufft = mean_periodogram_est(
        s.as_ref(),
        1024,
        12,
        7,
        48,
        Estimator::Nufft { tolerance: tol },
    )
    .unwrap();
    assert_eq!(nufft.realizations, 12);
    for (a, b) in nufft.power.iter().zip(&exact.power) {
        let bound = 2.0 * tol * (1024.0 * b.max(*a)).sqrt() + tol * tol * 1024.0;
        assert!((a - b).abs() <= bound, "{a} vs {b}");
    }
}

#[test]
fn plans_reject_bad_parameters_with_the_parameter_name() {
    for tol in [0.0, 5e-13, 2e-3, 1.0, f64::NAN, f64::INFINITY, -1e-9] {
        let e = Nufft::new(2, 8, tol).err().expect("rejected");
        assert_eq!(e.exit_code(), 2);
        let (param, allowed) = invalid(e);
        assert_eq!(param, Param::Tolerance);
        assert!(allowed.contains("1e-12 to 1e-3"), "{allowed}");
    }
    let e = Nufft::new(2, 0, 1e-6).err().expect("K = 0");
    assert_eq!(invalid(e).0, Param::MaxFreq);
    let e = Nufft::new(2, 1 << 20, 1e-6).err().expect("K too large");
    assert_eq!(invalid(e).0, Param::MaxFreq);
    let e = Nufft::new(0, 8, 1e-6).err().expect("d = 0");
    assert_eq!(invalid(e).0, Param::Dim);
    // Allowed as a grid, but the fine grid 540^3 would exceed its cap:
    // Nufft refuses, Auto falls back to the exact kernel.
    assert!(Nufft::new(3, 128, 1e-6).is_err());
    assert_eq!(choose(3, 100_000, 128, 1e-6).unwrap(), Estimator::Exact);
    let plan = PeriodogramPlan::new(2, 1, 8, Estimator::Auto { tolerance: 1e-6 }).unwrap();
    assert_eq!(plan.estimator(), Estimator::Exact);
}

#[test]
fn the_per_point_error_leaves_room_for_rounding() {
    for d in 1..=3 {
        for tol in TOLERANCES {
            let plan = Nufft::new(d, 32, tol).unwrap();
            assert!(plan.per_point_bound() * 1.05 <= 0.9 * tol);
            assert!(plan.width() >= mcvar::spectrum::nufft::paper_width(tol));
        }
    }
}

/// Plans at σ = 1.5 (`Nufft::with_upsampling`) keep the same guarantee
/// against the direct sums, white and coincident points, on a fine grid of
/// about (1.5/2)² of σ = 2's cells; below about 1e-11 no width up to 16
/// reaches ε there and the plan says so with the tolerance's name.
#[test]
fn low_upsampling_plans_keep_the_guarantee_on_a_smaller_grid() {
    use mcvar::spectrum::nufft::LOW_SIGMA;
    for (d, n, k) in [
        (1usize, 1000usize, 64u64),
        (2, 1000, 64),
        (2, 16384, 8),
        (2, 10, 128),
    ] {
        let pts = white(d, n);
        let exact = sums_naive(&pts, k);
        for tol in [1e-3, 1e-6, 1e-9, 1e-10] {
            let mut low = Nufft::with_upsampling(d, k, tol, LOW_SIGMA).unwrap();
            let two = Nufft::new(d, k, tol).unwrap();
            let err = sums_error(&low.fourier_sums(&pts), &exact, n);
            assert!(err <= tol, "d={d} N={n} K={k} ε={tol:e}: error {err:e}");
            let ratio = (low.fine_size() as f64 / two.fine_size() as f64).powi(2);
            assert!(
                ratio < 0.75,
                "K={k}: {} vs {}",
                low.fine_size(),
                two.fine_size()
            );
            assert!(low.width() >= two.width());
        }
    }
    let one = PointSet {
        dim: 2,
        coords: vec![0.0, 0.123456789],
    };
    let exact: Vec<[f64; 2]> = sums_naive(&one, 64)
        .iter()
        .map(|s| [s[0] * 5000.0, s[1] * 5000.0])
        .collect();
    let pts = PointSet {
        dim: 2,
        coords: [0.0, 0.123456789].repeat(5000),
    };
    let mut low = Nufft::with_upsampling(2, 64, 1e-10, LOW_SIGMA).unwrap();
    assert!(sums_error(&low.fourier_sums(&pts), &exact, 5000) <= 1e-10);
    // So the fast angular estimator's default ε = 1e-12 always runs at σ = 2.
    for k in [16u64, 64, 272, 904, 2048] {
        let e = Nufft::with_upsampling(2, k, 1e-12, LOW_SIGMA)
            .err()
            .expect("1e-12 at σ = 1.5");
        assert_eq!(invalid(e).0, Param::Tolerance);
    }
}

/// The folded sums H(a, b) = S(a, b) + (−1)^b S(−a, b), 0 ≤ a, b ≤ K, are the
/// sums of the points with their images (−x₀, x₁ + ½): checked against
/// [`sums_naive`] of that doubled set (the oracle, ~1e-15·N) within the
/// guarantee 2εN, at both upsamplings, for K + 1 even and odd (the last
/// column unpaired), clustered points at x₀ = 0 and ½ (where a point and its
/// image share cells) and coincident points (the worst case).
#[test]
fn folded_sums_are_the_sums_of_the_points_and_their_images() {
    let jitter = white(2, 200);
    let sets: Vec<(&str, PointSet)> = vec![
        ("white", white(2, 300)),
        ("edges", {
            let mut c = Vec::new();
            for (i, q) in jitter.points().enumerate() {
                let x0 = [0.0, 0.5, 1e-9, 0.5 - 1e-9, 1.0 - 1e-12][i % 5];
                c.extend([x0 + 1e-4 * q[0], q[1]]);
            }
            PointSet { dim: 2, coords: c }
        }),
        (
            "coincident",
            PointSet {
                dim: 2,
                coords: [0.123, 0.877].repeat(500),
            },
        ),
    ];
    for (k, tol, sigma) in [
        (9u64, 1e-12, mcvar::spectrum::nufft::SIGMA),
        (12, 1e-6, mcvar::spectrum::nufft::SIGMA),
        (13, 1e-9, mcvar::spectrum::nufft::LOW_SIGMA),
        (16, 1e-10, mcvar::spectrum::nufft::LOW_SIGMA),
    ] {
        let mut plan = Nufft::with_upsampling(2, k, tol, sigma).unwrap();
        for (name, pts) in &sets {
            let mut doubled = pts.coords.clone();
            for p in pts.points() {
                doubled.extend([-p[0], p[1] + 0.5]);
            }
            let exact = sums_naive(
                &PointSet {
                    dim: 2,
                    coords: doubled,
                },
                k,
            );
            let side = 2 * k as usize + 1;
            let mut worst: f64 = 0.0;
            let mut calls = 0;
            plan.for_each_folded_sum(pts, |a, b, re, im| {
                let e = exact[(a + k as usize) * side + b + k as usize];
                worst = worst.max((re - e[0]).hypot(im - e[1]));
                calls += 1;
            });
            assert_eq!(calls, (k as usize + 1).pow(2), "{name}");
            let n = pts.len() as f64;
            println!(
                "folded {name} K={k} ε={tol:e} σ={sigma}: |H~ − H|/N = {:.2e}",
                worst / n
            );
            assert!(
                worst <= 2.0 * tol * n,
                "{name} K={k} ε={tol:e}: {}",
                worst / n
            );
        }
    }
}
