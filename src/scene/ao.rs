//! Ambient occlusion at a surface point (§8):
//!
//! AO(x, n) = (1/π) ∫_{H²(n)} V(x, ω) (ω·n) dω,
//!
//! V(x, ω) = 1 when the ray from x + ε n in direction ω hits nothing closer
//! than the occlusion radius, else 0. ∫_{H²} (ω·n) dω = π, so AO = 1 for an
//! unoccluded point. Three estimators, each taking V as a closure so that
//! tests can run them on V ≡ 1:
//!
//! - [`ao_sphere`], the paper's: N points on the whole sphere S², rotated
//!   by a uniform random rotation (homogenization, §3.1), keeping the half
//!   with ω·n > 0: AO ≈ (4π/N) Σ_{ω·n>0} V(ω)(ω·n)/π. Each rotated point is
//!   uniform on S², so E[4·max(ω·n, 0)·V] = (4/4π)∫_{H²} V (ω·n) dω = AO.
//! - [`ao_hemisphere`]: N points of a folded pattern on H² (z ≥ 0), turned
//!   by a uniform random angle about the z axis and carried to the frame of
//!   n: AO ≈ (2π/N) Σ V(ω)(ω·n)/π. Folding a uniform point of S² gives a
//!   uniform point of H² (`sampler::sphere::fold`), a turn about z and the
//!   frame map are isometries taking H²(z) onto H²(n), so each ω is uniform
//!   on H²(n) and E[2 (ω·n) V] = (2/2π) ∫_{H²} V (ω·n) dω = AO: unbiased.
//! - [`ao_jittered`], the reference: a jittered grid of rows × cols strata
//!   of the unit square mapped to H² with density (ω·n)/π (Malley's method:
//!   r = √u, φ = 2πv on the disk, lifted to z = √(1 − r²)), so AO ≈ mean V;
//!   exactly 1 for an unoccluded point.

use super::raycast::{Hit, Ray, Scene};
use super::vec3::{V3, add, dot, frame, scale};
use crate::domain::PointSet;
use crate::domain::sphere::Rotation;
use crate::rng::{Stream, uniform};
use std::f64::consts::TAU;

/// The offset ε (mm) of secondary-ray origins along the normal: 10⁻² mm is
/// 2·10⁻⁵ of the box and ~10¹⁰ ulps at its coordinates, so rounding never
/// lets a ray hit its own surface, and far below any feature of the scene.
pub const EPSILON: f64 = 1e-2;

/// A shading point: a primary hit with its normal facing the viewer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadingPoint {
    /// The point x.
    pub x: V3,
    /// The unit normal n, on the side the primary ray came from.
    pub n: V3,
}

impl From<Hit> for ShadingPoint {
    fn from(h: Hit) -> Self {
        ShadingPoint {
            x: h.point,
            n: h.normal,
        }
    }
}

/// V(x, ω) of the module docs for a unit direction ω with ω·n > 0.
pub fn visible(scene: &Scene, p: &ShadingPoint, dir: V3, radius: f64) -> bool {
    let ray = Ray {
        origin: add(p.x, scale(p.n, EPSILON)),
        dir,
    };
    !scene.occluded(&ray, radius)
}

/// The sphere-mode estimate from `points` (unit vectors on S²) rotated by `rot`.
pub fn ao_sphere(n: V3, points: &PointSet, rot: &Rotation, mut v: impl FnMut(V3) -> bool) -> f64 {
    let mut sum = 0.0;
    for s in points.points() {
        let w = rot.apply(s);
        let c = dot(w, n);
        if c > 0.0 && v(w) {
            sum += c;
        }
    }
    4.0 * sum / points.len() as f64
}

/// The hemisphere-mode estimate from `points` (unit vectors with z ≥ 0)
/// turned by `azimuth` about z and carried to the frame of `n`.
pub fn ao_hemisphere(n: V3, points: &PointSet, azimuth: f64, mut v: impl FnMut(V3) -> bool) -> f64 {
    let (t, b) = frame(n);
    let (sa, ca) = azimuth.sin_cos();
    let mut sum = 0.0;
    for s in points.points() {
        let (x, y, z) = (ca * s[0] - sa * s[1], sa * s[0] + ca * s[1], s[2]);
        let w = add(add(scale(t, x), scale(b, y)), scale(n, z));
        if z > 0.0 && v(w) {
            sum += z;
        }
    }
    2.0 * sum / points.len() as f64
}

/// The reference estimate: mean V over one cosine-distributed direction in
/// each of `rows` × `cols` strata (rows in u = r², cols in φ/2π), jittered
/// by `rng`.
pub fn ao_jittered(
    n: V3,
    rows: usize,
    cols: usize,
    rng: &mut Stream,
    mut v: impl FnMut(V3) -> bool,
) -> f64 {
    let (t, b) = frame(n);
    let mut hits = 0u64;
    for i in 0..rows {
        for j in 0..cols {
            let u = (i as f64 + uniform(rng)) / rows as f64;
            let phi = TAU * (j as f64 + uniform(rng)) / cols as f64;
            let r = u.sqrt();
            let z = (1.0 - u).max(0.0).sqrt();
            let w = add(
                add(scale(t, r * phi.cos()), scale(b, r * phi.sin())),
                scale(n, z),
            );
            if v(w) {
                hits += 1;
            }
        }
    }
    hits as f64 / (rows * cols) as f64
}
