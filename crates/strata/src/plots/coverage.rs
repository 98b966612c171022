//! The coverage map: three orthographic views of the wall (from above, from the side, from the
//! front), each triangle coloured by the layers its vertices reached (mean over its three
//! vertices, over the full count), shaded by how squarely it faces the viewer, with the stop
//! seeds marked.
//!
//! Each view is rasterised with a depth buffer at one SVG unit per pixel and written as runs
//! of equal colour (`<rect>` per run), so the figure stays a few hundred kilobytes for a wall
//! of a million triangles; the seeds are drawn on top as circles.

use strata_mesh::SurfaceMesh;

use super::svg::{ramp, Svg};

/// Pixels of each view's drawing box (width, height).
const VIEW: [f64; 2] = [440.0, 260.0];
const PAD: f64 = 14.0;
const TOP: f64 = 44.0;
/// Colour levels of the layer fraction (0, 1/(L−1), …, 1).
const LEVELS: usize = 11;
/// Shade factors by |cos| between the normal and the view direction (below 1/3, below 2/3,
/// above).
const SHADES: [f64; 3] = [0.62, 0.8, 1.0];

/// The three views: (title, u axis, v axis, depth axis, depth sign: the viewer's side).
const VIEWS: [(&str, usize, usize, usize, f64); 3] = [
    ("from above (x, y)", 0, 1, 2, 1.0),
    ("from the side (x, z)", 0, 2, 1, -1.0),
    ("from the front (y, z)", 1, 2, 0, -1.0),
];

/// What the coverage map shows.
pub struct Coverage<'a> {
    /// The wall surface (its points and the triangles of `walls` patches).
    pub surface: &'a SurfaceMesh,
    /// Per patch: a wall.
    pub walls: &'a [bool],
    /// Layers reached per surface vertex (`None`: off the wall).
    pub vertex_layers: &'a [Option<u32>],
    /// The full layer count.
    pub full: u32,
    /// The seeds' positions.
    pub seeds: &'a [[f64; 3]],
}

/// The colour of palette entry `k` (`level · 3 + shade`).
fn palette(k: u16) -> String {
    let (level, shade) = (k as usize / 3, k as usize % 3);
    let c = ramp(level as f64 / (LEVELS - 1) as f64);
    let ch = |i: usize| u8::from_str_radix(&c[1 + 2 * i..3 + 2 * i], 16).unwrap_or(0);
    let f = SHADES[shade];
    format!("#{:02x}{:02x}{:02x}", ((ch(0) as f64) * f) as u8, ((ch(1) as f64) * f) as u8, ((ch(2) as f64) * f) as u8)
}

/// One rasterised view: palette index per pixel (`u16::MAX`: background), `nx × ny`.
struct Raster {
    nx: usize,
    ny: usize,
    px: Vec<u16>,
    depth: Vec<f64>,
}

impl Raster {
    fn new(nx: usize, ny: usize) -> Raster {
        Raster { nx, ny, px: vec![u16::MAX; nx * ny], depth: vec![f64::NEG_INFINITY; nx * ny] }
    }

    /// Fills the triangle `q` (pixel coordinates, depth; larger depth nearer) with `colour`.
    fn triangle(&mut self, q: [[f64; 3]; 3], colour: u16) {
        let x0 = q.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min).floor().max(0.0) as usize;
        let x1 = (q.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max).ceil() as usize).min(self.nx);
        let y0 = q.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min).floor().max(0.0) as usize;
        let y1 = (q.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max).ceil() as usize).min(self.ny);
        let area = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
        if area.abs() < 1e-12 {
            return;
        }
        for y in y0..y1 {
            for x in x0..x1 {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let w = |a: [f64; 3], b: [f64; 3]| ((b[0] - a[0]) * (cy - a[1]) - (cx - a[0]) * (b[1] - a[1])) / area;
                let (l0, l1, l2) = (w(q[1], q[2]), w(q[2], q[0]), w(q[0], q[1]));
                if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                    continue;
                }
                let d = l0 * q[0][2] + l1 * q[1][2] + l2 * q[2][2];
                let k = y * self.nx + x;
                if d > self.depth[k] {
                    self.depth[k] = d;
                    self.px[k] = colour;
                }
            }
        }
    }
}

/// The coverage map's SVG (`None` without wall triangles).
pub fn coverage_svg(c: &Coverage) -> Option<String> {
    let s = c.surface;
    let is_wall = |f: usize| s.tri_patch.get(f).is_some_and(|p| c.walls.get(p.idx()).copied().unwrap_or(false));
    let wall: Vec<usize> = (0..s.tris.len()).filter(|&f| is_wall(f)).collect();
    if wall.is_empty() {
        return None;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &f in &wall {
        for v in s.tris[f] {
            let p = s.points[v.idx()];
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
    }
    let full = c.full.max(1) as f64;
    let level = |f: usize| {
        let t = s.tris[f];
        let sum: f64 = t.iter().map(|v| c.vertex_layers.get(v.idx()).copied().flatten().unwrap_or(0) as f64).sum();
        (((sum / 3.0) / full).clamp(0.0, 1.0) * (LEVELS - 1) as f64).floor() as u16
    };
    let width = 2.0 * VIEW[0] + 3.0 * PAD;
    let height = TOP + 2.0 * VIEW[1] + 3.0 * PAD + 20.0;
    let mut svg = Svg::new(width, height, "layer coverage");
    let seeds_note =
        if c.seeds.is_empty() { "no seeds".to_string() } else { format!("{} seeds (circles)", c.seeds.len()) };
    svg.text([PAD, 20.0], 14.0, "start", &format!("layers reached on the wall, of {}; {seeds_note}", c.full));
    for (k, &(title, u, v, w, sign)) in VIEWS.iter().enumerate() {
        let (bx, by) = (PAD + (k % 2) as f64 * (VIEW[0] + PAD), TOP + (k / 2) as f64 * (VIEW[1] + PAD));
        let span = [(hi[u] - lo[u]).max(1e-300), (hi[v] - lo[v]).max(1e-300)];
        let scale = ((VIEW[0] - 8.0) / span[0]).min((VIEW[1] - 22.0) / span[1]);
        let (nx, ny) = ((span[0] * scale).ceil() as usize + 1, (span[1] * scale).ceil() as usize + 1);
        let (ox, oy) = (bx + 0.5 * (VIEW[0] - nx as f64), by + 18.0 + 0.5 * (VIEW[1] - 18.0 - ny as f64));
        let to_px = |p: [f64; 3]| [(p[u] - lo[u]) * scale, (hi[v] - p[v]) * scale, sign * p[w]];
        let mut r = Raster::new(nx, ny);
        for &f in &wall {
            let n = s.tri_normal_raw(strata_mesh::FaceId::from_idx(f));
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            let facing = if len > 0.0 { (n[w] / len).abs() } else { 0.0 };
            let shade = if facing < 1.0 / 3.0 {
                0
            } else if facing < 2.0 / 3.0 {
                1
            } else {
                2
            };
            let q = s.tris[f].map(|vid| to_px(s.points[vid.idx()]));
            r.triangle(q, level(f) * 3 + shade);
        }
        svg.rect(bx, by, VIEW[0], VIEW[1], "#f4f4f4", Some("#cccccc"));
        svg.text([bx + 6.0, by + 14.0], 12.0, "start", title);
        for y in 0..ny {
            let mut x = 0;
            while x < nx {
                let colour = r.px[y * nx + x];
                let start = x;
                while x < nx && r.px[y * nx + x] == colour {
                    x += 1;
                }
                if colour != u16::MAX {
                    svg.rect(ox + start as f64, oy + y as f64, (x - start) as f64, 1.0, &palette(colour), None);
                }
            }
        }
        for p in c.seeds {
            let q = to_px(*p);
            svg.circle([ox + q[0], oy + q[1]], 3.0, "none", "#000000");
        }
    }
    // colour bar in the fourth quadrant
    let (bx, by) = (PAD + VIEW[0] + PAD + 20.0, TOP + VIEW[1] + PAD + 40.0);
    for l in 0..LEVELS {
        svg.rect(bx + 30.0 * l as f64, by, 30.0, 16.0, &palette((l * 3 + 2) as u16), Some("#ffffff"));
    }
    svg.text([bx, by + 32.0], 11.0, "start", "0 layers");
    svg.text([bx + 30.0 * LEVELS as f64, by + 32.0], 11.0, "end", &format!("{} (full)", c.full));
    Some(svg.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::icosphere;

    #[test]
    fn a_fully_covered_sphere_is_red_everywhere_and_has_no_seed() {
        let s = icosphere(3);
        let layers = vec![Some(20); s.points.len()];
        let c = Coverage { surface: &s, walls: &[true], vertex_layers: &layers, full: 20, seeds: &[] };
        let svg = coverage_svg(&c).unwrap();
        // only the full-layer level's three shades appear in the views
        for l in 0..LEVELS - 1 {
            for sh in 0..3 {
                let col = palette((l * 3 + sh) as u16);
                // the colour bar shows every level once, shade 2
                let expect = usize::from(sh == 2);
                assert_eq!(svg.matches(&format!("fill=\"{col}\"")).count(), expect, "level {l} shade {sh}");
            }
        }
        assert!(svg.contains("no seeds") && !svg.contains("<circle"));
    }

    #[test]
    fn seeds_are_marked() {
        let s = icosphere(2);
        let layers = vec![Some(3); s.points.len()];
        let seeds = [s.points[0], s.points[5]];
        let c = Coverage { surface: &s, walls: &[true], vertex_layers: &layers, full: 20, seeds: &seeds };
        let svg = coverage_svg(&c).unwrap();
        assert_eq!(svg.matches("<circle").count(), 6);
        assert!(svg.contains("2 seeds"));
    }
}
