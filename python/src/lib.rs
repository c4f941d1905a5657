//! `mcvar` for Python (issue 18): the crate's samplers, spectra, variance
//! studies and E–10 / S–24 predictions with numpy arrays in and out.
//!
//! Every function runs the same library code as the `mcvar` binary with the
//! same checks in the same order, so that arrays are bitwise the CLI's for
//! the same seeds and errors carry the CLI's one-line message
//! ([`mcvar::Error::message`]): parameter and input errors raise
//! `ValueError`, output errors and anything unexpected `RuntimeError`.
//!
//! Long calls run on a worker thread while the calling thread waits with the
//! GIL released, waking every 50 ms to run Python's signal handlers
//! (`check_signals`): other Python threads run meanwhile, and Ctrl-C raises
//! `KeyboardInterrupt` at once. The library has no cancellation hook, so the
//! abandoned computation finishes on its worker (bounded by the budget
//! checks it passed) and its result is dropped.

use mcvar::domain::{Domain, PointSet, SphereDomain};
use mcvar::experiment::study::{build_sampler, run_sphere_study_with, run_study_with};
use mcvar::experiment::{HeldTrials, PredictMode, Progress, Recipe, Study};
use mcvar::integrand::sphere::sphere_integrand;
use mcvar::integrand::torus_integrand;
use mcvar::io::point_files::Geometry;
use mcvar::rng::stream;
use mcvar::sampler::external::array::array_sampler;
use mcvar::sampler::sphere::{SphereSampler, homogenized, sphere_sampler};
use mcvar::sampler::{Shifted, TorusSampler};
use mcvar::spectrum::angular::AngularEstimator;
use mcvar::spectrum::angular_mean::{
    AngularSpectrum, check_angular_budget, check_lmax, mean_angular_power, mean_angular_spectrum_of,
};
use mcvar::spectrum::angular_model::MeasuredAngular;
use mcvar::spectrum::estimator::{Estimator, choose};
use mcvar::spectrum::mean::{
    check_grid, check_mean_budget, mean_periodogram_est, mean_periodogram_of_est,
};
use mcvar::spectrum::radial::{RadialBin, radial_mean};
use mcvar::spectrum::{MeasuredSpectrum, SpectrumGrid};
use mcvar::variance::PredictionOptions;
use mcvar::{Error, Param};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::time::Duration;

/// The Python exception for a library error: `ValueError` for what the CLI
/// exits 2 with (bad parameters, unreadable input), `RuntimeError` otherwise;
/// the text is the CLI's line after `mcvar: error: `.
fn to_py(e: Error) -> PyErr {
    match e {
        Error::Output { .. } => PyRuntimeError::new_err(e.message()),
        _ => PyValueError::new_err(e.message()),
    }
}

/// A parameter of the Python API that the library has no [`Param`] for.
fn own(name: &str) -> Param {
    Param::Other(name.to_string())
}

/// Runs `work` on a worker thread, waiting with the GIL released and
/// running Python's signal handlers every 50 ms (see the crate doc).
fn run<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> mcvar::Result<T> + Send + 'static,
) -> PyResult<T> {
    use std::sync::mpsc::{RecvTimeoutError, channel};
    let (tx, rx) = channel();
    std::thread::Builder::new()
        .name("mcvar-py".into())
        .spawn(move || {
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
            let _ = tx.send(out);
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    let mut rx = rx;
    loop {
        // The receiver is Send, not Sync: moved into the detached closure and back.
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(50)), rx));
        rx = back;
        match got {
            Ok(Ok(result)) => return result.map_err(to_py),
            Ok(Err(panic)) => {
                let what = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                return Err(PyRuntimeError::new_err(format!(
                    "mcvar failed unexpectedly: {what}"
                )));
            }
            Err(RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err("mcvar's worker thread ended"));
            }
        }
    }
}

/// A count given as a Python int: negative ones are refused with the CLI's
/// line for the flag (`invalid --n = -5: a whole number from 1 to 67108864`),
/// not with pyo3's OverflowError.
fn count(param: Param, v: i64) -> PyResult<usize> {
    usize::try_from(v).map_err(|_| {
        let allowed = match param {
            Param::N => format!("a whole number from 1 to {}", mcvar::sampler::MAX_N),
            _ => format!("a whole number from 0 to {}", usize::MAX),
        };
        to_py(Error::param(param, v, allowed))
    })
}

fn count_opt(param: Param, v: Option<i64>) -> PyResult<Option<usize>> {
    v.map(|v| count(param, v)).transpose()
}

/// `torus`, `sphere` or `hemisphere`, as `--domain` takes them.
fn domain_of(text: &str) -> PyResult<Domain> {
    match text {
        "torus" => Ok(Domain::Torus),
        "sphere" => Ok(Domain::Sphere),
        "hemisphere" => Ok(Domain::Hemisphere),
        other => Err(to_py(Error::param(
            Param::Domain,
            mcvar::error::excerpt(other),
            "one of torus, sphere, hemisphere",
        ))),
    }
}

/// A user's point array: float64 (converted by numpy.asarray), C order,
/// shape (R, N, d) or (N, d) for one realization.
struct Points {
    coords: Vec<f64>,
    shape: [usize; 3],
}

fn points_of(obj: &Bound<'_, PyAny>) -> PyResult<Points> {
    let np = obj.py().import("numpy")?;
    let float64 = np.getattr("float64")?;
    let arr = np
        .getattr("ascontiguousarray")?
        .call1((obj, float64))
        .map_err(|e| {
            PyValueError::new_err(format!(
                "invalid points: an array of numbers of shape (R, N, d) or (N, d) ({e})"
            ))
        })?;
    let arr: PyReadonlyArrayDyn<'_, f64> = arr.extract()?;
    let shape = match *arr.shape() {
        [r, n, d] => [r, n, d],
        [n, d] => [1, n, d],
        ref other => {
            return Err(to_py(Error::param(
                own("points"),
                format!("an array of shape {other:?}"),
                "an array of shape (R, N, d) or (N, d)",
            )));
        }
    };
    if shape.contains(&0) {
        return Err(to_py(Error::param(
            own("points"),
            format!("an array of shape {:?}", arr.shape()),
            "at least one realization of at least one point of d >= 1 coordinates",
        )));
    }
    let coords = arr.as_slice().map(<[f64]>::to_vec).unwrap_or_else(|_| {
        // ascontiguousarray made it contiguous; this path is not taken.
        arr.as_array().iter().copied().collect()
    });
    Ok(Points { coords, shape })
}

/// The sets of a points array, each coordinate checked finite and, on the
/// torus, taken modulo 1, as `mcvar spectrum --input` reads a file.
fn sets_of(p: &Points, torus: bool) -> mcvar::Result<Vec<PointSet>> {
    let [r, n, d] = p.shape;
    let mut sets = Vec::with_capacity(r);
    for (i, chunk) in p.coords.chunks_exact(n * d).enumerate() {
        if let Some((j, x)) = chunk.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(Error::Input {
                path: "array".into(),
                message: format!(
                    "realization {}, point {}: coordinate {x} is not finite",
                    i + 1,
                    j / d + 1
                ),
            });
        }
        let coords = if torus {
            chunk
                .iter()
                .map(|&x| mcvar::domain::torus::wrap(x))
                .collect()
        } else {
            chunk.to_vec()
        };
        sets.push(PointSet { dim: d, coords });
    }
    Ok(sets)
}

/// `points` when the object is an array, None for a spec (a str).
fn spec_or_points(obj: &Bound<'_, PyAny>) -> PyResult<Result<String, Points>> {
    match obj.extract::<String>() {
        Ok(s) => Ok(Ok(s)),
        Err(_) => Ok(Err(points_of(obj)?)),
    }
}

fn registry_entries<'py, B>(
    py: Python<'py>,
    list: &[mcvar::sampler::descriptor::Descriptor<B>],
) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for s in list {
        let d = PyDict::new(py);
        d.set_item("name", s.name)?;
        d.set_item("summary", s.summary)?;
        d.set_item("valid_n", s.valid_n)?;
        let keys = PyList::empty(py);
        for k in s.keys {
            let kd = PyDict::new(py);
            kd.set_item("name", k.name)?;
            kd.set_item("default", k.default)?;
            kd.set_item("allowed", k.allowed)?;
            keys.append(kd)?;
        }
        d.set_item("keys", keys)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The samplers of a domain: a list of dicts with name, summary, valid_n
/// and keys (each a dict of name, default, allowed), as `mcvar list --format json`.
#[pyfunction]
#[pyo3(signature = (domain = "torus"))]
fn samplers<'py>(py: Python<'py>, domain: &str) -> PyResult<Bound<'py, PyList>> {
    match domain_of(domain)? {
        Domain::Torus => registry_entries(py, mcvar::sampler::torus::REGISTRY),
        _ => registry_entries(py, mcvar::sampler::sphere::REGISTRY),
    }
}

/// The integrands of a domain: a list of dicts with name, summary and keys
/// (their text), as `mcvar list --format json`.
#[pyfunction]
#[pyo3(signature = (domain = "torus"))]
fn integrands<'py>(py: Python<'py>, domain: &str) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    let add = |name: &str, summary: &str, keys: String| -> PyResult<()> {
        let d = PyDict::new(py);
        d.set_item("name", name)?;
        d.set_item("summary", summary)?;
        d.set_item("keys", keys)?;
        out.append(d)
    };
    match domain_of(domain)? {
        Domain::Torus => {
            for f in mcvar::integrand::TORUS_INTEGRANDS {
                add(f.name, f.summary, f.keys_text())?;
            }
        }
        _ => {
            for f in mcvar::integrand::sphere::SPHERE_INTEGRANDS {
                add(f.name, f.summary, f.keys_text())?;
            }
        }
    }
    Ok(out)
}

/// What `sample` needs of a sampler on either domain.
enum AnySampler {
    Torus(Box<dyn TorusSampler>),
    Sphere(Box<dyn SphereSampler>),
}

impl AnySampler {
    fn check_n(&self, n: usize) -> mcvar::Result<()> {
        match self {
            AnySampler::Torus(s) => s.check_n(n),
            AnySampler::Sphere(s) => s.check_n(n),
        }
    }
    fn tag(&self) -> String {
        match self {
            AnySampler::Torus(s) => s.stream_tag(),
            AnySampler::Sphere(s) => s.stream_tag(),
        }
    }
    fn sample(&self, n: usize, seed: u64, tag: &str, r: usize) -> mcvar::Result<PointSet> {
        let mut rng = stream(seed, tag, n as u64, r as u64);
        match self {
            AnySampler::Torus(s) => s.sample(n, &mut rng),
            AnySampler::Sphere(s) => s.sample(n, &mut rng),
        }
    }
}

/// Draws `realizations` point sets of `n` points: a float64 array (R, N, d),
/// realization r from the stream (seed, sampler, N, r), bitwise `mcvar
/// sample --format npy` with the same arguments (`shift` is `--shift` on the
/// torus, `rotate` `--rotate` on the sphere and hemisphere).
#[pyfunction]
#[pyo3(signature = (spec, n, realizations = 1, seed = 2015, domain = "torus", shift = false, dim = 2, rotate = false))]
#[allow(clippy::too_many_arguments)]
fn sample<'py>(
    py: Python<'py>,
    spec: String,
    n: i64,
    realizations: i64,
    seed: u64,
    domain: &str,
    shift: bool,
    dim: usize,
    rotate: bool,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let n = count(Param::N, n)?;
    let realizations = count(Param::Realizations, realizations)?;
    let domain = domain_of(domain)?;
    let (coords, d) = run(py, move || {
        // The checks of `mcvar sample`, in its order (src/cli/sample.rs).
        if domain == Domain::Torus && rotate {
            return Err(Error::param(
                own("rotate"),
                "set",
                "rotate is for domain sphere|hemisphere; use shift on the torus",
            ));
        }
        if domain != Domain::Torus && shift {
            return Err(Error::param(
                own("shift"),
                "set",
                "shift is for domain torus; use rotate on the sphere",
            ));
        }
        let sampler = match domain.spherical() {
            None => AnySampler::Torus(build_sampler(&spec, dim, shift)?),
            Some(d) => AnySampler::Sphere(sphere_sampler(
                &spec,
                rotate,
                d == SphereDomain::Hemisphere,
            )?),
        };
        sampler.check_n(n)?;
        if realizations == 0 || realizations.saturating_mul(n) > mcvar::sampler::MAX_N {
            return Err(Error::param(
                Param::Realizations,
                realizations,
                format!("from 1 to {} / N in all", mcvar::sampler::MAX_N),
            ));
        }
        let d = if domain == Domain::Torus { dim } else { 3 };
        let coords = n as f64 * d as f64;
        // The whole array is returned: R·N·d doubles, and one realization's copy.
        mcvar::budget::check_memory(
            Param::Realizations,
            realizations,
            8.0 * (realizations as f64 + 2.0) * coords,
            &format!("{realizations} realizations of N points in d = {d}"),
        )?;
        mcvar::budget::check_work(
            Param::Realizations,
            realizations,
            realizations as f64 * coords,
            "the realizations' coordinates",
        )?;
        let tag = sampler.tag();
        let mut out = Vec::with_capacity(realizations * n * d);
        for r in 0..realizations {
            let set = sampler.sample(n, seed, &tag, r)?;
            out.extend_from_slice(&set.coords);
        }
        Ok((out, d))
    })?;
    PyArray1::from_vec(py, coords).reshape(vec![realizations, n, d])
}

/// The radial mean as a dict of numpy arrays: frequency, power, count.
fn radial_dict<'py>(py: Python<'py>, bins: &[RadialBin]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "frequency",
        PyArray1::from_vec(py, bins.iter().map(|b| b.frequency).collect()),
    )?;
    d.set_item(
        "power",
        PyArray1::from_vec(py, bins.iter().map(|b| b.power).collect()),
    )?;
    d.set_item(
        "count",
        PyArray1::from_vec(py, bins.iter().map(|b| b.count as u64).collect()),
    )?;
    Ok(d)
}

/// The estimator of `estimator` and `tolerance`, checked as `mcvar spectrum` does.
fn estimator_of(estimator: &str, tolerance: f64) -> mcvar::Result<Estimator> {
    let est = match estimator.trim() {
        "auto" => Estimator::Auto { tolerance },
        "nufft" => Estimator::Nufft { tolerance },
        "exact" => Estimator::Exact,
        other => {
            return Err(Error::param(
                own("estimator"),
                mcvar::error::excerpt(other),
                "exact, nufft or auto",
            ));
        }
    };
    Estimator::Auto { tolerance }.check().map_err(|_| {
        Error::param(
            Param::Tolerance,
            mcvar::params::num(tolerance),
            "a number from 1e-12 to 1e-3",
        )
    })?;
    Ok(est)
}

/// `spectrum`'s result: the grid (or angular spectrum) and the radial mean.
type SpectrumPair<'py> = (Bound<'py, PyArrayDyn<f64>>, Option<Bound<'py, PyDict>>);

enum SpectrumOut {
    Torus(SpectrumGrid),
    Sphere(AngularSpectrum),
}

/// The mean periodogram of a sampler spec (drawing `realizations` sets of
/// `n` points from `seed`) or of a point array (R, N, d), on the grid
/// ‖ω‖∞ ≤ max_freq, and its radial mean: `(power, radial)`, power of shape
/// (2K+1,)*d with DC at [K, …, K], radial a dict of arrays frequency, power,
/// count. On the sphere and hemisphere (`lmax=`) the mean angular spectrum
/// P̆_S(l), l = 0..L, and None. Bitwise `mcvar spectrum --format npy`.
#[pyfunction]
#[pyo3(signature = (points_or_spec, n = None, realizations = None, max_freq = None, estimator = "auto", tolerance = 1e-9, seed = None, lmax = None, domain = "torus", dim = 2))]
#[allow(clippy::too_many_arguments)]
fn spectrum<'py>(
    py: Python<'py>,
    points_or_spec: &Bound<'py, PyAny>,
    n: Option<i64>,
    realizations: Option<i64>,
    max_freq: Option<u64>,
    estimator: &str,
    tolerance: f64,
    seed: Option<u64>,
    lmax: Option<usize>,
    domain: &str,
    dim: usize,
) -> PyResult<SpectrumPair<'py>> {
    let n = count_opt(Param::N, n)?;
    let realizations = count_opt(Param::Realizations, realizations)?;
    let domain = domain_of(domain)?;
    let source = spec_or_points(points_or_spec)?;
    let estimator = estimator.to_string();
    let out = run(py, move || {
        if let Err(p) = &source {
            if n.is_some() || realizations.is_some() || seed.is_some() {
                return Err(Error::param(
                    own("n/realizations/seed"),
                    "set",
                    "these are for a sampler spec; a point array sets N and the realizations",
                ));
            }
            if domain == Domain::Torus && p.shape[2] != dim && dim != 2 {
                return Err(Error::param(
                    Param::Dim,
                    dim,
                    "dim is for a sampler spec; a point array sets d",
                ));
            }
        }
        let m = realizations.unwrap_or(1);
        let seed = seed.unwrap_or(2015);
        if let Some(d) = domain.spherical() {
            return sphere_spectrum(source, n, m, seed, lmax, max_freq, d).map(SpectrumOut::Sphere);
        }
        // The checks of `mcvar spectrum` on the torus, in its order.
        let estimator = estimator_of(&estimator, tolerance)?;
        if lmax.is_some() {
            return Err(Error::param(
                Param::Lmax,
                "set",
                "--lmax is for --domain sphere|hemisphere; use --max-freq on the torus",
            ));
        }
        let k = max_freq.ok_or_else(|| {
            Error::param(Param::MaxFreq, "(missing)", "the torus needs --max-freq K")
        })?;
        let resolve = |est, d, n| match est {
            Estimator::Auto { tolerance } => choose(d, n, k, tolerance),
            other => Ok(other),
        };
        let check_out = |d: usize| {
            let cells = (2.0 * k as f64 + 1.0).powi(d as i32);
            mcvar::budget::check_memory(
                Param::MaxFreq,
                k,
                cells * 16.0 + 128.0 * (k as f64 + 1.0),
                &format!("the (2K+1)^{d} = {cells:.0} grid and its array"),
            )
        };
        let grid = match source {
            Ok(spec) => {
                let sampler = build_sampler(&spec, dim, false)?;
                let n =
                    n.ok_or_else(|| Error::param(Param::N, "(missing)", "--sampler needs --n"))?;
                sampler.check_n(n)?;
                check_grid(dim, k)?;
                check_out(dim)?;
                let est = resolve(estimator, dim, n)?;
                check_mean_budget(None, dim, n, m, k, Param::Realizations)?;
                mean_periodogram_est(sampler.as_ref(), n, m, seed, k, est)?
            }
            Err(points) => {
                let sets = sets_of(&points, true)?;
                let [_, n, d] = points.shape;
                check_grid(d, k)?;
                check_out(d)?;
                let est = resolve(estimator, d, n)?;
                mean_periodogram_of_est(&sets, k, est)?
            }
        };
        Ok(SpectrumOut::Torus(grid))
    })?;
    match out {
        SpectrumOut::Torus(grid) => {
            let radial = radial_mean(&grid);
            let shape = vec![grid.side(); grid.dim];
            let power = PyArray1::from_vec(py, grid.power).reshape(shape)?;
            Ok((power, Some(radial_dict(py, &radial)?)))
        }
        SpectrumOut::Sphere(s) => {
            let len = s.power.len();
            let power = PyArray1::from_vec(py, s.power).reshape(vec![len])?;
            Ok((power, None))
        }
    }
}

/// `spectrum` on S² or H², as `mcvar spectrum --domain sphere|hemisphere`.
fn sphere_spectrum(
    source: Result<String, Points>,
    n: Option<usize>,
    m: usize,
    seed: u64,
    lmax: Option<usize>,
    max_freq: Option<u64>,
    domain: SphereDomain,
) -> mcvar::Result<AngularSpectrum> {
    if max_freq.is_some() {
        return Err(Error::param(
            Param::MaxFreq,
            "set",
            "--max-freq is for the torus; use --lmax L on the sphere",
        ));
    }
    let lmax =
        lmax.ok_or_else(|| Error::param(Param::Lmax, "(missing)", "the sphere needs --lmax L"))?;
    check_lmax(lmax)?;
    let hemi = domain == SphereDomain::Hemisphere;
    match source {
        Ok(spec) => {
            let sampler = sphere_sampler(&spec, false, hemi)?;
            let n = n.ok_or_else(|| Error::param(Param::N, "(missing)", "--sampler needs --n"))?;
            sampler.check_n(n)?;
            check_angular_budget(
                n,
                m,
                lmax,
                AngularEstimator::Auto,
                false,
                Param::Realizations,
            )?;
            mean_angular_power(sampler.as_ref(), n, m, seed, lmax, AngularEstimator::Auto)
        }
        Err(points) => {
            if points.shape[2] != 3 {
                return Err(Error::param(
                    Param::Dim,
                    points.shape[2],
                    "unit vectors x y z (d = 3) on the sphere",
                ));
            }
            let sets = sets_of(&points, false)?;
            mcvar::io::points::check_unit_vectors(&sets, "array", hemi)?;
            mean_angular_spectrum_of(&sets, lmax, hemi)
        }
    }
}

/// `auto`, `closed-form`, `measured`, `walsh` or `none`, as `--predict`.
fn predict_mode(text: &str) -> mcvar::Result<PredictMode> {
    Ok(match text {
        "auto" => PredictMode::Auto,
        "closed-form" => PredictMode::ClosedForm,
        "measured" => PredictMode::Measured,
        "walsh" => PredictMode::Walsh,
        "none" => PredictMode::None,
        other => {
            return Err(Error::param(
                Param::Predict,
                mcvar::error::excerpt(other),
                "one of auto, closed-form, measured, walsh, none",
            ));
        }
    })
}

/// A convergence study's result (`mcvar variance`): one entry per N in each
/// numpy column, the fitted slope, and the CLI's JSON.
#[pyclass(frozen, module = "mcvar")]
struct Variance {
    study: Study,
}

fn column<'py>(
    py: Python<'py>,
    s: &Study,
    f: impl Fn(&mcvar::experiment::Row) -> f64,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, s.rows.iter().map(f).collect())
}

#[pymethods]
impl Variance {
    /// N of each row (int64).
    #[getter]
    fn n<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.study
                .rows
                .iter()
                .map(|r| r.measured.n as i64)
                .collect(),
        )
    }
    /// The trials of each row (int64).
    #[getter]
    fn trials<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.study
                .rows
                .iter()
                .map(|r| r.measured.trials as i64)
                .collect(),
        )
    }
    /// The mean of the trials' estimates.
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.study, |r| r.measured.mean)
    }
    /// The sample variance of the trials' estimates (n − 1 in the denominator).
    #[getter]
    fn variance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.study, |r| r.measured.variance)
    }
    /// The standard error of `variance`.
    #[getter]
    fn variance_se<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.study, |r| r.measured.variance_se)
    }
    /// The predicted variance (E–10 / S–24), NaN where none.
    #[getter]
    fn predicted<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.study, |r| {
            r.predicted_variance.unwrap_or(f64::NAN)
        })
    }
    /// predicted / variance, NaN where none.
    #[getter]
    fn ratio<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.study, |r| r.ratio.unwrap_or(f64::NAN))
    }
    /// (variance − predicted) / se, NaN where none.
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        column(py, &self.study, |r| r.z.unwrap_or(f64::NAN))
    }
    /// The table's flag column: "rare", "fp-limit" or "" per row.
    #[getter]
    fn flags(&self) -> Vec<&'static str> {
        self.study
            .rows
            .iter()
            .map(|r| {
                if !r.measurement_trusted() {
                    "rare"
                } else if r.measured.resolution_limited {
                    "fp-limit"
                } else {
                    ""
                }
            })
            .collect()
    }
    /// The fitted slope of log variance against log N, None when unfitted.
    #[getter]
    fn slope(&self) -> Option<f64> {
        self.study.slope.map(|s| s.value)
    }
    /// The slope's standard error from the fit's residuals (None under 3 rows).
    #[getter]
    fn slope_se(&self) -> Option<f64> {
        self.study.slope.and_then(|s| s.se)
    }
    /// The slope's standard error propagated from the variances' own.
    #[getter]
    fn slope_se_measurement(&self) -> Option<f64> {
        self.study.slope.map(|s| s.se_measurement)
    }
    /// The sampler's canonical spec with its wrappers (+shift, +rotate, +fold).
    #[getter]
    fn sampler(&self) -> String {
        self.study.sampler.clone()
    }
    /// The integrand's canonical spec.
    #[getter]
    fn integrand(&self) -> String {
        self.study.integrand.clone()
    }
    /// ∫F.
    #[getter]
    fn exact_integral(&self) -> f64 {
        self.study.exact_integral
    }
    /// Whether the sampler as run is homogeneous (E–10 holds only then).
    #[getter]
    fn homogeneous(&self) -> bool {
        self.study.homogeneous
    }
    /// The study as `mcvar variance --format json` writes it, byte for byte.
    fn to_json(&self) -> String {
        self.study.to_json()
    }
    fn __repr__(&self) -> String {
        format!(
            "Variance({} on {}, {} rows, slope {})",
            self.study.sampler,
            self.study.integrand,
            self.study.rows.len(),
            self.study
                .slope
                .map_or("None".to_string(), |s| format!("{:.3}", s.value))
        )
    }
}

/// Measured variance beside the predicted one at each N, and the slope, as
/// `mcvar variance` (one of `sampler`, a spec, or `points`, an array (R, N,
/// d) whose realizations are the trials, as a `file:` sampler's).
#[pyfunction]
#[pyo3(signature = (sampler = None, integrand = None, n = None, trials = None, seed = 2015, shift = true, predict = "auto", *, points = None, domain = "torus", dim = None, rotate = true, lmax = None, spectrum_realizations = 100, max_freq = 64, target_fraction = 1e-3))]
#[allow(clippy::too_many_arguments)]
fn variance(
    py: Python<'_>,
    sampler: Option<String>,
    integrand: Option<String>,
    n: Option<Vec<i64>>,
    trials: Option<i64>,
    seed: u64,
    shift: bool,
    predict: &str,
    points: Option<&Bound<'_, PyAny>>,
    domain: &str,
    dim: Option<usize>,
    rotate: bool,
    lmax: Option<usize>,
    spectrum_realizations: usize,
    max_freq: u64,
    target_fraction: f64,
) -> PyResult<Variance> {
    let trials = count_opt(Param::Trials, trials)?;
    let domain = domain_of(domain)?;
    let points = match (&sampler, points) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(to_py(Error::param(
                own("sampler/points"),
                if sampler.is_some() { "both" } else { "neither" },
                "give sampler=SPEC or points=ARRAY",
            )));
        }
        (None, Some(p)) => Some(points_of(p)?),
        (Some(_), None) => None,
    };
    let integrand = integrand.ok_or_else(|| {
        to_py(Error::param(
            Param::Integrand,
            "(missing)",
            "an integrand spec, NAME[:key=value,...]",
        ))
    })?;
    let predict = predict.to_string();
    let study = run(py, move || {
        // The checks of `mcvar variance`, in its order (src/cli/variance.rs).
        if domain == Domain::Torus && lmax.is_some() {
            return Err(Error::param(
                own("lmax"),
                "set",
                "lmax is for domain sphere|hemisphere",
            ));
        }
        if domain != Domain::Torus && dim.is_some() {
            return Err(Error::param(
                own("dim"),
                "set",
                "dim is for domain torus (the sphere and hemisphere are 2-D)",
            ));
        }
        if let Some(l) = lmax {
            check_lmax(l)?;
        }
        if !(target_fraction > 0.0 && target_fraction < 1.0) {
            return Err(Error::param(
                own("target_fraction"),
                mcvar::params::num(target_fraction),
                "a fraction in (0, 1)",
            ));
        }
        let n_list = match &n {
            None => Vec::new(),
            Some(list) => {
                let text = || {
                    list.iter()
                        .map(i64::to_string)
                        .collect::<Vec<_>>()
                        .join(",")
                };
                list.iter()
                    .map(|&x| {
                        usize::try_from(x).map_err(|_| {
                            Error::param(
                                Param::N,
                                mcvar::error::excerpt(&text()),
                                "a comma-separated list of positive integers",
                            )
                        })
                    })
                    .collect::<mcvar::Result<Vec<usize>>>()?
            }
        };
        let recipe = Recipe {
            seed,
            n: n_list,
            trials: trials.unwrap_or(1000),
            held: if trials.is_some() {
                HeldTrials::Exact
            } else {
                HeldTrials::All
            },
            shift,
            dim: dim.or(points.as_ref().map(|p| p.shape[2])).unwrap_or(2),
            predict: predict_mode(&predict)?,
            prediction: PredictionOptions {
                target_fraction,
                ..PredictionOptions::default()
            },
            spectrum_realizations,
            spectrum_max_freq: max_freq,
            rotate,
            spectrum_lmax: lmax,
            ..Recipe::default()
        };
        let progress = Progress::new(false);
        match (domain.spherical(), points) {
            (None, None) => {
                let spec = sampler.unwrap_or_default();
                mcvar::experiment::run_study(&spec, &integrand, &recipe, &progress)
            }
            (None, Some(p)) => {
                let f = torus_integrand(&integrand, recipe.dim)?;
                let base: Box<dyn TorusSampler> = Box::new(array_sampler(
                    p.coords,
                    p.shape,
                    Geometry::Torus(recipe.dim),
                )?);
                let s: Box<dyn TorusSampler> = if shift {
                    Box::new(Shifted { inner: base })
                } else {
                    base
                };
                run_study_with(s.as_ref(), f.as_ref(), &recipe, &progress)
            }
            (Some(d), None) => {
                let spec = sampler.unwrap_or_default();
                mcvar::experiment::study::run_sphere_study(&spec, &integrand, d, &recipe, &progress)
            }
            (Some(d), Some(p)) => {
                let hemi = d == SphereDomain::Hemisphere;
                let f = sphere_integrand(&integrand, d)?;
                let base: Box<dyn SphereSampler> = Box::new(array_sampler(
                    p.coords,
                    p.shape,
                    Geometry::Sphere { hemisphere: hemi },
                )?);
                let s = homogenized(base, rotate, hemi);
                run_sphere_study_with(s.as_ref(), f.as_ref(), &recipe, &progress)
            }
        }
    })?;
    Ok(Variance { study })
}

/// E–10's predicted Var(I_N) of `integrand` at N = `n` from a mean spectrum
/// the user measured: on the torus an array of shape (2K+1,)*d (DC at [K, …,
/// K], as `spectrum` returns), read as [`MeasuredSpectrum`] does (flat at
/// its outer half's plateau beyond K, and bounded there); on the sphere and
/// hemisphere S–24 from P̆_S(l), l = 0..L. Returns the prediction as a dict
/// (variance, max_freq, truncation_bound, bound_rigorous, target_met, model).
#[pyfunction]
#[pyo3(signature = (spectrum, integrand, n, *, domain = "torus", realizations = 1, target_fraction = 1e-3))]
fn predict<'py>(
    py: Python<'py>,
    spectrum: &Bound<'py, PyAny>,
    integrand: String,
    n: usize,
    domain: &str,
    realizations: usize,
    target_fraction: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let domain = domain_of(domain)?;
    let np = py.import("numpy")?;
    let arr = np
        .getattr("ascontiguousarray")?
        .call1((spectrum, np.getattr("float64")?))?;
    let arr: PyReadonlyArrayDyn<'_, f64> = arr.extract()?;
    let shape = arr.shape().to_vec();
    let power: Vec<f64> = arr.as_array().iter().copied().collect();
    let prediction = run(py, move || {
        if !(target_fraction > 0.0 && target_fraction < 1.0) {
            return Err(Error::param(
                own("target_fraction"),
                mcvar::params::num(target_fraction),
                "a fraction in (0, 1)",
            ));
        }
        if n == 0 || n > mcvar::sampler::MAX_N {
            return Err(Error::param(
                Param::N,
                n,
                format!("a whole number from 1 to {}", mcvar::sampler::MAX_N),
            ));
        }
        if let Some(x) = power.iter().find(|x| !x.is_finite()) {
            return Err(Error::param(
                Param::Spectrum,
                mcvar::params::num(*x),
                "finite values",
            ));
        }
        let shape_text = format!("an array of shape {shape:?}");
        match domain.spherical() {
            None => {
                let d = shape.len();
                let side = shape.first().copied().unwrap_or(0);
                if d == 0 || side % 2 == 0 || shape.iter().any(|&s| s != side) {
                    return Err(Error::param(
                        Param::Spectrum,
                        shape_text,
                        "an array of shape (2K+1,)*d, DC at the centre",
                    ));
                }
                let grid = SpectrumGrid {
                    dim: d,
                    k: (side / 2) as u64,
                    n,
                    realizations,
                    power,
                };
                let f = torus_integrand(&integrand, d)?;
                let model = MeasuredSpectrum::new(grid);
                mcvar::variance::predict(
                    &model,
                    f.as_ref(),
                    n,
                    PredictionOptions {
                        target_fraction,
                        ..PredictionOptions::default()
                    },
                )
            }
            Some(sd) => {
                if shape.len() != 1 || shape[0] < 2 {
                    return Err(Error::param(
                        Param::Spectrum,
                        shape_text,
                        "an array of shape (L+1,), P(l) for l = 0..L, L >= 1",
                    ));
                }
                let lmax = shape[0] - 1;
                check_lmax(lmax)?;
                let f = sphere_integrand(&integrand, sd)?;
                let model = MeasuredAngular::new(AngularSpectrum {
                    lmax,
                    n,
                    realizations,
                    hemisphere: sd == SphereDomain::Hemisphere,
                    power,
                    each: Vec::new(),
                });
                mcvar::variance::predict_sphere(&model, f.as_ref(), n, lmax)
            }
        }
    })?;
    let text = serde_json::to_string(&prediction)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialize the prediction: {e}")))?;
    py.import("json")?.getattr("loads")?.call1((text,))
}

/// mcvar: variance analysis for Monte Carlo integration (Pilleboue et al.
/// 2015), numpy in and out; every number bitwise the `mcvar` CLI's.
#[pymodule(name = "mcvar")]
fn mcvar_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(samplers, m)?)?;
    m.add_function(wrap_pyfunction!(integrands, m)?)?;
    m.add_function(wrap_pyfunction!(sample, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(variance, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_class::<Variance>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
