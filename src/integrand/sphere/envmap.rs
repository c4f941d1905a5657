//! An HDR environment map as an integrand on S² or H² (issue 7): the
//! luminance of an equirectangular image as a function of direction.
//!
//! Orientation: +z is up. Row j (from the top, j = 0..H) covers the polar
//! band θ ∈ [πj/H, π(j+1)/H), so the top row touches the north pole θ = 0;
//! column i covers the azimuths φ ∈ [2πi/W, 2π(i+1)/W), φ measured from +x
//! toward +y. F(p) is the pixel containing p: piecewise constant, so of the
//! worst-case class of §6 (discontinuous).
//!
//! Exact quantities, all from the pixels (Ω_j = (2π/W)(cos θ_j − cos θ_{j+1})
//! the solid angle of a pixel of row j):
//! - ∫F = Σ_j Ω_j Σ_i v_ij;
//! - the spectral energy Σ_{l≥1}(2l+1)P_F(l) = ∫F² − (∫F)²/(4π) (Parseval for
//!   S–15's orthonormal harmonics; ∫F² = Σ_j Ω_j Σ_i v_ij²);
//! - the coefficients ⟨F, Y_l^m⟩ = Σ_j Φ_j(m) ∫_{θ_j}^{θ_{j+1}} P̄_l^m(cos θ) sin θ dθ
//!   (convention of [`crate::special::legendre`]). The φ-integral over a row is
//!   closed form, as in [`crate::integrand::torus::Pixels`]:
//!   Φ_j(m) = Σ_i v_ij ∫ e^{−imφ} dφ = (2π/W) sinc(πm/W) e^{−iπm/W} D_j(m mod W),
//!   D_j the row's DFT. The θ-integrand P̄_l^m(cos θ) sin θ is a trigonometric
//!   polynomial of degree ≤ l + 1 ≤ L = lmax + 1 in θ, so the n-point
//!   Gauss–Legendre rule on each row (width h = π/H) has remainder
//!   h^{2n+1}(n!)⁴/((2n+1)((2n)!)³)·|f^{(2n)}(ξ)| (Abramowitz & Stegun 25.4.30)
//!   with |f^{(2n)}| ≤ L^{2n}‖f‖∞ (Bernstein's inequality) and
//!   ‖f‖∞ ≤ √((2l+1)/4π): n is the least with
//!   (Lh)^{2n}(n!)⁴/((2n+1)((2n)!)³) ≤ 2⁻⁶⁰ ([`nodes_per_row`]), which makes
//!   the quadrature error 2⁻⁶⁰·h‖f‖∞ per row, far below rounding.
//!   P_F(l) = (1/(2l+1))(|a_l0|² + 2Σ_{m≥1}|a_lm|²), since a_{l,−m} = (−1)^m conj(a_lm)
//!   for real F.
//!
//! The spectrum is computed once per degree bucket (the least power of two
//! ≥ max(lmax, 64)) and cached, so its values depend on the requested lmax
//! only, never on the order of requests; the work is parallel over fixed
//! chunks of m, written to per-m slots and summed in a fixed order, so it
//! does not depend on the thread count either. The nodes of the southern
//! rows are the mirror images θ ↦ π − θ of the northern ones and
//! P̄_l^m(−x) = (−1)^{l+m}P̄_l^m(x), which halves the Legendre work; this needs
//! H even (also where the horizon of H² must fall on a row boundary).
//!
//! Tail: the tail beyond lmax is known exactly as the difference
//! E − Σ_{l=1}^{lmax}(2l+1)P_F(l), E the exact spectral energy; [`tail_bound`]
//! returns it (clamped at 0) plus a rounding margin of 1e-9·∫F², which bounds
//! the truncation error of a variance prediction summed to lmax.
//!
//! On H² (paper/hemisphere.md) F is the sky z ≥ 0, the top H/2 rows, handled
//! through its even extension F_e: ⟨F_e, Y_l^m⟩ = (1 + (−1)^l)⟨F·1_{z≥0}, Y_l^m⟩,
//! so P_{F_e}(l) = 4P_upper(l) at even l and 0 at odd l (as in
//! [`super::HemiCap`]); ∫F is over H² only, and
//! E = ∫_{S²}F_e² − (∫_{S²}F_e)²/(4π) = 2∫_{H²}F² − (∫_{H²}F)²/π.
//!
//! [`tail_bound`]: SphereIntegrand::tail_bound

use super::SphereIntegrand;
use super::SphereIntegrandDescriptor;
use crate::domain::SphereDomain;
use crate::error::{Error, Param, Result};
use crate::io::hdr::{BUILTIN_NAME, is_builtin, load_image};
use crate::special::legendre::{INV_SCALE, SCALE};
use crate::special::quadrature::gauss_legendre;
use crate::special::sinc::sinc;
use crate::theory::IntegrandClass;
use rayon::prelude::*;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

/// The pixel grid and everything exact about it, shared by every [`Envmap`]
/// built from the same file.
#[derive(Debug)]
pub struct EnvmapGrid {
    label: String,
    w: usize,
    h: usize,
    /// Row-major, top row (θ = 0) first.
    values: Vec<f64>,
    /// Ω_j per row.
    omega: Vec<f64>,
    /// Cached spectra by (hemisphere, degree bucket).
    spectra: Mutex<SpectrumCache>,
}

/// Spectra by (hemisphere, degree bucket).
type SpectrumCache = HashMap<(bool, usize), Arc<Vec<f64>>>;

/// The least n with (Lh)^{2n}(n!)⁴/((2n+1)((2n)!)³) ≤ 2⁻⁶⁰, L = lmax + 1,
/// h = π/H: Gauss–Legendre nodes per row that make the θ-quadrature exact to
/// far below rounding (module docs).
pub fn nodes_per_row(lmax: usize, h: usize) -> usize {
    let lh = (lmax + 1) as f64 * PI / h as f64;
    let target = -60.0 * 2f64.ln();
    let ln_fact = |k: usize| (1..=k).map(|i| (i as f64).ln()).sum::<f64>();
    (1..)
        .find(|&n| {
            let log = 2.0 * n as f64 * lh.ln() + 4.0 * ln_fact(n)
                - ((2 * n + 1) as f64).ln()
                - 3.0 * ln_fact(2 * n);
            log <= target
        })
        .expect("the remainder bound decreases to 0")
}

/// The degree bucket a request for `lmax` is computed at.
fn bucket(lmax: usize) -> usize {
    lmax.max(64).next_power_of_two()
}

impl EnvmapGrid {
    /// A W × H equirectangular grid of finite values, row-major from the top
    /// row; H must be even. `label` is the spec's path.
    pub fn new(w: usize, h: usize, values: Vec<f64>, label: &str) -> Result<Self> {
        crate::integrand::check_pixel_grid(w, h, &values)?;
        if h % 2 == 1 {
            return Err(Error::param(
                Param::ImageSize,
                format!("{w} x {h}"),
                "an even height for envmap (the equator, the horizon of H², must be a row boundary)",
            ));
        }
        let dphi = 2.0 * PI / w as f64;
        let omega = (0..h)
            .map(|j| {
                let (a, b) = (PI * j as f64 / h as f64, PI * (j + 1) as f64 / h as f64);
                // cos a − cos b without cancellation.
                dphi * 2.0 * ((a + b) / 2.0).sin() * ((b - a) / 2.0).sin()
            })
            .collect();
        Ok(EnvmapGrid {
            label: label.to_string(),
            w,
            h,
            values,
            omega,
            spectra: Mutex::new(HashMap::new()),
        })
    }

    /// (W, H).
    pub fn size(&self) -> (usize, usize) {
        (self.w, self.h)
    }

    /// Σ over rows 0..rows of Ω_j Σ_i g(v_ij).
    fn row_sum(&self, rows: usize, g: impl Fn(f64) -> f64) -> f64 {
        (0..rows)
            .map(|j| {
                let s: f64 = self.values[j * self.w..(j + 1) * self.w]
                    .iter()
                    .map(|&v| g(v))
                    .sum();
                self.omega[j] * s
            })
            .sum()
    }

    fn spectrum(&self, hemisphere: bool, lmax: usize) -> Arc<Vec<f64>> {
        let key = (hemisphere, bucket(lmax));
        let mut cache = self.spectra.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(s) = cache.get(&key) {
            return s.clone();
        }
        let s = Arc::new(self.compute_spectrum(hemisphere, key.1));
        cache.insert(key, s.clone());
        s
    }

    /// P(l), l = 0..=lmax, of the map (of F_e built from the top half on H²).
    fn compute_spectrum(&self, hemisphere: bool, lmax: usize) -> Vec<f64> {
        let (w, h) = (self.w, self.h);
        let scale = self.values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if scale == 0.0 {
            return vec![0.0; lmax + 1];
        }
        // Row DFTs of the normalized map (values ≤ 1 keep every sum far from overflow).
        let mut planner = FftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(w);
        let mut rows: Vec<Complex64> = self
            .values
            .iter()
            .map(|&v| Complex64::new(v / scale, 0.0))
            .collect();
        for r in rows.chunks_exact_mut(w) {
            fft.process(r);
        }
        // Φ_j(m) for m = 0..=lmax.
        let phi = |j: usize, m: usize| -> Complex64 {
            let t = PI * m as f64 / w as f64;
            let f = 2.0 * PI / w as f64 * sinc(t);
            rows[j * w + m % w] * Complex64::from_polar(f, -t)
        };
        // Northern nodes: row j < H/2, Gauss–Legendre on [θ_j, θ_{j+1}].
        let n = nodes_per_row(lmax, h);
        let (t, wt) = gauss_legendre(n);
        let dh = PI / h as f64;
        let half = h / 2;
        let nk = (half * n).div_ceil(4) * 4; // padded with zero-weight nodes
        let mut node_row = vec![usize::MAX; nk];
        let mut weight = vec![0.0; nk];
        let (mut xs, mut ss) = (vec![0.0; nk], vec![1.0; nk]);
        for j in 0..half {
            for q in 0..n {
                let k = j * n + q;
                let theta = dh * (j as f64 + (1.0 + t[q]) / 2.0);
                let (s, c) = theta.sin_cos();
                node_row[k] = j;
                weight[k] = dh / 2.0 * wt[q] * s;
                xs[k] = c;
                ss[k] = s;
            }
        }
        let us: Vec<f64> = xs
            .iter()
            .zip(&ss)
            .map(|(x, s)| s * s / (1.0 + x.abs()))
            .collect();
        let sign: Vec<f64> = xs
            .iter()
            .map(|&x| if x < 0.0 { -1.0 } else { 1.0 })
            .collect();
        // Fixed chunks of m (independent of the thread count).
        let chunk = lmax.div_ceil(64).max(1);
        let starts: Vec<usize> = (0..=lmax).step_by(chunk).collect();
        let per_m: Vec<Vec<Vec<f64>>> = starts
            .par_iter()
            .map(|&m0| {
                let m1 = (m0 + chunk).min(lmax + 1);
                // Sectoral start values P̄_m^m·SCALE at every node, as LegendreTable::eval.
                let mut pmm = vec![SCALE / (4.0 * PI).sqrt(); nk];
                for m in 1..m0 {
                    advance_sectoral(&mut pmm, &ss, m);
                }
                let mut out = Vec::with_capacity(m1 - m0);
                let mut buf = Buffers::new(nk);
                for m in m0..m1 {
                    if m > 0 {
                        advance_sectoral(&mut pmm, &ss, m);
                    }
                    // Even (l + m even) and odd node weights × Φ.
                    for k in 0..nk {
                        let j = node_row[k];
                        let (a, b) = if j == usize::MAX {
                            (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0))
                        } else if hemisphere {
                            (phi(j, m), Complex64::new(0.0, 0.0))
                        } else {
                            (phi(j, m), phi(h - 1 - j, m))
                        };
                        let (e, o) = ((a + b) * weight[k], (a - b) * weight[k]);
                        buf.er[k] = e.re;
                        buf.ei[k] = e.im;
                        buf.or[k] = o.re;
                        buf.oi[k] = o.im;
                    }
                    out.push(column(&mut buf, &pmm, &xs, &us, &sign, m, lmax));
                }
                out
            })
            .collect();
        // Fixed-order reduction over m.
        let mut power = vec![0.0; lmax + 1];
        for (m, col) in per_m.iter().flatten().enumerate() {
            let mult = if m == 0 { 1.0 } else { 2.0 };
            for (d, a2) in col.iter().enumerate() {
                power[m + d] += mult * a2;
            }
        }
        let s2 = scale * scale;
        for (l, p) in power.iter_mut().enumerate() {
            *p *= s2 / (2 * l + 1) as f64;
            if hemisphere {
                *p = if l % 2 == 0 { 4.0 * *p } else { 0.0 };
            }
        }
        power
    }
}

/// Multiplies the sectoral values by −√((2m+1)/(2m))·sin θ (P̄_{m−1}^{m−1} → P̄_m^m),
/// flushing to 0 below the normal range as [`crate::special::legendre`] does.
fn advance_sectoral(pmm: &mut [f64], ss: &[f64], m: usize) {
    let mf = m as f64;
    let c = -((2.0 * mf + 1.0) / (2.0 * mf)).sqrt();
    for (p, s) in pmm.iter_mut().zip(ss) {
        *p *= c * s;
        if p.abs() < f64::MIN_POSITIVE {
            *p = 0.0;
        }
    }
}

struct Buffers {
    er: Vec<f64>,
    ei: Vec<f64>,
    or: Vec<f64>,
    oi: Vec<f64>,
    p1: Vec<f64>,
    p2: Vec<f64>,
}

impl Buffers {
    fn new(nk: usize) -> Self {
        let z = || vec![0.0; nk];
        Buffers {
            er: z(),
            ei: z(),
            or: z(),
            oi: z(),
            p1: z(),
            p2: z(),
        }
    }
}

/// |Σ_k P̄_l^m(x_k)·c_k|² for l = m..=lmax (c_k the even or odd
/// weights by the parity of l + m), by the column recurrence of
/// [`crate::special::legendre`] run over all nodes at once.
fn column(
    buf: &mut Buffers,
    pmm: &[f64],
    xs: &[f64],
    us: &[f64],
    sign: &[f64],
    m: usize,
    lmax: usize,
) -> Vec<f64> {
    let mf = m as f64;
    let mut out = Vec::with_capacity(lmax + 1 - m);
    let dot = |p: &[f64], cr: &[f64], ci: &[f64]| -> f64 {
        // Four fixed lanes, summed in a fixed order.
        let (mut sr, mut si) = ([0.0; 4], [0.0; 4]);
        for ((p, cr), ci) in p
            .chunks_exact(4)
            .zip(cr.chunks_exact(4))
            .zip(ci.chunks_exact(4))
        {
            for q in 0..4 {
                sr[q] += p[q] * cr[q];
                si[q] += p[q] * ci[q];
            }
        }
        let re = ((sr[0] + sr[1]) + (sr[2] + sr[3])) * INV_SCALE;
        let im = ((si[0] + si[1]) + (si[2] + si[3])) * INV_SCALE;
        re * re + im * im
    };
    buf.p1.copy_from_slice(pmm);
    out.push(dot(&buf.p1, &buf.er, &buf.ei));
    if m == lmax {
        return out;
    }
    let a = (2.0 * mf + 3.0).sqrt();
    for ((p1, p2), x) in buf.p1.iter_mut().zip(buf.p2.iter_mut()).zip(xs) {
        *p2 = *p1;
        *p1 = a * x * *p2;
    }
    out.push(dot(&buf.p1, &buf.or, &buf.oi));
    for l in m + 2..=lmax {
        let lf = l as f64;
        let a = ((4.0 * lf * lf - 1.0) / (lf * lf - mf * mf)).sqrt();
        let l1 = lf - 1.0;
        let b = ((l1 * l1 - mf * mf) / (4.0 * l1 * l1 - 1.0)).sqrt();
        for k in 0..xs.len() {
            let p1 = buf.p1[k];
            let p = a * (sign[k] * (p1 - us[k] * p1) - b * buf.p2[k]);
            buf.p2[k] = p1;
            buf.p1[k] = p;
        }
        out.push(if (l + m).is_multiple_of(2) {
            dot(&buf.p1, &buf.er, &buf.ei)
        } else {
            dot(&buf.p1, &buf.or, &buf.oi)
        });
    }
    out
}

/// The envmap integrand on S² or H².
#[derive(Debug, Clone)]
pub struct Envmap {
    grid: Arc<EnvmapGrid>,
    domain: SphereDomain,
}

fn grids() -> &'static Mutex<HashMap<String, Arc<EnvmapGrid>>> {
    static GRIDS: OnceLock<Mutex<HashMap<String, Arc<EnvmapGrid>>>> = OnceLock::new();
    GRIDS.get_or_init(|| Mutex::new(HashMap::new()))
}

impl Envmap {
    /// The luminance of the image at `path` (a Radiance .hdr or OpenEXR
    /// file, or `builtin`/[`BUILTIN_NAME`]) on `domain`. Loaded once per
    /// path per process and shared, with its cached spectra.
    pub fn load(path: &str, domain: SphereDomain) -> Result<Self> {
        let key = if is_builtin(path) { BUILTIN_NAME } else { path };
        let mut map = grids().lock().unwrap_or_else(|e| e.into_inner());
        let grid = match map.get(key) {
            Some(g) => g.clone(),
            None => {
                let img = load_image(key)?;
                let g = Arc::new(EnvmapGrid::new(
                    img.width,
                    img.height,
                    img.luminance(),
                    key,
                )?);
                map.insert(key.to_string(), g.clone());
                g
            }
        };
        Ok(Envmap { grid, domain })
    }

    /// A synthetic map: `w` × `h` values, row-major from the top row (θ = 0).
    pub fn from_grid(
        w: usize,
        h: usize,
        values: Vec<f64>,
        label: &str,
        domain: SphereDomain,
    ) -> Result<Self> {
        Ok(Envmap {
            grid: Arc::new(EnvmapGrid::new(w, h, values, label)?),
            domain,
        })
    }

    /// The shared grid.
    pub fn grid(&self) -> &EnvmapGrid {
        &self.grid
    }

    fn hemi(&self) -> bool {
        self.domain == SphereDomain::Hemisphere
    }

    /// ∫F² over the domain, exact.
    pub fn square_integral(&self) -> f64 {
        let g = &self.grid;
        g.row_sum(if self.hemi() { g.h / 2 } else { g.h }, |v| v * v)
    }
}

impl SphereIntegrand for Envmap {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("envmap:path={}", self.grid.label)
    }
    fn domain(&self) -> SphereDomain {
        self.domain
    }
    fn value(&self, p: &[f64]) -> f64 {
        let g = &self.grid;
        // On H², a point below the horizon reads the even extension F(−p).
        let sgn = if self.hemi() && p[2] < 0.0 { -1.0 } else { 1.0 };
        let (x, y, z) = (sgn * p[0], sgn * p[1], sgn * p[2]);
        let theta = (x * x + y * y).sqrt().atan2(z);
        let mut phi = y.atan2(x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let j = ((theta / PI * g.h as f64) as usize).min(g.h - 1);
        let i = ((phi / (2.0 * PI) * g.w as f64) as usize).min(g.w - 1);
        g.values[j * g.w + i]
    }
    fn integral(&self) -> f64 {
        let g = &self.grid;
        g.row_sum(if self.hemi() { g.h / 2 } else { g.h }, |v| v)
    }
    fn angular_power(&self, lmax: usize) -> Vec<f64> {
        self.grid.spectrum(self.hemi(), lmax)[..=lmax].to_vec()
    }
    fn spectral_energy(&self) -> f64 {
        let (i, q) = (self.integral(), self.square_integral());
        if self.hemi() {
            2.0 * q - i * i / PI
        } else {
            q - i * i / (4.0 * PI)
        }
    }
    fn tail_bound(&self, lmax: usize) -> f64 {
        let p = self.grid.spectrum(self.hemi(), lmax);
        let partial: f64 = (1..=lmax).map(|l| (2 * l + 1) as f64 * p[l]).sum();
        let total = if self.hemi() {
            2.0 * self.square_integral()
        } else {
            self.square_integral()
        };
        (self.spectral_energy() - partial).max(0.0) + 1e-9 * total
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::WorstCase
    }
    fn concentration(&self) -> Option<crate::integrand::Concentration> {
        let g = &self.grid;
        let (rows, mu) = if self.hemi() {
            (g.h / 2, 2.0 * PI)
        } else {
            (g.h, 4.0 * PI)
        };
        crate::integrand::Concentration::of_pieces(
            (0..rows * g.w).map(|k| (g.values[k], g.omega[k / g.w] / mu)),
        )
    }
    fn tabulated(&self) -> bool {
        true
    }
}

/// The registry entry: the environment map of Fig. 6's real integrands.
pub const DESCRIPTOR: SphereIntegrandDescriptor = SphereIntegrandDescriptor {
    name: "envmap",
    summary: "luminance of an equirectangular HDR map (+z up = top row, phi from +x to +y); on H^2 the sky; exact SH spectrum by per-pixel quadrature",
    keys: &[crate::io::PATH_KEY],
    build: |spec, domain| {
        let path = spec.string("path", crate::io::BUILTIN_NAME)?;
        Ok(Box::new(
            Envmap::load(&path, domain).map_err(|e| e.in_key("integrand key envmap:path"))?,
        ))
    },
};
