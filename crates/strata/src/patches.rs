//! Per-patch layer settings (`[patch."NAME"]` sections of a case file, `NAME` a glob with `*`
//! and `?`): a layer count (`layers = 0` for a wall without layers), a first height and a
//! growth ratio per wall patch, turned into per-vertex values for the layer stage. Two
//! sections may match one patch only if they set different keys.
//!
//! A vertex on several wall patches takes the smallest count, the smallest first height and
//! the smallest growth of them, so the shared edge has one column and no crack; criterion 4
//! then ramps the count across the edge one layer per ring, the first heights are graded from
//! the edge by at most [`FIRST_HEIGHT_GRADE`] per edge of the wall (a first-cell height that
//! jumps by a factor ten from one column to the next is a solver's problem, not a geometric
//! one), and the growths by at most `FIRST_HEIGHT_GRADE^(1/(n_l − 1))` per edge, so that the
//! growth alone changes the top layer of two neighbouring columns by at most that grade too.

use serde::Serialize;
use strata_mesh::{SurfaceMesh, VertexId};

use crate::Error;

/// Largest ratio between the first heights of two wall vertices joined by an edge.
pub const FIRST_HEIGHT_GRADE: f64 = 1.2;

/// The settings of one `[patch."PATTERN"]` section.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PatchStack {
    /// Layer count on the patch (0: no layers).
    pub layers: Option<u32>,
    /// First-layer height on the patch (input units).
    pub first_height: Option<f64>,
    /// Growth ratio μ of the stack on the patch.
    pub growth: Option<f64>,
}

/// A section: the glob it applies to and its settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PatchRule {
    /// Patch name or glob (`*` any run of characters, `?` one character).
    pub pattern: String,
    /// The settings.
    pub stack: PatchStack,
}

/// Whether `name` matches the glob `pattern` (`*` and `?`; every other character itself).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    // iterative matcher with one backtrack point for the last `*`
    let (mut i, mut j, mut star, mut mark) = (0usize, 0usize, None::<usize>, 0usize);
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some(i);
            mark = j;
            i += 1;
        } else if let Some(s) = star {
            i = s + 1;
            mark += 1;
            j = mark;
        } else {
            return false;
        }
    }
    while i < p.len() && p[i] == '*' {
        i += 1;
    }
    i == p.len()
}

/// The settings of each patch of `s` (indexed by patch). A rule whose pattern matches no patch,
/// that sets a non-positive or non-finite first height, or that sets a key another rule also
/// sets on the same patch (two globs overlapping), is refused naming the file and the patches.
pub fn resolve(file: &str, s: &SurfaceMesh, rules: &[PatchRule]) -> Result<Vec<PatchStack>, Error> {
    let mut out = vec![PatchStack::default(); s.patches.len()];
    let mut set_by: Vec<[Option<&str>; 3]> = vec![[None; 3]; s.patches.len()];
    let names: Vec<&str> = s.patches.iter().map(|p| p.name.as_str()).collect();
    for r in rules {
        if let Some(h) = r.stack.first_height {
            if !(h.is_finite() && h > 0.0) {
                return Err(Error::Params(format!(
                    "{file}: [patch.\"{}\"] first_height {h} must be a positive number",
                    r.pattern
                )));
            }
        }
        if let Some(mu) = r.stack.growth {
            if !(mu.is_finite() && (1.0..=10.0).contains(&mu)) {
                return Err(Error::Params(format!(
                    "{file}: [patch.\"{}\"] growth {mu} must be a number in [1, 10]",
                    r.pattern
                )));
            }
        }
        let hits: Vec<usize> = (0..names.len()).filter(|&k| glob_match(&r.pattern, names[k])).collect();
        if hits.is_empty() {
            return Err(Error::UnknownPatch {
                file: file.into(),
                name: r.pattern.clone(),
                available: names.join(", "),
            });
        }
        for k in hits {
            let given = [r.stack.layers.is_some(), r.stack.first_height.is_some(), r.stack.growth.is_some()];
            for (key, given) in given.into_iter().enumerate() {
                if !given {
                    continue;
                }
                if let Some(other) = set_by[k][key] {
                    return Err(Error::Params(format!(
                        "{file}: patch {} gets {} from both [patch.\"{other}\"] and [patch.\"{}\"]",
                        names[k],
                        ["layers", "first_height", "growth"][key],
                        r.pattern
                    )));
                }
                set_by[k][key] = Some(&r.pattern);
            }
            if r.stack.layers.is_some() {
                out[k].layers = r.stack.layers;
            }
            if r.stack.first_height.is_some() {
                out[k].first_height = r.stack.first_height;
            }
            if r.stack.growth.is_some() {
                out[k].growth = r.stack.growth;
            }
        }
    }
    Ok(out)
}

/// Per surface vertex: the smallest layer count of the wall patches around it (`u32::MAX`
/// where none sets one, and off the wall), for the layer stage's limits. Empty when no patch
/// sets a count.
pub fn vertex_layer_limits(s: &SurfaceMesh, walls: &[bool], per_patch: &[PatchStack]) -> Vec<u32> {
    if per_patch.iter().all(|p| p.layers.is_none()) {
        return Vec::new();
    }
    let mut lim = vec![u32::MAX; s.points.len()];
    for (t, p) in s.tris.iter().zip(&s.tri_patch) {
        let (true, Some(n)) =
            (walls.get(p.idx()).copied().unwrap_or(false), per_patch.get(p.idx()).and_then(|x| x.layers))
        else {
            continue;
        };
        for v in t {
            lim[v.idx()] = lim[v.idx()].min(n);
        }
    }
    lim
}

/// Per surface vertex: the first height, `h0` unless a wall patch around it sets one (the
/// smallest of them), then graded by [`FIRST_HEIGHT_GRADE`] along the wall edges (a fixed
/// point of `h_v ≤ FIRST_HEIGHT_GRADE · h_u` over every edge). Empty when no patch sets one.
pub fn vertex_first_heights(s: &SurfaceMesh, walls: &[bool], per_patch: &[PatchStack], h0: f64) -> Vec<f64> {
    if per_patch.iter().all(|p| p.first_height.is_none()) {
        return Vec::new();
    }
    graded_minimum(s, walls, |p| per_patch.get(p).and_then(|x| x.first_height).unwrap_or(h0), FIRST_HEIGHT_GRADE, h0)
}

/// Per surface vertex: the growth ratio, `mu` unless a wall patch around it sets one (the
/// smallest of them), then graded along the wall edges so that `μ_v ≤ g μ_u` over every edge,
/// `g = FIRST_HEIGHT_GRADE^(1/(n − 1))` for `n` layers (the growth alone then changes the top
/// layer `h0 μ^(n−1)` of two neighbours by at most [`FIRST_HEIGHT_GRADE`]). Empty when no patch
/// sets one.
pub fn vertex_growths(s: &SurfaceMesh, walls: &[bool], per_patch: &[PatchStack], mu: f64, n: u32) -> Vec<f64> {
    if per_patch.iter().all(|p| p.growth.is_none()) {
        return Vec::new();
    }
    let grade = FIRST_HEIGHT_GRADE.powf(1.0 / f64::from(n.max(2) - 1));
    graded_minimum(s, walls, |p| per_patch.get(p).and_then(|x| x.growth).unwrap_or(mu), grade, mu)
}

/// Per surface vertex: the smallest `value(patch)` of the wall patches around it, then lowered
/// to the fixed point of `x_v ≤ grade · x_u` over every wall edge; `default` off the wall.
fn graded_minimum(s: &SurfaceMesh, walls: &[bool], value: impl Fn(usize) -> f64, grade: f64, default: f64) -> Vec<f64> {
    let mut h = vec![f64::INFINITY; s.points.len()];
    let mut wall_tris: Vec<[VertexId; 3]> = Vec::new();
    for (t, p) in s.tris.iter().zip(&s.tri_patch) {
        if !walls.get(p.idx()).copied().unwrap_or(false) {
            continue;
        }
        let hp = value(p.idx());
        for v in t {
            h[v.idx()] = h[v.idx()].min(hp);
        }
        wall_tris.push(*t);
    }
    // grading to a fixed point: each pass only lowers values, and a value never goes below
    // the smallest one set, so the passes end
    loop {
        let mut changed = false;
        for t in &wall_tris {
            for k in 0..3 {
                let (a, b) = (t[k].idx(), t[(k + 1) % 3].idx());
                for (x, y) in [(a, b), (b, a)] {
                    let lim = grade * h[y];
                    if h[x] > lim {
                        h[x] = lim;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    for x in &mut h {
        if !x.is_finite() {
            *x = default;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes::box_surface;
    use strata_mesh::{BoundaryKind, Patch, PatchId};

    #[test]
    fn globs() {
        assert!(glob_match("wing_*", "wing_upper") && glob_match("wing_*", "wing_"));
        assert!(!glob_match("wing_*", "fuselage") && !glob_match("wing", "wing_upper"));
        assert!(glob_match("w?ng*", "wing") && glob_match("*", "") && glob_match("*a*b", "xxaxxb"));
        assert!(!glob_match("*a*b", "xxaxxbx"));
    }

    /// A box whose top face is a patch `top`: 20 layers on the sides, 5 on the top.
    fn two_patch_box() -> SurfaceMesh {
        let mut s = box_surface([0.0; 3], [1.0; 3], 4);
        s.patches = vec![Patch::new("sides", BoundaryKind::Wall), Patch::new("top", BoundaryKind::Wall)];
        for f in 0..s.tris.len() {
            if s.tri_points(strata_mesh::FaceId::from_idx(f)).iter().all(|p| p[2] == 1.0) {
                s.tri_patch[f] = PatchId::from_idx(1);
            }
        }
        s
    }

    #[test]
    fn the_smallest_setting_wins_on_shared_vertices_and_heights_are_graded() {
        let s = two_patch_box();
        let rules = [
            PatchRule {
                pattern: "t*".into(),
                stack: PatchStack { layers: Some(5), first_height: Some(1e-4), growth: None },
            },
            PatchRule { pattern: "sides".into(), stack: PatchStack::default() },
        ];
        let per = resolve("box", &s, &rules).unwrap();
        assert_eq!(per[1].layers, Some(5));
        let lim = vertex_layer_limits(&s, &[true, true], &per);
        for (v, p) in s.points.iter().enumerate() {
            assert_eq!(lim[v], if p[2] == 1.0 { 5 } else { u32::MAX }, "{p:?}");
        }
        let h = vertex_first_heights(&s, &[true, true], &per, 1e-3);
        for (v, p) in s.points.iter().enumerate() {
            if p[2] == 1.0 {
                assert_eq!(h[v], 1e-4);
            }
            assert!(h[v] <= 1e-3 && h[v] >= 1e-4);
        }
        // one ring below the top edge: graded, not jumping to 1e-3
        let ring = s.points.iter().position(|p| p[2] == 0.75 && p[0] == 0.0 && p[1] == 0.5).unwrap();
        assert!((h[ring] - 1.2e-4).abs() < 1e-12, "{}", h[ring]);
        // growth 1.05 on the top against 1.3 elsewhere, 11 layers: graded by 1.2^(1/10) per edge
        let per = vec![PatchStack::default(), PatchStack { growth: Some(1.05), ..Default::default() }];
        let mu = vertex_growths(&s, &[true, true], &per, 1.3, 11);
        assert_eq!(mu[ring], 1.05 * 1.2f64.powf(0.1));
        for (v, p) in s.points.iter().enumerate() {
            assert!(mu[v] >= 1.05 && mu[v] <= 1.3 && (p[2] < 1.0 || mu[v] == 1.05), "{p:?}: {}", mu[v]);
        }
    }

    #[test]
    fn unknown_patterns_and_bad_heights_are_refused() {
        let s = two_patch_box();
        let r = [PatchRule { pattern: "wing_*".into(), stack: PatchStack::default() }];
        let e = resolve("box.stl", &s, &r).unwrap_err().to_string();
        assert!(e.contains("wing_*") && e.contains("sides, top"), "{e}");
        let r =
            [PatchRule { pattern: "top".into(), stack: PatchStack { first_height: Some(-1.0), ..Default::default() } }];
        assert!(resolve("box.stl", &s, &r).is_err());
        let r = [PatchRule { pattern: "top".into(), stack: PatchStack { growth: Some(0.9), ..Default::default() } }];
        let e = resolve("box.stl", &s, &r).unwrap_err().to_string();
        assert!(e.contains("growth 0.9"), "{e}");
        let five = PatchStack { layers: Some(5), ..Default::default() };
        let r =
            [PatchRule { pattern: "t*".into(), stack: five.clone() }, PatchRule { pattern: "*p".into(), stack: five }];
        let e = resolve("box.stl", &s, &r).unwrap_err().to_string();
        assert!(e.contains("top gets layers from both"), "{e}");
    }
}
