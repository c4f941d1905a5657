//! The Cornell box of §8 (Fig. 6(f)), from the measured geometry shipped in
//! `paper/data/cornell-box.txt` (Cornell University Program of Computer
//! Graphics, "Cornell Box Data"; millimetres, y up, the camera looks along +z).
//!
//! Each line `name x y z x y z x y z x y z` is a quad, corners in order.
//! Quads become two triangles (a, b, c) and (a, c, d): the measured quads are
//! slightly non-planar (the red wall's corners are off one plane by a few mm),
//! so no single plane would fit them. A name ending in `_block_top` is the
//! top of a block standing on the floor: its four side faces drop straight
//! down from the top's edges to y = 0 (the bottom touches the floor and is
//! never seen, so it is not modelled). The light quad is skipped: it is
//! coplanar with the ceiling (y = 548.8) and inside it, so for ambient
//! occlusion it *is* ceiling; modelling it would only add a coplanar
//! duplicate. The front of the box (z = 0) is open.

use super::raycast::{Ray, Scene, Triangle};
use super::vec3::{V3, add, cross, normalize, scale};
use crate::error::{Error, Result};

/// The shipped geometry file.
pub const CORNELL_TEXT: &str = include_str!("../../paper/data/cornell-box.txt");

/// The name under which the shipped file is reported in parse errors.
const SHIPPED: &str = "paper/data/cornell-box.txt";

/// A pinhole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The eye.
    pub position: V3,
    /// The unit viewing direction.
    pub forward: V3,
    /// The unit up vector, orthogonal to `forward`.
    pub up: V3,
    /// The vertical field of view, degrees.
    pub vfov_degrees: f64,
}

impl Camera {
    /// The camera of the shipped file's comment line: position
    /// (278, 273, −800), looking along +z, up +y, vertical field of view
    /// 39.3077° (Cornell Box Data).
    pub fn cornell() -> Self {
        Camera {
            position: [278.0, 273.0, -800.0],
            forward: [0.0, 0.0, 1.0],
            up: [0.0, 1.0, 0.0],
            vfov_degrees: 39.3077,
        }
    }

    /// The primary ray through the centre of pixel (`col`, `row`) of a
    /// `width` × `height` image, row 0 at the top, square pixels. The image's
    /// right is forward × up (for the Cornell camera −x, so the red wall,
    /// x ≈ 556, is on the left, as in the published images). The direction
    /// is unit.
    pub fn primary_ray(&self, col: usize, row: usize, width: usize, height: usize) -> Ray {
        let t = (self.vfov_degrees.to_radians() / 2.0).tan();
        let aspect = width as f64 / height as f64;
        let sx = (2.0 * (col as f64 + 0.5) / width as f64 - 1.0) * t * aspect;
        let sy = (1.0 - 2.0 * (row as f64 + 0.5) / height as f64) * t;
        let right = cross(self.forward, self.up);
        let dir = normalize(add(self.forward, add(scale(right, sx), scale(self.up, sy))));
        Ray {
            origin: self.position,
            dir,
        }
    }
}

/// A parsed quad.
#[derive(Debug, Clone, PartialEq)]
pub struct Quad {
    /// Its name in the file.
    pub name: String,
    /// The corners, in order.
    pub corners: [V3; 4],
}

/// The quads of a geometry text, in file order, with the line-numbered error
/// of the first malformed line. `source` names the text in errors.
pub fn parse_quads(text: &str, source: &str) -> Result<Vec<Quad>> {
    let mut quads = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |message: String| Error::Input {
            path: source.to_string(),
            message: format!("line {}: {message}", k + 1),
        };
        let mut words = line.split_whitespace();
        let name = words.next().unwrap_or_default().to_string();
        let values: Vec<&str> = words.collect();
        if values.len() != 12 {
            return Err(bad(format!(
                "`{name}` has {} numbers; a quad is 4 corners of 3 coordinates (12 numbers)",
                values.len()
            )));
        }
        let mut c = [0.0; 12];
        for (slot, w) in c.iter_mut().zip(&values) {
            *slot = w
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("`{w}` is not a finite number")))?;
        }
        let corners = [
            [c[0], c[1], c[2]],
            [c[3], c[4], c[5]],
            [c[6], c[7], c[8]],
            [c[9], c[10], c[11]],
        ];
        quads.push(Quad { name, corners });
    }
    Ok(quads)
}

/// The two triangles of a quad: (a, b, c) and (a, c, d).
fn push_quad(tris: &mut Vec<Triangle>, q: [V3; 4]) {
    tris.push(Triangle {
        v: [q[0], q[1], q[2]],
    });
    tris.push(Triangle {
        v: [q[0], q[2], q[3]],
    });
}

/// The scene of a geometry text (see the module docs for the rules).
pub fn from_text(text: &str) -> Result<Scene> {
    scene_of(text, "geometry text")
}

fn scene_of(text: &str, source: &str) -> Result<Scene> {
    let mut triangles = Vec::new();
    for q in parse_quads(text, source)? {
        if q.name == "light" {
            continue;
        }
        push_quad(&mut triangles, q.corners);
        if q.name.ends_with("_block_top") {
            for k in 0..4 {
                let (a, b) = (q.corners[k], q.corners[(k + 1) % 4]);
                push_quad(&mut triangles, [a, b, [b[0], 0.0, b[2]], [a[0], 0.0, a[2]]]);
            }
        }
    }
    Ok(Scene { triangles })
}

/// The Cornell box from the shipped file: 5 walls × 2 + 2 blocks × 10 = 30 triangles.
pub fn cornell_scene() -> Result<Scene> {
    scene_of(CORNELL_TEXT, SHIPPED)
}
