//! Histogram figures: equal-width bins over a fixed range, the count on a linear axis, and the
//! thresholds the paper judges the measure by drawn as dashed lines with their labels.

use super::svg::Svg;

const W: f64 = 560.0;
const H: f64 = 320.0;
/// Plot area margins: left, right, top, bottom (pixels).
const M: [f64; 4] = [64.0, 16.0, 36.0, 48.0];

/// One histogram to draw.
pub struct HistogramPlot<'a> {
    /// Title (and the SVG's id).
    pub title: &'a str,
    /// The measure on the x axis, with its unit.
    pub x_label: &'a str,
    /// Range of the bins.
    pub lo: f64,
    /// Upper end of the last bin.
    pub hi: f64,
    /// Counts of equal-width bins over `[lo, hi]`.
    pub counts: &'a [u64],
    /// Dashed vertical lines: position and label.
    pub thresholds: &'a [(f64, String)],
}

/// A "nice" step (1, 2 or 5 × 10^k) giving about `n` ticks over `span`.
pub fn nice_step(span: f64, n: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / n.max(1.0);
    let p = 10f64.powf(raw.log10().floor());
    let f = raw / p;
    p * if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    }
}

/// A tick label without trailing zeros.
pub fn tick_label(v: f64) -> String {
    if v.abs() >= 1e5 || (v != 0.0 && v.abs() < 1e-3) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The SVG of `h`.
pub fn histogram_svg(h: &HistogramPlot) -> String {
    let mut s = Svg::new(W, H, h.title);
    let (x0, x1, y0, y1) = (M[0], W - M[1], H - M[3], M[2]);
    let span = h.hi - h.lo;
    let xs = |v: f64| x0 + (v - h.lo) / span * (x1 - x0);
    let total: u64 = h.counts.iter().sum();
    let top = h.counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let y_step = nice_step(top, 4.0);
    let y_top = (top / y_step).ceil() * y_step;
    let ys = |c: f64| y0 - c / y_top * (y0 - y1);
    s.text([W / 2.0, 22.0], 15.0, "middle", &format!("{} ({} values)", h.title, total));
    // bars
    let n = h.counts.len().max(1) as f64;
    for (i, &c) in h.counts.iter().enumerate() {
        if c == 0 {
            continue;
        }
        let (a, b) = (h.lo + span * i as f64 / n, h.lo + span * (i + 1) as f64 / n);
        s.rect(xs(a), ys(c as f64), xs(b) - xs(a), y0 - ys(c as f64), "#4575b4", Some("#ffffff"));
    }
    // axes and ticks
    s.line([x0, y0], [x1, y0], "#000000", 1.0, false);
    s.line([x0, y0], [x0, y1], "#000000", 1.0, false);
    let x_step = nice_step(span, 5.0);
    let mut v = (h.lo / x_step).ceil() * x_step;
    while v <= h.hi + 1e-9 * span.abs() {
        s.line([xs(v), y0], [xs(v), y0 + 4.0], "#000000", 1.0, false);
        s.text([xs(v), y0 + 17.0], 11.0, "middle", &tick_label(v));
        v += x_step;
    }
    let mut c = 0.0;
    while c <= y_top + 0.5 * y_step {
        s.line([x0 - 4.0, ys(c)], [x0, ys(c)], "#000000", 1.0, false);
        s.text([x0 - 7.0, ys(c) + 4.0], 11.0, "end", &tick_label(c));
        c += y_step;
    }
    s.text([(x0 + x1) / 2.0, H - 10.0], 12.0, "middle", h.x_label);
    s.vertical_text([16.0, (y0 + y1) / 2.0], 12.0, "cells");
    for (k, (t, label)) in h.thresholds.iter().enumerate() {
        if !(h.lo..=h.hi).contains(t) {
            continue;
        }
        s.line([xs(*t), y0], [xs(*t), y1], "#d73027", 1.5, true);
        // labels near the right end go to the left of their line
        let (dx, anchor) = if xs(*t) > x1 - 0.3 * (x1 - x0) { (-4.0, "end") } else { (4.0, "start") };
        s.text([xs(*t) + dx, y1 + 12.0 + 13.0 * k as f64], 11.0, anchor, label);
    }
    s.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_labels_are_round() {
        assert_eq!(nice_step(1.0, 5.0), 0.2);
        assert_eq!(nice_step(180.0, 5.0), 50.0);
        assert_eq!(nice_step(7300.0, 4.0), 2000.0);
        assert_eq!(tick_label(0.2), "0.2");
        assert_eq!(tick_label(100.0), "100");
        assert_eq!(tick_label(-0.0), "0");
    }

    #[test]
    fn a_histogram_has_one_bar_per_filled_bin_and_its_thresholds() {
        let counts = [0, 3, 10, 0, 1];
        let th = [(0.2, "ρ = 0.2".to_string())];
        let p = HistogramPlot { title: "prism rho", x_label: "ρ", lo: 0.0, hi: 1.0, counts: &counts, thresholds: &th };
        let svg = histogram_svg(&p);
        // background + 3 bars
        assert_eq!(svg.matches("<rect").count(), 4, "{svg}");
        assert!(svg.contains("stroke-dasharray") && svg.contains("ρ = 0.2"));
        assert!(svg.contains("(14 values)"));
    }
}
