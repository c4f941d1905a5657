//! The full recipes' budget of points per N (`Recipe::max_points`) and the
//! figures' scale (`FigureScale`): the trials each N gets, that a budgeted
//! row is the row of an unbudgeted study with those trials, and that a
//! figure's spectrum is kept as a cell and read back bit for bit.

use mcvar::experiment::cells::CellStore;
use mcvar::experiment::figures::{FigureScale, torus_profile};
use mcvar::experiment::reproduce::{
    FULL_MAX_POINTS, FULL_SLOW_MAX_POINTS, full_recipe, full_sphere_recipe, quick_recipe,
    quick_sphere_recipe,
};
use mcvar::experiment::study::MIN_CAPPED_TRIALS;
use mcvar::experiment::{Progress, Recipe, run_study};

/// min(trials, max(P/N, 100)), worked out by hand for the full recipes:
/// 2^24/65536 = 256, 2^24/49152 = 341.33 → 341, 2^24/16384 = 1024 → 1000;
/// the optimizing samplers' 2^17/256 = 512, 2^17/1024 = 128,
/// 2^17/4096 = 32 → 100 on T², 2^17/192 = 682.67 → 682, 2^17/768 = 170.67
/// → 170, 2^17/3072 → 100 on S², and their 50 spectrum realizations.
#[test]
fn the_full_recipes_trials_per_n_are_the_budget_s() {
    let t = full_recipe();
    let at: Vec<usize> = t.n.iter().map(|&n| t.trials_at(n)).collect();
    assert_eq!(at, vec![1000, 1000, 1000, 1000, 1000, 1000, 256]);
    let s = full_sphere_recipe();
    let at: Vec<usize> = s.n.iter().map(|&n| s.trials_at(n)).collect();
    assert_eq!(at, vec![1000, 1000, 1000, 1000, 1000, 1000, 341]);
    let slow = t.for_sampler(true);
    let at: Vec<usize> = slow.n.iter().map(|&n| slow.trials_at(n)).collect();
    assert_eq!(at, vec![1000, 1000, 512, 128, 100]);
    assert_eq!(slow.spectrum_realizations, 50);
    let slow = s.for_sampler(true);
    let at: Vec<usize> = slow.n.iter().map(|&n| slow.trials_at(n)).collect();
    assert_eq!(at, vec![1000, 1000, 682, 170, 100]);
    assert_eq!(slow.spectrum_realizations, 50);
    assert_eq!((FULL_MAX_POINTS, FULL_SLOW_MAX_POINTS), (1 << 24, 1 << 17));
    // The floor never raises trials above the recipe's own.
    let few = Recipe {
        trials: 40,
        max_points: Some(1),
        ..Recipe::default()
    };
    assert_eq!(few.trials_at(1 << 20), 40);
    assert_eq!(MIN_CAPPED_TRIALS, 100);
    // The quick recipes have no budget: the golden snapshots' trials.
    for r in [quick_recipe(), quick_sphere_recipe()] {
        assert!(r.n.iter().all(|&n| r.trials_at(n) == r.trials));
        let slow = r.for_sampler(true);
        assert!(slow.n.iter().all(|&n| slow.trials_at(n) == slow.trials));
    }
}

/// A budgeted study's row at N is the row an unbudgeted study with
/// trials_at(N) trials computes (trial t's stream depends on (seed, N, t)
/// only), and its rare-hit count uses that row's trials: the HDR image's
/// concentration × N × trials.
#[test]
fn a_budgeted_row_is_the_row_of_its_own_trials() {
    let budgeted = Recipe {
        n: vec![16, 64, 256],
        trials: 400,
        max_points: Some(6400),
        ..quick_recipe()
    };
    let progress = Progress::new(false);
    let image = "image";
    let s = run_study("white", image, &budgeted, &progress).unwrap();
    let trials: Vec<usize> = s.rows.iter().map(|r| r.measured.trials).collect();
    assert_eq!(trials, vec![400, 100, 100]);
    for (row, t) in s.rows.iter().zip([400, 100, 100]) {
        let plain = Recipe {
            n: vec![row.measured.n],
            trials: t,
            max_points: None,
            ..budgeted.clone()
        };
        let one = run_study("white", image, &plain, &progress).unwrap();
        assert_eq!(one.rows[0].measured, row.measured, "N = {}", row.measured.n);
        let (a, b) = (row.rare_hits.unwrap(), one.rows[0].rare_hits.unwrap());
        assert_eq!(a, b, "rare hits at N = {}", row.measured.n);
    }
}

/// The paper's scale: 1000 realizations, the optimizing samplers' own
/// count, pair correlations from at most 32 sets; the quick scale keeps
/// the recipe's (so paper/quick's figures do not change).
#[test]
fn the_figure_scale_picks_the_realizations() {
    let r = full_recipe();
    let paper = FigureScale::paper(16384, 16);
    assert_eq!(paper.recipe(&r, false).spectrum_realizations, 1000);
    assert_eq!(
        paper
            .recipe(&r.for_sampler(true), true)
            .spectrum_realizations,
        16
    );
    assert_eq!(
        paper
            .pcf_recipe(&paper.recipe(&r, false))
            .spectrum_realizations,
        32
    );
    assert_eq!(
        paper
            .pcf_recipe(&paper.recipe(&r, true))
            .spectrum_realizations,
        16
    );
    let quick = FigureScale::quick(1024);
    let q = quick_recipe();
    assert_eq!(quick.recipe(&q, false).spectrum_realizations, 100);
    assert_eq!(
        quick
            .recipe(&q.for_sampler(true), true)
            .spectrum_realizations,
        24
    );
    assert_eq!(quick.pcf_recipe(&q).spectrum_realizations, 100);
}

/// A figure's spectrum is a cell: computed once, then read back equal to
/// the one computed without a store, bit for bit; another N is another cell.
#[test]
fn a_figure_spectrum_is_kept_and_read_back() {
    let dir = std::env::temp_dir().join(format!("mcvar-figcell-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let store = CellStore::new(&dir);
    let plain = Recipe {
        spectrum_realizations: 8,
        ..quick_recipe()
    };
    let kept = Recipe {
        cells: Some(store.clone()),
        ..plain.clone()
    };
    let direct = torus_profile("jittered", 256, &plain).unwrap();
    let first = torus_profile("jittered", 256, &kept).unwrap();
    let again = torus_profile("jittered", 256, &kept).unwrap();
    assert_eq!(store.counts(), (1, 1));
    assert_eq!(first, direct);
    assert_eq!(again, direct);
    torus_profile("jittered", 64, &kept).unwrap();
    assert_eq!(store.counts(), (2, 1));
    std::fs::remove_dir_all(&dir).unwrap();
}
