//! Sharded runs (`mcvar reproduce … --shard K/M`): the cells of a recipe
//! split over M processes that share one output folder, then merged by a
//! run without `--shard`, which finds every cell done ([`super::cells`]) and
//! writes the tables, figures and report exactly as one process would.
//!
//! **The assignment.** The unit is a sampler: every cell of one sampler (all
//! its domains, integrands and N, and its Cornell box rows) goes to one
//! shard, so a shard runs the same code as `--only` does. Units are given a
//! cost ([`unit_cost`]: Σ over its studies of N × trials, × [`SLOW_FACTOR`]
//! for the optimizing samplers, whose realizations cost 10–1000 white-noise
//! sets) and assigned greedily, largest first, each to the least loaded
//! shard (ties: the lower index; units of equal cost in name order): the
//! longest-processing-time rule, within 4/3 of the best makespan (Graham
//! 1969). The assignment is a function of the unit list and M only.
//!
//! **Finishing.** A shard that has computed all its cells writes
//! `DIR/shards/K-of-M.json` (its samplers and cell counts) last; a killed
//! shard writes none. The merge reads these markers and names the shards
//! that did not finish; it then refuses, or with `--missing compute`
//! computes their cells itself.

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

/// How much more an optimizing sampler's cell costs than a fast one's per
/// point and trial, for the balance (a rough middle of the 10–1000 range
/// of [`crate::sampler::descriptor::Cost::Optimizing`]).
pub const SLOW_FACTOR: f64 = 100.0;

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

/// The cost of a unit of studies: Σ N × trials over its (N, trials)
/// pairs, × [`SLOW_FACTOR`] when `slow`.
pub fn unit_cost(cells: impl IntoIterator<Item = (usize, usize)>, slow: bool) -> f64 {
    let sum: f64 = cells.into_iter().map(|(n, t)| n as f64 * t as f64).sum();
    if slow { sum * SLOW_FACTOR } else { sum }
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
