//! The gain "spectrum" beside the Fourier spectrum (issue 16): one SVG, a
//! row per sampler, two panels per row, and a CSV of the gains drawn.
//!
//! Left: the gain coefficients of 2-D sets (src/spectrum/gains.rs; Owen 1997,
//! eq. (3.3)–(3.5)): the heat map Γ_{{1,2},(κ1,κ2)} for κ_j < depth, κ1 to
//! the right and κ2 up, with the 1-D gains Γ_{{1},κ1} as a strip above it
//! (aligned with the κ1 columns) and Γ_{{2},κ2} as a strip to its right
//! (aligned with the κ2 rows). With depth ≤ [`MAX_CELL_TEXT_DEPTH`] every
//! cell also carries its value (2 significant digits; exact zeros and
//! integers as such). The panel shows the mean of the gains of the entry's
//! sets, exactly: Σ numerators over M·N(b−1)^{|u|}. Nested uniform
//! scrambling keeps the number of leading digits every pair of points
//! shares, so every Owen-scrambled realization of a net has the gains of the
//! unscrambled net, and their mean is those gains; for jittered and white
//! noise the mean over M sets estimates the expected gain (1 for white noise
//! at every scale).
//!
//! Right: the entry's mean periodogram P(ω) on ‖ω‖∞ ≤ K (src/spectrum/mean.rs),
//! DC at the centre, ω_x to the right, ω_y up (as
//! [`crate::spectrum::image`]), each frequency a square of s×s pixels, s the
//! least integer with s(2K+1) ≥ [`PANEL`], drawn [`PANEL`] pixels wide.
//!
//! Both panels share one colour scale, so that "below white noise" reads the
//! same on both ([`colour`]): log10 v from −2 to 2 through the 11 colours of
//! ColorBrewer's diverging RdBu, dark blue (v ≤ 1e-2) – near white (v = 1,
//! white noise on either side) – dark red (v ≥ 1e2); exactly 0 black (a
//! net's vanishing gains); a negative or NaN value mid gray (neither occurs:
//! Γ ≥ 0, as a variance of a function with a single component shows, and
//! P ≥ 0). DC, P(0) = N, is drawn at its value. A colour bar at the bottom
//! shows the scale. Rasters are embedded as PNG data URIs (RFC 2397):
//! one per gain panel and one per spectrum, one for the colour bar.
//!
//! The CSV: `sampler,u,kappa,gain,numerator,denominator,sets`, one row per
//! entry, u (1-based, by size then lexicographically) and κ (row-major), as
//! `mcvar gains` writes them; gain = numerator/denominator, the mean over
//! `sets` sets (denominator = sets·N(b−1)^{|u|}).
//!
//! [`write_qmc_gain_figure`] draws the QMC study's picture: Sobol and PMJ02
//! Owen-scrambled, jittered and white at N = 1024, depth 12.

use crate::error::{Error, Param, Result};
use crate::experiment::study::build_sampler;
use crate::sampler::TorusSampler;
use crate::scene::png::{encode_rgb8, png_data_uri};
use crate::spectrum::SpectrumGrid;
use crate::spectrum::gains::{Gains, gains};
use crate::spectrum::mean::{check_grid, check_mean_budget, mean_periodogram};
use std::fmt::Write as _;
use std::path::Path;

/// One row of the figure.
#[derive(Debug, Clone, PartialEq)]
pub struct GainEntry {
    /// The row's title: the sampler's spec.
    pub label: String,
    /// The gains of one or more 2-D sets of one N, base and depth: the
    /// panel and the CSV show their exact mean.
    pub gains: Vec<Gains>,
    /// The mean periodogram (d = 2) for the right panel; None leaves it out.
    pub spectrum: Option<SpectrumGrid>,
}

/// The side in pixels of the heat map and of the spectrum as drawn.
pub const PANEL: usize = 384;
/// Up to this depth each cell of the gain panel carries its value.
pub const MAX_CELL_TEXT_DEPTH: usize = 16;
/// The colour of an exact 0.
pub const ZERO: [u8; 3] = [0, 0, 0];
/// The colour of a negative or NaN value.
pub const INVALID: [u8; 3] = [128, 128, 128];
/// log10 of the values drawn in the first and last colours.
pub const LOG10_RANGE: (f64, f64) = (-2.0, 2.0);

/// ColorBrewer 2.0 RdBu, 11 classes (Brewer, colorbrewer2.org), from dark
/// blue to dark red, reversed so that small values are blue.
const RDBU: [[u8; 3]; 11] = [
    [0x05, 0x30, 0x61],
    [0x21, 0x66, 0xac],
    [0x43, 0x93, 0xc3],
    [0x92, 0xc5, 0xde],
    [0xd1, 0xe5, 0xf0],
    [0xf7, 0xf7, 0xf7],
    [0xfd, 0xdb, 0xc7],
    [0xf4, 0xa5, 0x82],
    [0xd6, 0x60, 0x4d],
    [0xb2, 0x18, 0x2b],
    [0x67, 0x00, 0x1f],
];

/// The colour of a gain or a power v: [`ZERO`] for 0, [`INVALID`] for a
/// negative or NaN value, else t = (log10 v − lo)/(hi − lo) clamped to
/// [0, 1] ([`LOG10_RANGE`]), linear in RGB between the 11 RdBu anchors at
/// t = 0, 0.1, …, 1, rounded: 1e-2 and below #053061, 1 #f7f7f7, 1e2 and
/// above #67001f.
pub fn colour(v: f64) -> [u8; 3] {
    if v == 0.0 {
        return ZERO;
    }
    if v.is_nan() || v < 0.0 {
        return INVALID;
    }
    let (lo, hi) = LOG10_RANGE;
    let t = ((v.log10() - lo) / (hi - lo)).clamp(0.0, 1.0) * 10.0;
    let i = (t.floor() as usize).min(9);
    let f = t - i as f64;
    let (a, b) = (RDBU[i], RDBU[i + 1]);
    std::array::from_fn(|c| (a[c] as f64 + f * (b[c] as f64 - a[c] as f64)).round() as u8)
}

/// The exact mean of Γ_{u,κ} over the entry's sets: (numerator, denominator).
fn mean_gain(gs: &[Gains], subset: usize, kappa: &[usize]) -> (i128, i128) {
    let num = gs.iter().map(|g| g.numerator(subset, kappa)).sum();
    (num, gs[0].denominator(subset) * gs.len() as i128)
}

/// Checks that an entry's gains are of 2-D sets of one shape and its
/// spectrum 2-D.
fn check_entry(e: &GainEntry) -> Result<()> {
    let Some(g0) = e.gains.first() else {
        return Err(Error::param(
            Param::Input,
            format!("{}: no gains", e.label),
            "the gains of at least one set",
        ));
    };
    if let Some(g) = e.gains.iter().find(|g| g.dim != 2) {
        return Err(Error::param(
            Param::Dim,
            g.dim,
            "2: the gain figure draws 2-D sets",
        ));
    }
    if e.gains
        .iter()
        .any(|g| (g.n, g.base, g.depth) != (g0.n, g0.base, g0.depth))
    {
        return Err(Error::param(
            Param::Input,
            format!("{}: gains of different N, base or depth", e.label),
            "the gains of sets of one N, base and depth",
        ));
    }
    if let Some(s) = &e.spectrum
        && s.dim != 2
    {
        return Err(Error::param(
            Param::Dim,
            s.dim,
            "2: the gain figure draws 2-D spectra",
        ));
    }
    Ok(())
}

/// A cell's value as text: 0 and whole numbers as such, else 2
/// significant digits (`1.0` is not an exact 1).
fn cell_text(num: i128, den: i128) -> String {
    if num % den == 0 {
        return (num / den).to_string();
    }
    let v = num as f64 / den as f64;
    if v >= 10.0 {
        return format!("{v:.0}");
    }
    if v < 0.01 {
        return format!("{v:.0e}");
    }
    // 2 significant digits; one decimal fewer when rounding reaches the
    // next decade (0.996 is 1.0, not 1.00).
    let decimals = (1 - v.log10().floor() as i32).max(0) as usize;
    let t = format!("{v:.decimals$}");
    if decimals > 0
        && t.parse::<f64>()
            .is_ok_and(|r| r >= 10f64.powi(v.log10().floor() as i32 + 1))
    {
        format!("{v:.prec$}", prec = decimals - 1)
    } else {
        t
    }
}

/// Black or white text, whichever contrasts with the cell's colour
/// (relative luminance, ITU-R BT.709 weights, on the 8-bit values).
fn text_colour(c: [u8; 3]) -> &'static str {
    let y = 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
    if y < 128.0 { "#fff" } else { "#000" }
}

/// XML-escaped text.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Text with `_{…}` subscripts as SVG tspans (shifted down 4 px, at 75 %),
/// escaped.
fn rich(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    let mut lowered = false;
    while let Some(i) = rest.find("_{") {
        let (head, tail) = rest.split_at(i);
        if !head.is_empty() {
            if lowered {
                let _ = write!(out, "<tspan dy=\"-4\">{}</tspan>", esc(&nbsp(head)));
                lowered = false;
            } else {
                out.push_str(&esc(head));
            }
        }
        let end = tail.find('}').unwrap_or(tail.len());
        let sub = &tail[2.min(end)..end];
        let dy = if lowered { 0 } else { 4 };
        let _ = write!(
            out,
            "<tspan dy=\"{dy}\" font-size=\"75%\">{}</tspan>",
            esc(sub)
        );
        lowered = true;
        rest = tail.get(end + 1..).unwrap_or("");
    }
    if !rest.is_empty() {
        if lowered {
            let _ = write!(out, "<tspan dy=\"-4\">{}</tspan>", esc(&nbsp(rest)));
        } else {
            out.push_str(&esc(rest));
        }
    }
    out
}

/// Leading spaces as no-break spaces: renderers drop a tspan's leading
/// white space.
fn nbsp(s: &str) -> String {
    let t = s.trim_start_matches(' ');
    "\u{a0}".repeat(s.len() - t.len()) + t
}

/// An SVG text element.
fn text(out: &mut String, x: f64, y: f64, size: u32, anchor: &str, extra: &str, body: &str) {
    let _ = writeln!(
        out,
        "<text x=\"{x:.1}\" y=\"{y:.1}\" font-family=\"sans-serif\" font-size=\"{size}\" text-anchor=\"{anchor}\"{extra}>{body}</text>"
    );
}

/// An embedded raster drawn at (x, y), `w` × `h` pixels.
fn image(out: &mut String, x: f64, y: f64, w: usize, h: usize, png: &[u8]) {
    let _ = writeln!(
        out,
        "<image x=\"{x:.1}\" y=\"{y:.1}\" width=\"{w}\" height=\"{h}\" preserveAspectRatio=\"none\" image-rendering=\"optimizeSpeed\" style=\"image-rendering:pixelated\" href=\"{}\"/>",
        png_data_uri(png)
    );
}

/// The pixel side of a gain cell at this depth.
fn cell_side(depth: usize) -> usize {
    (PANEL / depth.max(1)).max(4)
}

/// The gap in pixels between the heat map and its strips.
const GAP: usize = 8;

/// The gain panel's raster: the top strip Γ_{{1},κ1}, the heat map, the
/// right strip Γ_{{2},κ2}, white between them.
fn gain_raster(gs: &[Gains]) -> (Vec<u8>, usize, usize) {
    let g = &gs[0];
    let (d, c) = (g.depth, cell_side(g.depth));
    let map = d * c;
    let (w, h) = (map + GAP + c, c + GAP + map);
    let mut rgb = vec![255u8; w * h * 3];
    let mut fill = |x0: usize, y0: usize, col: [u8; 3]| {
        for y in y0..y0 + c {
            for x in x0..x0 + c {
                rgb[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&col);
            }
        }
    };
    let (s1, s2, s12) = subset_indices(g);
    let v = |s: usize, k: &[usize]| {
        let (n, dd) = mean_gain(gs, s, k);
        n as f64 / dd as f64
    };
    for k1 in 0..d {
        fill(k1 * c, 0, colour(v(s1, &[k1])));
        for k2 in 0..d {
            // κ2 up: row d − 1 − κ2 of the map.
            fill(
                k1 * c,
                c + GAP + (d - 1 - k2) * c,
                colour(v(s12, &[k1, k2])),
            );
        }
    }
    for k2 in 0..d {
        fill(map + GAP, c + GAP + (d - 1 - k2) * c, colour(v(s2, &[k2])));
    }
    (rgb, w, h)
}

fn subset_indices(g: &Gains) -> (usize, usize, usize) {
    // subsets(2) = {1}, {2}, {1,2} (src/spectrum/gains.rs).
    let at = |u: &[usize]| g.subset_index(u).expect("a 2-D set has every subset");
    (at(&[0]), at(&[1]), at(&[0, 1]))
}

/// The spectrum's raster (module doc) and its side in pixels.
fn spectrum_raster(grid: &SpectrumGrid) -> (Vec<u8>, usize) {
    let k = grid.k as usize;
    let side = grid.side();
    let s = PANEL.div_ceil(side).max(1);
    let px = side * s;
    let mut rgb = vec![0u8; px * px * 3];
    for r in 0..side {
        let iy = 2 * k - r;
        for c in 0..side {
            let col = colour(grid.power[c * side + iy]);
            for dy in 0..s {
                let row = (r * s + dy) * px;
                for dx in 0..s {
                    let i = (row + c * s + dx) * 3;
                    rgb[i..i + 3].copy_from_slice(&col);
                }
            }
        }
    }
    (rgb, px)
}

/// The spectrum raster's side in pixels for the largest frequency K.
fn spectrum_side(k: u64) -> f64 {
    let side = 2.0 * k as f64 + 1.0;
    (PANEL as f64 / side).ceil().max(1.0) * side
}

/// Checks the rasters of `entries` against the memory budget: per pixel
/// the RGB triple, the PNG (at most about as large) and its base64 text.
fn check_budget(entries: &[GainEntry]) -> Result<()> {
    let mut bytes = 0.0;
    for e in entries {
        if let Some(s) = &e.spectrum {
            let px = spectrum_side(s.k);
            bytes += 8.0 * px * px;
        }
        let c = cell_side(e.gains[0].depth) as f64;
        let side = e.gains[0].depth as f64 * c + GAP as f64 + c;
        bytes += 8.0 * side * side + 256.0 * (e.gains[0].depth as f64 + 1.0).powi(2);
    }
    let k = entries
        .iter()
        .filter_map(|e| e.spectrum.as_ref().map(|s| s.k))
        .max()
        .unwrap_or(0);
    crate::budget::check_memory(Param::MaxFreq, k, bytes, "the gain figure's pictures")
}

/// Layout of a row (pixels).
const LEFT: f64 = 90.0;
const SPEC_X: f64 = 640.0;
const WIDTH: f64 = 1080.0;
const TOP: f64 = 64.0;
const BAR_H: f64 = 110.0;

fn row_height(depth: usize) -> f64 {
    let c = cell_side(depth);
    TOP + (c + GAP + depth * c) as f64 + 56.0
}

/// The SVG text of the figure (module doc): a row per entry, the colour
/// bar at the bottom.
pub fn gain_figure_svg(entries: &[GainEntry]) -> Result<String> {
    if entries.is_empty() {
        return Err(Error::param(
            Param::Input,
            "(none)",
            "at least one sampler's gains for the figure",
        ));
    }
    for e in entries {
        check_entry(e)?;
    }
    check_budget(entries)?;
    let heights: Vec<f64> = entries
        .iter()
        .map(|e| row_height(e.gains[0].depth))
        .collect();
    let total = heights.iter().sum::<f64>() + BAR_H;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{total:.0}\" viewBox=\"0 0 {WIDTH} {total:.0}\">"
    );
    let _ = writeln!(
        out,
        "<rect x=\"0\" y=\"0\" width=\"{WIDTH}\" height=\"{total:.0}\" fill=\"#fff\"/>"
    );
    let mut y0 = 0.0;
    for (e, h) in entries.iter().zip(&heights) {
        draw_row(&mut out, e, y0)?;
        y0 += h;
    }
    colour_bar(&mut out, y0)?;
    out.push_str("</svg>\n");
    Ok(out)
}

/// Tick positions: every value if there are at most 16, else every 4th.
fn ticks(count: usize) -> impl Iterator<Item = usize> {
    let step = if count <= 16 { 1 } else { 4 };
    (0..count).step_by(step)
}

fn draw_row(out: &mut String, e: &GainEntry, y0: f64) -> Result<()> {
    let g = &e.gains[0];
    let m = e.gains.len();
    let (d, c) = (g.depth, cell_side(g.depth));
    let cf = c as f64;
    let map = (d * c) as f64;
    let base = if g.base == 2 {
        String::new()
    } else {
        format!(", base {}", g.base)
    };
    text(
        out,
        WIDTH / 2.0,
        y0 + 26.0,
        18,
        "middle",
        "",
        &esc(&format!("{}, N = {}", e.label, g.n)),
    );
    let sets = if m == 1 {
        "One set".to_string()
    } else {
        format!("Mean of {m} sets")
    };
    text(
        out,
        LEFT + map / 2.0,
        y0 + 50.0,
        13,
        "middle",
        "",
        &rich(&format!(
            "{sets}{base}: gains Γ_{{1,2}}(κ_{{1}}, κ_{{2}}), margins Γ_{{1}}, Γ_{{2}}"
        )),
    );
    // The gain panel.
    let top = y0 + TOP;
    let map_top = top + cf + GAP as f64;
    let (rgb, w, h) = gain_raster(&e.gains);
    image(out, LEFT, top, w, h, &encode_rgb8(&rgb, w, h)?);
    let (s1, s2, s12) = subset_indices(g);
    if d <= MAX_CELL_TEXT_DEPTH {
        let size = if c >= 28 { 10 } else { 8 };
        let mut cell = |x: f64, y: f64, s: usize, k: &[usize]| {
            let (num, den) = mean_gain(&e.gains, s, k);
            let fill = text_colour(colour(num as f64 / den as f64));
            text(
                out,
                x + cf / 2.0,
                y + cf / 2.0 + size as f64 / 3.0,
                size,
                "middle",
                &format!(" fill=\"{fill}\""),
                &esc(&cell_text(num, den)),
            );
        };
        for k1 in 0..d {
            cell(LEFT + (k1 * c) as f64, top, s1, &[k1]);
            for k2 in 0..d {
                let y = map_top + ((d - 1 - k2) * c) as f64;
                cell(LEFT + (k1 * c) as f64, y, s12, &[k1, k2]);
            }
        }
        for k2 in 0..d {
            let y = map_top + ((d - 1 - k2) * c) as f64;
            cell(LEFT + map + GAP as f64, y, s2, &[k2]);
        }
    }
    let bottom = map_top + map;
    for k in ticks(d) {
        let x = LEFT + (k as f64 + 0.5) * cf;
        text(out, x, bottom + 16.0, 12, "middle", "", &k.to_string());
        let y = map_top + (d - 1 - k) as f64 * cf + cf / 2.0 + 4.0;
        text(out, LEFT - 6.0, y, 12, "end", "", &k.to_string());
    }
    text(
        out,
        LEFT + map / 2.0,
        bottom + 38.0,
        13,
        "middle",
        "",
        &rich("κ_{1}"),
    );
    let yl = map_top + map / 2.0;
    text(
        out,
        LEFT - 34.0,
        yl,
        13,
        "middle",
        &format!(" transform=\"rotate(-90 {:.1} {yl:.1})\"", LEFT - 34.0),
        &rich("κ_{2}"),
    );
    text(
        out,
        LEFT - 6.0,
        top + cf / 2.0 + 4.0,
        12,
        "end",
        "",
        &rich("Γ_{1}"),
    );
    let xr = LEFT + map + GAP as f64 + cf + 6.0;
    text(out, xr, yl + 4.0, 12, "start", "", &rich("Γ_{2}"));
    // The spectrum panel, its square aligned with the heat map.
    let p = PANEL as f64;
    let sy = map_top + map / 2.0 - p / 2.0;
    match &e.spectrum {
        None => {
            text(
                out,
                SPEC_X + p / 2.0,
                y0 + 50.0,
                13,
                "middle",
                "",
                "no spectrum",
            );
        }
        Some(s) => {
            text(
                out,
                SPEC_X + p / 2.0,
                y0 + 50.0,
                13,
                "middle",
                "",
                &esc(&format!(
                    "mean periodogram P(ω), {} realization{}, K = {}",
                    s.realizations,
                    if s.realizations == 1 { "" } else { "s" },
                    s.k
                )),
            );
            let (rgb, px) = spectrum_raster(s);
            image(out, SPEC_X, sy, PANEL, PANEL, &encode_rgb8(&rgb, px, px)?);
            let k = s.k as i64;
            let side = (2 * k + 1) as f64;
            for w in [-k, -k / 2, 0, k / 2, k] {
                let x = SPEC_X + (w + k) as f64 / side * p + p / side / 2.0;
                text(out, x, sy + p + 16.0, 12, "middle", "", &w.to_string());
                let y = sy + (k - w) as f64 / side * p + p / side / 2.0 + 4.0;
                text(out, SPEC_X - 6.0, y, 12, "end", "", &w.to_string());
            }
            text(
                out,
                SPEC_X + p / 2.0,
                sy + p + 38.0,
                13,
                "middle",
                "",
                &rich("ω_{x}"),
            );
            let yl = sy + p / 2.0;
            text(
                out,
                SPEC_X - 40.0,
                yl,
                13,
                "middle",
                &format!(" transform=\"rotate(-90 {:.1} {yl:.1})\"", SPEC_X - 40.0),
                &rich("ω_{y}"),
            );
        }
    }
    Ok(())
}

/// The colour bar: a black swatch for 0, then the scale from 1e-2 to 1e2.
fn colour_bar(out: &mut String, y0: f64) -> Result<()> {
    let (w, h) = (480usize, 16usize);
    let (lo, hi) = LOG10_RANGE;
    let mut rgb = Vec::with_capacity(w * h * 3);
    for _ in 0..h {
        for x in 0..w {
            let t = lo + (hi - lo) * (x as f64 + 0.5) / w as f64;
            rgb.extend_from_slice(&colour(10f64.powf(t)));
        }
    }
    let x0 = (WIDTH - w as f64) / 2.0;
    let y = y0 + 20.0;
    image(out, x0, y, w, h, &encode_rgb8(&rgb, w, h)?);
    let _ = writeln!(
        out,
        "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"{h}\" height=\"{h}\" fill=\"#000\"/>",
        x0 - 40.0
    );
    text(
        out,
        x0 - 40.0 + h as f64 / 2.0,
        y + h as f64 + 16.0,
        12,
        "middle",
        "",
        "0",
    );
    for e in lo as i32..=hi as i32 {
        let x = x0 + (e as f64 - lo) / (hi - lo) * w as f64;
        let _ = writeln!(
            out,
            "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#000\"/>",
            y + h as f64,
            y + h as f64 + 4.0
        );
        text(
            out,
            x,
            y + h as f64 + 16.0,
            12,
            "middle",
            "",
            &crate::plot::tick_label(10f64.powi(e)),
        );
    }
    text(
        out,
        WIDTH / 2.0,
        y + h as f64 + 40.0,
        13,
        "middle",
        "",
        &esc(
            "Γ (left) and P (right) on one log scale: 1 = white noise, blue below, red above; black = exactly 0",
        ),
    );
    Ok(())
}

/// The CSV of the gains drawn (module doc).
pub fn gain_figure_csv(entries: &[GainEntry]) -> Result<String> {
    let mut out = String::from("sampler,u,kappa,gain,numerator,denominator,sets\n");
    for e in entries {
        check_entry(e)?;
        let g = &e.gains[0];
        for (s, u) in g.subsets.iter().enumerate() {
            for kappa in g.kappas(u.len()) {
                let (num, den) = mean_gain(&e.gains, s, &kappa);
                let join = |v: &mut dyn Iterator<Item = usize>| {
                    v.map(|x| x.to_string()).collect::<Vec<_>>().join(",")
                };
                let _ = writeln!(
                    out,
                    "\"{}\",\"{}\",\"{}\",{},{num},{den},{}",
                    e.label.replace('"', "\"\""),
                    join(&mut u.iter().map(|j| j + 1)),
                    join(&mut kappa.iter().copied()),
                    num as f64 / den as f64,
                    e.gains.len()
                );
            }
        }
    }
    Ok(out)
}

/// Writes the figure's SVG at `out_svg` and, beside it, its CSV (the same
/// path with the extension `csv`), each whole or not at all
/// ([`crate::io::output`]).
pub fn write_gain_figure(entries: &[GainEntry], out_svg: &Path) -> Result<()> {
    let svg = gain_figure_svg(entries)?;
    let csv = gain_figure_csv(entries)?;
    crate::io::output::write_file(out_svg, svg)?;
    crate::io::output::write_file(out_svg.with_extension("csv"), csv)
}

/// The gains of realizations 0..m of `sampler` at N in base `base` to
/// `depth` (realization r drawn from `stream(seed, stream_tag, N, r)`, the
/// sets `mcvar sample` writes): one set for a deterministic pattern, at
/// most as many as a file holds.
pub fn sampler_gains(
    sampler: &dyn TorusSampler,
    n: usize,
    base: u64,
    depth: usize,
    seed: u64,
    m: usize,
) -> Result<Vec<Gains>> {
    sampler.check_n(n)?;
    let dim = sampler.dim();
    crate::budget::check_memory(
        Param::N,
        n,
        8.0 * n as f64 * dim as f64,
        &format!("a realization of N points in d = {dim}"),
    )?;
    let m = if sampler.deterministic() {
        1
    } else {
        sampler.realizations(n).map_or(m, |r| r.min(m))
    }
    .max(1);
    sampler.prepare(n, seed, m)?;
    let tag = sampler.stream_tag();
    (0..m)
        .map(|r| {
            let set = sampler.sample(n, &mut crate::rng::stream(seed, &tag, n as u64, r as u64))?;
            gains(&set.coords, dim, base, depth)
        })
        .collect()
}

/// The mean periodogram of realizations 0..m at N on ‖ω‖∞ ≤ K by the exact
/// kernel (so the figure depends only on its parameters): one realization
/// when every one has the same periodogram, at most as many as a file holds.
pub fn sampler_spectrum(
    sampler: &dyn TorusSampler,
    n: usize,
    seed: u64,
    m: usize,
    k: u64,
) -> Result<SpectrumGrid> {
    sampler.check_n(n)?;
    check_grid(sampler.dim(), k)?;
    let m = if sampler.deterministic_spectrum() {
        1
    } else {
        sampler.realizations(n).map_or(m, |r| r.min(m))
    }
    .max(1);
    check_mean_budget(None, sampler.dim(), n, m, k, Param::SpectrumRealizations)?;
    // Its picture, refused now rather than after the periodograms.
    let px = spectrum_side(k);
    crate::budget::check_memory(
        Param::MaxFreq,
        k,
        8.0 * px * px,
        &format!("the {px:.0}x{px:.0} picture of the spectrum"),
    )?;
    sampler.prepare(n, seed, m)?;
    mean_periodogram(sampler, n, m, seed, k)
}

/// One row for `spec` in 2-D: the gains of `sets` realizations (base 2) and,
/// unless `spectrum_realizations` is 0, the mean periodogram of that many
/// realizations on ‖ω‖∞ ≤ `max_freq`.
pub fn gain_entry(
    spec: &str,
    n: usize,
    depth: usize,
    seed: u64,
    sets: usize,
    spectrum_realizations: usize,
    max_freq: u64,
) -> Result<GainEntry> {
    let sampler = build_sampler(spec, 2, false)?;
    let gains = sampler_gains(sampler.as_ref(), n, 2, depth, seed, sets)?;
    let spectrum = if spectrum_realizations == 0 {
        None
    } else {
        Some(sampler_spectrum(
            sampler.as_ref(),
            n,
            seed,
            spectrum_realizations,
            max_freq,
        )?)
    };
    Ok(GainEntry {
        label: sampler.spec(),
        gains,
        spectrum,
    })
}

/// The samplers of the QMC study's gain figure: the Owen-scrambled nets
/// (whose gains are the unscrambled nets'), jittered and white noise.
pub const QMC_GAIN_SAMPLERS: [&str; 4] = [
    "sobol:scramble=owen",
    "pmj02:scramble=owen",
    "jittered",
    "white",
];
/// Its N (a (0,10,2)-net for Sobol and PMJ02; 32² for jittered).
pub const QMC_GAIN_N: usize = 1024;
/// Its depth: κ_j from 0 to 11, two levels beyond log2 N = 10.
pub const QMC_GAIN_DEPTH: usize = 12;
/// The sets whose gains it averages.
pub const QMC_GAIN_SETS: usize = 16;

/// Writes `qmc-gains.svg` and `qmc-gains.csv` into `dir`: the rows of
/// [`QMC_GAIN_SAMPLERS`] at [`QMC_GAIN_N`], depth [`QMC_GAIN_DEPTH`], the
/// mean gains of [`QMC_GAIN_SETS`] sets, the mean periodogram of
/// `spectrum_realizations` realizations on ‖ω‖∞ ≤ `max_freq`.
pub fn write_qmc_gain_figure(
    dir: &Path,
    seed: u64,
    spectrum_realizations: usize,
    max_freq: u64,
) -> Result<()> {
    let entries = QMC_GAIN_SAMPLERS
        .iter()
        .map(|spec| {
            gain_entry(
                spec,
                QMC_GAIN_N,
                QMC_GAIN_DEPTH,
                seed,
                QMC_GAIN_SETS,
                spectrum_realizations,
                max_freq,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    write_gain_figure(&entries, &dir.join("qmc-gains.svg"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subscripts_become_tspans() {
        assert_eq!(rich("a<b"), "a&lt;b");
        assert_eq!(
            rich("Γ_{1,2}(κ_{1})"),
            "Γ<tspan dy=\"4\" font-size=\"75%\">1,2</tspan><tspan dy=\"-4\">(κ</tspan><tspan dy=\"4\" font-size=\"75%\">1</tspan><tspan dy=\"-4\">)</tspan>"
        );
        assert_eq!(
            rich("ω_{x}"),
            "ω<tspan dy=\"4\" font-size=\"75%\">x</tspan>"
        );
        assert_eq!(
            rich("Γ_{2} (one)"),
            "Γ<tspan dy=\"4\" font-size=\"75%\">2</tspan><tspan dy=\"-4\">\u{a0}(one)</tspan>"
        );
    }

    #[test]
    fn cell_texts_keep_exact_values_apart() {
        assert_eq!(cell_text(0, 16), "0");
        assert_eq!(cell_text(32, 16), "2");
        assert_eq!(cell_text(15, 16), "0.94");
        assert_eq!(cell_text(31, 16), "1.9");
        assert_eq!(cell_text(1, 1024), "1e-3");
        assert_eq!(cell_text(1, 64), "0.016");
        assert_eq!(cell_text(161, 16), "10");
        // 0.996 and 0.0996 round into the next decade.
        assert_eq!(cell_text(996, 1000), "1.0");
        assert_eq!(cell_text(996, 10000), "0.10");
        assert_eq!(cell_text(95, 100), "0.95");
    }
}
