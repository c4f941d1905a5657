//! The [`SpectrumModel`] trait: an exact (or measured) mean spectrum ⟨P_S(ω)⟩.

/// How a model writes ⟨P_S(ω)⟩, so that the E–10 sum is taken in the form
/// that converges fastest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// `term(ω)` is ⟨P_S(ω)⟩ itself, and vanishes off the lattice sZ^d, s = `lattice_spacing()`.
    Direct,
    /// `term(ω)` is G(ω) = 1 − ⟨P_S(ω)⟩. E–10 is then
    /// (1/N)[Σ_{ω≠0}|F̂(ω)|² − Σ_{ω≠0} G(ω)|F̂(ω)|²], whose first sum is
    /// ∫|F|² − (∫F)² exactly (Parseval), and whose second converges fast
    /// when G decays (white noise: G = 0; jittered: G = Π sinc²).
    OneMinus,
}

/// A [`Form::Direct`] model that is `value` on a lattice L* of Z² (0
/// excluded) and 0 elsewhere, given by a basis: a rank-1 lattice's
/// spectrum (N on its dual lattice). E–10 then sums over L* alone, out to a
/// radius, and bounds the rest by counting lattice points
/// ([`crate::variance::predict`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DualLattice2d {
    /// ⟨P_S⟩ on L* \ {0}.
    pub value: u64,
    /// A basis of L*, Lagrange-reduced (|b₁| ≤ |b₂|, |b₁·b₂| ≤ |b₁|²/2).
    pub basis: [[i64; 2]; 2],
}

/// A mean periodogram ⟨P_S(ω)⟩ on Z^d, at one N.
pub trait SpectrumModel: Send + Sync {
    /// What it is, e.g. `jittered (E-40), k = 8`.
    fn describe(&self) -> String;
    /// The dimension d.
    fn dim(&self) -> usize;
    /// The form of [`term`](Self::term).
    fn form(&self) -> Form;
    /// ⟨P_S(ω)⟩ (Direct) or 1 − ⟨P_S(ω)⟩ (OneMinus), for ω ≠ 0.
    fn term(&self, omega: &[i64]) -> f64;
    /// ⟨P_S(ω)⟩ for ω ≠ 0, computed without cancellation.
    fn mean_power(&self, omega: &[i64]) -> f64 {
        match self.form() {
            Form::Direct => self.term(omega),
            Form::OneMinus => 1.0 - self.term(omega),
        }
    }
    /// An upper bound on |term(ω)| over all ω with ‖ω‖∞ > k.
    fn term_bound_beyond(&self, k: u64) -> f64;
    /// For Direct models: term vanishes off sZ^d.
    fn lattice_spacing(&self) -> u64 {
        1
    }
    /// The largest ‖ω‖∞ at which the model is known (measured grids); None: all.
    fn max_freq(&self) -> Option<u64> {
        None
    }
    /// False when [`term_bound_beyond`](Self::term_bound_beyond) is an
    /// assumption rather than a proof (measured spectra).
    fn bound_is_rigorous(&self) -> bool {
        true
    }
    /// For OneMinus models known up to [`max_freq`](Self::max_freq): the value
    /// ⟨P_S⟩ is taken at beyond it. 1 (G = 0) unless the model says otherwise.
    fn plateau(&self) -> f64 {
        1.0
    }
    /// For a Direct model in d = 2 that is a constant on a lattice and 0
    /// elsewhere: that lattice ([`DualLattice2d`]). None (the default): the
    /// sum runs over the box ‖ω‖∞ ≤ K.
    fn dual_lattice_2d(&self) -> Option<DualLattice2d> {
        None
    }
}

/// The model's ⟨P_S(ω)⟩ on the grid ‖ω‖∞ ≤ k, with N at DC as a periodogram
/// has it; `realizations` is 0, marking an exact spectrum.
pub fn tabulate(model: &dyn SpectrumModel, n: usize, k: u64) -> super::SpectrumGrid {
    let mut grid = super::SpectrumGrid::zeros(model.dim(), k, n);
    let mut omega = vec![0i64; model.dim()];
    for idx in 0..grid.power.len() {
        grid.omega(idx, &mut omega);
        grid.power[idx] = if omega.iter().all(|&w| w == 0) {
            n as f64
        } else {
            model.mean_power(&omega)
        };
    }
    grid
}
