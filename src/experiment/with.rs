//! Samplers added to `mcvar reproduce` by `--with SPEC`: any sampler spec
//! (a registered sampler with other keys, or points from outside mcvar),
//! run beside the paper's samplers in every study, table, figure and report
//! section of its domain.
//!
//! # Which domain
//! A SPEC runs on every domain whose builder accepts it and on which it
//! makes some of the recipe's N (the torus builder in the recipe's
//! dimension, then the sphere one): a file of 2-D points is the torus's, a
//! file of unit vectors S²'s, and H²'s too when all its points have z ≥ 0;
//! a registered sphere sampler runs on S² and, folded, on H², as in the
//! paper. `torus:SPEC`, `sphere:SPEC` (S² and H²) and `hemisphere:SPEC` (H²
//! only) narrow the domains tried. A spec that runs on none of them is an
//! error naming the flag, with each domain's reason.
//!
//! # Duplicates
//! A spec whose canonical form ([`TorusSampler::spec`]) is that of a sampler
//! already in the run on that domain (a registered one `--only` keeps, or an
//! earlier `--with`) is an error: the run would draw one sampler twice.
//!
//! # Trials and N
//! An added sampler runs the recipe of the registered samplers of its kind
//! (the optimizing samplers' schedule when its descriptor is an optimizing
//! one), with two changes, both up front, before any work:
//! - the N it cannot make ([`TorusSampler::check_n`] fails: no file for
//!   that N) are left out, and said in the table and the report; none at
//!   all is an error;
//! - when it holds R realizations ([`TorusSampler::realizations`]) at some
//!   N, with R below the recipe's trials, it runs min R trials at every N
//!   (and at most that many realizations in a measured spectrum); fewer
//!   than [`MIN_TRIALS`] is an error.
//!
//! Its cells are keyed as every study's, with its content digest at N when
//! it has one (see `study::rows_over`), so a changed file is recomputed.

use super::Progress;
use super::study::{Recipe, Study, build_sampler, run_sphere_study, run_study};
use crate::error::{Error, Param, Result};
use crate::integrand::PAPER_TORUS_INTEGRANDS;
use crate::integrand::sphere::SPHERE_INTEGRANDS;
use crate::sampler::sphere::{SphereDomain, sphere_sampler};
use crate::sampler::{sphere, torus, torus_sampler};

/// The fewest trials an added sampler may run: fewer give no usable
/// variance standard error (its estimate needs the fourth moment).
pub const MIN_TRIALS: usize = 4;

/// The longest legend label; a longer spec keeps its head and tail.
pub const LABEL_CHARS: usize = 32;

/// What a study of an added sampler carries for the figures and the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Added {
    /// Its place in the `--with` list, from 0: its colour
    /// ([`crate::plot::ACCENTS`]) and its figure files (`fig4-with1.svg`).
    pub index: usize,
    /// The spec as given (without a `torus:` / `sphere:` prefix).
    pub spec: String,
    /// Its legend label: the spec, shortened to [`LABEL_CHARS`].
    pub label: String,
    /// Where its points come from ([`crate::sampler::TorusSampler::external`]);
    /// None for a generator of mcvar's.
    pub external: Option<String>,
    /// The trials it ran (per N).
    pub trials: usize,
    /// The recipe's trials, which it ran fewer of when it holds fewer realizations.
    pub recipe_trials: usize,
    /// The recipe's N it could not make, each with the reason.
    pub skipped: Vec<(usize, String)>,
}

/// One domain's plan of an added sampler: its recipe and its [`Added`].
#[derive(Debug, Clone, PartialEq)]
pub struct DomainPlan {
    /// The recipe it runs (N and trials adjusted, see the module doc).
    pub recipe: Recipe,
    /// What its studies carry.
    pub added: Added,
}

/// A `--with` spec, resolved: where it runs, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct WithPlan {
    /// The spec as given, without a domain prefix.
    pub spec: String,
    /// On T^d.
    pub torus: Option<DomainPlan>,
    /// On S².
    pub sphere: Option<DomainPlan>,
    /// On H².
    pub hemisphere: Option<DomainPlan>,
}

/// `spec`, or its first and last characters with `…` between when it is
/// longer than [`LABEL_CHARS`].
pub fn label(spec: &str) -> String {
    let chars: Vec<char> = spec.chars().collect();
    if chars.len() <= LABEL_CHARS {
        return spec.to_string();
    }
    let head = (LABEL_CHARS - 1) / 2;
    let tail = LABEL_CHARS - 1 - head;
    let mut s: String = chars[..head].iter().collect();
    s.push('…');
    s.extend(&chars[chars.len() - tail..]);
    s
}

/// The recipe of an added sampler on one domain, from `base` (the
/// registered samplers' recipe of its kind): the N that `check_n` accepts,
/// and the trials clamped to the realizations it holds (module doc).
/// `param` names the flag in errors.
pub fn plan_recipe(
    base: &Recipe,
    spec: &str,
    param: &Param,
    check_n: impl Fn(usize) -> Result<()>,
    realizations: impl Fn(usize) -> Option<usize>,
) -> Result<(Recipe, Vec<(usize, String)>)> {
    let mut kept = Vec::new();
    let mut skipped = Vec::new();
    for &n in &base.n {
        match check_n(n) {
            Ok(()) => kept.push(n),
            Err(e) => skipped.push((n, e.to_string())),
        }
    }
    if kept.is_empty() {
        return Err(Error::param(
            param.clone(),
            spec,
            format!(
                "a sampler that makes some of the recipe's N {:?}; at N = {}: {}",
                base.n,
                skipped.first().map_or(0, |s| s.0),
                skipped.first().map_or("", |s| s.1.as_str())
            ),
        ));
    }
    let held = kept
        .iter()
        .filter_map(|&n| realizations(n).map(|r| (r, n)))
        .min();
    let mut recipe = Recipe {
        n: kept,
        ..base.clone()
    };
    if let Some((r, n)) = held {
        if r < MIN_TRIALS {
            return Err(Error::param(
                param.clone(),
                spec,
                format!(
                    "at least {MIN_TRIALS} realizations at every N it runs (it holds {r} at N = {n})"
                ),
            ));
        }
        recipe.trials = recipe.trials.min(r);
        recipe.spectrum_realizations = recipe.spectrum_realizations.min(r);
    }
    Ok((recipe, skipped))
}

/// Splits a `torus:`, `sphere:` or `hemisphere:` prefix off a spec.
fn split_domain(text: &str) -> (Option<&'static str>, &str) {
    for d in ["torus", "sphere", "hemisphere"] {
        if let Some(rest) = text.strip_prefix(d).and_then(|r| r.strip_prefix(':')) {
            return (Some(d), rest);
        }
    }
    (None, text)
}

/// Resolves the `--with` specs against the run: each one's domains and, per
/// domain, its recipe (module doc). `keep` says which registered samplers
/// the run draws (`--only`); `torus_recipe` and `sphere_recipe` are the
/// run's. Every error names `param` and the spec.
pub fn plan_with(
    specs: &[String],
    param: &Param,
    keep: &dyn Fn(&str) -> bool,
    torus_recipe: &Recipe,
    sphere_recipe: &Recipe,
) -> Result<Vec<WithPlan>> {
    let mut plans: Vec<WithPlan> = Vec::new();
    // Canonical specs already in the run, per domain.
    let mut on_torus: Vec<String> = torus::REGISTRY
        .iter()
        .filter(|d| d.in_paper() && keep(d.name))
        .filter_map(|d| torus_sampler(d.name, torus_recipe.dim).ok())
        .map(|s| s.spec())
        .collect();
    let mut on_sphere: Vec<String> = sphere::REGISTRY
        .iter()
        .filter(|d| d.in_paper() && keep(d.name))
        .filter_map(|d| sphere_sampler(d.name, false, false).ok())
        .map(|s| s.spec())
        .collect();
    for (index, text) in specs.iter().enumerate() {
        let (only, spec) = split_domain(text);
        let t = match only {
            Some("sphere" | "hemisphere") => None,
            _ => Some(torus_sampler(spec, torus_recipe.dim)),
        };
        let s = match only {
            Some("torus") => None,
            Some("hemisphere") => Some(sphere_sampler(spec, false, true)),
            _ => Some(sphere_sampler(spec, false, false)),
        };
        let (t, t_err) = match t {
            Some(Ok(x)) => (Some(x), None),
            Some(Err(e)) => (None, Some(e)),
            None => (None, None),
        };
        let (s, s_err) = match s {
            Some(Ok(x)) => (Some(x), None),
            Some(Err(e)) => (None, Some(e)),
            None => (None, None),
        };
        if t.is_none() && s.is_none() {
            let why: Vec<String> = [("the torus", t_err), ("the sphere", s_err)]
                .into_iter()
                .filter_map(|(d, e)| e.map(|e| format!("on {d}: {e}")))
                .collect();
            return Err(Error::param(
                param.clone(),
                text,
                format!(
                    "a sampler spec that builds on the torus or the sphere (torus:SPEC, sphere:SPEC, hemisphere:SPEC name one); {}",
                    why.join("; ")
                ),
            ));
        }
        let added = |external: Option<String>, recipe: &Recipe, skipped| Added {
            index,
            spec: spec.to_string(),
            label: label(spec),
            external,
            trials: recipe.trials,
            recipe_trials: 0,
            skipped,
        };
        let duplicate = |canon: &str| {
            Error::param(
                param.clone(),
                text,
                format!(
                    "a sampler not already in the run: {canon} is (drop it, or leave it out of --only)"
                ),
            )
        };
        // Why a bare spec runs on none of the domains it builds on.
        let mut reasons: Vec<String> = Vec::new();
        let mut plan = WithPlan {
            spec: spec.to_string(),
            torus: None,
            sphere: None,
            hemisphere: None,
        };
        if let Some(sampler) = t {
            let canon = sampler.spec();
            if on_torus.contains(&canon) {
                return Err(duplicate(&canon));
            }
            on_torus.push(canon);
            let slow = torus::descriptor(sampler.name()).is_some_and(|d| d.slow());
            let base = torus_recipe.for_sampler(slow);
            let built = build_sampler(spec, base.dim, base.shift)?;
            match plan_recipe(
                &base,
                text,
                param,
                |n| built.check_n(n),
                |n| built.realizations(n),
            ) {
                Ok((recipe, skipped)) => {
                    let mut a = added(built.external(), &recipe, skipped);
                    a.recipe_trials = base.trials;
                    plan.torus = Some(DomainPlan { recipe, added: a });
                }
                // A spec runs where it can (module doc).
                Err(e) => reasons.push(format!("on the torus: {e}")),
            }
        }
        if let Some(sampler) = s {
            let canon = sampler.spec();
            if on_sphere.contains(&canon) {
                return Err(duplicate(&canon));
            }
            on_sphere.push(canon);
            let slow = sphere::descriptor(sampler.name()).is_some_and(|d| d.slow());
            let base = sphere_recipe.for_sampler(slow);
            let domains: &[SphereDomain] = match only {
                Some("sphere") | None => &[SphereDomain::Sphere, SphereDomain::Hemisphere],
                _ => &[SphereDomain::Hemisphere],
            };
            for &domain in domains {
                let hemi = domain == SphereDomain::Hemisphere;
                let planned = sphere_sampler(spec, base.rotate, hemi).and_then(|built| {
                    let (recipe, skipped) = plan_recipe(
                        &base,
                        text,
                        param,
                        |n| built.check_n(n),
                        |n| built.realizations(n),
                    )?;
                    let mut a = added(built.external(), &recipe, skipped);
                    a.recipe_trials = base.trials;
                    Ok(DomainPlan { recipe, added: a })
                });
                let p = match planned {
                    Ok(p) => Some(p),
                    Err(e) => {
                        let name = if hemi { "the hemisphere" } else { "the sphere" };
                        reasons.push(format!("on {name}: {e}"));
                        None
                    }
                };
                match domain {
                    SphereDomain::Sphere => plan.sphere = p,
                    SphereDomain::Hemisphere => plan.hemisphere = p,
                }
            }
        }
        if plan.torus.is_none() && plan.sphere.is_none() && plan.hemisphere.is_none() {
            return Err(Error::param(
                param.clone(),
                text,
                format!(
                    "a sampler that makes some of the recipe's N on some domain; {}",
                    reasons.join("; ")
                ),
            ));
        }
        plans.push(plan);
    }
    Ok(plans)
}

/// Every added torus sampler on every torus integrand, in `--with` order.
pub fn run_torus_added(
    plans: &[WithPlan],
    progress: &Progress,
    mut each: impl FnMut(&Study) -> Result<()>,
) -> Result<Vec<Study>> {
    let mut studies = Vec::new();
    for p in plans {
        let Some(d) = &p.torus else { continue };
        for f in PAPER_TORUS_INTEGRANDS {
            let mut study = run_study(&p.spec, f.name, &d.recipe, progress)?;
            study.added = Some(d.added.clone());
            each(&study)?;
            studies.push(study);
        }
    }
    Ok(studies)
}

/// Every added sphere sampler on every sphere integrand of `domain`, in
/// `--with` order.
pub fn run_sphere_added(
    plans: &[WithPlan],
    domain: SphereDomain,
    progress: &Progress,
    mut each: impl FnMut(&Study) -> Result<()>,
) -> Result<Vec<Study>> {
    let mut studies = Vec::new();
    for p in plans {
        let plan = match domain {
            SphereDomain::Sphere => &p.sphere,
            SphereDomain::Hemisphere => &p.hemisphere,
        };
        let Some(d) = plan else { continue };
        for f in SPHERE_INTEGRANDS {
            let mut study = run_sphere_study(&p.spec, f.name, domain, &d.recipe, progress)?;
            study.added = Some(d.added.clone());
            each(&study)?;
            studies.push(study);
        }
    }
    Ok(studies)
}

/// The lines table.txt adds after the studies' table when samplers were
/// added: per added sampler and domain, where its points come from, the N
/// it ran and skipped, and its trials. Empty when none was.
pub fn added_text(studies: &[Study]) -> String {
    let mut out = String::new();
    let mut seen: Vec<(crate::domain::Domain, usize)> = Vec::new();
    for s in studies {
        let Some(a) = &s.added else { continue };
        if seen.contains(&(s.domain, a.index)) {
            continue;
        }
        seen.push((s.domain, a.index));
        out.push_str(&format!(
            "added with --with: {} on {}: {}; {}\n",
            a.spec,
            s.domain,
            origin_text(a),
            runs_text(a, s)
        ));
    }
    out
}

/// "points from FILE" or "generated by mcvar".
pub fn origin_text(a: &Added) -> String {
    match &a.external {
        Some(e) => format!("points from {e}"),
        None => "generated by mcvar".to_string(),
    }
}

/// "N = [..], 1000 trials" with the skipped N, a clamp of the trials and
/// the N where the recipe's budget of points ([`Recipe::max_points`]) left
/// fewer trials said.
pub fn runs_text(a: &Added, s: &Study) -> String {
    let ns: Vec<usize> = s.rows.iter().map(|r| r.measured.n).collect();
    let mut t = format!("N = {ns:?}, {} trials", a.trials);
    let fewer: Vec<String> = s
        .rows
        .iter()
        .filter(|r| r.measured.trials < a.trials)
        .map(|r| format!("{} at N = {}", r.measured.trials, r.measured.n))
        .collect();
    if !fewer.is_empty() {
        t.push_str(&format!(
            " ({} under the budget of points per N)",
            fewer.join(", ")
        ));
    }
    if a.trials < a.recipe_trials {
        t.push_str(&format!(
            " (the recipe's {}: it holds {} realizations)",
            a.recipe_trials, a.trials
        ));
    }
    if !a.skipped.is_empty() {
        let skipped: Vec<String> = a
            .skipped
            .iter()
            .map(|(n, why)| format!("N = {n} ({why})"))
            .collect();
        t.push_str(&format!("; skipped {}", skipped.join(", ")));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::PointSet;
    use crate::experiment::study::run_study_with;
    use crate::rng::Stream;
    use crate::sampler::TorusSampler;

    /// Jittered sampling that claims to hold 7 realizations at N = 64, to
    /// make N = 16 and 64 only, and to have the content digest in `.1`
    /// (0: none): a stand-in for a file sampler.
    struct Seven(Box<dyn TorusSampler>, std::sync::atomic::AtomicU64);

    impl TorusSampler for Seven {
        fn name(&self) -> &'static str {
            "seven"
        }
        fn spec(&self) -> String {
            "seven".into()
        }
        fn dim(&self) -> usize {
            2
        }
        fn check_n(&self, n: usize) -> Result<()> {
            if n == 16 || n == 64 {
                Ok(())
            } else {
                Err(Error::param(Param::N, n, "16 or 64"))
            }
        }
        fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
            self.0.sample(n, rng)
        }
        fn homogeneous(&self) -> bool {
            true
        }
        fn realizations(&self, n: usize) -> Option<usize> {
            (n == 64).then_some(7)
        }
        fn content_digest(&self, _n: usize) -> Result<Option<u64>> {
            let d = self.1.load(std::sync::atomic::Ordering::Relaxed);
            Ok((d != 0).then_some(d))
        }
    }

    fn seven() -> Seven {
        Seven(torus_sampler("jittered", 2).unwrap(), 0.into())
    }

    fn param() -> Param {
        Param::Other("--with".into())
    }

    #[test]
    fn fewer_realizations_clamp_the_trials_and_unmade_n_are_skipped() {
        let s = seven();
        let base = Recipe {
            n: vec![16, 64, 256],
            trials: 1000,
            spectrum_realizations: 100,
            spectrum_max_freq: 8,
            predict: crate::experiment::PredictMode::Measured,
            ..Recipe::default()
        };
        let (recipe, skipped) = plan_recipe(
            &base,
            "seven",
            &param(),
            |n| s.check_n(n),
            |n| s.realizations(n),
        )
        .unwrap();
        assert_eq!(recipe.n, vec![16, 64]);
        assert_eq!(recipe.trials, 7);
        assert_eq!(recipe.spectrum_realizations, 7);
        assert_eq!(skipped.len(), 1);
        assert_eq!(skipped[0].0, 256);
        assert!(skipped[0].1.contains("16 or 64"), "{}", skipped[0].1);
        // The study runs 7 trials at every N it makes.
        let f = crate::integrand::torus_integrand("gaussian", 2).unwrap();
        let study = run_study_with(&s, f.as_ref(), &recipe, &Progress::new(false)).unwrap();
        let trials: Vec<(usize, usize)> = study
            .rows
            .iter()
            .map(|r| (r.measured.n, r.measured.trials))
            .collect();
        assert_eq!(trials, vec![(16, 7), (64, 7)]);
        // Its measured prediction's standard error comes from the 7
        // realizations it holds (the spread of per-realization predictions).
        assert!(study.rows.iter().all(|r| {
            r.prediction
                .as_ref()
                .is_some_and(|p| p.variance_se.is_some())
        }));
        // More realizations than trials: the recipe's trials stand.
        let (r, _) = plan_recipe(
            &Recipe {
                trials: 5,
                ..base.clone()
            },
            "seven",
            &param(),
            |n| s.check_n(n),
            |n| s.realizations(n),
        )
        .unwrap();
        assert_eq!(r.trials, 5);
    }

    /// Under a budget of points the text names the N with fewer trials:
    /// 6400 points leave 400 trials at N = 16 and 100 at 64 (hand values).
    #[test]
    fn the_runs_text_names_the_n_a_budget_trims() {
        let s = torus_sampler("jittered", 2).unwrap();
        let recipe = Recipe {
            n: vec![16, 64],
            trials: 400,
            max_points: Some(6400),
            predict: crate::experiment::PredictMode::None,
            ..Recipe::default()
        };
        let f = crate::integrand::torus_integrand("disk", 2).unwrap();
        let study = run_study_with(s.as_ref(), f.as_ref(), &recipe, &Progress::new(false)).unwrap();
        let a = Added {
            index: 0,
            spec: "seven".into(),
            label: "seven".into(),
            external: None,
            trials: 400,
            recipe_trials: 400,
            skipped: Vec::new(),
        };
        let text = runs_text(&a, &study);
        assert!(
            text.starts_with("N = [16, 64], 400 trials (100 at N = 64 under the budget"),
            "{text}"
        );
    }

    #[test]
    fn a_changed_content_digest_recomputes_the_cells_and_the_same_one_reuses_them() {
        use crate::experiment::cells::CellStore;
        use std::sync::atomic::Ordering;
        let dir = std::env::temp_dir().join(format!("mcvar-with-digest-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let store = CellStore::new(&dir);
        let recipe = Recipe {
            n: vec![16, 64],
            trials: 7,
            cells: Some(store.clone()),
            predict: crate::experiment::PredictMode::None,
            ..Recipe::default()
        };
        let f = crate::integrand::torus_integrand("disk", 2).unwrap();
        let s = seven();
        let p = Progress::new(false);
        let run = |s: &Seven| run_study_with(s, f.as_ref(), &recipe, &p).unwrap();
        // No digest (a generator): keyed as every registered study.
        let plain = run(&s);
        assert_eq!(store.counts(), (2, 0));
        s.1.store(0xfeed, Ordering::Relaxed);
        let first = run(&s);
        assert_eq!(store.counts(), (4, 0), "a digest is a new key");
        assert_eq!(run(&s).rows, first.rows);
        assert_eq!(store.counts(), (4, 2), "the same digest: read back");
        s.1.store(0xbeef, Ordering::Relaxed);
        run(&s);
        assert_eq!(store.counts(), (6, 2), "a changed file: recomputed");
        s.1.store(0, Ordering::Relaxed);
        assert_eq!(run(&s).rows, plain.rows);
        assert_eq!(store.counts(), (6, 4));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn too_few_realizations_or_no_n_are_errors_naming_the_flag() {
        let base = Recipe {
            n: vec![16, 64],
            ..Recipe::default()
        };
        let e = plan_recipe(&base, "mine", &param(), |_| Ok(()), |_| Some(3))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--with") && e.contains("at least 4") && e.contains("holds 3"),
            "{e}"
        );
        assert!(plan_recipe(&base, "mine", &param(), |_| Ok(()), |_| Some(4)).is_ok());
        let e = plan_recipe(
            &base,
            "mine",
            &param(),
            |n| Err(Error::param(Param::N, n, "none")),
            |_| None,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("--with") && e.contains("[16, 64]"), "{e}");
    }

    #[test]
    fn labels_keep_short_specs_and_shorten_long_ones() {
        assert_eq!(label("poisson-disk:rho=0.6"), "poisson-disk:rho=0.6");
        let long = "file:path=/very/long/folder/of/point/sets/mine_{n}.txt";
        let l = label(long);
        assert_eq!(l.chars().count(), LABEL_CHARS);
        assert!(
            l.starts_with("file:path=/very") && l.ends_with("mine_{n}.txt"),
            "{l}"
        );
    }

    #[test]
    fn domains_duplicates_and_bad_specs() {
        let keep = |n: &str| n == "jittered";
        let (t, s) = (Recipe::default(), Recipe::default());
        let plans = plan_with(
            &["latin-hypercube".into(), "sphere:fibonacci".into()],
            &param(),
            &keep,
            &t,
            &s,
        )
        .unwrap();
        assert!(plans[0].torus.is_some() && plans[0].sphere.is_none());
        assert!(plans[1].torus.is_none() && plans[1].sphere.is_some());
        assert!(plans[1].hemisphere.is_some());
        assert_eq!(plans[1].sphere.as_ref().unwrap().added.index, 1);
        // white builds on both domains.
        let p = plan_with(&["white".into()], &param(), &keep, &t, &s).unwrap();
        assert!(p[0].torus.is_some() && p[0].sphere.is_some());
        // Already in the run: jittered (kept by --only), or twice the same.
        for specs in [
            vec!["jittered".to_string()],
            vec!["white".into(), "torus:white".into()],
        ] {
            let e = plan_with(&specs, &param(), &keep, &t, &s)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("--with") && e.contains("already in the run"),
                "{e}"
            );
        }
        let e = plan_with(&["jitterd".into()], &param(), &keep, &t, &s)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--with") && e.contains("torus") && e.contains("sphere"),
            "{e}"
        );
        assert!(plan_with(&["torus:fibonacci".into()], &param(), &keep, &t, &s).is_err());
    }
}
