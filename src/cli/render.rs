//! `mcvar render cornell`: an ambient-occlusion image of the Cornell box
//! (§8, Fig. 6(f)) as a PNG, with its MSE against the jittered reference.

use clap::ValueEnum;
use mcvar::io::output::{OutputFile, sweep_beside};
use mcvar::scene::png::encode_png;
use mcvar::scene::reference::reference;
use mcvar::scene::{AoMode, CornellRecipe, image_mse, render_cornell};
use mcvar::{Error, Param, Result};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SceneName {
    /// The Cornell box (paper/data/cornell-box.txt).
    Cornell,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Mode {
    /// The paper's: a sphere pattern rotated at random per pixel, the visible half kept.
    Sphere,
    /// The folded (hemisphere) pattern, turned about the normal at random per pixel.
    Hemisphere,
}

/// Render a scene (the Cornell box of §8) with a sphere sampler, as a PNG, with its MSE
///
/// The ambient-occlusion image of the Cornell box of §8 (Fig. 6(f); geometry
/// from paper/data/cornell-box.txt) as an 8-bit sRGB grayscale PNG, with its
/// MSE against the jittered reference (default 32768 rays per pixel) and the
/// render time. One primary ray per pixel centre (64 × 64 by default); pixels
/// that look past the box are black and left out of the MSE. --mode sphere is
/// the paper's (a sphere pattern, rotated at random per pixel, its visible
/// half kept); hemisphere uses the folded pattern. Pixels share a pool of R
/// realizations (p mod R), each with its own rotation; the default occlusion
/// radius is infinite (only the open front lets rays escape, so the whole box
/// is noisy). The reference is cached on disk next to the point-set cache.
/// examples/cornell_table.rs prints the MSE table and slopes of every sphere
/// sampler.
///
/// Example:
///
///     $ mcvar render cornell --sampler ccvt --n 48 --mode hemisphere --width 32 --height 32 --out ccvt48.png
///     cornell ccvt hemisphere N=48 32x32: MSE 8.1916e-4 ± 4.0e-5 against the reference (32768 rays per pixel, 0.00 s); render 0.06 s; wrote ccvt48.png
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// The scene.
    #[arg(value_enum)]
    scene: SceneName,
    /// The sphere sampler, NAME[:key=value,...] (see `mcvar list`), or `reference`
    /// for the reference image (jittered, --reference-rays per pixel).
    #[arg(long)]
    sampler: String,
    /// Directions per pixel (not used by the reference).
    #[arg(long)]
    n: Option<usize>,
    /// The PNG file to write.
    #[arg(long)]
    out: PathBuf,
    /// How directions are drawn.
    #[arg(long, value_enum, default_value = "sphere")]
    mode: Mode,
    /// Image width, pixels.
    #[arg(long, default_value_t = CornellRecipe::full().width)]
    width: usize,
    /// Image height, pixels.
    #[arg(long, default_value_t = CornellRecipe::full().height)]
    height: usize,
    /// The seed of every stream.
    #[arg(long, default_value_t = CornellRecipe::full().seed)]
    seed: u64,
    /// The occlusion radius in mm, or inf.
    #[arg(long, default_value_t = CornellRecipe::full().radius)]
    radius: f64,
    /// Realizations in the pool that pixels share (pixel p uses p mod R).
    #[arg(long, default_value_t = CornellRecipe::full().pool)]
    pool: usize,
    /// Secondary rays per pixel of the reference, 2k².
    #[arg(long, default_value_t = CornellRecipe::full().reference_rays)]
    reference_rays: usize,
}

pub fn run(a: Args) -> Result<()> {
    let SceneName::Cornell = a.scene;
    let recipe = CornellRecipe {
        width: a.width,
        height: a.height,
        radius: a.radius,
        seed: a.seed,
        reference_rays: a.reference_rays,
        pool: a.pool,
    };
    recipe.check()?;
    let mode = match a.mode {
        Mode::Sphere => AoMode::Sphere,
        Mode::Hemisphere => AoMode::Hemisphere,
    };
    let is_reference = a.sampler == "reference";
    let n = match (is_reference, a.n) {
        (true, _) => None,
        (false, Some(n)) => Some(n),
        (false, None) => {
            return Err(Error::param(
                Param::N,
                "missing",
                "directions per pixel, required unless --sampler reference",
            ));
        }
    };
    if let Some(n) = n {
        // Fail on a bad sampler or N before the (slow) reference.
        mcvar::scene::render::mode_sampler(&a.sampler, mode, n)?;
    }
    // And on a render over the memory budget or the work cap.
    mcvar::scene::render::check_budget(n, &recipe)?;
    // Create the output's temporary first, so that an unwritable path
    // (a missing, read-only or non-directory folder) fails (exit 1) before
    // the slow reference; the PNG is renamed into place once it is whole.
    let out_name = a.out.display().to_string();
    sweep_beside(&a.out);
    let mut file = OutputFile::create(&a.out)?;
    let start = Instant::now();
    let reference_img = reference(&recipe)?;
    let reference_seconds = start.elapsed().as_secs_f64();
    let (w, h) = (recipe.width, recipe.height);
    match n {
        None => {
            file.write_bytes(&encode_png(&reference_img)?)?;
            file.commit()?;
            println!(
                "cornell reference {w}x{h}, {} jittered rays per pixel: {reference_seconds:.2} s (cached after the first run); wrote {out_name}",
                recipe.reference_rays
            );
        }
        Some(n) => {
            let start = Instant::now();
            let img = render_cornell(&a.sampler, mode, n, &recipe)?;
            let seconds = start.elapsed().as_secs_f64();
            let (mse, se) = image_mse(&img, &reference_img)?;
            file.write_bytes(&encode_png(&img)?)?;
            file.commit()?;
            println!(
                "cornell {} {} N={n} {w}x{h}: MSE {mse:.4e} ± {se:.1e} against the reference ({} rays per pixel, {reference_seconds:.2} s); render {seconds:.2} s; wrote {out_name}",
                a.sampler,
                mode.name(),
                recipe.reference_rays
            );
        }
    }
    Ok(())
}
