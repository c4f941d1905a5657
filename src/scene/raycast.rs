//! Ray casting against a list of triangles: Möller–Trumbore intersection
//! (Möller & Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection",
//! JGT 2(1), 1997), nearest hit and any-hit occlusion.
//!
//! The search is brute force over every triangle. The Cornell box has 30
//! triangles; a BVH would save at most a constant factor of a few on a scene
//! this small (its traversal costs a handful of box tests per ray) while
//! adding a build step and a second code path to verify, so we model no more
//! than the scene needs.

use super::vec3::{V3, add, cross, dot, normalize, scale, sub};

/// Hits closer than this (mm) are ignored, so a ray never finds the surface
/// it starts on through rounding.
pub const T_MIN: f64 = 1e-9;

/// A ray o + t·d, t > 0; `dir` need not be unit, distances are in units of |dir|.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// The origin.
    pub origin: V3,
    /// The direction.
    pub dir: V3,
}

impl Ray {
    /// The point at parameter t.
    pub fn at(&self, t: f64) -> V3 {
        add(self.origin, scale(self.dir, t))
    }
}

/// A triangle, two-sided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// The corners.
    pub v: [V3; 3],
}

impl Triangle {
    /// The ray parameter t > [`T_MIN`] where `ray` crosses the triangle, by
    /// Möller–Trumbore (barycentric coordinates from Cramer's rule; no
    /// back-face culling). None for a miss or a ray parallel to the plane.
    pub fn intersect(&self, ray: &Ray) -> Option<f64> {
        let e1 = sub(self.v[1], self.v[0]);
        let e2 = sub(self.v[2], self.v[0]);
        let p = cross(ray.dir, e2);
        let det = dot(e1, p);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let s = sub(ray.origin, self.v[0]);
        let u = dot(s, p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = cross(s, e1);
        let v = dot(ray.dir, q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = dot(e2, q) * inv;
        (t > T_MIN).then_some(t)
    }

    /// The unit geometric normal e1 × e2 (orientation follows the corner order).
    pub fn normal(&self) -> V3 {
        normalize(cross(sub(self.v[1], self.v[0]), sub(self.v[2], self.v[0])))
    }
}

/// The nearest hit of a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// The ray parameter (the distance, for a unit direction).
    pub t: f64,
    /// The hit point.
    pub point: V3,
    /// The unit geometric normal, oriented toward the ray's origin (n·d < 0).
    pub normal: V3,
    /// Which triangle.
    pub triangle: usize,
}

/// A scene: a list of triangles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// The triangles.
    pub triangles: Vec<Triangle>,
}

impl Scene {
    /// The nearest hit along `ray`, if any.
    pub fn nearest(&self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<(f64, usize)> = None;
        for (k, tri) in self.triangles.iter().enumerate() {
            if let Some(t) = tri.intersect(ray)
                && best.is_none_or(|(b, _)| t < b)
            {
                best = Some((t, k));
            }
        }
        best.map(|(t, k)| {
            let n = self.triangles[k].normal();
            let normal = if dot(n, ray.dir) > 0.0 {
                scale(n, -1.0)
            } else {
                n
            };
            Hit {
                t,
                point: ray.at(t),
                normal,
                triangle: k,
            }
        })
    }

    /// True when some triangle crosses `ray` at T_MIN < t < `t_max` (any
    /// hit: the search stops at the first).
    pub fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.triangles
            .iter()
            .any(|tri| tri.intersect(ray).is_some_and(|t| t < t_max))
    }
}
