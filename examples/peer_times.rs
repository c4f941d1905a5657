//! The mcvar side of benches/peers/run.sh: times one spectrum of the first
//! realization in an NPY point file (`mcvar sample --format npy`, shape
//! (R, N, d)), in-process, and writes the spectra for the peers' accuracy.
//!
//! - `sphere POINTS.npy L OUTDIR`: the direct SH sum (exact to rounding) and the
//!   fast estimator (ε = 1e-12, 1e-10, 3e-10, 1e-9, 3e-9, 1e-8), writing OUTDIR/direct.npy
//!   (with its time in OUTDIR/direct.secs: a later call on the same OUTDIR
//!   reads both back instead of summing again) and OUTDIR/fast.npy
//!   (P_S(l), l = 0..L);
//! - `torus POINTS.npy K OUTDIR`: the exact periodogram kernel and the NUFFT
//!   (ε = 1e-9, plan reused), writing OUTDIR/exact.npy and OUTDIR/nufft.npy
//!   ((2K+1)² grids).
//!
//! - `sphere-mean POINTS.npy L OUTDIR`: the mean fast spectrum of every
//!   realization in the file on 1 and 2 threads (seconds per spectrum).
//!
//! Prints `name seconds max-relative-error` lines (the error against the exact
//! estimator, max over l or ω of |P̃ − P|/P); times are the best of 3 after a
//! warm-up. Run with `RAYON_NUM_THREADS=1` for one thread.

use mcvar::domain::PointSet;
use mcvar::spectrum::angular::AngularEstimator;
use mcvar::spectrum::angular::direct;
use mcvar::spectrum::angular_fast::fast;
use mcvar::spectrum::angular_mean::mean_angular_spectrum_of_est;
use mcvar::spectrum::nufft::Nufft;
use mcvar::spectrum::periodogram::Periodogram;
use std::time::Instant;

fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut out = f();
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        out = f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, out)
}

fn max_rel(a: &[f64], exact: &[f64]) -> f64 {
    a.iter()
        .zip(exact)
        .map(|(x, e)| (x - e).abs() / e.abs().max(1e-300))
        .fold(0.0, f64::max)
}

fn write(path: &std::path::Path, v: &[f64]) {
    let bytes = mcvar::io::npy::to_bytes(&[v.len() as u64], v).expect("npy");
    std::fs::write(path, bytes).expect("write");
}

/// An NPY file's shape and values.
fn read(path: &std::path::Path) -> (Vec<u64>, Vec<f64>) {
    let file = std::fs::File::open(path).expect("open");
    let npy = npyz::NpyFile::new(std::io::BufReader::new(file)).expect("npy header");
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec().expect("npy data"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        eprintln!("usage: peer_times sphere|torus POINTS.npy L|K OUTDIR");
        std::process::exit(2);
    }
    let (shape, values) = read(std::path::Path::new(&args[2]));
    let (n, d) = (shape[1] as usize, shape[2] as usize);
    let pts = PointSet {
        dim: d,
        coords: values[..n * d].to_vec(),
    };
    let size: usize = args[3].parse().expect("L or K");
    let out = std::path::Path::new(&args[4]);
    std::fs::create_dir_all(out).expect("outdir");
    match args[1].as_str() {
        "sphere" => {
            // The direct sum is slow at large N: once, timed, and read back
            // (with its time) by later rounds on the same OUTDIR.
            let (dpath, tpath) = (out.join("direct.npy"), out.join("direct.secs"));
            let (exact, td) = match std::fs::read_to_string(&tpath) {
                Ok(secs) => (read(&dpath).1, secs.trim().parse().expect("direct.secs")),
                Err(_) => {
                    let t = Instant::now();
                    let exact = direct(&pts, size);
                    let td: f64 = t.elapsed().as_secs_f64();
                    write(&dpath, &exact);
                    std::fs::write(&tpath, format!("{td:.6}\n")).expect("write");
                    (exact, td)
                }
            };
            println!("mcvar-direct {td:.6} 0");
            for tol in [1e-12, 1e-10, 3e-10, 1e-9, 3e-9, 1e-8] {
                let (tf, f) = best_of(3, || fast(&pts, size, tol).unwrap());
                if tol == 1e-12 {
                    write(&out.join("fast.npy"), &f.power);
                }
                let bound = f
                    .bound
                    .iter()
                    .zip(&exact)
                    .map(|(b, e)| b / e)
                    .fold(0.0, f64::max);
                println!(
                    "mcvar-fast-{tol:e} {tf:.6} {:.3e} bound-rel {bound:.1e}",
                    max_rel(&f.power, &exact)
                );
            }
        }
        "torus" => {
            let k = size as u64;
            let mut exact_plan = Periodogram::new(2, k);
            let (te, exact) = best_of(1, || exact_plan.compute(&pts));
            write(&out.join("exact.npy"), &exact.power);
            println!("mcvar-exact {te:.6} 0");
            let mut plan = Nufft::new(2, k, 1e-9).unwrap();
            let (tn, g) = best_of(3, || plan.compute(&pts));
            write(&out.join("nufft.npy"), &g.power);
            println!(
                "mcvar-nufft-1e-9 {tn:.6} {:.3e}",
                max_rel(&g.power, &exact.power)
            );
        }
        // Threads: the mean fast spectrum (ε = 1e-10) of every realization
        // in the file, on 1 and on 2 threads (realizations run in parallel;
        // one spectrum runs on one thread); seconds per spectrum.
        "sphere-mean" => {
            let r = shape[0] as usize;
            let sets: Vec<PointSet> = (0..r)
                .map(|i| PointSet {
                    dim: d,
                    coords: values[i * n * d..(i + 1) * n * d].to_vec(),
                })
                .collect();
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .expect("pool");
                let (t, _) = best_of(2, || {
                    pool.install(|| {
                        mean_angular_spectrum_of_est(
                            &sets,
                            size,
                            false,
                            AngularEstimator::Fast { tolerance: 1e-10 },
                        )
                        .unwrap()
                    })
                });
                println!(
                    "mcvar-fast-1e-10-mean-of-{r}-{threads}-threads {:.6}",
                    t / r as f64
                );
            }
        }
        // Profiling aid: the fast estimator alone, 20 times.
        "sphere-fast" => {
            let (tf, _) = best_of(20, || fast(&pts, size, 1e-12).unwrap());
            println!("mcvar-fast-1e-12 {tf:.6}");
        }
        other => {
            eprintln!("unknown mode {other}");
            std::process::exit(2);
        }
    }
}
