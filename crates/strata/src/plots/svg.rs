//! A minimal SVG document writer: rectangles, polygons, lines, circles and text, with every
//! coordinate printed to a fixed number of decimals so that the same figure gives the same
//! bytes. Text is left to the viewer's fonts (SVG `<text>`), so nothing here needs a font
//! library.

use std::fmt::Write as _;

/// Decimals of every coordinate written (pixels).
const DECIMALS: usize = 2;

/// An SVG document being built, `width × height` pixels, origin top left.
pub struct Svg {
    body: String,
    width: f64,
    height: f64,
    title: String,
}

/// Escapes `&`, `<`, `>` and `"` for SVG/HTML text and attributes.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.DECIMALS$}")
    } else {
        "0".into()
    }
}

impl Svg {
    /// An empty document with a white background and `title` (its `<title>` and `id` source).
    pub fn new(width: f64, height: f64, title: &str) -> Svg {
        let mut s = Svg { body: String::new(), width, height, title: title.to_string() };
        s.rect(0.0, 0.0, width, height, "#ffffff", None);
        s
    }

    /// A filled rectangle, with an optional stroke colour.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: &str, stroke: Option<&str>) {
        let stroke = stroke.map_or(String::new(), |c| format!(" stroke=\"{c}\" stroke-width=\"0.5\""));
        let _ = writeln!(
            self.body,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{fill}\"{stroke}/>",
            num(x),
            num(y),
            num(w.max(0.0)),
            num(h.max(0.0))
        );
    }

    /// A filled polygon with a thin outline.
    pub fn polygon(&mut self, pts: &[[f64; 2]], fill: &str, stroke: &str, stroke_width: f64) {
        let mut p = String::with_capacity(pts.len() * 14);
        for q in pts {
            let _ = write!(p, "{},{} ", num(q[0]), num(q[1]));
        }
        let _ = writeln!(
            self.body,
            "<polygon points=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"{}\"/>",
            p.trim_end(),
            num(stroke_width)
        );
    }

    /// A line segment.
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], stroke: &str, width: f64, dashed: bool) {
        let dash = if dashed { " stroke-dasharray=\"4 3\"" } else { "" };
        let _ = writeln!(
            self.body,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{stroke}\" stroke-width=\"{}\"{dash}/>",
            num(a[0]),
            num(a[1]),
            num(b[0]),
            num(b[1]),
            num(width)
        );
    }

    /// A circle.
    pub fn circle(&mut self, c: [f64; 2], r: f64, fill: &str, stroke: &str) {
        let _ = writeln!(
            self.body,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{fill}\" stroke=\"{stroke}\" stroke-width=\"0.8\"/>",
            num(c[0]),
            num(c[1]),
            num(r)
        );
    }

    /// Text at `at`; `anchor` is `start`, `middle` or `end`.
    pub fn text(&mut self, at: [f64; 2], size: f64, anchor: &str, s: &str) {
        let _ = writeln!(
            self.body,
            "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"{}\" text-anchor=\"{anchor}\">{}</text>",
            num(at[0]),
            num(at[1]),
            num(size),
            escape(s)
        );
    }

    /// Text rotated by −90° (a vertical axis label) centred on `at`.
    pub fn vertical_text(&mut self, at: [f64; 2], size: f64, s: &str) {
        let _ = writeln!(
            self.body,
            "<text transform=\"translate({},{}) rotate(-90)\" font-family=\"sans-serif\" font-size=\"{}\" \
             text-anchor=\"middle\">{}</text>",
            num(at[0]),
            num(at[1]),
            num(size),
            escape(s)
        );
    }

    /// The finished document.
    pub fn finish(self) -> String {
        let id: String =
            self.title.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"{id}\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\">\n<title>{t}</title>\n{body}</svg>\n",
            w = num(self.width),
            h = num(self.height),
            t = escape(&self.title),
            body = self.body
        )
    }
}

/// `n` colours from blue (0) to red (1) through green and yellow, for `t ∈ [0, 1]`.
pub fn ramp(t: f64) -> String {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    // piecewise-linear blue → cyan → green → yellow → red
    let stops: [[f64; 3]; 5] =
        [[49.0, 54.0, 149.0], [69.0, 117.0, 180.0], [116.0, 196.0, 118.0], [254.0, 224.0, 139.0], [215.0, 48.0, 39.0]];
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let c: Vec<u8> = (0..3).map(|k| (stops[i][k] + f * (stops[i + 1][k] - stops[i][k])).round() as u8).collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documents_are_well_formed_and_escaped() {
        let mut s = Svg::new(100.0, 50.0, "ρ < 0.2 & more");
        s.text([1.0, 2.0], 10.0, "start", "a<b");
        s.polygon(&[[0.0, 0.0], [1.0, 0.0], [0.5, 1.0 / 3.0]], "#000", "#fff", 0.5);
        let doc = s.finish();
        assert!(doc.starts_with("<svg ") && doc.ends_with("</svg>\n"));
        assert!(doc.contains("a&lt;b") && doc.contains("&amp; more"));
        assert!(doc.contains("0.50,0.33"), "{doc}");
    }

    #[test]
    fn the_ramp_runs_blue_to_red() {
        assert_eq!(ramp(0.0), "#313695");
        assert_eq!(ramp(1.0), "#d73027");
        assert_eq!(ramp(f64::NAN), ramp(0.0));
    }
}
