"""mcvar: variance analysis for Monte Carlo integration (Pilleboue et al. 2015).

numpy arrays in and out; every number is bitwise the one the `mcvar` CLI
prints for the same arguments and seed. Bad parameters raise ValueError with
the CLI's one-line message; long calls release the GIL and stop on Ctrl-C.
"""

from typing import Literal, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

Domain = Literal["torus", "sphere", "hemisphere"]
Points = npt.ArrayLike  # float array of shape (R, N, d) or (N, d)

class Key(TypedDict):
    name: str
    default: str
    allowed: str

class SamplerInfo(TypedDict):
    name: str
    summary: str
    valid_n: str
    keys: list[Key]

class IntegrandInfo(TypedDict):
    name: str
    summary: str
    keys: str

class Radial(TypedDict):
    frequency: npt.NDArray[np.float64]
    power: npt.NDArray[np.float64]
    count: npt.NDArray[np.uint64]

class Prediction(TypedDict, total=False):
    variance: float
    max_freq: int
    truncation_bound: float
    bound_rigorous: bool
    target_met: bool
    model: str
    variance_se: float

def samplers(domain: Domain = "torus") -> list[SamplerInfo]:
    """The samplers of a domain, as `mcvar list --format json`."""

def integrands(domain: Domain = "torus") -> list[IntegrandInfo]:
    """The integrands of a domain, as `mcvar list --format json`."""

def sample(
    spec: str,
    n: int,
    realizations: int = 1,
    seed: int = 2015,
    domain: Domain = "torus",
    shift: bool = False,
    dim: int = 2,
    rotate: bool = False,
) -> npt.NDArray[np.float64]:
    """Realizations of a sampler: float64 (R, N, d) (d = 3 on the sphere),
    realization r from the stream (seed, sampler, N, r); `mcvar sample --format npy`."""

def spectrum(
    points_or_spec: Union[str, Points],
    n: Optional[int] = None,
    realizations: Optional[int] = None,
    max_freq: Optional[int] = None,
    estimator: Literal["auto", "exact", "nufft"] = "auto",
    tolerance: float = 1e-9,
    seed: Optional[int] = None,
    lmax: Optional[int] = None,
    domain: Domain = "torus",
    dim: int = 2,
) -> tuple[npt.NDArray[np.float64], Optional[Radial]]:
    """The mean periodogram on ||ω||∞ <= max_freq, shape (2K+1,)*d with DC
    (= N) at the centre, and its radial mean; on the sphere (lmax=) the mean
    angular spectrum, shape (L+1,), and None. `mcvar spectrum --format npy`."""

class Variance:
    """A convergence study (`mcvar variance`): one entry per N in each column."""

    @property
    def n(self) -> npt.NDArray[np.int64]: ...
    @property
    def trials(self) -> npt.NDArray[np.int64]: ...
    @property
    def mean(self) -> npt.NDArray[np.float64]: ...
    @property
    def variance(self) -> npt.NDArray[np.float64]: ...
    @property
    def variance_se(self) -> npt.NDArray[np.float64]: ...
    @property
    def predicted(self) -> npt.NDArray[np.float64]:
        """E–10 / S–24's prediction; NaN where none."""
    @property
    def ratio(self) -> npt.NDArray[np.float64]: ...
    @property
    def z(self) -> npt.NDArray[np.float64]: ...
    @property
    def flags(self) -> list[str]:
        """"rare", "fp-limit" or "" per row, as the table's flag column."""
    @property
    def slope(self) -> Optional[float]: ...
    @property
    def slope_se(self) -> Optional[float]: ...
    @property
    def slope_se_measurement(self) -> Optional[float]: ...
    @property
    def sampler(self) -> str: ...
    @property
    def integrand(self) -> str: ...
    @property
    def exact_integral(self) -> float: ...
    @property
    def homogeneous(self) -> bool: ...
    def to_json(self) -> str:
        """Byte for byte what `mcvar variance --format json` writes."""

def variance(
    sampler: Optional[str] = None,
    integrand: Optional[str] = None,
    n: Optional[Sequence[int]] = None,
    trials: Optional[int] = None,
    seed: int = 2015,
    shift: bool = True,
    predict: Literal["auto", "closed-form", "measured", "walsh", "none"] = "auto",
    *,
    points: Optional[Points] = None,
    domain: Domain = "torus",
    dim: Optional[int] = None,
    rotate: bool = True,
    lmax: Optional[int] = None,
    spectrum_realizations: int = 100,
    max_freq: int = 64,
    target_fraction: float = 1e-3,
) -> Variance:
    """Measured variance beside E–10's prediction at each N, and the slope.
    Give `sampler` (a spec) or `points` (an array (R, N, d) whose R
    realizations are the trials, as a `file:` sampler's; trials defaults to
    all of them). With shift=True (rotate=True on the sphere) each trial is
    homogenized by a random shift drawn from (seed, spec, N, r)."""

def predict(
    spectrum: npt.ArrayLike,
    integrand: str,
    n: int,
    *,
    domain: Domain = "torus",
    realizations: int = 1,
    target_fraction: float = 1e-3,
) -> Prediction:
    """E–10's Var(I_N) from a mean periodogram of shape (2K+1,)*d (DC at the
    centre, as `spectrum` returns; taken flat at its outer half's plateau
    beyond K), or S–24's from an angular spectrum (L+1,) on the sphere."""
