//! Sharded runs (`mcvar reproduce … --shard K/M`): the cells of a recipe
//! split over M processes that share one output folder, then merged by a
//! run without `--shard`, which finds every cell done ([`super::cells`]) and
//! writes the tables, figures and report exactly as one process would.
//!
//! **The assignment.** The unit is a sampler: every cell of one sampler (all
//! its domains, integrands and N, and its Cornell box rows) goes to one
//! shard, so a shard runs the same code as `--only` does. Units are given a
//! cost (Σ over its studies of N × trials, [`unit_cost`], × the sampler's
//! measured factor, [`PAPER_COST`]; for a sampler not listed, 1 or
//! [`SLOW_FACTOR`] for an optimizing one) and assigned greedily, largest first, each to the least loaded
//! shard (ties: the lower index; units of equal cost in name order): the
//! longest-processing-time rule, within 4/3 of the best makespan of the
//! predicted costs (Graham 1969). The assignment is a function of the unit
//! list and M only. `reproduce`'s units are [`paper_units`]; the QMC study's
//! (`reproduce qmc --shard K/M`) are its sampler specs, each with every value
//! the study computes for it, costed by [`crate::experiment::qmc::qmc_units`]
//! with per-sampler factors measured as documented there.
//!
//! **Finishing.** A shard that has computed all its cells writes
//! `DIR/shards/K-of-M.json` (its samplers, cell counts, predicted cost and
//! measured seconds) last; a killed shard writes none. The merge reads these
//! markers and names the shards that did not finish; it then refuses, or
//! with `--missing compute` computes their cells itself. It prints the
//! predicted cost share of each finished shard beside its share of the
//! measured seconds ([`balance_text`]) and writes that table to
//! `DIR/shards/balance.txt`.
//!
//! **The cost model against the clock.** Measured on the quick recipe,
//! point-set cache off, 2 cores shared with builds, each shard after the
//! other:
//!
//! ```text
//! for k in 0 1 2; do MCVAR_CACHE_DIR=off mcvar reproduce --quick --out-dir /tmp/shq --shard $k/3; done
//! mcvar reproduce --quick --out-dir /tmp/shq      # the merge: DIR/shards/balance.txt
//! ```
//!
//! With the first model (Σ N × trials, × 100 for the optimizing samplers)
//! the three shards were predicted at 33.5 / 33.5 / 33.0 % of the cost and
//! took 88.7 / 36.3 / 29.8 s (57 / 23 / 19 %): the largest 1.72 × the mean
//! where 1.01 was predicted. Per sampler (from the progress lines' times):
//! poisson-disk 43.1 s, fpo 34.2, step 24.2, ccvt 13.3, bnot 10.0,
//! healpix-jittered 7.5, healpix-regular 7.3, fibonacci 4.0,
//! latin-hypercube 3.9, white 3.1, jittered 2.5, regular 1.7 (154.8 s in
//! all): the optimizing samplers cost 450–1700 white-noise points per point
//! (not 100), and Poisson-disk darts 14. [`PAPER_COST`] holds these
//! factors. Run again with them (a new assignment, the same command into a
//! fresh folder, the machine busier: 232 s in all), the shards took
//! 82.5 / 66.2 / 83.6 s, predicted 34.0 / 33.0 / 33.0 % and measured
//! 35.5 / 28.5 / 36.0 %: the largest 1.08 × the mean (1.02 predicted).
//!
//! **The unit's limit.** A sampler is one unit, so no shard ends before the
//! largest sampler does. Scaled from the quick recipe's seconds by each
//! unit's Σ N × trials (`cargo run --release --example shard_plan -- full
//! 1,4,16,64 seconds=FILE`), the full recipe takes about 1.6 h of 2-core
//! time on one task, and 0.6 h on any M ≥ 4: FPO's unit alone (37 % of
//! the cost; step's is 26 %, CCVT's 15 %). More tasks help only with more
//! CPUs each (`--cpus-per-task`); splitting a sampler's N over shards would
//! lift the limit (each N's sets are its own). The QMC study the same way
//! ([`crate::experiment::qmc::QMC_COST`]): about 0.9 h on one task, 0.33 h
//! on M ≥ 4 (PMJ02's unit, 36 %). Linear scaling underestimates the
//! optimizing samplers at N = 4096, whose sets cost more than linearly
//! (benches/README.md: FPO and step, 1100 sets of about 2 s each there).

use crate::error::{Error, Param, Result};
use std::path::Path;

/// A shard K of M (0 ≤ K < M).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K.
    pub index: usize,
    /// M.
    pub count: usize,
}

/// The most shards a run may be split into.
pub const MAX_SHARDS: usize = 10_000;

/// How much more an optimizing sampler's cell costs than white noise's per
/// point and trial, for a sampler [`PAPER_COST`] does not list (an added
/// one): the round middle of the four measured there (450–1700).
pub const SLOW_FACTOR: f64 = 1000.0;

/// Each paper sampler's time per point and trial relative to white
/// noise's, everything of its unit included (its studies on every domain,
/// their spectra, its Cornell rows): its measured seconds over its Σ N ×
/// trials, over white noise's, to two digits. Measured on the quick recipe
/// with the point-set cache off (module documentation).
pub const PAPER_COST: &[(&str, f64)] = &[
    ("white", 1.0),
    ("regular", 1.4),
    ("jittered", 2.0),
    ("latin-hypercube", 3.1),
    ("poisson-disk", 14.0),
    ("bnot", 510.0),
    ("fpo", 1700.0),
    ("step", 1200.0),
    ("healpix-regular", 3.9),
    ("healpix-jittered", 4.0),
    ("fibonacci", 2.2),
    ("ccvt", 450.0),
];

/// The factor of `name` in `table`; for a sampler not listed,
/// [`SLOW_FACTOR`] when `slow`, else 1.
pub fn cost_factor(table: &[(&str, f64)], name: &str, slow: bool) -> f64 {
    table
        .iter()
        .find(|c| c.0 == name)
        .map_or(if slow { SLOW_FACTOR } else { 1.0 }, |c| c.1)
}

impl Shard {
    /// `K/M`, the parameter named `param` in errors.
    pub fn parse(text: &str, param: Param) -> Result<Shard> {
        let bad = || {
            Error::param(
                param.clone(),
                crate::error::excerpt(text),
                format!("K/M with 0 <= K < M <= {MAX_SHARDS}, e.g. 0/3"),
            )
        };
        let (k, m) = text.split_once('/').ok_or_else(bad)?;
        let (k, m): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            m.trim().parse().map_err(|_| bad())?,
        );
        if m == 0 || m > MAX_SHARDS || k >= m {
            return Err(bad());
        }
        Ok(Shard { index: k, count: m })
    }

    /// The marker file's name: `K-of-M.json`.
    pub fn marker(&self) -> String {
        format!("{}-of-{}.json", self.index, self.count)
    }
}

/// The size of a unit's studies: Σ N × trials over its (N, trials) pairs
/// (its cost is this × its [`cost_factor`]).
pub fn unit_cost(cells: impl IntoIterator<Item = (usize, usize)>) -> f64 {
    cells.into_iter().map(|(n, t)| n as f64 * t as f64).sum()
}

/// The shard of each unit (module doc): units by decreasing cost (ties in
/// name order), each to the least loaded shard (ties: the lower index).
pub fn assign(units: &[(String, f64)], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..units.len()).collect();
    order.sort_by(|&a, &b| {
        units[b]
            .1
            .total_cmp(&units[a].1)
            .then_with(|| units[a].0.cmp(&units[b].0))
    });
    let mut load = vec![0.0f64; count.max(1)];
    let mut shard = vec![0; units.len()];
    for i in order {
        let (k, _) = load
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1).then_with(|| a.0.cmp(&b.0)))
            .expect("count >= 1");
        shard[i] = k;
        load[k] += units[i].1;
    }
    shard
}

/// What a finished shard writes last.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct Marker {
    /// K.
    pub shard: usize,
    /// M.
    pub of: usize,
    /// Its units (samplers), in the run's order.
    pub units: Vec<String>,
    /// Its estimated cost ([`unit_cost`]) and the total of all shards.
    pub cost: f64,
    /// The total over all shards.
    pub total_cost: f64,
    /// Cells computed and read back.
    pub cells: (usize, usize),
    /// Wall-clock seconds the shard took (for checking the cost model).
    pub seconds: f64,
}

/// The shards of `dir/shards/`: None when no sharded run wrote there; else
/// M and the finished K (in order). Markers of two different M are an error.
pub fn finished(dir: &Path) -> Result<Option<(usize, Vec<usize>)>> {
    let folder = dir.join("shards");
    let Ok(entries) = std::fs::read_dir(&folder) else {
        return Ok(None);
    };
    let mut seen: Vec<(usize, usize)> = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let Some(stem) = name.strip_suffix(".json") else {
            continue;
        };
        let Some((k, m)) = stem.split_once("-of-") else {
            continue;
        };
        if let (Ok(k), Ok(m)) = (k.parse::<usize>(), m.parse::<usize>()) {
            seen.push((k, m));
        }
    }
    if seen.is_empty() {
        return Ok(None);
    }
    let m = seen[0].1;
    if seen.iter().any(|s| s.1 != m) {
        return Err(Error::Input {
            path: folder.display().to_string(),
            message: "markers of runs split into different numbers of shards; remove the folder \
                      and rerun the shards"
                .into(),
        });
    }
    let mut ks: Vec<usize> = seen.into_iter().map(|s| s.0).filter(|&k| k < m).collect();
    ks.sort_unstable();
    ks.dedup();
    Ok(Some((m, ks)))
}

/// The units a sharded `reproduce` splits: each paper
/// sampler `keep` takes, by name, and each added spec as `with:SPEC`, with
/// its cost Σ N × trials over its studies (× the slow factor).
pub fn paper_units(
    keep: &dyn Fn(&str) -> bool,
    plans: &[super::with::WithPlan],
    recipe: &super::Recipe,
    sphere_recipe: &super::Recipe,
) -> Vec<(String, f64)> {
    let mut units: Vec<(String, f64)> = Vec::new();
    let mut add = |name: &str, cost: f64| match units.iter_mut().find(|u| u.0 == name) {
        Some(u) => u.1 += cost,
        None => units.push((name.to_string(), cost)),
    };
    let cells = |r: &super::Recipe, studies: usize| {
        r.n.iter()
            .flat_map(move |&n| std::iter::repeat_n((n, r.trials_at(n)), studies))
            .collect::<Vec<_>>()
    };
    let torus_integrands = crate::integrand::PAPER_TORUS_INTEGRANDS.len();
    let sphere_integrands = crate::integrand::sphere::SPHERE_INTEGRANDS.len();
    for s in crate::sampler::torus::REGISTRY
        .iter()
        .filter(|s| s.in_paper() && keep(s.name))
    {
        let r = recipe.for_sampler(s.slow());
        add(
            s.name,
            cost_factor(PAPER_COST, s.name, s.slow()) * unit_cost(cells(&r, torus_integrands)),
        );
    }
    for s in crate::sampler::sphere::REGISTRY
        .iter()
        .filter(|s| s.in_paper() && keep(s.name))
    {
        let r = sphere_recipe.for_sampler(s.slow());
        add(
            s.name,
            cost_factor(PAPER_COST, s.name, s.slow()) * unit_cost(cells(&r, 2 * sphere_integrands)),
        );
    }
    for p in plans {
        let cost = [&p.torus, &p.sphere, &p.hemisphere]
            .into_iter()
            .flatten()
            .map(|d| unit_cost(cells(&d.recipe, torus_integrands.max(sphere_integrands))))
            .sum();
        add(&format!("with:{}", p.spec), cost);
    }
    units
}

/// The units of `shard` (in the order of `units`) and their total cost,
/// by [`assign`].
pub fn units_of(units: &[(String, f64)], shard: Shard) -> (Vec<String>, f64) {
    let owner = assign(units, shard.count);
    let mine: Vec<&(String, f64)> = units
        .iter()
        .zip(&owner)
        .filter(|(_, k)| **k == shard.index)
        .map(|(u, _)| u)
        .collect();
    (
        mine.iter().map(|u| u.0.clone()).collect(),
        mine.iter().map(|u| u.1).sum(),
    )
}

/// The markers of the finished shards `done` of M in `dir/shards/`, in K
/// order; a marker that does not parse is left out.
pub fn markers(dir: &Path, m: usize, done: &[usize]) -> Vec<Marker> {
    done.iter()
        .filter_map(|&k| {
            let name = Shard { index: k, count: m }.marker();
            let text = std::fs::read_to_string(dir.join("shards").join(name)).ok()?;
            serde_json::from_str(&text).ok()
        })
        .collect()
}

/// The cost model against the clock: per finished shard its share of the
/// predicted cost (its [`Marker::cost`] over their sum) beside its share of
/// the measured seconds, and for each the largest shard over the mean (the
/// makespan's excess over a perfect balance). What the merge prints and
/// writes to `DIR/shards/balance.txt`.
pub fn balance_text(markers: &[Marker]) -> String {
    use std::fmt::Write as _;
    let cost: f64 = markers.iter().map(|m| m.cost).sum();
    let secs: f64 = markers.iter().map(|m| m.seconds).sum();
    let share = |x: f64, total: f64| if total > 0.0 { x / total } else { 0.0 };
    let mut out =
        String::from("shard   predicted   measured   seconds   cells computed/read   units\n");
    for m in markers {
        let _ = writeln!(
            out,
            "{:<7} {:>8.1} % {:>8.1} % {:>9.1}   {:>19}   {}",
            format!("{}/{}", m.shard, m.of),
            100.0 * share(m.cost, cost),
            100.0 * share(m.seconds, secs),
            m.seconds,
            format!("{}/{}", m.cells.0, m.cells.1),
            m.units.join(",")
        );
    }
    let excess = |v: Vec<f64>, total: f64| {
        let max = v.into_iter().fold(0.0, f64::max);
        share(max * markers.len() as f64, total)
    };
    let _ = writeln!(
        out,
        "largest shard / mean: predicted {:.2}, measured {:.2} ({} shards)",
        excess(markers.iter().map(|m| m.cost).collect(), cost),
        excess(markers.iter().map(|m| m.seconds).collect(), secs),
        markers.len()
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The best makespan by brute force over every assignment.
    fn optimum(costs: &[f64], m: usize) -> f64 {
        let total = m.pow(costs.len() as u32);
        (0..total)
            .map(|mut code| {
                let mut load = vec![0.0; m];
                for c in costs {
                    load[code % m] += c;
                    code /= m;
                }
                load.into_iter().fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Graham (1969): the longest-processing-time rule's makespan is at most
    /// (4/3 − 1/(3M)) of the optimum; checked against brute force on seeded
    /// random instances of 8 units on 2 and 3 shards.
    #[test]
    fn lpt_is_within_grahams_bound_of_the_optimum() {
        let mut rng = crate::rng::stream(7, "shard-test", 8, 0);
        for _ in 0..40 {
            let costs: Vec<f64> = (0..8)
                .map(|_| 1.0 + crate::rng::below(&mut rng, 99) as f64)
                .collect();
            let units: Vec<(String, f64)> = costs
                .iter()
                .enumerate()
                .map(|(i, &c)| (format!("u{i}"), c))
                .collect();
            for m in [2, 3] {
                let shard = assign(&units, m);
                let mut load = vec![0.0; m];
                for (u, &k) in units.iter().zip(&shard) {
                    load[k] += u.1;
                }
                let make = load.into_iter().fold(0.0, f64::max);
                let best = optimum(&costs, m);
                let bound = (4.0 / 3.0 - 1.0 / (3.0 * m as f64)) * best;
                assert!(make <= bound + 1e-9, "{costs:?} m={m}: {make} vs {best}");
            }
        }
    }

    /// By hand: costs 5, 4, 3, 3, 3 on 2 shards go 5→0, 4→1, 3→1, 3→0, 3→1
    /// (loads 8 and 10); equal costs in name order; more shards than units
    /// leave the last ones empty.
    #[test]
    fn assignment_by_hand() {
        let u = |v: &[(&str, f64)]| -> Vec<(String, f64)> {
            v.iter().map(|(n, c)| (n.to_string(), *c)).collect()
        };
        let units = u(&[("a", 5.0), ("b", 4.0), ("c", 3.0), ("d", 3.0), ("e", 3.0)]);
        assert_eq!(assign(&units, 2), vec![0, 1, 1, 0, 1]);
        assert_eq!(assign(&u(&[("x", 1.0), ("y", 2.0)]), 4), vec![1, 0]);
    }

    /// By hand: costs 3 and 1, seconds 2 and 2: shares 75/25 % and
    /// 50/50 %, largest over mean 1.50 and 1.00.
    #[test]
    fn the_balance_table_by_hand() {
        let marker = |k: usize, cost: f64, seconds: f64| Marker {
            shard: k,
            of: 2,
            units: vec![format!("u{k}")],
            cost,
            total_cost: 4.0,
            cells: (k, 1),
            seconds,
        };
        let t = balance_text(&[marker(0, 3.0, 2.0), marker(1, 1.0, 2.0)]);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 4, "{t}");
        let cols = |l: &str| l.split_whitespace().map(String::from).collect::<Vec<_>>();
        assert_eq!(
            cols(lines[1])[..7],
            ["0/2", "75.0", "%", "50.0", "%", "2.0", "0/1"]
        );
        assert_eq!(
            cols(lines[2])[..7],
            ["1/2", "25.0", "%", "50.0", "%", "2.0", "1/1"]
        );
        assert!(
            lines[3].contains("predicted 1.50, measured 1.00 (2 shards)"),
            "{t}"
        );
    }

    /// units_of agrees with assign on the hand example above.
    #[test]
    fn a_shards_units_are_the_assignments() {
        let units: Vec<(String, f64)> =
            [("a", 5.0), ("b", 4.0), ("c", 3.0), ("d", 3.0), ("e", 3.0)]
                .iter()
                .map(|(n, c)| (n.to_string(), *c))
                .collect();
        let s = |index| Shard { index, count: 2 };
        assert_eq!(units_of(&units, s(0)), (vec!["a".into(), "d".into()], 8.0));
        assert_eq!(
            units_of(&units, s(1)),
            (vec!["b".into(), "c".into(), "e".into()], 10.0)
        );
    }

    #[test]
    fn shard_specs_parse_or_name_the_flag() {
        let p = |t: &str| Shard::parse(t, Param::Other("--shard".into()));
        assert_eq!(p("2/3").unwrap(), Shard { index: 2, count: 3 });
        assert_eq!(p("0/1").unwrap().marker(), "0-of-1.json");
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2", "0/10001", ""] {
            let e = p(bad).unwrap_err().to_string();
            assert!(e.contains("--shard") && e.contains("K/M"), "{bad}: {e}");
        }
    }
}
