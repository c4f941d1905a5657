//! The paper's figures from finished studies: one SVG and one CSV per panel
//! row of Figs. 2, 4, 5 and 6, the bounds of Figs. 4 and 5 beside ours, and
//! the crossing points of §8. Which samplers have a Fig. 4/5 panel, and its
//! bounds, their descriptors say ([`crate::sampler::descriptor`]); studies
//! are found by the descriptor names they carry, not by spec strings.

use crate::domain::{Domain, SphereDomain};
use crate::error::Result;
use crate::experiment::cornell::CornellStudy;
use crate::experiment::figures::{
    Crossing, comparison_chart, comparison_chart_with_predictions, crossing, sampler_row,
    sphere_profile, sphere_profile_by, torus_pcf_panel, torus_profile, torus_profile_by,
};
use crate::experiment::figures::{FigureScale, SpectrumPanel};
use crate::experiment::{Progress, Recipe, Study};
use crate::integrand::sphere::sphere_integrand;
use crate::integrand::sphere::{cap, envmap, sh};
use crate::integrand::torus::{disk, gaussian, image};
use crate::integrand::torus_integrand;
use crate::plot::{Chart, write_csv, write_svg, write_svg_grid, write_svg_grid_linear};
use crate::plot::{Series, Style};
use crate::sampler::descriptor::{Descriptor, SphereDescriptor, TorusDescriptor};
use crate::sampler::{sphere, torus};
use crate::theory::bounds::{Family, PaperBounds, fit_bounds};
use crate::theory::profile::{Space, SpectralProfile};
use crate::variance::{variance_under, variance_under_sphere_integrand};
use serde::Serialize;
use std::path::Path;

/// Fig. 4's torus samplers, in the paper's order (by panel: 4(a), 4(d), …):
/// the descriptors with a panel.
pub fn fig4() -> Vec<&'static TorusDescriptor> {
    by_panel(torus::REGISTRY)
}

/// Fig. 5's sphere samplers, in the paper's order.
pub fn fig5() -> Vec<&'static SphereDescriptor> {
    by_panel(sphere::REGISTRY)
}

fn by_panel<B>(registry: &'static [Descriptor<B>]) -> Vec<&'static Descriptor<B>> {
    let mut v: Vec<(&'static str, &'static Descriptor<B>)> = registry
        .iter()
        .filter_map(|d| d.paper.map(|p| (p().panel, d)))
        .collect();
    v.sort_by_key(|(panel, _)| *panel);
    v.into_iter().map(|(_, d)| d).collect()
}

/// Which figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Figure {
    /// Theoretical profiles and rates (§7).
    Fig2,
    /// Torus samplers: spectrum, Gaussian, disk.
    Fig4,
    /// Sphere samplers: spectrum, Y_4^0, cap.
    Fig5,
    /// Every sampler on each integrand, the Cornell box, and the crossing points.
    Fig6,
    /// Only Fig. 6(f): the Cornell box's ambient occlusion, MSE against N.
    CornellAo,
    /// All of them.
    All,
    /// Not a figure of the paper: the study of the renderers' samplers
    /// (Sobol', PMJ02, Halton, lattices) and where the theory fails.
    Qmc,
}

impl Figure {
    /// True when asking for `self` writes `f` (all writes every figure;
    /// Fig. 6 includes its Cornell panel).
    pub fn includes(self, f: Figure) -> bool {
        (self == Figure::All && f != Figure::Qmc)
            || self == f
            || (self == Figure::Fig6 && f == Figure::CornellAo)
    }
}

fn write(dir: &Path, name: &str, charts: &[Chart]) -> Result<()> {
    write_svg(charts, &dir.join(format!("{name}.svg")), 520, 420)?;
    write_csv(charts, &dir.join(format!("{name}.csv")))
}

fn write_grid(dir: &Path, name: &str, charts: &[Chart], cols: usize) -> Result<()> {
    write_svg_grid(charts, cols, &dir.join(format!("{name}.svg")), 520, 420)?;
    write_csv(charts, &dir.join(format!("{name}.csv")))
}

/// MSE against N of every sampler's Cornell image in `mode`.
fn cornell_chart(title: &str, cornell: &[CornellStudy], mode: &str) -> Chart {
    Chart {
        title: title.to_string(),
        x_label: "N (secondary rays per pixel)".into(),
        y_label: "MSE".into(),
        series: cornell
            .iter()
            .filter(|c| c.curve.mode == mode)
            .map(|c| Series {
                name: c.curve.sampler.clone(),
                points: c.curve.rows.iter().map(|r| (r.n as f64, r.mse)).collect(),
                style: if c.added.is_none() && c.sampler_name == sphere::white::DESCRIPTOR.name {
                    Style::Dashed
                } else {
                    Style::LineMarkers
                },
                accent: c.added,
            })
            .collect(),
    }
}

/// The study of sampler `sampler` on integrand `integrand` in `domain`.
pub fn find<'a>(
    studies: &'a [Study],
    domain: Domain,
    sampler: &str,
    integrand: &str,
) -> Option<&'a Study> {
    studies.iter().find(|s| {
        s.added.is_none()
            && s.domain == domain
            && s.sampler_name == sampler
            && s.integrand_name == integrand
    })
}

/// The studies of the samplers `reproduce --with` added on `domain`, per
/// added sampler (in `--with` order) its studies on `a` and `b`.
fn added_pairs<'a>(
    studies: &'a [Study],
    domain: Domain,
    a: &str,
    b: &str,
) -> Vec<(&'a Study, &'a Study)> {
    let of = |index: usize, integrand: &str| {
        studies.iter().find(|s| {
            s.domain == domain
                && s.integrand_name == integrand
                && s.added.as_ref().is_some_and(|x| x.index == index)
        })
    };
    let mut seen = Vec::new();
    let mut out = Vec::new();
    for s in studies.iter().filter(|s| s.domain == domain) {
        let Some(x) = &s.added else { continue };
        if seen.contains(&x.index) {
            continue;
        }
        seen.push(x.index);
        if let (Some(p), Some(q)) = (of(x.index, a), of(x.index, b)) {
            out.push((p, q));
        }
    }
    out
}

/// The families of the paper's bounds on a space (Figs. 4 and 5), with α
/// free: those an added sampler's spectrum is fitted with.
fn paper_families(space: Space) -> Vec<Family> {
    let profiles: Vec<SpectralProfile> = match space {
        Space::Torus { .. } => fig4()
            .iter()
            .filter_map(|d| d.paper.map(|p| p()))
            .flat_map(|p| [p.lower, p.upper])
            .collect(),
        Space::Sphere => fig5()
            .iter()
            .filter_map(|d| d.paper.map(|p| p()))
            .flat_map(|p| [p.lower, p.upper])
            .collect(),
    };
    let mut out: Vec<Family> = Vec::new();
    for p in profiles {
        let f = match family_of(&p) {
            Family::Step { .. } => Family::Step { alpha: None },
            Family::Ramp { b, .. } => Family::Ramp { b, alpha: None },
            Family::Constant => Family::Constant,
        };
        if !out.contains(&f) {
            out.push(f);
        }
    }
    out
}

/// A bound family with the paper's α, from one of the paper's profiles.
fn family_of(p: &SpectralProfile) -> Family {
    match *p {
        SpectralProfile::Constant { .. } => Family::Constant,
        SpectralProfile::Step { alpha, .. } => Family::Step { alpha: Some(alpha) },
        SpectralProfile::Ramp { alpha, b, .. } => Family::Ramp {
            b,
            alpha: Some(alpha),
        },
    }
}

/// The paper's bounds of Figs. 4 and 5 beside ours, fitted to our measured
/// spectrum with the paper's family and α, and whether the measured variance
/// lies between the variance bounds each gives.
#[derive(Debug, Clone, Serialize)]
pub struct BoundsReport {
    /// The figure panel, e.g. "4(a)"; `with 1` for the first sampler
    /// `reproduce --with` added.
    pub panel: String,
    /// The sampler's spec.
    pub sampler: String,
    /// Its descriptor name.
    #[serde(skip)]
    pub sampler_name: &'static str,
    /// The paper's (lower, upper); None for an added sampler.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper: Option<(SpectralProfile, SpectralProfile)>,
    /// Ours, fitted at the measured N.
    pub ours: (SpectralProfile, SpectralProfile),
    /// Per integrand: how many N have the measured variance within 3
    /// standard errors of [lower, upper], under our bounds and the paper's
    /// (None without the paper's), of how many.
    pub inside: Vec<(String, usize, Option<usize>, usize)>,
}

fn profile_series(
    panel: &SpectrumPanel,
    p: &SpectralProfile,
    name: String,
    style: Style,
) -> Series {
    let space = panel.measured.space;
    let n = panel.measured.n;
    let sq = n.sqrt();
    Series {
        name,
        points: panel
            .measured
            .points
            .iter()
            .map(|&(f, _)| (f / sq, p.eval(f, n, space)))
            .collect(),
        style,
        accent: None,
    }
}

/// The bounds of one of the paper's samplers' rows: series for the three
/// charts and the report.
fn bounds_for(
    sampler_name: &'static str,
    pb: &PaperBounds,
    panel: &SpectrumPanel,
    studies: &[&Study],
) -> Result<(Vec<Vec<Series>>, BoundsReport)> {
    let paper = (pb.lower, pb.upper);
    let lower = match fit_bounds(family_of(&paper.0), &panel.measured) {
        Ok(b) => b.lower,
        Err(_) => fit_bounds(Family::Constant, &panel.measured)?.lower,
    };
    // A step cannot lie above a spectrum that is positive below its edge
    // (Fig. 4(m) compares step noise with its target, not a bound): there
    // the upper bound is the constant one.
    let upper = match fit_bounds(family_of(&paper.1), &panel.measured) {
        Ok(b) => b.upper,
        Err(_) => fit_bounds(Family::Constant, &panel.measured)?.upper,
    };
    bounds_series(
        sampler_name,
        pb.panel.to_string(),
        (lower, upper),
        Some(paper),
        panel,
        studies,
    )
}

/// Σ_j P̆(ν_j; N) over the measured frequencies: the area criterion of
/// [`crate::theory::bounds`] by which the tightest bound is chosen.
fn area(p: &SpectralProfile, panel: &SpectrumPanel) -> f64 {
    let (n, space) = (panel.measured.n, panel.measured.space);
    panel
        .measured
        .points
        .iter()
        .map(|&(f, _)| p.eval(f, n, space))
        .sum()
}

/// The bounds of an added sampler's row: each family of the paper's bounds
/// on its space ([`paper_families`], α free) fitted to its measured
/// spectrum, the tightest lower (largest area) and the tightest upper
/// (smallest area) among them, by the criterion every fit uses.
fn added_bounds_for(
    sampler_name: &'static str,
    panel_name: String,
    panel: &SpectrumPanel,
    studies: &[&Study],
) -> Result<(Vec<Vec<Series>>, BoundsReport)> {
    let mut lower: Option<SpectralProfile> = None;
    let mut upper: Option<SpectralProfile> = None;
    for family in paper_families(panel.measured.space) {
        let Ok(b) = fit_bounds(family, &panel.measured) else {
            continue;
        };
        if lower.is_none_or(|l| area(&b.lower, panel) > area(&l, panel)) {
            lower = Some(b.lower);
        }
        if upper.is_none_or(|u| area(&b.upper, panel) < area(&u, panel)) {
            upper = Some(b.upper);
        }
    }
    let constant = fit_bounds(Family::Constant, &panel.measured)?;
    bounds_series(
        sampler_name,
        panel_name,
        (
            lower.unwrap_or(constant.lower),
            upper.unwrap_or(constant.upper),
        ),
        None,
        panel,
        studies,
    )
}

/// The series of a row's bounds, ours and the paper's where it gives them,
/// and the report of how many N lie inside each.
fn bounds_series(
    sampler_name: &'static str,
    panel_name: String,
    (lower, upper): (SpectralProfile, SpectralProfile),
    paper: Option<(SpectralProfile, SpectralProfile)>,
    panel: &SpectrumPanel,
    studies: &[&Study],
) -> Result<(Vec<Vec<Series>>, BoundsReport)> {
    let mut first = vec![
        profile_series(panel, &lower, "our lower bound".into(), Style::Line),
        profile_series(panel, &upper, "our upper bound".into(), Style::Line),
    ];
    if let Some(paper) = &paper {
        first.push(profile_series(
            panel,
            &paper.0,
            "paper's lower bound".into(),
            Style::Dashed,
        ));
        first.push(profile_series(
            panel,
            &paper.1,
            "paper's upper bound".into(),
            Style::Dashed,
        ));
    }
    let mut per_chart = vec![first];
    let mut inside = Vec::new();
    for s in studies {
        let var = |p: &SpectralProfile, n: f64| -> Result<f64> {
            match panel.measured.space {
                Space::Sphere => {
                    let f = sphere_integrand(&s.integrand, SphereDomain::Sphere)?;
                    variance_under_sphere_integrand(p, n, f.as_ref())
                }
                Space::Torus { .. } => {
                    let f = torus_integrand(&s.integrand, 2)?;
                    Ok(variance_under(p, n, f.as_ref()))
                }
            }
        };
        let mut series = Vec::new();
        let mut counts = [0usize; 2];
        let mut pairs = vec![(&lower, &upper, "our")];
        if let Some(paper) = &paper {
            pairs.push((&paper.0, &paper.1, "paper's"));
        }
        let rows: Vec<_> = s
            .rows
            .iter()
            .filter(|r| !r.measured.resolution_limited)
            .collect();
        for (k, (lo, hi, name)) in pairs.into_iter().enumerate() {
            let mut lo_pts = Vec::new();
            let mut hi_pts = Vec::new();
            for r in &rows {
                let n = r.measured.n as f64;
                let (a, b) = (var(lo, n)?, var(hi, n)?);
                lo_pts.push((n, a));
                hi_pts.push((n, b));
                let (v, se) = (r.measured.variance, r.measured.variance_se);
                if v >= a - 3.0 * se && v <= b + 3.0 * se {
                    counts[k] += 1;
                }
            }
            let style = if k == 0 { Style::Line } else { Style::Dashed };
            series.push(Series {
                name: format!("{name} lower bound"),
                points: lo_pts,
                style,
                accent: None,
            });
            series.push(Series {
                name: format!("{name} upper bound"),
                points: hi_pts,
                style,
                accent: None,
            });
        }
        inside.push((
            s.integrand.clone(),
            counts[0],
            paper.is_some().then_some(counts[1]),
            rows.len(),
        ));
        per_chart.push(series);
    }
    let report = BoundsReport {
        panel: panel_name,
        sampler: panel.sampler.clone(),
        sampler_name,
        paper,
        ours: (lower, upper),
        inside,
    };
    Ok((per_chart, report))
}

/// One sampler's row of Fig. 4 or 5 (`figure`-NAME.svg): its spectrum and
/// its two studies, with the caption's bounds beside ours where the paper
/// gives them (their report is pushed to `reports`).
fn sampler_row_with_bounds(
    dir: &Path,
    figure: &str,
    name: &'static str,
    paper: Option<fn() -> PaperBounds>,
    profile: &SpectrumPanel,
    studies: [&Study; 2],
    reports: &mut Vec<BoundsReport>,
) -> Result<()> {
    let mut extra = vec![Vec::new(); 3];
    if let Some(pb) = paper.map(|p| p()) {
        let (series, report) = bounds_for(name, &pb, profile, &studies)?;
        extra = series;
        reports.push(report);
    }
    write(
        dir,
        &format!("{figure}-{name}"),
        &sampler_row(profile, &studies, |i| extra[i].clone()),
    )
}

/// The N of a paper sphere sampler's Fig. 5 panel: `n`, or where the
/// sampler cannot make it (HEALPix makes 12·4^d) the largest N below it
/// of the recipe's that it makes.
fn figure_n(name: &str, n: usize, recipe: &Recipe) -> Result<usize> {
    let s = crate::sampler::sphere::sphere_sampler(name, recipe.rotate, false)?;
    if s.check_n(n).is_ok() {
        return Ok(n);
    }
    Ok(recipe
        .n
        .iter()
        .copied()
        .filter(|&m| m < n && s.check_n(m).is_ok())
        .max()
        .unwrap_or(n))
}

/// The N of an added sampler's spectrum panel: `n` (the paper's samplers')
/// when its study ran there, else the largest N it ran.
fn profile_n(s: &Study, n: usize) -> usize {
    let ns: Vec<usize> = s.rows.iter().map(|r| r.measured.n).collect();
    if ns.contains(&n) {
        n
    } else {
        ns.last().copied().unwrap_or(n)
    }
}

/// An added sampler's row of Fig. 4 or 5 (`figure`-withK.svg, K its place
/// in the `--with` list from 1), with its fitted bounds.
fn added_row(
    dir: &Path,
    figure: &str,
    s: &Study,
    profile: &SpectrumPanel,
    studies: [&Study; 2],
    reports: &mut Vec<BoundsReport>,
) -> Result<()> {
    let k = s.added.as_ref().map_or(0, |a| a.index) + 1;
    let (extra, report) = added_bounds_for(s.sampler_name, format!("with {k}"), profile, &studies)?;
    reports.push(report);
    write(
        dir,
        &format!("{figure}-with{k}"),
        &sampler_row(profile, &studies, |i| extra[i].clone()),
    )
}

/// One crossing point of §8.
#[derive(Debug, Clone, Serialize)]
pub struct CrossingReport {
    /// The sampler that overtakes.
    pub sampler: String,
    /// The one it overtakes.
    pub other: String,
    /// Its descriptor name.
    #[serde(skip)]
    pub other_name: &'static str,
    /// Its largest N measured.
    #[serde(skip)]
    pub other_max_n: usize,
    /// The integrand.
    pub integrand: String,
    /// Where, by log-log interpolation between measured N.
    pub crossing: Crossing,
    /// What the paper says.
    pub paper: &'static str,
    /// True when one of the two was added by `reproduce --with`.
    #[serde(skip)]
    pub added: bool,
}

/// What a crossing report of an added sampler says in place of the paper's claim.
pub const NO_CLAIM: &str = "no claim (a sampler added with --with)";

/// Writes the requested figures of the torus and sphere studies into `dir`,
/// each domain's spectra by its recipe at its figure scale.
pub fn write_figures(
    which: Figure,
    dir: &Path,
    studies: &[Study],
    cornell: &[CornellStudy],
    (recipe, torus_scale): (&Recipe, FigureScale),
    (sphere_recipe, sphere_scale): (&Recipe, FigureScale),
    progress: &Progress,
) -> Result<(Vec<CrossingReport>, Vec<BoundsReport>)> {
    let mut reports = Vec::new();
    if which.includes(Figure::Fig2) {
        let curves = crate::experiment::figures::theory_curves();
        write(
            dir,
            "fig2",
            &crate::experiment::figures::theory_charts(&curves),
        )?;
        crate::io::output::write_file(
            dir.join("fig2.json"),
            serde_json::to_string_pretty(&curves).expect("curves serialize"),
        )?;
    }
    if which.includes(Figure::Fig4) {
        // The PCF column (fig4-pcf.svg), beside the spectra's rows.
        let mut pcf = Vec::new();
        for d in fig4() {
            let (Some(g), Some(f)) = (
                find(studies, Domain::Torus, d.name, gaussian::DESCRIPTOR.name),
                find(studies, Domain::Torus, d.name, disk::DESCRIPTOR.name),
            ) else {
                continue;
            };
            let r = torus_scale.recipe(&recipe.for_sampler(d.slow()), d.slow());
            let n = torus_scale.n;
            let pr = torus_scale.pcf_recipe(&r);
            progress.note(&format!(
                "fig4 {}: spectrum of {} realizations at N = {n}, pair correlation of {}",
                d.name, r.spectrum_realizations, pr.spectrum_realizations
            ));
            let profile = progress.timed(d.name, "figures", || {
                torus_profile_by(d.name, n, &r, torus_scale.estimator)
            })?;
            sampler_row_with_bounds(dir, "fig4", d.name, d.paper, &profile, [g, f], &mut reports)?;
            let panel = progress.timed(d.name, "figures", || {
                torus_pcf_panel(d.name, d.name, n, &pr)
            })?;
            pcf.push(panel);
        }
        for (g, f) in added_pairs(
            studies,
            Domain::Torus,
            gaussian::DESCRIPTOR.name,
            disk::DESCRIPTOR.name,
        ) {
            let a = g.added.as_ref().expect("added");
            let n = profile_n(g, torus_scale.n);
            let profile = torus_profile(&a.spec, n, &g.recipe)?;
            added_row(dir, "fig4", g, &profile, [g, f], &mut reports)?;
            let title = format!("with {}", a.index + 1);
            let r = torus_scale.pcf_recipe(&g.recipe);
            pcf.push(torus_pcf_panel(&a.spec, &title, n, &r)?);
        }
        if !pcf.is_empty() {
            write_svg_grid_linear(&pcf, 3, &dir.join("fig4-pcf.svg"), 520, 420)?;
            write_csv(&pcf, &dir.join("fig4-pcf.csv"))?;
        }
    }
    if which.includes(Figure::Fig5) {
        for d in fig5() {
            let (Some(y), Some(c)) = (
                find(studies, Domain::Sphere, d.name, sh::DESCRIPTOR.name),
                find(studies, Domain::Sphere, d.name, cap::DESCRIPTOR.name),
            ) else {
                continue;
            };
            let r = sphere_scale.recipe(&sphere_recipe.for_sampler(d.slow()), d.slow());
            let n = figure_n(d.name, sphere_scale.n, &r)?;
            progress.note(&format!(
                "fig5 {}: angular spectrum of {} realizations at N = {n}",
                d.name, r.spectrum_realizations
            ));
            let profile = progress.timed(d.name, "figures", || {
                sphere_profile_by(d.name, n, &r, sphere_scale.angular)
            })?;
            sampler_row_with_bounds(dir, "fig5", d.name, d.paper, &profile, [y, c], &mut reports)?;
        }
        for (y, c) in added_pairs(
            studies,
            Domain::Sphere,
            sh::DESCRIPTOR.name,
            cap::DESCRIPTOR.name,
        ) {
            let a = y.added.as_ref().expect("added");
            let n = profile_n(y, sphere_scale.n);
            let profile = sphere_profile(&a.spec, n, &y.recipe)?;
            added_row(dir, "fig5", y, &profile, [y, c], &mut reports)?;
        }
    }
    if which.includes(Figure::CornellAo) && !cornell.is_empty() {
        write(
            dir,
            "cornell",
            &[
                cornell_chart(
                    "Cornell box AO: sphere samples, visible half",
                    cornell,
                    "sphere",
                ),
                cornell_chart("Cornell box AO: hemisphere samples", cornell, "hemisphere"),
            ],
        )?;
    }
    let mut crossings = Vec::new();
    if which.includes(Figure::Fig6) {
        let of = |domain: Domain, integrand: &str| -> Vec<&Study> {
            studies
                .iter()
                .filter(|s| s.domain == domain && s.integrand_name == integrand)
                .collect()
        };
        let panel = |domain: Domain, integrand: &str, title: &str| {
            comparison_chart(title, &of(domain, integrand))
        };
        // The HDR map's sun makes measured variances heavy-tailed (few
        // trials sample it): its panels add the E–10 / S–24 predictions.
        let predicted = |domain: Domain, integrand: &str, title: &str| {
            comparison_chart_with_predictions(title, &of(domain, integrand))
        };
        let (t, s2, h2) = (Domain::Torus, Domain::Sphere, Domain::Hemisphere);
        let (gauss, disk, image) = (
            gaussian::DESCRIPTOR.name,
            disk::DESCRIPTOR.name,
            image::DESCRIPTOR.name,
        );
        let (sh, cap, envmap) = (
            sh::DESCRIPTOR.name,
            cap::DESCRIPTOR.name,
            envmap::DESCRIPTOR.name,
        );
        let blank = Chart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
        };
        // The paper's layout: the torus on top, the (hemi)sphere below.
        let charts = vec![
            panel(t, gauss, "(a) Gaussian on T²"),
            panel(t, disk, "(b) disk on T²"),
            predicted(t, image, "(c) HDR image on T² (dashed: E–10)"),
            blank,
            panel(s2, sh, "(d) Y_4^0 on S²"),
            panel(s2, cap, "(e) cap on S²"),
            predicted(s2, envmap, "HDR environment map on S² (dashed: S–24)"),
            cornell_chart(
                "(f) Cornell box AO (sphere samples, visible half)",
                cornell,
                "sphere",
            ),
        ];
        write_grid(dir, "fig6", &charts, 4)?;
        write(
            dir,
            "fig6-hemisphere",
            &[
                panel(h2, sh, "Y_4^0 on H²"),
                panel(h2, cap, "cap on H²"),
                predicted(h2, envmap, "HDR map on H², the sky (dashed: S–24)"),
            ],
        )?;
        let jittered = torus::jittered::DESCRIPTOR.name;
        for claim in super::report::CROSSING_CLAIMS {
            for integrand in [gauss, disk] {
                if let (Some(j), Some(o)) = (
                    find(studies, t, jittered, integrand),
                    find(studies, t, claim.other.name, integrand),
                ) {
                    crossings.push(CrossingReport {
                        sampler: j.sampler.clone(),
                        other: o.sampler.clone(),
                        other_name: claim.other.name,
                        other_max_n: o.rows.last().map_or(0, |r| r.measured.n),
                        integrand: j.integrand.clone(),
                        crossing: crossing(j, o),
                        paper: claim.paper,
                        added: false,
                    });
                }
            }
        }
        // Each added sampler against jittered, both ways.
        for integrand in [gauss, disk] {
            let Some(j) = find(studies, t, jittered, integrand) else {
                continue;
            };
            for a in studies
                .iter()
                .filter(|s| s.added.is_some() && s.domain == t && s.integrand_name == integrand)
            {
                for (x, y) in [(a, j), (j, a)] {
                    crossings.push(CrossingReport {
                        sampler: x.sampler.clone(),
                        other: y.sampler.clone(),
                        other_name: y.sampler_name,
                        other_max_n: y.rows.last().map_or(0, |r| r.measured.n),
                        integrand: x.integrand.clone(),
                        crossing: crossing(x, y),
                        paper: NO_CLAIM,
                        added: true,
                    });
                }
            }
        }
    }
    Ok((crossings, reports))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fig. 5's N at the paper's 4096: HEALPix makes only 12·4^d, so its
    /// panel is at 3072, the full sphere recipe's largest N below 4096;
    /// white noise, Poisson disk and CCVT make 4096 itself.
    #[test]
    fn a_sampler_that_cannot_make_the_figure_n_takes_the_largest_below() {
        let r = crate::experiment::reproduce::full_sphere_recipe();
        assert_eq!(figure_n("healpix-jittered", 4096, &r).unwrap(), 3072);
        for name in ["white", "poisson-disk", "ccvt"] {
            assert_eq!(figure_n(name, 4096, &r).unwrap(), 4096, "{name}");
        }
        assert_eq!(figure_n("healpix-jittered", 768, &r).unwrap(), 768);
    }

    /// The paper's Figs. 4 and 5 (their captions): the panels' samplers in
    /// the paper's order, each with the caption's panel letter.
    #[test]
    fn the_paper_panels_are_the_descriptors_with_bounds() {
        let t: Vec<(&str, &str)> = fig4()
            .iter()
            .map(|d| (d.name, d.paper.unwrap()().panel))
            .collect();
        assert_eq!(
            t,
            vec![
                ("jittered", "4(a)"),
                ("poisson-disk", "4(d)"),
                ("fpo", "4(g)"),
                ("bnot", "4(j)"),
                ("step", "4(m)"),
            ]
        );
        let s: Vec<(&str, &str)> = fig5()
            .iter()
            .map(|d| (d.name, d.paper.unwrap()().panel))
            .collect();
        assert_eq!(
            s,
            vec![
                ("white", "5(a)"),
                ("healpix-jittered", "5(d)"),
                ("poisson-disk", "5(g)"),
                ("ccvt", "5(j)"),
            ]
        );
        // Fig. 4(a)'s caption: α = √3/π.
        let j = torus::jittered::DESCRIPTOR.paper.unwrap()();
        assert_eq!(j.upper.alpha(), Some(3f64.sqrt() / std::f64::consts::PI));
        // Fig. 4(m) compares step noise with its target, not bounds.
        assert!(torus::step::DESCRIPTOR.paper.unwrap()().approximation);
    }
}
