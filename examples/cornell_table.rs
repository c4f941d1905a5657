//! Prints the Fig. 6(f) table: the MSE of every sphere sampler's Cornell AO
//! image against the reference, per N and mode, with render times and the
//! fitted slopes. `cargo run --example cornell_table [--full] [N ...]`
//! (default the quick recipe and N = 12, 48, 192, 768). `--reference-error`
//! also renders the reference with the next seed: half the MSE between the
//! two estimates the reference's own mean squared error, the floor under
//! every curve.

use mcvar::experiment::cornell::cornell_convergence;
use mcvar::experiment::progress::Progress;
use mcvar::sampler::sphere::REGISTRY as SPHERE_SAMPLERS;
use mcvar::scene::reference::reference;
use mcvar::scene::{AoMode, CornellRecipe};
use std::time::Instant;

fn main() -> mcvar::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let recipe = if args.iter().any(|a| a == "--full") {
        CornellRecipe::full()
    } else {
        CornellRecipe::quick()
    };
    let mut ns: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    if ns.is_empty() {
        ns = vec![12, 48, 192, 768];
    }
    let start = Instant::now();
    reference(&recipe)?;
    println!(
        "reference {}x{}, {} rays: {:.1} s (0 when cached)",
        recipe.width,
        recipe.height,
        recipe.reference_rays,
        start.elapsed().as_secs_f64()
    );
    if args.iter().any(|a| a == "--reference-error") {
        let a = reference(&recipe)?;
        let other = CornellRecipe {
            seed: recipe.seed + 1,
            ..recipe
        };
        let b = mcvar::scene::reference::compute_reference(&other)?;
        let (mse, se) = mcvar::scene::image_mse(&a, &b)?;
        println!(
            "reference mean squared error (half the MSE between seeds): {:.2e} ± {:.1e}",
            mse / 2.0,
            se / 2.0
        );
        return Ok(());
    }
    let progress = Progress::new(true);
    println!("| sampler | mode | N | MSE | se | render s |");
    println!("|---|---|---|---|---|---|");
    let mut slopes = Vec::new();
    for mode in [AoMode::Sphere, AoMode::Hemisphere] {
        for info in SPHERE_SAMPLERS {
            let curve = cornell_convergence(info.name, mode, &ns, &recipe, Some(&progress), None)?;
            for r in &curve.rows {
                println!(
                    "| {} | {} | {} | {:.3e} | {:.1e} | {:.2} |",
                    info.name,
                    mode.name(),
                    r.n,
                    r.mse,
                    r.se,
                    r.seconds
                );
            }
            slopes.push((info.name, mode.name(), curve.slope));
        }
    }
    println!("\n| sampler | mode | slope | se |");
    println!("|---|---|---|---|");
    for (name, mode, s) in slopes {
        match s {
            Some(s) => println!(
                "| {name} | {mode} | {:.2} | {:.2} |",
                s.value,
                s.se.unwrap_or(f64::NAN)
            ),
            None => println!("| {name} | {mode} | - | - |"),
        }
    }
    println!("total {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
