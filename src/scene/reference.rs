//! The reference image of §8: at each primary hit, 2k² secondary rays from
//! a jittered k × 2k grid mapped cosine-weighted ([`ao_jittered`]; the paper
//! uses "32k secondary rays … sampled via a jittered sampling pattern"),
//! pixel p's jitter from the stream (seed, `cornell/reference`, 2k², p).
//!
//! It is the slow part of every Cornell experiment and is needed again by
//! every N and sampler, so it is cached in memory and on disk: one file per
//! recipe in the `cornell-reference-v1` folder beside the point-set cache
//! (`sampler::cache::default_dir`; `MCVAR_CACHE_DIR=off` turns it off),
//! named by a hash of a key that spells out every parameter and
//! [`REFERENCE_VERSION`]. The file holds the key itself (a hash collision is
//! a miss), the values as little-endian f64 (NaN for a missed pixel) and an
//! FNV-1a checksum: a short, corrupt or foreign file is a miss and is
//! rewritten. Files are written whole through [`crate::io::output`].

use super::ao::{ao_jittered, visible};
use super::cornell::cornell_scene;
use super::render::{AoImage, CornellRecipe, shading_points};
use crate::error::Result;
use crate::rng::{fnv1a64, stream};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, LazyLock, Mutex};

/// Changes whenever the code changes the reference's values (geometry,
/// camera, estimator, streams), so an old file is never read as new.
pub const REFERENCE_VERSION: &str = "cornell-reference-1";

const MAGIC: &[u8; 8] = b"MCVARCB1";

/// The cache key: every parameter the reference depends on.
fn key(recipe: &CornellRecipe) -> String {
    format!(
        "{REFERENCE_VERSION} width={} height={} radius={:e} seed={} rays={}",
        recipe.width, recipe.height, recipe.radius, recipe.seed, recipe.reference_rays
    )
}

/// Computes the reference without any cache.
pub fn compute_reference(recipe: &CornellRecipe) -> Result<AoImage> {
    recipe.check()?;
    let (rows, cols) = recipe.reference_grid()?;
    let scene = cornell_scene()?;
    let rays = recipe.reference_rays as u64;
    let values = shading_points(&scene, recipe)
        .par_iter()
        .enumerate()
        .map(|(p, sp)| {
            sp.map(|sp| {
                let mut rng = stream(recipe.seed, "cornell/reference", rays, p as u64);
                ao_jittered(sp.n, rows, cols, &mut rng, |w| {
                    visible(&scene, &sp, w, recipe.radius)
                })
            })
        })
        .collect();
    Ok(AoImage {
        width: recipe.width,
        height: recipe.height,
        values,
    })
}

static MEMORY: LazyLock<Mutex<HashMap<String, Arc<AoImage>>>> =
    LazyLock::new(|| Mutex::new(HashMap::new()));

/// The folder of reference files, when the disk cache is on.
pub fn reference_dir() -> Option<PathBuf> {
    crate::sampler::cache::default_dir().map(|d| d.with_file_name("cornell-reference-v1"))
}

/// The reference image of `recipe`, from the memory cache, else the disk
/// cache in `dir`, else computed (and stored in both).
pub fn reference_in(recipe: &CornellRecipe, dir: Option<&std::path::Path>) -> Result<Arc<AoImage>> {
    recipe.check()?;
    let k = key(recipe);
    if let Some(img) = MEMORY.lock().unwrap_or_else(|e| e.into_inner()).get(&k) {
        return Ok(img.clone());
    }
    let img = match dir.and_then(|d| load(d, recipe)) {
        Some(img) => img,
        None => {
            let img = compute_reference(recipe)?;
            if let Some(d) = dir {
                store(d, recipe, &img);
            }
            img
        }
    };
    let img = Arc::new(img);
    MEMORY
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(k, img.clone());
    Ok(img)
}

/// The reference image of `recipe`, cached in memory and in [`reference_dir`].
pub fn reference(recipe: &CornellRecipe) -> Result<Arc<AoImage>> {
    reference_in(recipe, reference_dir().as_deref())
}

/// The file of `recipe`'s reference in `dir`.
pub fn reference_path(dir: &std::path::Path, recipe: &CornellRecipe) -> PathBuf {
    dir.join(format!("{:016x}.bin", fnv1a64(key(recipe).as_bytes())))
}

/// The reference stored in `dir` for `recipe`, if a whole, matching file is there.
pub fn load(dir: &std::path::Path, recipe: &CornellRecipe) -> Option<AoImage> {
    read(&reference_path(dir, recipe), &key(recipe), recipe)
}

/// Stores `img` as `recipe`'s reference in `dir`, best effort.
pub fn store(dir: &std::path::Path, recipe: &CornellRecipe, img: &AoImage) {
    write(&reference_path(dir, recipe), &key(recipe), img);
}

fn encode(k: &str, img: &AoImage) -> Vec<u8> {
    let mut b = Vec::with_capacity(24 + k.len() + 8 * img.values.len());
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&(k.len() as u64).to_le_bytes());
    b.extend_from_slice(k.as_bytes());
    for v in &img.values {
        b.extend_from_slice(&v.unwrap_or(f64::NAN).to_le_bytes());
    }
    let sum = fnv1a64(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

fn read(path: &std::path::Path, k: &str, recipe: &CornellRecipe) -> Option<AoImage> {
    let b = std::fs::read(path).ok()?;
    let head = 16 + k.len();
    let len = head + 8 * recipe.pixels() + 8;
    if b.len() != len || &b[..8] != MAGIC || &b[16..head] != k.as_bytes() {
        return None;
    }
    let (body, sum) = b.split_at(len - 8);
    if fnv1a64(body).to_le_bytes() != sum {
        return None;
    }
    let values = body[head..]
        .chunks_exact(8)
        .map(|c| {
            let v = f64::from_le_bytes(c.try_into().expect("8 bytes"));
            (!v.is_nan()).then_some(v)
        })
        .collect();
    Some(AoImage {
        width: recipe.width,
        height: recipe.height,
        values,
    })
}

/// Best effort: a cache that cannot be written costs time only, and leaves
/// no temporary (see [`crate::io::output`]); the temporaries of killed runs
/// are swept on the first write of a process.
fn write(path: &std::path::Path, k: &str, img: &AoImage) {
    static SWEPT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let Some(dir) = path.parent() else { return };
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    if !SWEPT.swap(true, std::sync::atomic::Ordering::Relaxed) {
        crate::io::output::sweep_temps(dir);
    }
    let _ = crate::io::output::write_file(path, encode(k, img));
}
