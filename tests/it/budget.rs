//! The resource budget (src/budget.rs): the commands of issue 13 that
//! panicked, allocated without bound or never ended are refused up front with
//! exit code 2 and a message naming the parameter and the estimate; a small
//! --max-memory or MCVAR_MAX_MEMORY refuses what the default accepts; and the
//! streaming accumulations that replaced per-realization buffers give the
//! same bits as a plain in-order sum.

use mcvar::spectrum::angular::{AngularEstimator, angular_spectrum};
use mcvar::spectrum::angular_mean::{SpherePoints, mean_angular_power, mean_angular_spectrum};
use mcvar::variance::Moments;
use mcvar::variance::estimate::measure_with;
use std::process::{Command, Output};

fn mcvar_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_mcvar"));
    c.args(args)
        .env("MCVAR_CACHE_DIR", "off")
        .env_remove("MCVAR_MAX_MEMORY");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("runs")
}

fn mcvar(args: &[&str]) -> Output {
    mcvar_env(args, &[])
}

/// Exit code 2 and one line on stderr containing every needle, no panic,
/// nothing on stdout.
fn assert_refused(out: &Output, args: &[&str], needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("mcvar: error: invalid "),
        "{args:?}: {err}"
    );
    for n in needles {
        assert!(last.contains(n), "{args:?}: `{last}` lacks `{n}`");
    }
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?} wrote to stdout");
}

#[test]
fn small_radii_no_longer_allocate_by_cells() {
    // 2.8e9 grid cells (66 GB) before; now a map of the 16 occupied cells.
    let out = mcvar(&[
        "sample",
        "--sampler",
        "poisson-disk:rho=1e-4",
        "--n",
        "16",
        "--max-memory",
        "4M",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 16);
}

#[test]
fn a_small_budget_refuses_what_the_default_accepts() {
    // N = 4096 at the default rho: 4096·√3/0.49 ≈ 121² cells, 64 bytes each,
    // and 32 bytes a point: 1 068 096 bytes ≈ 1.0 MiB; 1M (1 048 576) is below that.
    let args = ["sample", "--sampler", "poisson-disk", "--n", "4096"];
    assert_eq!(mcvar(&args).status.code(), Some(0));
    let mut small: Vec<&str> = args.to_vec();
    small.extend(["--max-memory", "1M"]);
    assert_refused(
        &mcvar(&small),
        &small,
        &[
            "poisson-disk:rho = 0.7",
            "needs about 1.0 MiB",
            "budget of 1.0 MiB (set by --max-memory)",
        ],
    );
    assert_refused(
        &mcvar_env(&args, &[("MCVAR_MAX_MEMORY", "1M")]),
        &args,
        &[
            "needs about 1.0 MiB",
            "budget of 1.0 MiB (set by MCVAR_MAX_MEMORY)",
        ],
    );
    // The flag wins over the environment, both ways.
    assert_eq!(
        mcvar_env(
            &[&args[..], &["--max-memory", "1G"]].concat(),
            &[("MCVAR_MAX_MEMORY", "1M")]
        )
        .status
        .code(),
        Some(0)
    );
    // A spectrum: K = 64 in d = 2 is 16641 frequencies; its mean alone is
    // above 1M (a wave's block sums), its json output too.
    let spec = [
        "spectrum",
        "--sampler",
        "white",
        "--n",
        "16",
        "--max-freq",
        "64",
    ];
    assert_eq!(mcvar(&spec).status.code(), Some(0));
    assert_refused(
        &mcvar(&[&spec[..], &["--max-memory", "1M"]].concat()),
        &spec,
        &["--max-freq = 64", "16641", "budget of 1.0 MiB"],
    );
}

#[test]
fn bad_budgets_are_refused_naming_where_they_came_from() {
    for bad in [
        "0", "-1", "-5M", "NaN", "inf", "12X", "1e30T", "0.5", "", "G",
    ] {
        let args = ["list", "--max-memory", bad];
        assert_refused(&mcvar(&args), &args, &["--max-memory", "a memory size"]);
        let args = ["list"];
        assert_refused(
            &mcvar_env(&args, &[("MCVAR_MAX_MEMORY", bad)]),
            &args,
            &["MCVAR_MAX_MEMORY", "a memory size"],
        );
    }
    // Long garbage is echoed as a short excerpt only.
    let long = "9".repeat(5000) + "Q";
    let out = mcvar(&["list", "--max-memory", &long]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stderr.len() < 600, "{} bytes", out.stderr.len());
}

/// Realizations of white noise on S², as `SpherePoints`.
fn white() -> Box<dyn mcvar::sampler::sphere::SphereSampler> {
    mcvar::sampler::sphere::sphere_sampler("white", false, false).unwrap()
}

#[test]
fn the_wave_accumulated_angular_mean_is_the_in_order_sum_bit_for_bit() {
    // 150 realizations: two full waves of 64 and a partial one. Oracle: each
    // realization's spectrum summed in index order in a plain loop, then
    // divided by M, as the code did before it accumulated in waves.
    let (n, m, seed, lmax) = (24, 150, 5, 12);
    let s = white();
    let mut sum = vec![0.0; lmax + 1];
    for r in 0..m {
        let p = angular_spectrum(
            &s.realization(n, seed, r as u64).unwrap(),
            lmax,
            AngularEstimator::Auto,
        );
        sum.iter_mut().zip(&p).for_each(|(a, v)| *a += v);
    }
    sum.iter_mut().for_each(|v| *v /= m as f64);
    let streamed =
        mean_angular_power(s.as_ref(), n, m, seed, lmax, AngularEstimator::Auto).unwrap();
    let kept = mean_angular_spectrum(s.as_ref(), n, m, seed, lmax, AngularEstimator::Auto).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&streamed.power), bits(&sum));
    assert_eq!(bits(&kept.power), bits(&sum));
    assert!(streamed.each.is_empty());
    assert_eq!(kept.each.len(), m);
}

#[test]
fn the_direct_kernel_is_the_same_for_any_wave_of_groups() {
    // N = 3000 points are 3 groups of 1024 for the direct SH kernel (N > L+3
    // picks it); 1 thread sums them one wave at a time, 3 threads in one
    // wave: the same additions in the same order, so the same bits. Oracle
    // for the values: the addition theorem, to rounding.
    let s = white();
    let pts = s.realization(3000, 1, 0).unwrap();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| angular_spectrum(&pts, 16, AngularEstimator::Direct))
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(one, three);
    let addition = angular_spectrum(&pts, 16, AngularEstimator::Addition);
    for (l, (a, b)) in one.iter().zip(&addition).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(1.0),
            "l = {l}: {a} vs {b}"
        );
    }
}

#[test]
fn the_wave_merged_moments_are_the_block_merge_bit_for_bit() {
    // 70 000 trials: 1094 blocks of 64, more than one wave of 1024 blocks.
    // Oracle: the blocks' moments pushed and merged in block order in a
    // plain loop. Trial values: a fixed irrational sequence.
    let trials = 70_000;
    let value = |t: u64| ((t as f64 + 0.5) * 0.618_033_988_749_895).fract();
    let m = measure_with(1, trials, 0.25, 1.0, |t| Ok(value(t))).unwrap();
    let mut total = Moments::default();
    for b in 0..trials.div_ceil(64) {
        let mut block = Moments::default();
        for t in b * 64..((b + 1) * 64).min(trials) {
            block.push(value(t as u64) - 0.25);
        }
        total.merge(&block);
    }
    assert_eq!(m.bias.to_bits(), total.mean.to_bits());
    assert_eq!(m.variance.to_bits(), total.variance().to_bits());
    assert_eq!(m.variance_se.to_bits(), total.variance_se().to_bits());
}
