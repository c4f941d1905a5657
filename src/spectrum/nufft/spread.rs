//! Step 1 of the NUFFT (see [`super`]): spreading every point onto the
//! periodic fine grid with the tensor product of its axes' kernel weights
//! (N2), in the order of the points' fine-grid bins, optionally as Kahan
//! sums; the adds run four wide where the CPU has AVX (the same operations,
//! so the same bits). After Barnett, Magland & af Klinteberg 2019,
//! \[Barnett2019\], §3.1.

use super::kernel::{Kernel, stencil, weights_m, weights_w};
use crate::domain::PointSet;

/// x mod 1 in [0, 1).
#[inline(always)]
fn unit(x: f64) -> f64 {
    if (0.0..1.0).contains(&x) {
        x
    } else {
        let r = x - x.floor();
        if r < 1.0 { r } else { 0.0 }
    }
}

/// Fine cells per bin on the leading axes and on the last (contiguous) axis:
/// points are spread bin by bin, so that consecutive stencils share cache lines.
const BIN_LEAD: usize = 4;
const BIN_LAST: usize = 16;

/// Work buffers of the spreading.
#[derive(Default, Clone)]
pub(super) struct Spreader {
    /// The points' indices, in bin order (a stable counting sort).
    order: Vec<u32>,
    keys: Vec<u32>,
    counts: Vec<u32>,
    wts: Vec<f64>,
    l0: Vec<usize>,
    outer_w: Vec<f64>,
    outer_o: Vec<usize>,
    tmp_w: Vec<f64>,
    tmp_o: Vec<usize>,
    /// The crowd count and its sliding sums ([`crowd`]).
    crowd: Vec<u32>,
    crowd_next: Vec<u32>,
}

/// Step 1 for width W: adds every point's stencil (N2) to `fine`, in point
/// order; with COMP, as Kahan sums whose compensations are in `comp`.
#[inline(always)]
fn spread_w<const W: usize, const COMP: bool>(
    kernel: &Kernel,
    points: &PointSet,
    fine: &mut [f64],
    comp: &mut [f64],
    sp: &mut Spreader,
) {
    let (d, n) = (points.dim, kernel.n);
    let rows = W.pow(d as u32 - 1);
    sp.wts.resize(d * W, 0.0);
    sp.l0.resize(d, 0);
    for b in [&mut sp.outer_w, &mut sp.tmp_w] {
        b.resize(rows, 0.0);
    }
    for b in [&mut sp.outer_o, &mut sp.tmp_o] {
        b.resize(rows, 0);
    }
    for &j in &sp.order {
        let p = &points.coords[j as usize * d..(j as usize + 1) * d];
        let mut i = 0;
        while i + 1 < d {
            let (v, l0) = weights_m::<W, 2>(kernel, [unit(p[i]), unit(p[i + 1])]);
            sp.wts[i * W..(i + 1) * W].copy_from_slice(&v[0]);
            sp.wts[(i + 1) * W..(i + 2) * W].copy_from_slice(&v[1]);
            sp.l0[i] = l0[0];
            sp.l0[i + 1] = l0[1];
            i += 2;
        }
        if i < d {
            let (v, l0) = weights_w::<W>(kernel, unit(p[i]));
            sp.wts[i * W..(i + 1) * W].copy_from_slice(&v);
            sp.l0[i] = l0;
        }
        // The tensor product of the first d − 1 axes' weights, with the
        // fine row each term lands in.
        sp.outer_w[0] = 1.0;
        sp.outer_o[0] = 0;
        let mut len = 1;
        for i in 0..d - 1 {
            let wi = &sp.wts[i * W..(i + 1) * W];
            let l0 = sp.l0[i];
            for j in 0..len {
                let (ow, oo) = (sp.outer_w[j], sp.outer_o[j] * n);
                for (t, &v) in wi.iter().enumerate() {
                    let l = l0 + t;
                    let l = if l >= n { l - n } else { l };
                    sp.tmp_w[j * W + t] = ow * v;
                    sp.tmp_o[j * W + t] = oo + l;
                }
            }
            len *= W;
            std::mem::swap(&mut sp.outer_w, &mut sp.tmp_w);
            std::mem::swap(&mut sp.outer_o, &mut sp.tmp_o);
        }
        // A local copy: the compiler cannot tell that `fine` and `sp.wts` do not
        // overlap, and would reload the weights after every store.
        let last: [f64; W] = sp.wts[(d - 1) * W..].try_into().expect("W weights");
        let l = sp.l0[d - 1];
        for (&ow, &oo) in sp.outer_w[..len].iter().zip(&sp.outer_o[..len]) {
            let start = oo * n;
            if l + W <= n {
                let dst: &mut [f64; W] = (&mut fine[start + l..start + l + W])
                    .try_into()
                    .expect("W cells");
                if COMP {
                    let c: &mut [f64; W] = (&mut comp[start + l..start + l + W])
                        .try_into()
                        .expect("W cells");
                    for t in 0..W {
                        kahan(&mut dst[t], &mut c[t], ow * last[t]);
                    }
                } else {
                    for t in 0..W {
                        dst[t] += ow * last[t];
                    }
                }
            } else {
                // The stencil wraps around the end of the row.
                for (t, &v) in last.iter().enumerate() {
                    let li = l + t;
                    let li = start + if li >= n { li - n } else { li };
                    if COMP {
                        kahan(&mut fine[li], &mut comp[li], ow * v);
                    } else {
                        fine[li] += ow * v;
                    }
                }
            }
        }
    }
}

/// Fills `sp.order` with the points' indices sorted by the bin of their
/// fine cell (stable, so the order depends on the points alone).
pub(super) fn bin_order(points: &PointSet, n: usize, sp: &mut Spreader) {
    let d = points.dim;
    let len = points.len();
    let mut nbins = 1usize;
    for i in 0..d {
        let b = if i + 1 == d { BIN_LAST } else { BIN_LEAD };
        nbins *= n.div_ceil(b);
    }
    sp.keys.clear();
    for p in points.points() {
        let mut key = 0usize;
        for (i, &x) in p.iter().enumerate() {
            let b = if i + 1 == d { BIN_LAST } else { BIN_LEAD };
            let cell = ((unit(x) * n as f64) as usize).min(n - 1);
            key = key * n.div_ceil(b) + cell / b;
        }
        sp.keys.push(key as u32);
    }
    sp.counts.clear();
    sp.counts.resize(nbins + 1, 0);
    for &k in &sp.keys {
        sp.counts[k as usize + 1] += 1;
    }
    for b in 0..nbins {
        sp.counts[b + 1] += sp.counts[b];
    }
    sp.order.clear();
    sp.order.resize(len, 0);
    for (j, &k) in sp.keys.iter().enumerate() {
        let slot = &mut sp.counts[k as usize];
        sp.order[*slot as usize] = j as u32;
        *slot += 1;
    }
}

/// Fine cells per cell of the crowd count, per axis.
const CROWD_CELL: usize = 4;

/// An upper bound on the points that add to any one fine cell: a point at x
/// adds to the w cells from ⌈n·x − w/2⌉ on each axis, so a cell q receives
/// only from points whose fine cell is within r = ⌊w/2⌋ + 1 of q on every
/// axis. The points are counted on a grid of CROWD_CELL^d fine cells, and the
/// bound is the largest count in a periodic box of ⌈(2r+1)/CROWD_CELL⌉ + 1
/// of those cells per axis, which holds any such neighbourhood (separable
/// sliding sums, O((n/CROWD_CELL)^d)). It is N when the points coincide and of
/// order (w+3)^d·N/n^d, plus its fluctuation, when they are spread out.
pub(super) fn crowd(points: &PointSet, n: usize, w: usize, sp: &mut Spreader) -> u64 {
    debug_assert_eq!(sp.order.len(), points.len(), "after bin_order");
    let d = points.dim;
    let len = n.div_ceil(CROWD_CELL);
    let total = len.pow(d as u32);
    let counts = &mut sp.crowd;
    counts.clear();
    counts.resize(total, 0);
    // In bin order (after `bin_order`), so that the increments stay local.
    for &j in &sp.order {
        let p = &points.coords[j as usize * d..(j as usize + 1) * d];
        let mut key = 0;
        for &x in p {
            let cell = ((unit(x) * n as f64) as usize).min(n - 1);
            key = key * len + cell / CROWD_CELL;
        }
        counts[key] += 1;
    }
    let win = crowd_window(w, len, 0);
    let next = &mut sp.crowd_next;
    next.clear();
    next.resize(total, 0);
    // Axis i: `inner` cells per step along it (the lines of it side by
    // side, so that each step is a contiguous sweep), `outer` such slabs.
    let mut sums = Vec::new();
    let mut inner = 1;
    for _ in 0..d {
        let outer = total / (len * inner);
        for o in 0..outer {
            if inner == 1 {
                // The contiguous axis: one running sum.
                let line = &counts[o * len..(o + 1) * len];
                let mut s: u32 = (0..win).map(|j| line[j % len]).sum();
                for (j, out) in next[o * len..(o + 1) * len].iter_mut().enumerate() {
                    *out = s;
                    // (j + win) mod len, with win ≤ len (no division in the loop).
                    let ahead = if j + win < len {
                        j + win
                    } else {
                        j + win - len
                    };
                    s = s + line[ahead] - line[j];
                }
                continue;
            }
            let line = |j: usize| (o * len + j % len) * inner;
            // The windows [j, j + win) along the axis, wrapped.
            sums.clear();
            sums.resize(inner, 0u32);
            for j in 0..win {
                for (s, &c) in sums.iter_mut().zip(&counts[line(j)..][..inner]) {
                    *s += c;
                }
            }
            for j in 0..len {
                let (add, sub) = (line(j + win), line(j));
                next[sub..sub + inner].copy_from_slice(&sums);
                for r in 0..inner {
                    sums[r] = sums[r] + counts[add + r] - counts[sub + r];
                }
            }
        }
        std::mem::swap(counts, next);
        inner *= len;
    }
    counts.iter().copied().max().unwrap_or(0) as u64
}

/// Crowd cells per axis of [`crowd`]'s boxes at width w, plus `extra`, at
/// most the `len` cells of an axis: ⌈(2r+1)/CROWD_CELL⌉ + 1 with r = ⌊w/2⌋ + 1.
fn crowd_window(w: usize, len: usize, extra: usize) -> usize {
    ((2 * (w / 2 + 1) + 1).div_ceil(CROWD_CELL) + 1 + extra).min(len)
}

/// [`crowd`] made exact where it decides, in d = 2: whether some fine cell
/// receives more than `limit` points. Returns crowd's bound where that is at
/// most `limit` (or `limit` is 0, or d ≠ 2); otherwise each box of the bound
/// that counts more than `limit` is refined to the exact counts of the
/// CROWD_CELL² cells it stands for (every point of the box and one more
/// crowd cell around it, taken from the bins of [`bin_order`] that cover
/// them, tested against the cells with its own stencil, [`stencil`]), and
/// the result is the first exact count above `limit`, or
/// else the largest of the exact counts and the other boxes' bounds. So the
/// result is at most `limit` exactly when no cell receives more than `limit`
/// points, and then it bounds every cell's count. Past `budget` refined boxes
/// it stops and returns crowd's bound (above `limit`): the refinement costs
/// up to (win + 1)²·CROWD_CELL² tests per box, and a set whose boxes mostly
/// exceed `limit` is compensated anyway.
pub(super) fn crowd_within(
    points: &PointSet,
    kernel: &Kernel,
    sp: &mut Spreader,
    limit: u64,
    budget: usize,
) -> u64 {
    let (n, w) = (kernel.n, kernel.w);
    let coarse = crowd(points, n, w, sp);
    if coarse <= limit || limit == 0 || points.dim != 2 {
        return coarse;
    }
    let len = n.div_ceil(CROWD_CELL);
    // One crowd cell more than crowd's window, so that a point whose stencil
    // reaches a cell is in its refined box wherever the last, partial crowd
    // cell of an axis falls.
    let win = crowd_window(w, len, 1);
    let r = w / 2 + 1;
    // The box's points are taken from `bin_order`'s bins (after it,
    // counts[k] ends bin k): a bin row is a crowd row (BIN_LEAD =
    // CROWD_CELL), a bin column four crowd columns, so the bins that cover
    // the box hold its points and a few more, which the stencil test below
    // leaves out, as it does every point whose stencil misses the cell.
    const { assert!(BIN_LEAD == CROWD_CELL && BIN_LAST.is_multiple_of(CROWD_CELL)) };
    let (order, ends) = (&sp.order, &sp.counts);
    let bin_cols = n.div_ceil(BIN_LAST);
    let per = BIN_LAST / CROWD_CELL;
    let bin = |k: usize| &order[if k == 0 { 0 } else { ends[k - 1] as usize }..ends[k] as usize];
    let mut cols = Vec::with_capacity(win);
    let mut best = 0u64;
    let mut refined = 0;
    for (bx, &s) in sp.crowd.iter().enumerate() {
        if u64::from(s) <= limit {
            best = best.max(u64::from(s));
            continue;
        }
        refined += 1;
        if refined > budget {
            return coarse;
        }
        // Box (b0, b1) bounds the cells q with ⌊((q − r) mod n)/CROWD_CELL⌋ = b on
        // each axis, q = (c + r) mod n for c in the crowd cell b; it starts one
        // crowd cell early here (see `win`).
        let (b0, b1) = (bx / len, bx % len);
        let cells = |b: usize| {
            let lo = b * CROWD_CELL;
            (lo..(lo + CROWD_CELL).min(n)).map(move |c| (c + r) % n)
        };
        let mut count = [[0u64; CROWD_CELL]; CROWD_CELL];
        // The bin columns of the box's crowd columns, each once.
        cols.clear();
        cols.extend((0..win).map(|a1| ((b1 + len - 1 + a1) % len) / per));
        cols.sort_unstable();
        cols.dedup();
        for a0 in 0..win {
            let row = (b0 + len - 1 + a0) % len;
            for &c in &cols {
                for &j in bin(row * bin_cols + c) {
                    let p = &points.coords[2 * j as usize..2 * j as usize + 2];
                    let s0 = stencil(n, w, unit(p[0])).0;
                    let s1 = stencil(n, w, unit(p[1])).0;
                    for (i0, q0) in cells(b0).enumerate() {
                        if (q0 + n - s0) % n >= w {
                            continue;
                        }
                        for (i1, q1) in cells(b1).enumerate() {
                            if (q1 + n - s1) % n < w {
                                count[i0][i1] += 1;
                            }
                        }
                    }
                }
            }
        }
        let m = count.iter().flatten().copied().max().unwrap_or(0);
        if m > limit {
            return m;
        }
        best = best.max(m);
    }
    best
}

/// s += y as a Kahan sum with compensation c (the value is s − c).
#[inline(always)]
fn kahan(s: &mut f64, c: &mut f64, y: f64) {
    let y = y - *c;
    let t = *s + y;
    *c = (t - *s) - y;
    *s = t;
}

/// Step 1 for the plan's width, compiled for the baseline target.
#[inline(always)]
fn spread_any<const COMP: bool>(
    kernel: &Kernel,
    points: &PointSet,
    fine: &mut [f64],
    comp: &mut [f64],
    sp: &mut Spreader,
) {
    macro_rules! go {
        ($($w:literal)*) => {
            match kernel.w {
                $($w => spread_w::<$w, COMP>(kernel, points, fine, comp, sp),)*
                _ => unreachable!("kernel width"),
            }
        };
    }
    go!(2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

/// [`spread_any`] compiled with AVX enabled: four-wide f64 arithmetic. The
/// operations are the same (no FMA contraction), so the bits are too.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn spread_avx<const COMP: bool>(
    kernel: &Kernel,
    points: &PointSet,
    fine: &mut [f64],
    comp: &mut [f64],
    sp: &mut Spreader,
) {
    spread_any::<COMP>(kernel, points, fine, comp, sp)
}

/// Step 1, on the widest vector unit the CPU has.
pub(super) fn spread<const COMP: bool>(
    kernel: &Kernel,
    points: &PointSet,
    fine: &mut [f64],
    comp: &mut [f64],
    sp: &mut Spreader,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX (checked just above), the only
        // requirement of `spread_avx`.
        unsafe { spread_avx::<COMP>(kernel, points, fine, comp, sp) };
        return;
    }
    spread_any::<COMP>(kernel, points, fine, comp, sp)
}
