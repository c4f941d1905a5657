"""The Python package against the CLI (bit for bit), against numpy's own
statistics, and against closed forms; shapes, dtypes, errors, the GIL."""

import io
import json
import math
import threading
import time

import numpy as np
import pytest

import mcvar
from conftest import cli, cli_error


def npy(stdout):
    return np.load(io.BytesIO(stdout), allow_pickle=False)


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


# --- the registry ----------------------------------------------------------


def test_registry_is_the_clis():
    listed = json.loads(cli("list", "--format", "json")[0])
    for domain, key in (("torus", "torus"), ("sphere", "sphere"), ("hemisphere", "sphere")):
        assert mcvar.samplers(domain) == listed[key]["samplers"]
        assert mcvar.integrands(domain) == listed[key]["integrands"]
    assert "jittered" in [s["name"] for s in mcvar.samplers()]


# --- sample: bitwise the CLI's npy ----------------------------------------


@pytest.mark.parametrize(
    "spec,n,r,seed,shift,dim",
    [("jittered", 64, 3, 7, False, 2), ("white", 100, 2, 2015, True, 3), ("sobol", 256, 2, 11, True, 2)],
)
def test_sample_torus_equals_cli(spec, n, r, seed, shift, dim):
    args = ["sample", "--sampler", spec, "--n", n, "--realizations", r, "--seed", seed,
            "--dim", dim, "--format", "npy"] + (["--shift"] if shift else [])
    want = npy(cli(*args)[0])
    got = mcvar.sample(spec, n, realizations=r, seed=seed, shift=shift, dim=dim)
    assert got.shape == (r, n, dim) and got.dtype == np.float64
    assert same_bits(got, want)


@pytest.mark.parametrize("domain", ["sphere", "hemisphere"])
def test_sample_sphere_equals_cli(domain):
    want = npy(cli("sample", "--domain", domain, "--sampler", "healpix-jittered", "--n", 48,
                   "--realizations", 2, "--rotate", "--format", "npy")[0])
    got = mcvar.sample("healpix-jittered", 48, realizations=2, domain=domain, rotate=True)
    assert got.shape == (2, 48, 3)
    assert same_bits(got, want)


def test_sample_defaults_are_the_clis():
    # seed 2015, one realization, d = 2, no shift.
    want = npy(cli("sample", "--sampler", "jittered", "--n", 16, "--format", "npy")[0])
    assert same_bits(mcvar.sample("jittered", 16), want)


# --- spectrum: bitwise the CLI's -------------------------------------------


@pytest.mark.parametrize("estimator", ["exact", "nufft", "auto"])
def test_spectrum_of_a_spec_equals_cli(estimator):
    args = ["spectrum", "--sampler", "jittered", "--n", 64, "--realizations", 5, "--seed", 3,
            "--max-freq", 8, "--estimator", estimator, "--quiet"]
    want_grid = npy(cli(*args, "--format", "npy")[0])
    want = json.loads(cli(*args, "--format", "json")[0])
    power, radial = mcvar.spectrum("jittered", n=64, realizations=5, seed=3, max_freq=8,
                                   estimator=estimator)
    assert power.shape == (17, 17) and power.dtype == np.float64
    assert same_bits(power, want_grid)
    assert power[8, 8] == 64.0  # DC holds N
    assert radial["frequency"].tolist() == [b["frequency"] for b in want["radial"]]
    assert radial["power"].tolist() == [b["power"] for b in want["radial"]]
    assert radial["count"].tolist() == [b["count"] for b in want["radial"]]


def test_spectrum_of_an_array_equals_cli_input(tmp_path):
    pts = mcvar.sample("white", 50, realizations=4, seed=5)
    # The txt format with repr's shortest round-trip decimals: read back exactly.
    path = tmp_path / "pts.txt"
    path.write_text("#\n".join("".join(f"{float(x)!r} {float(y)!r}\n" for x, y in s) for s in pts))
    want = npy(cli("spectrum", "--input", path, "--max-freq", 6, "--estimator", "exact",
                   "--format", "npy")[0])
    power, _ = mcvar.spectrum(pts, max_freq=6, estimator="exact")
    assert same_bits(power, want)


def test_spectrum_sphere_equals_cli():
    want = npy(cli("spectrum", "--domain", "sphere", "--sampler", "healpix-jittered", "--n", 192,
                   "--realizations", 4, "--lmax", 8, "--format", "npy", "--quiet")[0])
    power, radial = mcvar.spectrum("healpix-jittered", n=192, realizations=4, lmax=8,
                                   domain="sphere")
    assert radial is None and power.shape == (9,)
    assert same_bits(power, want)


def test_periodogram_of_one_point_is_one():
    # Closed form: one point has |e^{-2πiω·x}|²/1 = 1 at every ω.
    power, radial = mcvar.spectrum(np.array([[[0.3, 0.7]]]), max_freq=3, estimator="exact")
    assert np.allclose(power, 1.0, rtol=0, atol=1e-12)
    assert np.allclose(radial["power"], 1.0, rtol=0, atol=1e-12)


# --- variance ---------------------------------------------------------------


@pytest.mark.parametrize(
    "args,kwargs",
    [
        (["--sampler", "jittered", "--integrand", "disk", "--n", "16,64,256", "--trials", 100],
         dict(sampler="jittered", integrand="disk", n=[16, 64, 256], trials=100)),
        (["--sampler", "white", "--integrand", "gaussian", "--n", "16,64", "--trials", 80,
          "--no-shift", "--seed", 9, "--predict", "none"],
         dict(sampler="white", integrand="gaussian", n=[16, 64], trials=80, shift=False, seed=9,
              predict="none")),
        (["--sampler", "sobol", "--integrand", "disk:r=0.3", "--n", "64,256", "--trials", 60,
          "--predict", "measured", "--spectrum-realizations", 10, "--max-freq", 16],
         dict(sampler="sobol", integrand="disk:r=0.3", n=[64, 256], trials=60, predict="measured",
              spectrum_realizations=10, max_freq=16)),
        (["--domain", "sphere", "--sampler", "fibonacci", "--integrand", "cap:theta=30",
          "--n", "64,256", "--trials", 50],
         dict(sampler="fibonacci", integrand="cap:theta=30", n=[64, 256], trials=50,
              domain="sphere")),
    ],
)
def test_variance_json_equals_cli(args, kwargs):
    want = cli("variance", *args, "--format", "json", "--quiet")[0].decode()
    v = mcvar.variance(**kwargs)
    assert v.to_json() == want
    doc = json.loads(want)
    rows = doc["rows"]
    assert v.n.dtype == np.int64 and v.n.tolist() == [r["n"] for r in rows]
    assert same_bits(v.variance, np.array([r["variance"] for r in rows]))
    assert same_bits(v.mean, np.array([r["mean"] for r in rows]))
    assert same_bits(v.variance_se, np.array([r["variance_se"] for r in rows]))
    pred = np.array([r.get("predicted_variance", math.nan) for r in rows])
    assert np.array_equal(v.predicted, pred, equal_nan=True)
    for col in ("ratio", "z"):
        assert np.array_equal(getattr(v, col), np.array([r.get(col, math.nan) for r in rows]),
                              equal_nan=True)
    assert len(v.flags) == len(rows)
    if doc["slope"] is not None:
        assert v.slope == doc["slope"]["value"] and v.slope_se == doc["slope"]["se"]


def _disk(x, r=0.25):
    return (((x[..., 0] - 0.5) ** 2 + (x[..., 1] - 0.5) ** 2) < r * r).astype(float)


def test_user_array_without_shift_gives_numpys_mean_and_variance():
    pts = mcvar.sample("jittered", 64, realizations=300, seed=4)
    v = mcvar.variance(points=pts, integrand="disk", shift=False, predict="none")
    est = _disk(pts).mean(axis=1)  # I_N of each trial, µ(T²) = 1
    assert v.n.tolist() == [64] and v.trials.tolist() == [300]
    assert v.mean[0] == pytest.approx(est.mean(), rel=1e-12)
    assert v.variance[0] == pytest.approx(est.var(ddof=1), rel=1e-9)
    assert not v.homogeneous


def test_user_array_equals_the_file_sampler(tmp_path):
    pts = mcvar.sample("white", 32, realizations=40, seed=8)
    path = tmp_path / "pts.npy"
    np.save(path, pts)

    def file_study(*extra):
        return json.loads(cli("variance", "--sampler", f"file:path={path}", "--integrand",
                              "gaussian", "--format", "json", "--quiet", *extra)[0])

    # Unshifted: the sets as given, every number the file sampler's.
    want = file_study("--no-shift")
    got = json.loads(mcvar.variance(points=pts, integrand="gaussian", shift=False).to_json())
    assert got["sampler"] == "array:shape=40x32x2"
    for key in ("rows", "slope", "homogeneous", "exact_integral", "integrand", "recipe"):
        assert got[key] == want[key], key
    # Shifted: the shifts come from the stream of (seed, the sampler's spec, N, r), and
    # the spec names the array rather than the file, so the measurement differs; the
    # measured-spectrum prediction (shift-invariant up to rounding) does not.
    want = file_study()
    got = json.loads(mcvar.variance(points=pts, integrand="gaussian").to_json())
    assert got["rows"][0]["mean"] != want["rows"][0]["mean"]
    assert got["rows"][0]["predicted_variance"] == pytest.approx(
        want["rows"][0]["predicted_variance"], rel=1e-12)


def test_predict_white_spectrum_is_the_closed_form():
    # White noise: Var(I_N) = (∫F² − (∫F)²)/N; the disk indicator has ∫F = ∫F² = πr².
    r, n = 0.25, 64
    p = mcvar.predict(np.ones((33, 33)), "disk", n)
    a = math.pi * r * r
    assert p["variance"] == pytest.approx((a - a * a) / n, rel=1e-6)


def test_predict_sphere_white_is_the_closed_form():
    # White noise on S²: I_N = (4π/N) Σ F(s_k), Var = (4π)² p(1 − p)/N for a cap of area
    # fraction p = (1 − cos θ)/2.
    n, theta = 100, math.radians(40)
    p = mcvar.predict(np.ones(65), "cap:theta=40", n, domain="sphere")
    frac = (1 - math.cos(theta)) / 2
    assert p["variance"] == pytest.approx((4 * math.pi) ** 2 * frac * (1 - frac) / n, rel=1e-3)


def test_predict_from_a_measured_spectrum_matches_the_measured_variance():
    power, _ = mcvar.spectrum("jittered", n=64, realizations=200, max_freq=32)
    p = mcvar.predict(power, "gaussian", 64, realizations=200)
    v = mcvar.variance(sampler="jittered", integrand="gaussian", n=[64], trials=2000, seed=1)
    z = (v.variance[0] - p["variance"]) / v.variance_se[0]
    assert abs(z) < 4, (v.variance[0], p["variance"])


# --- errors: ValueError with the CLI's message --------------------------------


@pytest.mark.parametrize(
    "call,args",
    [
        (lambda: mcvar.sample("jittered", 0), ["sample", "--sampler", "jittered", "--n", 0]),
        (lambda: mcvar.sample("jittered", -5), ["sample", "--sampler", "jittered", "--n", -5]),
        (lambda: mcvar.sample("jittered", 4, realizations=-1),
         ["sample", "--sampler", "jittered", "--n", 4, "--realizations", -1]),
        (lambda: mcvar.variance(sampler="jittered", integrand="disk", n=[16], trials=-3),
         ["variance", "--sampler", "jittered", "--integrand", "disk", "--n", "16", "--trials", -3]),
        (lambda: mcvar.variance(sampler="jittered", integrand="disk", n=[16, -4]),
         ["variance", "--sampler", "jittered", "--integrand", "disk", "--n", "16,-4"]),
        (lambda: mcvar.sample("nosuch", 4), ["sample", "--sampler", "nosuch", "--n", 4]),
        (lambda: mcvar.sample("jittered", 16, realizations=0),
         ["sample", "--sampler", "jittered", "--n", 16, "--realizations", 0]),
        (lambda: mcvar.spectrum("jittered", n=16, max_freq=4, tolerance=0.5),
         ["spectrum", "--sampler", "jittered", "--n", 16, "--max-freq", 4, "--tolerance", "0.5"]),
        (lambda: mcvar.spectrum("jittered", n=16),
         ["spectrum", "--sampler", "jittered", "--n", 16]),
        (lambda: mcvar.variance(sampler="jittered", integrand="nosuch", n=[16]),
         ["variance", "--sampler", "jittered", "--integrand", "nosuch", "--n", "16"]),
        (lambda: mcvar.variance(sampler="jittered", integrand="disk:r=2", n=[16]),
         ["variance", "--sampler", "jittered", "--integrand", "disk:r=2", "--n", "16"]),
        (lambda: mcvar.sample("jittered", 16, domain="cube"),
         ["sample", "--sampler", "jittered", "--n", 16, "--domain", "cube"]),
    ],
)
def test_errors_carry_the_clis_message(call, args):
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value) == cli_error(*args)


def test_bad_arrays_are_value_errors_not_crashes():
    with pytest.raises(ValueError, match="not finite"):
        mcvar.variance(points=np.full((2, 4, 2), np.nan), integrand="disk", shift=False)
    with pytest.raises(ValueError, match="outside"):
        mcvar.variance(points=np.full((2, 4, 2), 1.5), integrand="disk")
    with pytest.raises(ValueError, match="shape"):
        mcvar.spectrum(np.zeros(5), max_freq=2)
    with pytest.raises(ValueError):
        mcvar.variance(points=np.zeros((3, 4, 2)), integrand="disk", trials=5)
    with pytest.raises(ValueError, match="shape"):
        mcvar.predict(np.ones((4, 4)), "disk", 16)
    with pytest.raises(ValueError, match="give sampler"):
        mcvar.variance(sampler="jittered", points=np.zeros((1, 4, 2)), integrand="disk")


# --- the GIL --------------------------------------------------------------------


def test_a_second_thread_runs_during_a_long_spectrum():
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    # Sized on this machine to take about a second (bitwise results do not depend on it).
    t0 = time.perf_counter()
    mcvar.spectrum("white", n=4096, realizations=4, max_freq=64, estimator="exact")
    m = min(4000, max(4, math.ceil(4 * 1.0 / max(time.perf_counter() - t0, 1e-3))))
    t = threading.Thread(target=tick)
    t.start()
    start = time.perf_counter()
    try:
        mcvar.spectrum("white", n=4096, realizations=m, max_freq=64, estimator="exact")
    finally:
        end = time.perf_counter()
        stop.set()
        t.join()
    during = [x for x in ticks if start < x < end]
    assert end - start > 0.2, "the call was too short to tell"
    # Holding the GIL the ticker would get at most a tick or two in.
    assert len(during) >= 10, (len(during), end - start)


def test_ctrl_c_interrupts_a_long_call():
    import signal
    import subprocess
    import sys

    script = (
        "import mcvar, sys\n"
        "print('ready', flush=True)\n"
        "try:\n"
        "    mcvar.spectrum('white', n=8192, realizations=4000, max_freq=64, estimator='exact')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(0)\n"
        "sys.exit(3)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    start = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    # The call takes about a minute whole; the interrupt lands within the 50 ms poll.
    assert p.returncode == 0 and "interrupted" in out
    assert time.perf_counter() - start < 5
