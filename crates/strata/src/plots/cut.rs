//! The cut view: the cells an axis-aligned plane crosses, each drawn as its section with the
//! plane (prisms, pyramids and tetrahedra in three colours, as in the paper's Figs. 8–12), and
//! the section of the wall, around the body.
//!
//! The view window is the wall's section grown by [`WINDOW_GROWTH`] of its larger extent on
//! every side (the walls' bounding box when the plane misses them).
//!
//! A cell is cut when some vertex lies below the plane and some on or above it; its section
//! is the polygon of the points where its edges cross the plane, ordered by angle about their
//! mean (exact for convex cells; a prism of a layer is convex up to its twist). Only sections
//! that meet the view window are drawn.

use strata_mesh::cell::descriptor;
use strata_mesh::{BoundaryKind, CellKind, VolumeMesh};

use super::svg::{escape, Svg};

const W: f64 = 900.0;
/// Largest and smallest figure height (pixels); between them it follows the window's shape.
const H_MAX: f64 = 620.0;
const H_MIN: f64 = 240.0;
/// Margin of the drawing inside the figure (pixels; the top one holds the title and legend).
const MARGIN: [f64; 2] = [12.0, 44.0];
/// The view window is the wall's section, each side grown by this share of its larger extent.
pub const WINDOW_GROWTH: f64 = 0.25;

/// An axis-aligned cutting plane `x[axis] = value`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Cut {
    /// 0, 1 or 2 for x, y, z.
    pub axis: usize,
    /// The plane's coordinate.
    pub value: f64,
}

impl Cut {
    /// Parses `x=V`, `y=V` or `z=V`.
    pub fn parse(s: &str) -> Result<Cut, String> {
        let bad = || format!("cut plane {s:?}: expected x=V, y=V or z=V (V a number)");
        let (a, v) = s.split_once('=').ok_or_else(bad)?;
        let axis = match a.trim() {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            _ => return Err(bad()),
        };
        let value: f64 = v.trim().parse().map_err(|_| bad())?;
        if !value.is_finite() {
            return Err(bad());
        }
        Ok(Cut { axis, value })
    }

    /// The plane `y = ` the centre of the walls' bounding box (`None` without walls).
    pub fn through_walls(mesh: &VolumeMesh) -> Option<Cut> {
        let (lo, hi) = wall_box(mesh)?;
        Some(Cut { axis: 1, value: 0.5 * (lo[1] + hi[1]) })
    }

    /// The two in-plane axes (u to the right, v up).
    fn plane_axes(self) -> [usize; 2] {
        match self.axis {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        }
    }

    /// `x=V` etc.
    pub fn label(self) -> String {
        format!("{}={}", ["x", "y", "z"][self.axis.min(2)], self.value)
    }
}

/// Bounding box of the wall boundary triangles.
fn wall_box(mesh: &VolumeMesh) -> Option<([f64; 3], [f64; 3])> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut any = false;
    for (t, p) in mesh.bnd_tris.iter().zip(&mesh.bnd_tri_patch) {
        if mesh.patches.get(p.idx()).is_some_and(|q| q.kind == BoundaryKind::Wall) {
            for v in t {
                let x = mesh.points[v.idx()];
                for d in 0..3 {
                    lo[d] = lo[d].min(x[d]);
                    hi[d] = hi[d].max(x[d]);
                }
            }
            any = true;
        }
    }
    any.then_some((lo, hi))
}

/// The section of the cell with vertex positions `p` and edges `edges`, in plane coordinates.
fn section(p: &[[f64; 3]], edges: &[[usize; 2]], cut: Cut) -> Vec<[f64; 2]> {
    let [u, v] = cut.plane_axes();
    let (a, c) = (cut.axis, cut.value);
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(6);
    for &[i, j] in edges {
        let (pi, pj) = (p[i], p[j]);
        if (pi[a] < c) == (pj[a] < c) {
            continue;
        }
        let t = (c - pi[a]) / (pj[a] - pi[a]);
        pts.push([pi[u] + t * (pj[u] - pi[u]), pi[v] + t * (pj[v] - pi[v])]);
    }
    if pts.len() < 3 {
        return Vec::new();
    }
    let n = pts.len() as f64;
    let m = [pts.iter().map(|q| q[0]).sum::<f64>() / n, pts.iter().map(|q| q[1]).sum::<f64>() / n];
    pts.sort_by(|x, y| (x[1] - m[1]).atan2(x[0] - m[0]).total_cmp(&(y[1] - m[1]).atan2(y[0] - m[0])));
    pts
}

/// Colour of each kind's sections.
fn colour(kind: CellKind) -> &'static str {
    match kind {
        CellKind::Prism => "#4575b4",
        CellKind::Pyramid => "#f46d43",
        CellKind::Tet => "#fee090",
        CellKind::Hex => "#999999",
    }
}

/// The cut view of `mesh` at `cut`, around its walls (`None` without wall triangles).
pub fn cut_svg(mesh: &VolumeMesh, cut: Cut) -> Option<String> {
    let (lo, hi) = wall_box(mesh)?;
    let [u, v] = cut.plane_axes();
    let segments = wall_section(mesh, cut);
    // the window: the wall's section (or, when the plane misses the wall, its box) grown
    let mut b = [lo[u], hi[u], lo[v], hi[v]];
    if !segments.is_empty() {
        b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        for q in segments.iter().flatten() {
            b = [b[0].min(q[0]), b[1].max(q[0]), b[2].min(q[1]), b[3].max(q[1])];
        }
    }
    let (gu, gv) = (WINDOW_GROWTH * (b[1] - b[0]).max(1e-300), WINDOW_GROWTH * (b[3] - b[2]).max(1e-300));
    let g = gu.max(gv);
    let win = [b[0] - g, b[1] + g, b[2] - g, b[3] + g];
    let aw = W - 2.0 * MARGIN[0];
    let fit = aw * (win[3] - win[2]) / (win[1] - win[0]) + MARGIN[1] + MARGIN[0];
    let h = fit.clamp(H_MIN, H_MAX);
    let ah = h - MARGIN[1] - MARGIN[0];
    let scale = (aw / (win[1] - win[0])).min(ah / (win[3] - win[2]));
    let (ox, oy) =
        (MARGIN[0] + 0.5 * (aw - scale * (win[1] - win[0])), MARGIN[1] + 0.5 * (ah - scale * (win[3] - win[2])));
    let to_px = |q: [f64; 2]| [ox + (q[0] - win[0]) * scale, oy + (win[3] - q[1]) * scale];
    let title = format!("cut {}", cut.label());
    let mut s = Svg::new(W, h, &title);
    let mut counts = [0usize; 4];
    for kind in [CellKind::Tet, CellKind::Pyramid, CellKind::Prism, CellKind::Hex] {
        let d = descriptor(kind);
        let cells: Box<dyn Iterator<Item = &[strata_mesh::VertexId]>> = match kind {
            CellKind::Tet => Box::new(mesh.tets.iter().map(|c| &c[..])),
            CellKind::Pyramid => Box::new(mesh.pyramids.iter().map(|c| &c[..])),
            CellKind::Prism => Box::new(mesh.prisms.iter().map(|c| &c[..])),
            CellKind::Hex => Box::new(mesh.hexes.iter().map(|c| &c[..])),
        };
        let mut p = [[0.0; 3]; 8];
        for c in cells {
            for (k, id) in c.iter().enumerate() {
                p[k] = mesh.points[id.idx()];
            }
            let sec = section(&p[..c.len()], d.edges, cut);
            if sec.is_empty() {
                continue;
            }
            let inside = sec.iter().any(|q| q[0] >= win[0] && q[0] <= win[1] && q[1] >= win[2] && q[1] <= win[3]);
            if !inside {
                continue;
            }
            counts[kind as usize] += 1;
            let px: Vec<[f64; 2]> = sec.into_iter().map(to_px).collect();
            s.polygon(&px, colour(kind), "#333333", 0.3);
        }
    }
    // the wall's section, on top
    for [a, b] in &segments {
        s.line(to_px(*a), to_px(*b), "#000000", 1.2, false);
    }
    // sections that reach past the window are masked by the frame
    let [fx0, fy0] = to_px([win[0], win[3]]);
    let [fx1, fy1] = to_px([win[1], win[2]]);
    s.rect(0.0, 0.0, W, fy0, "#ffffff", None);
    s.rect(0.0, fy1, W, h - fy1, "#ffffff", None);
    s.rect(0.0, 0.0, fx0, h, "#ffffff", None);
    s.rect(fx1, 0.0, W - fx1, h, "#ffffff", None);
    s.rect(fx0, fy0, fx1 - fx0, fy1 - fy0, "none", Some("#999999"));
    let legend = format!(
        "{}: prisms {}, pyramids {}, tetrahedra {} cut in view",
        escape(&title),
        counts[CellKind::Prism as usize],
        counts[CellKind::Pyramid as usize],
        counts[CellKind::Tet as usize]
    );
    s.text([MARGIN[0], 18.0], 14.0, "start", &legend);
    for (k, kind) in [CellKind::Prism, CellKind::Pyramid, CellKind::Tet].into_iter().enumerate() {
        let x = MARGIN[0] + 110.0 * k as f64;
        s.rect(x, 26.0, 12.0, 12.0, colour(kind), Some("#333333"));
        s.text([x + 16.0, 36.0], 12.0, "start", ["prism", "pyramid", "tetrahedron"][k]);
    }
    Some(s.finish())
}

/// The segments where the wall triangles cross the plane, in plane coordinates.
fn wall_section(mesh: &VolumeMesh, cut: Cut) -> Vec<[[f64; 2]; 2]> {
    let mut out = Vec::new();
    for (t, pa) in mesh.bnd_tris.iter().zip(&mesh.bnd_tri_patch) {
        if mesh.patches.get(pa.idx()).is_some_and(|q| q.kind == BoundaryKind::Wall) {
            let p: Vec<[f64; 3]> = t.iter().map(|v| mesh.points[v.idx()]).collect();
            out.extend(section_segment(&p, cut));
        }
    }
    out
}

/// Where triangle `p` crosses the plane, as a segment in plane coordinates.
fn section_segment(p: &[[f64; 3]], cut: Cut) -> Option<[[f64; 2]; 2]> {
    let pts = {
        let [u, v] = cut.plane_axes();
        let (a, c) = (cut.axis, cut.value);
        let mut out = Vec::with_capacity(2);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let (pi, pj) = (p[i], p[j]);
            if (pi[a] < c) != (pj[a] < c) {
                let t = (c - pi[a]) / (pj[a] - pi[a]);
                out.push([pi[u] + t * (pj[u] - pi[u]), pi[v] + t * (pj[v] - pi[v])]);
            }
        }
        out
    };
    (pts.len() == 2).then(|| [pts[0], pts[1]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::prism_block;

    #[test]
    fn parse_planes() {
        assert_eq!(Cut::parse("y=0.3"), Ok(Cut { axis: 1, value: 0.3 }));
        assert_eq!(Cut::parse(" Z = -2 "), Ok(Cut { axis: 2, value: -2.0 }));
        assert!(Cut::parse("w=1").is_err() && Cut::parse("x=").is_err() && Cut::parse("x=inf").is_err());
    }

    #[test]
    fn a_unit_tet_cut_in_half_is_a_triangle() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let sec = section(&p, descriptor(CellKind::Tet).edges, Cut { axis: 2, value: 0.5 });
        assert_eq!(sec.len(), 3);
        let area = 0.5
            * ((sec[1][0] - sec[0][0]) * (sec[2][1] - sec[0][1]) - (sec[2][0] - sec[0][0]) * (sec[1][1] - sec[0][1]));
        // counter-clockwise, the triangle (0,0), (0.5,0), (0,0.5)
        assert!((area - 0.125).abs() < 1e-12, "{area}");
    }

    #[test]
    fn a_block_of_prisms_is_drawn_as_prism_sections() {
        let mut m = prism_block([3, 3, 2], [0.0; 3], [1.0; 3]);
        for p in &mut m.patches {
            p.kind = BoundaryKind::Wall;
        }
        let svg = cut_svg(&m, Cut { axis: 1, value: 0.5 }).expect("walls");
        assert!(svg.contains("prisms ") && svg.contains("#4575b4"));
        assert!(!svg.contains("prisms 0,"), "{}", &svg[..400]);
        assert!(svg.matches("<polygon").count() >= 6);
    }
}
