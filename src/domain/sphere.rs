//! The unit sphere S² (µ = 4π) and hemisphere H² (µ = 2π). Point sets are
//! [`PointSet`]s of dimension 3 holding unit vectors (x, y, z).

use super::PointSet;
use crate::rng::{Stream, uniform};
use std::f64::consts::{PI, TAU};

/// µ(S²).
pub const SPHERE_MEASURE: f64 = 4.0 * PI;
/// µ(H²).
pub const HEMISPHERE_MEASURE: f64 = 2.0 * PI;

/// The unit vector at longitude `lon` and latitude `lat` (radians).
pub fn from_lonlat(lon: f64, lat: f64) -> [f64; 3] {
    let (sl, cl) = lat.sin_cos();
    let (so, co) = lon.sin_cos();
    [cl * co, cl * so, sl]
}

/// A uniform point on S²: z = 1 − 2u, φ = 2πv (Archimedes' hat-box theorem).
pub fn uniform_point(rng: &mut Stream) -> [f64; 3] {
    let z = 1.0 - 2.0 * uniform(rng);
    let phi = TAU * uniform(rng);
    let s = (1.0 - z * z).max(0.0).sqrt();
    [s * phi.cos(), s * phi.sin(), z]
}

/// A 3×3 rotation matrix, row-major.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation(pub [[f64; 3]; 3]);

impl Rotation {
    /// A rotation uniform in the Haar measure of SO(3), from a uniform unit
    /// quaternion (Shoemake, "Uniform random rotations", Graphics Gems III, 1992).
    pub fn uniform(rng: &mut Stream) -> Self {
        let (u1, u2, u3) = (uniform(rng), uniform(rng), uniform(rng));
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (w, x, y, z) = (
            b * (TAU * u3).cos(),
            a * (TAU * u2).sin(),
            a * (TAU * u2).cos(),
            b * (TAU * u3).sin(),
        );
        Rotation([
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - z * w),
                2.0 * (x * z + y * w),
            ],
            [
                2.0 * (x * y + z * w),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - x * w),
            ],
            [
                2.0 * (x * z - y * w),
                2.0 * (y * z + x * w),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ])
    }

    /// R·p.
    pub fn apply(&self, p: &[f64]) -> [f64; 3] {
        let r = &self.0;
        [
            r[0][0] * p[0] + r[0][1] * p[1] + r[0][2] * p[2],
            r[1][0] * p[0] + r[1][1] * p[1] + r[1][2] * p[2],
            r[2][0] * p[0] + r[2][1] * p[1] + r[2][2] * p[2],
        ]
    }

    /// Rotates every point of a set, renormalizing to unit length.
    pub fn rotate(&self, set: &mut PointSet) {
        for p in set.coords.chunks_exact_mut(3) {
            let q = normalize(self.apply(p));
            p.copy_from_slice(&q);
        }
    }
}

/// v/|v|.
pub fn normalize(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

/// Folds a point onto the upper hemisphere through the antipodal map:
/// p if z ≥ 0, else −p. The hemisphere is then a fundamental domain of the
/// projective plane, whose functions are the even functions on S² (§5).
pub fn fold(p: &[f64]) -> [f64; 3] {
    if p[2] >= 0.0 {
        [p[0], p[1], p[2]]
    } else {
        [-p[0], -p[1], -p[2]]
    }
}

/// The largest | |p| − 1 | over a set: how far it is from the unit sphere.
pub fn max_norm_error(set: &PointSet) -> f64 {
    set.points()
        .map(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs())
        .fold(0.0, f64::max)
}
