//! `mcvar reproduce`.

use super::output::{emit, json};
use super::own;
use mcvar::domain::Domain;
use mcvar::experiment::Progress;
use mcvar::experiment::cells::CellStore;
use mcvar::experiment::cornell::{
    CornellStudy, cornell_table, full_cornell, quick_cornell, run_cornell_with,
};
use mcvar::experiment::paper_figures::{Figure, write_figures};
use mcvar::experiment::report::{figures_json, findings_text, report_markdown};
use mcvar::experiment::reproduce::{
    full_figures, full_recipe, full_sphere_recipe, quick_figures, quick_recipe,
    quick_sphere_recipe, results_csv, run_spherical_of, run_torus_of, studies_jsonl, table,
};
use mcvar::experiment::with::{added_text, plan_with, run_sphere_added, run_torus_added};
use mcvar::io::output::{DirLock, create_dir, output_error, sweep_temps, write_file};
use mcvar::sampler::sphere::SphereDomain;
use mcvar::scene::{AoMode, CornellRecipe, png::write_png, reference, render_cornell};
use mcvar::{Error, Result};
use std::path::{Path, PathBuf};

/// Run the convergence study of every sampler on every integrand
///
/// Every sampler on every integrand of each domain, homogenized (shifted on
/// the torus, rotated on S² and H²), then the paper's figures from it (default
/// all), per panel row an SVG with its CSV:
///   fig2        the §7 profiles' model variances, best and worst case, on T²
///               and S²;
///   fig4        per torus sampler: mean spectrum with the paper's and our
///               fitted bounds | Gaussian | disk, each variance with its bounds;
///   fig5        the same on S²: Y_4^0 and the cap;
///   fig6        the paper's two rows: every sampler on the Gaussian, the disk
///               and (c) the HDR image on T²; on Y_4^0, the cap and the
///               environment map on S²; (f) the Cornell box's ambient
///               occlusion, MSE against N. fig6-hemisphere.svg is the same on
///               H²; the HDR panels add the E–10 / S–24 predictions as dashed
///               lines. Also cornell.svg (the Cornell curves in both modes)
///               with cornell/reference.png and each sampler's image at
///               N = 192;
///   cornell-ao  only the Cornell box (fig6 includes it);
/// and figures.json: every slope, the §8 crossing points, every bound pair
/// with how many N have the measured variance inside it. `all` also writes
/// report.md: each numbered claim of the paper beside ours with a verdict.
///
/// --quick: torus N = 16, 64, …, 4096 and sphere N = 12, 48, …, 3072, 1000
/// trials (the optimizing samplers N ≤ 1024 and ≤ 768, 64 trials), the
/// Cornell box at 32 × 32 pixels and N = 12…768; the golden test runs the same
/// studies. Without it, the paper's scale: N up to 65536 (torus) and 49152
/// (sphere), 1000 trials under a budget of 2^24 points per N (256 at
/// 65536, 341 at 49152; the optimizing samplers to 4096 and 3072 under
/// 2^17: 1000 trials to N = 64, then 512, 128 and 100 on T², and spectra
/// from 50 realizations), Figs. 4 and 5 at the
/// paper's N = 16384 and 4096 from 1000 realizations (the optimizing
/// samplers 16 and 100), the Cornell box at 64 × 64 and N up to 3072. How
/// long each takes: benches/README.md.
///
/// It prints the table and writes summary.json, results.csv, studies.jsonl and
/// table.txt under out/reproduce-quick/ (out/reproduce-full/, or --out-dir
/// DIR), each file whole (written to a temporary and renamed into place).
/// Every finished (sampler, integrand, N) cell is kept in DIR/cells/, so an
/// interrupted run, started again with the same folder, resumes where it
/// stopped and ends with the same numbers, bit for bit (the Cornell box's MSE
/// rows are kept the same way); --fresh recomputes every cell. --only runs the
/// named samplers only. A run locks DIR (DIR/.mcvar.lock): a second run on
/// the same folder says so on stderr, waits, then reuses the cells. Each
/// cell holds a checksum; a damaged cell is recomputed, with a note on
/// stderr. The table's columns and markers (*, !, fp-limit) and
/// the JSON files' fields: paper/reference.md.
///
/// --with SPEC (repeatable) adds a sampler of your own, any sampler spec
/// (a registered one with other keys, or points from outside), to every
/// study, figure, crossing search and the report of its domain: on every
/// domain whose builder takes SPEC and where it makes some of the recipe's
/// N (a file of 2-D points: the torus; of unit vectors: S², and H² when all
/// have z ≥ 0; a registered sphere sampler: S² and, folded, H²);
/// torus:SPEC, sphere:SPEC (S² and H²) or hemisphere:SPEC narrow it. Its legend entry is SPEC (cut to
/// 32 characters), its colour black, then dark teal, wine, olive, navy,
/// brown in --with order, none of them a registered sampler's; its Fig. 4
/// or 5 row is fig4-withK.svg / fig5-withK.svg (K its place in the list),
/// with the paper's bound families fitted to its spectrum. An N it cannot
/// make is skipped, a sampler holding fewer realizations than the trials
/// runs that many (at least 4); the table and report say so, and where its
/// points come from. A SPEC already in the run is an error.
///
/// qmc (not part of all): the study of the samplers renderers use (issue
/// 15; paper/qmc.md explains it): jittered, Sobol' (owen, xor, none),
/// Halton (owen, permute, none), Hammersley, Kronecker, rank-1 and PMJ02
/// (owen, none) on the disk, the Gaussian and the product Π 2x_i, shifted
/// and not, N = 16..4096 with --quick (to 65536 without), 1000 trials:
/// E–10 beside the measured and (deterministic sets) the exact real-space
/// variance, §7's rate from each radial profile beside the slope, the
/// shift's cost for scrambled nets, the bias of unshifted deterministic
/// sets, N = 3·2^(m−1), and the Fibonacci against the Korobov lattice.
/// It writes qmc-table.txt, qmc.json, qmc-report.md and the qmc-*.svg
/// figures (each with its CSV) under out/reproduce-qmc-quick/ (or -full/);
/// --only and --with choose its samplers. --shard K/M and the merge work as
/// for the main job, a sampler with all its values being a unit.
///
/// Examples:
///
///     mcvar reproduce --quick                        # the main job
///     mcvar reproduce qmc --quick                    # the renderers' samplers
///     mcvar reproduce fig4 --quick --only jittered,bnot
///     mcvar reproduce fig6 --quick --only jittered --with poisson-disk:rho=0.6
///     mcvar reproduce cornell-ao --quick --out-dir out/cornell
#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// Which figures to write besides the table (fig2, fig4, fig5, fig6, all), or the qmc study.
    #[arg(value_enum, default_value = "all")]
    which: Figure,
    /// The quick recipes (torus N = 16..4096, sphere N = 12..3072, 1000 trials);
    /// without it, the full ones (N up to 65536 and 49152, up to 1000 trials).
    #[arg(long)]
    quick: bool,
    /// Output folder (default out/reproduce-quick or out/reproduce-full).
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
    /// Only these samplers (names as `mcvar list` gives them, comma-separated), on every domain that has them.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Recompute every cell: delete the finished cells an earlier run kept in DIR/cells.
    #[arg(long)]
    fresh: bool,
    /// Add this sampler (any sampler spec; torus:SPEC, sphere:SPEC or hemisphere:SPEC narrow its domains) to every study and figure; repeatable.
    #[arg(long = "with", value_name = "SPEC")]
    with: Vec<String>,
    /// Compute only shard K of M (K/M, 0 <= K < M): its samplers' cells, into DIR/cells, and no figures;
    /// a later run without --shard merges (src/experiment/shard.rs has the assignment).
    #[arg(long, value_name = "K/M")]
    shard: Option<String>,
    /// What a merge does when some shards did not finish: refuse (say which), or compute their cells here.
    #[arg(long, value_enum, default_value = "refuse")]
    missing: Missing,
}

/// What a merge does about unfinished shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Missing {
    /// Refuse, naming the shards that did not finish.
    Refuse,
    /// Compute their cells in this run.
    Compute,
}

/// Every study of the recipes for the samplers `keep` takes and the added
/// `plans`: T² (registered, then added), then S² and H².
fn run_all_studies(
    keep: &dyn Fn(&str) -> bool,
    plans: &[mcvar::experiment::with::WithPlan],
    recipe: &mcvar::experiment::Recipe,
    sphere_recipe: &mcvar::experiment::Recipe,
    progress: &Progress,
) -> Result<Vec<mcvar::experiment::Study>> {
    let mut studies = run_torus_of(keep, recipe, progress, |_| Ok(()))?;
    studies.extend(run_torus_added(plans, progress, |_| Ok(()))?);
    let mut spherical = run_spherical_of(keep, sphere_recipe, progress, |_| Ok(()))?;
    for domain in [SphereDomain::Sphere, SphereDomain::Hemisphere] {
        spherical.extend(run_sphere_added(plans, domain, progress, |_| Ok(()))?);
    }
    // S² (the registered samplers, then the added), then H².
    spherical.sort_by_key(|s| s.domain == Domain::Hemisphere);
    studies.extend(spherical);
    Ok(studies)
}

/// The Cornell box rows of the samplers `keep` takes and of the added
/// `plans` that have S².
fn cornell_of(
    keep: &dyn Fn(&str) -> bool,
    plans: &[mcvar::experiment::with::WithPlan],
    (recipe, ns): (&CornellRecipe, &[usize]),
    progress: &Progress,
    cells: Option<&CellStore>,
) -> Result<Vec<CornellStudy>> {
    let added: Vec<(usize, String)> = plans
        .iter()
        .filter_map(|p| p.sphere.as_ref().map(|d| (d.added.index, p.spec.clone())))
        .collect();
    run_cornell_with(keep, &added, recipe, ns, progress, cells)
}

/// PNGs of the reference and of every sampler's image at the recipe's third
/// N (192), in DIR/cornell/.
fn write_cornell_images(
    dir: &Path,
    recipe: &CornellRecipe,
    ns: &[usize],
    cornell: &[CornellStudy],
    progress: &Progress,
) -> Result<()> {
    let out = dir.join("cornell");
    create_dir(&out)?;
    sweep_temps(&out);
    let png = |name: String, img: &mcvar::scene::AoImage| -> Result<()> {
        write_png(img, &out.join(name))
    };
    png("reference.png".into(), reference(recipe)?.as_ref())?;
    let n = ns[ns.len().min(3) - 1];
    for c in cornell {
        let mode = if c.curve.mode == "sphere" {
            AoMode::Sphere
        } else {
            AoMode::Hemisphere
        };
        // An added sampler's images are withK-…, K its place in the --with list.
        let name = c
            .added
            .map_or_else(|| c.sampler_name.to_string(), |k| format!("with{}", k + 1));
        png(
            format!("{name}-{}-N{n}.png", c.curve.mode),
            &render_cornell(&c.curve.sampler, mode, n, recipe)?,
        )?;
    }
    progress.note(&format!(
        "wrote the Cornell images (N = {n}) in {}",
        out.display()
    ));
    Ok(())
}

/// Shard `shard` of a run split into `units` (src/experiment/shard.rs):
/// `compute` computes the cells of its units into `store`, then its marker
/// DIR/shards/K-of-M.json is written, last. No table, figure or report.
fn run_shard(
    shard: mcvar::experiment::shard::Shard,
    units: &[(String, f64)],
    dir: &Path,
    store: &CellStore,
    progress: &Progress,
    compute: impl FnOnce(&[String]) -> Result<()>,
) -> Result<()> {
    let (mine, cost) = mcvar::experiment::shard::units_of(units, shard);
    let start = std::time::Instant::now();
    progress.note(&format!(
        "shard {}/{}: {}",
        shard.index,
        shard.count,
        if mine.is_empty() {
            "no samplers (more shards than samplers)".to_string()
        } else {
            mine.join(", ")
        }
    ));
    compute(&mine)?;
    let marker = mcvar::experiment::shard::Marker {
        shard: shard.index,
        of: shard.count,
        units: mine,
        cost,
        total_cost: units.iter().map(|u| u.1).sum(),
        cells: store.counts(),
        seconds: start.elapsed().as_secs_f64(),
    };
    let markers = dir.join("shards");
    create_dir(&markers)?;
    emit(Some(&markers.join(shard.marker())), &json(&marker))?;
    progress.note(&format!(
        "shard {}/{} done in {:.1} s ({} cells computed, {} read back); merge with the same command without --shard",
        shard.index, shard.count, marker.seconds, marker.cells.0, marker.cells.1
    ));
    progress.print_profile();
    Ok(())
}

/// The merge's look at DIR/shards (when a sharded run wrote there): it
/// refuses, naming the shards without a marker, or with `--missing
/// compute` says so and lets the run compute their cells; then the cost
/// model against the clock for the finished shards, on stderr and in
/// DIR/shards/balance.txt.
fn check_shards(dir: &Path, missing: Missing, progress: &Progress) -> Result<()> {
    use mcvar::experiment::shard::{balance_text, finished, markers};
    let Some((m, done)) = finished(dir)? else {
        return Ok(());
    };
    let folder = dir.join("shards");
    let absent: Vec<String> = (0..m)
        .filter(|k| !done.contains(k))
        .map(|k| format!("{k}/{m}"))
        .collect();
    if !absent.is_empty() {
        if missing == Missing::Refuse {
            return Err(Error::param(
                own("--missing"),
                "refuse",
                format!(
                    "shard{} {} did not finish (no {}/K-of-{m}.json): rerun {} with --shard, \
                     or pass --missing compute to compute the missing cells in this run",
                    if absent.len() == 1 { "" } else { "s" },
                    absent.join(", "),
                    folder.display(),
                    if absent.len() == 1 { "it" } else { "them" }
                ),
            ));
        }
        progress.note(&format!(
            "shards {} did not finish: computing their cells here",
            absent.join(", ")
        ));
    }
    let text = balance_text(&markers(dir, m, &done));
    write_file(folder.join("balance.txt"), &text)?;
    progress.note(&format!(
        "the shards' predicted cost against their measured time ({}):\n{}",
        folder.join("balance.txt").display(),
        text.trim_end()
    ));
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    if a.which == Figure::Qmc {
        return run_qmc_study(a);
    }
    let shard = a
        .shard
        .as_deref()
        .map(|t| mcvar::experiment::shard::Shard::parse(t, own("--shard")))
        .transpose()?;
    let scales = if a.quick {
        quick_figures()
    } else {
        full_figures()
    };
    let (mut recipe, mut sphere_recipe) = if a.quick {
        (quick_recipe(), quick_sphere_recipe())
    } else {
        (full_recipe(), full_sphere_recipe())
    };
    if let Some(bad) = a.only.iter().find(|n| !mcvar::sampler::is_registered(n)) {
        return Err(Error::param(
            own("--only"),
            bad,
            "sampler names as `mcvar list` gives them, comma-separated",
        ));
    }
    let keep = |name: &str| a.only.is_empty() || a.only.iter().any(|o| o == name);
    // Every --with spec resolved (domain, N, trials) before anything is written.
    let mut plans = plan_with(&a.with, &own("--with"), &keep, &recipe, &sphere_recipe)?;
    let default_dir = if a.quick {
        "out/reproduce-quick"
    } else {
        "out/reproduce-full"
    };
    let dir = a.out_dir.unwrap_or_else(|| PathBuf::from(default_dir));
    create_dir(&dir)?;
    // One run at a time on a folder: a second one waits here, then reuses
    // the first one's cells.
    let _lock = DirLock::acquire(&dir, |note| eprintln!("mcvar: {note}"))?;
    sweep_temps(&dir);
    let csv = dir.join("results.csv");
    let jsonl = dir.join("studies.jsonl");
    // Written whole at the end (from the studies), never appended; the
    // cells keep finished work for a resumed run.
    for p in [&csv, &jsonl] {
        if p.exists() {
            std::fs::remove_file(p).map_err(|e| output_error(p, e))?;
        }
    }
    // Finished cells are kept as they finish: an interrupted run, started
    // again with the same folder, resumes where it stopped.
    let cells = dir.join("cells");
    let markers = dir.join("shards");
    if a.fresh {
        for d in [&cells, &markers] {
            if d.exists() {
                std::fs::remove_dir_all(d).map_err(|e| output_error(d, e))?;
            }
        }
    }
    sweep_temps(&cells);
    recipe.cells = Some(CellStore::new(&cells));
    sphere_recipe.cells = recipe.cells.clone();
    for p in &mut plans {
        for d in [&mut p.torus, &mut p.sphere, &mut p.hemisphere]
            .into_iter()
            .flatten()
        {
            d.recipe.cells = recipe.cells.clone();
        }
    }
    let progress = Progress::new(!a.quiet);
    let (cornell_recipe, cornell_n) = if a.quick {
        quick_cornell()
    } else {
        full_cornell()
    };
    let units = mcvar::experiment::shard::paper_units(&keep, &plans, &recipe, &sphere_recipe);
    if let Some(shard) = shard {
        let store = recipe.cells.clone().expect("set above");
        return run_shard(shard, &units, &dir, &store, &progress, |mine| {
            let keep_mine = |name: &str| keep(name) && mine.iter().any(|m| m == name);
            plans.retain(|p| mine.contains(&format!("with:{}", p.spec)));
            if a.which != Figure::CornellAo {
                run_all_studies(&keep_mine, &plans, &recipe, &sphere_recipe, &progress)?;
            }
            if a.which.includes(Figure::CornellAo) {
                cornell_of(
                    &keep_mine,
                    &plans,
                    (&cornell_recipe, &cornell_n),
                    &progress,
                    recipe.cells.as_ref(),
                )?;
            }
            Ok(())
        });
    }
    check_shards(&dir, a.missing, &progress)?;
    let mut studies = Vec::new();
    if a.which != Figure::CornellAo {
        studies = run_all_studies(&keep, &plans, &recipe, &sphere_recipe, &progress)?;
        write_file(&csv, results_csv(&studies))?;
        write_file(&jsonl, studies_jsonl(&studies))?;
    }
    let mut cornell = Vec::new();
    if a.which.includes(Figure::CornellAo) {
        cornell = cornell_of(
            &keep,
            &plans,
            (&cornell_recipe, &cornell_n),
            &progress,
            recipe.cells.as_ref(),
        )?;
        write_cornell_images(&dir, &cornell_recipe, &cornell_n, &cornell, &progress)?;
    }
    let summary = dir.join("summary.json");
    emit(
        Some(&summary),
        &json(&serde_json::json!({
            "recipe": recipe, "sphere_recipe": sphere_recipe, "studies": studies,
            "cornell_recipe": format!("{cornell_recipe:?}"), "cornell_n": cornell_n, "cornell": cornell,
        })),
    )?;
    let (crossings, bounds) = write_figures(
        a.which,
        &dir,
        &studies,
        &cornell,
        (&recipe, scales[0]),
        (&sphere_recipe, scales[1]),
        &progress,
    )?;
    emit(
        Some(&dir.join("figures.json")),
        &json(&figures_json(&studies, &cornell, &crossings, &bounds)),
    )?;
    let mut text = table(&studies);
    text.push_str(&added_text(&studies));
    if !cornell.is_empty() {
        text.push_str(&cornell_table(&cornell));
    }
    text.push_str(&findings_text(&crossings, &bounds));
    emit(Some(&dir.join("table.txt")), &text)?;
    if a.which == Figure::All {
        let name = if a.quick { "quick" } else { "full" };
        emit(
            Some(&dir.join("report.md")),
            &report_markdown(
                name,
                &studies,
                &cornell,
                (&cornell_recipe, &cornell_n),
                &crossings,
                &bounds,
            ),
        )?;
    }
    emit(None, &text)?;
    progress.note(&format!(
        "wrote {}, {}, {} and table.txt",
        summary.display(),
        csv.display(),
        jsonl.display()
    ));
    progress.print_profile();
    Ok(())
}

/// `mcvar reproduce qmc`: the study of [`mcvar::experiment::qmc`], its
/// tables, figures, JSON and report in DIR (default out/reproduce-qmc-quick
/// or out/reproduce-qmc-full).
fn run_qmc_study(a: Args) -> Result<()> {
    use mcvar::experiment::qmc::{
        full_qmc, qmc_samplers, qmc_table, qmc_units, quick_qmc, run_qmc_with,
    };
    let shard = a
        .shard
        .as_deref()
        .map(|t| mcvar::experiment::shard::Shard::parse(t, own("--shard")))
        .transpose()?;
    let recipe = if a.quick { quick_qmc() } else { full_qmc() };
    let samplers = qmc_samplers(&a.only, &a.with, &own("--with"))?;
    if samplers.is_empty() {
        return Err(Error::param(
            own("--only"),
            a.only.join(","),
            format!(
                "names of the study's samplers: {}",
                mcvar::experiment::qmc::QMC_SAMPLERS.join(", ")
            ),
        ));
    }
    let default_dir = if a.quick {
        "out/reproduce-qmc-quick"
    } else {
        "out/reproduce-qmc-full"
    };
    let dir = a.out_dir.unwrap_or_else(|| PathBuf::from(default_dir));
    create_dir(&dir)?;
    let _lock = DirLock::acquire(&dir, |note| eprintln!("mcvar: {note}"))?;
    sweep_temps(&dir);
    let cells = dir.join("cells");
    if a.fresh {
        for d in [&cells, &dir.join("shards")] {
            if d.exists() {
                std::fs::remove_dir_all(d).map_err(|e| output_error(d, e))?;
            }
        }
    }
    sweep_temps(&cells);
    let progress = Progress::new(!a.quiet);
    let store = CellStore::new(&cells);
    if let Some(shard) = shard {
        // The units are the study's samplers (each with its profile, exact
        // variances, Walsh predictions; rank-1 with the lattice rows).
        let units = qmc_units(&recipe, &samplers)?;
        return run_shard(shard, &units, &dir, &store, &progress, |mine| {
            run_qmc_with(&recipe, mine, Some(store.clone()), &progress).map(|_| ())
        });
    }
    check_shards(&dir, a.missing, &progress)?;
    let study = run_qmc_with(&recipe, &samplers, Some(store), &progress)?;
    let text = qmc_table(&study);
    emit(Some(&dir.join("qmc.json")), &json(&study))?;
    mcvar::experiment::qmc_report::write_qmc_figures(&dir, &study)?;
    emit(
        Some(&dir.join("qmc-report.md")),
        &mcvar::experiment::qmc_report::qmc_report(&study),
    )?;
    emit(Some(&dir.join("qmc-table.txt")), &text)?;
    emit(None, &text)?;
    progress.note(&format!(
        "wrote qmc.json, qmc-table.txt, qmc-report.md and the figures in {}",
        dir.display()
    ));
    progress.print_profile();
    Ok(())
}
