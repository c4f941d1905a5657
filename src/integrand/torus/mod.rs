//! Integrands on T^d, one file each: the disk and the image on T², the
//! Gaussian, the ball, the box and the product on T^d for d = 1…4.

pub mod axis_box;
pub mod ball;
pub mod disk;
pub mod gaussian;
pub mod image;
mod pixels;
pub mod product;

pub use axis_box::AxisBox;
pub use ball::Ball;
pub use disk::Disk;
pub use gaussian::Gaussian;
pub use image::Image;
pub use pixels::Pixels;

use crate::error::{Error, Param, Result};
use crate::params::{Key, Spec};

/// The key `cx` of the centred integrands (disk, Gaussian, ball, box).
pub const CX: Key = Key {
    name: "cx",
    default: "0.5",
    allowed: "",
};

/// The key `cy` of the centred integrands.
pub const CY: Key = Key {
    name: "cy",
    default: "0.5",
    allowed: "",
};

/// The key `cz` of the centred integrands on T^d, d ≥ 3.
pub const CZ: Key = Key {
    name: "cz",
    default: "0.5",
    allowed: "d >= 3",
};

/// The key `cw` of the centred integrands on T^4.
pub const CW: Key = Key {
    name: "cw",
    default: "0.5",
    allowed: "d = 4",
};

/// The centre's keys, one per axis.
pub const CENTRE_KEYS: [Key; 4] = [CX, CY, CZ, CW];

/// The largest dimension of the integrands on T^d.
pub const MAX_DIM: usize = 4;

/// Refuses a dimension outside 1…[`MAX_DIM`] for `name`: an error naming --dim.
pub fn check_dim(name: &str, dim: usize) -> Result<()> {
    if (1..=MAX_DIM).contains(&dim) {
        Ok(())
    } else {
        Err(Error::param(
            Param::Dim,
            dim,
            format!("{name} is implemented in d = 1 to {MAX_DIM}"),
        ))
    }
}

/// Refuses any dimension but 2 for a 2-D integrand `name`: an error naming --dim.
pub fn only_2d(name: &str, dim: usize) -> Result<()> {
    if dim == 2 {
        Ok(())
    } else {
        Err(Error::param(
            Param::Dim,
            dim,
            format!("{name} is implemented in d = 2"),
        ))
    }
}

/// The centre (cx, cy, cz, cw) from a spec in dimension `dim`: the first
/// `dim` keys, each 0.5 by default; a key of an axis past `dim` is an error
/// naming it (cz in d = 2), not an unknown key. Unused coordinates are 0.5.
pub fn centre(spec: &mut Spec, dim: usize) -> Result<[f64; 4]> {
    let mut c = [0.5; 4];
    for (i, key) in CENTRE_KEYS.iter().enumerate() {
        if i < dim {
            c[i] = spec.f64(key.name, 0.5)?;
        } else if let Some(v) = spec.text(key.name) {
            return Err(Error::param(
                Param::integrand_key(&spec.name, key.name),
                crate::error::excerpt(&v),
                format!(
                    "no value: {} is a centre coordinate for d >= {} and this run has d = {dim} (--dim)",
                    key.name,
                    i + 1
                ),
            ));
        }
    }
    Ok(c)
}
