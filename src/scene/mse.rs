//! The MSE of a sampler's AO image against the reference (Fig. 6(f)'s
//! ordinate); its convergence in N is [`crate::experiment::cornell`]'s.

use super::reference::reference;
use super::render::{AoImage, AoMode, CornellRecipe, render_cornell};
use crate::error::{Error, Param, Result};
use serde::Serialize;
use std::time::Instant;

/// One point of the convergence curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct MseRow {
    /// Points per pixel.
    pub n: usize,
    /// Mean over the hit pixels of (AO_N − AO_ref)².
    pub mse: f64,
    /// Its standard error, sd of the per-pixel squared errors / √pixels.
    pub se: f64,
    /// Render time (not counting the reference), seconds.
    pub seconds: f64,
}

/// (mean, standard error) of the squared errors of `img` against `reference`
/// over the pixels both define, summed in pixel order (so the value does not
/// depend on the thread count).
pub fn image_mse(img: &AoImage, reference: &AoImage) -> Result<(f64, f64)> {
    if (img.width, img.height) != (reference.width, reference.height) {
        return Err(Error::param(
            Param::ImageSize,
            format!("{}x{}", img.width, img.height),
            format!("the reference's {}x{}", reference.width, reference.height),
        ));
    }
    let e: Vec<f64> = img
        .values
        .iter()
        .zip(&reference.values)
        .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).powi(2)))
        .collect();
    let m = e.len() as f64;
    if e.is_empty() {
        return Ok((0.0, 0.0));
    }
    let mean = e.iter().sum::<f64>() / m;
    let var = if e.len() > 1 {
        e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1.0)
    } else {
        0.0
    };
    Ok((mean, (var / m).sqrt()))
}

/// The MSE row of `spec` at N in `mode`.
pub fn cornell_mse(spec: &str, mode: AoMode, n: usize, recipe: &CornellRecipe) -> Result<MseRow> {
    let reference = reference(recipe)?;
    let start = Instant::now();
    let img = render_cornell(spec, mode, n, recipe)?;
    let seconds = start.elapsed().as_secs_f64();
    let (mse, se) = image_mse(&img, &reference)?;
    Ok(MseRow {
        n,
        mse,
        se,
        seconds,
    })
}
