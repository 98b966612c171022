//! Direction repair: a node that the element checks of a layer would stop (an invalid cell, or
//! a corner below the removal threshold, algorithms.md §5.4–§5.5) first looks for another
//! visible direction, near its own, for which every cell it takes part in is valid and above
//! the threshold. The search judges the cells that would be made, by the exact checks of the
//! layer loop, so it acts where the geometry of the cells fails, whatever made the direction.
//!
//! Why: the smoothed direction of a node is a compromise over its 1-ring, bounded by the
//! smoothing's tilt cap. At a convex corner joined to its neighbours by needle triangles (a
//! wing's tip trailing-edge corner, where a 14.5° wedge meets the tip edge through slivers a
//! few tenths of a millimetre wide) the corner's visible directions lie in a thin wedge, and
//! its neighbours' lateral edges leave the needles' plane at another angle: the prism on a
//! needle has a negative sub-tetrahedron whichever step the corner takes (its determinant is
//! linear in the corner's step), while the same step along a direction turned within the
//! corner's visible wedge gives a valid prism. Raising the tilt cap everywhere moves every
//! direction, and costs layers elsewhere; the repair moves only the node whose cells fail, and
//! only when a direction that makes them all pass exists.
//!
//! Before the node turns, the other moving corners of its failing cells are turned (towards
//! the node's direction first, then by the same search as below, on their own cells), since
//! they usually see the fluid from a wider cone than the failing node ([`repair_node`]).
//!
//! The candidates are the node's direction turned by each of [`REPAIR_TILTS_DEG`] towards
//! [`REPAIR_AZIMUTHS`] azimuths around it. A candidate is taken only when it is visible from
//! every face of the node with the smoothing's margin and every cell of the node's faces,
//! with the other nodes' images as they are, is valid by exact `orient3d` on every
//! sub-tetrahedron, has no negative node-wise ρ and no corner below its removal threshold
//! (the tests of the layer loop). The smallest tilt with a passing candidate wins, and among
//! its candidates the one whose worst relative ρ is largest (the first on ties): the result
//! depends only on the node's geometry and its neighbours' images.

use strata_mesh::geom::{add, cross, dot, normalize, scale};

use crate::classify::FrontGeometry;
use crate::front::{Front, StopReason};
use crate::transition::{check_face_with_bottom, corner_relative_rhos, lateral, Lateral};

/// Per node, a count kept for one layer of the layer loop (the repairs and the squeezes tried
/// at it), cleared at the next layer in time proportional to the nodes counted.
#[derive(Clone, Debug, Default)]
pub(crate) struct LayerCounts {
    count: Vec<u8>,
    touched: Vec<u32>,
}

impl LayerCounts {
    /// Counts for `nn` nodes, all 0.
    pub(crate) fn new(nn: usize) -> Self {
        Self { count: vec![0; nn], touched: Vec::new() }
    }

    /// Follows a front grown to `nn` nodes (the new nodes at 0).
    pub(crate) fn resize(&mut self, nn: usize) {
        self.count.resize(nn, 0);
    }

    /// Sets every count back to 0 at the start of a layer.
    pub(crate) fn new_layer(&mut self) {
        for &i in &self.touched {
            self.count[i as usize] = 0;
        }
        self.touched.clear();
    }

    /// Node `i`'s count in this layer.
    #[inline]
    pub(crate) fn get(&self, i: usize) -> u8 {
        self.count[i]
    }

    /// Adds one to node `i`'s count.
    pub(crate) fn bump(&mut self, i: usize) {
        if self.count[i] == 0 {
            self.touched.push(i as u32);
        }
        self.count[i] = self.count[i].saturating_add(1);
    }
}

/// After node `j`'s image `img[j]` changed within a rebuild pass: its lateral edge follows,
/// and its faces are checked again.
pub(crate) fn image_changed(front: &Front, img: &[[f64; 3]], lat: &mut [Lateral], dirty_face: &mut [bool], j: usize) {
    lat[j] = lateral(front.node_pos[j], img[j]);
    for &f in front.node_faces.row(j) {
        dirty_face[f as usize] = true;
    }
}

/// Per node, whether its repair was tried in the current layer, and the work list of
/// [`RepairMarks::repair_before_stops`]: each node is repaired at most once per layer, so the
/// rebuild passes of the layer loop still end.
#[derive(Clone, Debug, Default)]
pub(crate) struct RepairMarks {
    tried: LayerCounts,
    changed: Vec<(usize, [f64; 3])>,
}

impl RepairMarks {
    /// Marks for `nn` nodes, none tried.
    pub(crate) fn new(nn: usize) -> Self {
        Self { tried: LayerCounts::new(nn), changed: Vec::new() }
    }

    /// Follows a front grown to `nn` nodes (the new nodes not tried).
    pub(crate) fn resize(&mut self, nn: usize) {
        self.tried.resize(nn);
    }

    /// Clears the marks at the start of a layer.
    pub(crate) fn new_layer(&mut self) {
        self.tried.new_layer();
    }

    /// The repairs of one rebuild pass: every element stop (`Inverted`, `Quality`) in `stops`
    /// of a moving node not yet tried in this layer and not `fixed` (slip plane nodes) first
    /// runs [`repair_node`]; the directions it changes are written to `front.node_dir`,
    /// their lateral edges to `lat` and their faces marked dirty, whether it succeeds or not
    /// (it changes nothing when it fails). A repaired node's stops are removed from `stops`;
    /// the rest are kept, in order. `stops` must be sorted (by node first), so that the later
    /// entries of a repaired node, which judged its old image, go with it.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn repair_before_stops(
        &mut self,
        front: &mut Front,
        geo: &FrontGeometry,
        img: &mut [[f64; 3]],
        lat: &mut [Lateral],
        moving: &[bool],
        dirty_face: &mut [bool],
        stops: &mut Vec<(usize, StopReason)>,
        quality_stop: f64,
        visibility: &[f64],
        sin_margin: f64,
        fixed: &[bool],
    ) {
        debug_assert!(stops.windows(2).all(|w| w[0] <= w[1]));
        let mut kept = 0;
        let mut repaired: Option<usize> = None;
        for k in 0..stops.len() {
            let (i, r) = stops[k];
            if repaired == Some(i) {
                continue;
            }
            if matches!(r, StopReason::Inverted | StopReason::Quality)
                && moving[i]
                && self.tried.get(i) == 0
                && !fixed[i]
            {
                self.tried.bump(i);
                self.changed.clear();
                let ok = repair_node(
                    front,
                    geo,
                    img,
                    moving,
                    i,
                    quality_stop,
                    visibility,
                    sin_margin,
                    fixed,
                    &mut self.changed,
                );
                for &(j, d) in &self.changed {
                    front.node_dir[j] = d;
                    image_changed(front, img, lat, dirty_face, j);
                }
                if ok {
                    repaired = Some(i);
                    continue;
                }
            }
            stops[kept] = stops[k];
            kept += 1;
        }
        stops.truncate(kept);
    }
}

/// Tilts (degrees) from the node's direction tried by [`repair_direction`], smallest first.
pub const REPAIR_TILTS_DEG: [f64; 6] = [5.0, 10.0, 20.0, 30.0, 45.0, 60.0];

/// Azimuths tried around the node's direction at each tilt.
pub const REPAIR_AZIMUTHS: usize = 16;

/// A unit vector perpendicular to the unit vector `d`: `d` crossed with the coordinate axis
/// it is least aligned with (first on ties), normalised.
fn perpendicular(d: [f64; 3]) -> Option<[f64; 3]> {
    let a = d.map(f64::abs);
    let axis = if a[0] <= a[1] && a[0] <= a[2] {
        [1.0, 0.0, 0.0]
    } else if a[1] <= a[2] {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    normalize(cross(d, axis))
}

/// Worst relative ρ of the cells of node `i`'s faces with `i`'s image at `img_i` (the other
/// images from `img`), or `None` when a cell is invalid, has a negative node-wise ρ, or has a
/// corner below its removal threshold ([`crate::march::quality_threshold`] of its node's
/// `visibility`).
#[allow(clippy::too_many_arguments)]
fn cells_pass(
    front: &Front,
    geo: &FrontGeometry,
    img: &[[f64; 3]],
    moving: &[bool],
    i: usize,
    img_i: [f64; 3],
    quality_stop: f64,
    visibility: &[f64],
) -> Option<f64> {
    let mut worst = f64::INFINITY;
    for &f in front.node_faces.row(i) {
        let f = f as usize;
        let fc = front.faces[f];
        let mv = fc.map(|n| moving[n.idx()]);
        let bot = fc.map(|n| front.node_pos[n.idx()]);
        let top = fc.map(|n| if n.idx() == i { img_i } else { img[n.idx()] });
        let (qb, nb) = (geo.face_shape[f], geo.face_normal[f]);
        let c = check_face_with_bottom(bot, top, mv, qb, nb)?;
        if !c.valid || c.worst_rho < 0.0 {
            return None;
        }
        let rel = corner_relative_rhos(bot, top, mv, qb, nb);
        for k in 0..3 {
            if rel[k] < crate::march::quality_threshold(quality_stop, visibility[fc[k].idx()]) {
                return None;
            }
            worst = worst.min(rel[k]);
        }
    }
    Some(worst)
}

/// Whether the cell of face `f` passes the layer loop's element checks with the images `img`.
fn face_passes(
    front: &Front,
    geo: &FrontGeometry,
    img: &[[f64; 3]],
    moving: &[bool],
    f: usize,
    quality_stop: f64,
    visibility: &[f64],
) -> bool {
    let fc = front.faces[f];
    let mv = fc.map(|n| moving[n.idx()]);
    let bot = fc.map(|n| front.node_pos[n.idx()]);
    let top = fc.map(|n| img[n.idx()]);
    let (qb, nb) = (geo.face_shape[f], geo.face_normal[f]);
    let Some(c) = check_face_with_bottom(bot, top, mv, qb, nb) else { return true };
    if !c.valid || c.worst_rho < 0.0 {
        return false;
    }
    let rel = corner_relative_rhos(bot, top, mv, qb, nb);
    (0..3).all(|k| rel[k] >= crate::march::quality_threshold(quality_stop, visibility[fc[k].idx()]))
}

/// Below this `sin` of the angle between two unit vectors, they count as equal or opposite
/// (a construction tolerance: the great circle through them is not defined).
const MIN_SLERP_SIN: f64 = 1e-12;

/// The unit vector a fraction `t` of the way from the unit vector `a` to the unit vector `b`
/// along the great circle (`None` when they are opposite or equal).
fn slerp(a: [f64; 3], b: [f64; 3], t: f64) -> Option<[f64; 3]> {
    let c = dot(a, b).clamp(-1.0, 1.0);
    let w = c.acos();
    let s = w.sin();
    if s.is_nan() || s <= MIN_SLERP_SIN {
        return None;
    }
    normalize(add(scale(a, ((1.0 - t) * w).sin() / s), scale(b, (t * w).sin() / s)))
}

/// Fractions of the way from a neighbour's direction to the failing node's tried by
/// [`repair_node`], smallest first.
pub const REPAIR_BLENDS: [f64; 4] = [0.25, 0.5, 0.75, 1.0];

/// The repair of the moving node `i` that an element check would stop (module docs): first
/// each failing cell of `i`'s faces is mended by turning another moving corner `j` of it
/// (in corner order) towards `i`'s direction, by the first of [`REPAIR_BLENDS`] for which
/// every cell of `j`'s faces passes (what a larger tilt of the smoothing at `j` gives: the
/// lateral edges of a needle's corners closer to parallel); a cell still failing is then
/// mended by the first other moving corner for which [`repair_direction`] finds a turn
/// (any azimuth) under which every cell of that corner's faces passes; only if a cell is
/// still failing is `i`'s own direction turned ([`repair_direction`]). The corners go first
/// because the failing node is the one whose visible directions are the narrowest (the apex
/// of a needle, a knife edge, a wing's tip trailing-edge corner): a turn there moves the
/// column sideways within a thin wedge, and the next layer's fresh direction, computed from
/// the front so bent, leans further (on ONERA M6 the tip trailing-edge nodes turned by 30°,
/// 45° and 30° in three layers ended up marching along the edge); its corners usually see
/// the fluid from a wider cone. `img` is updated for every node whose
/// direction changes, and the new directions are pushed to `changed`. `true` when every cell
/// of `i`'s faces passes at the end; `false` when no repair makes them all pass, and then
/// nothing is changed (`img` as given, `changed` empty: `img[j]` of a moving node `j` is
/// `node_pos[j] + node_step[j]·node_dir[j]`, as the layer loop makes it); `fixed[j]` marks the nodes that may not be turned (slip
/// plane nodes, nodes already turned in this layer).
#[allow(clippy::too_many_arguments)]
pub(crate) fn repair_node(
    front: &Front,
    geo: &FrontGeometry,
    img: &mut [[f64; 3]],
    moving: &[bool],
    i: usize,
    quality_stop: f64,
    visibility: &[f64],
    sin_margin: f64,
    fixed: &[bool],
    changed: &mut Vec<(usize, [f64; 3])>,
) -> bool {
    let di = front.node_dir[i];
    for &f in front.node_faces.row(i) {
        let f = f as usize;
        if face_passes(front, geo, img, moving, f, quality_stop, visibility) {
            continue;
        }
        'corners: for n in front.faces[f] {
            let j = n.idx();
            if j == i || !moving[j] || fixed[j] || changed.iter().any(|&(c, _)| c == j) {
                continue;
            }
            let (dj, step) = (front.node_dir[j], front.node_step[j]);
            for t in REPAIR_BLENDS {
                let Some(c) = slerp(dj, di, t) else { continue 'corners };
                if front.node_faces.row(j).iter().any(|&g| dot(c, geo.face_normal[g as usize]) < sin_margin) {
                    continue;
                }
                let img_j = add(front.node_pos[j], scale(c, step));
                if cells_pass(front, geo, img, moving, j, img_j, quality_stop, visibility).is_some() {
                    img[j] = img_j;
                    changed.push((j, c));
                    break 'corners;
                }
            }
        }
    }
    // Then each cell still failing is mended by a direction of another moving corner found
    // by the search of `repair_direction` (any turn of that corner, not only towards `i`),
    // before `i` itself turns.
    for &f in front.node_faces.row(i) {
        let f = f as usize;
        if face_passes(front, geo, img, moving, f, quality_stop, visibility) {
            continue;
        }
        for n in front.faces[f] {
            let j = n.idx();
            if j == i || !moving[j] || fixed[j] || changed.iter().any(|&(c, _)| c == j) {
                continue;
            }
            if let Some(c) = repair_direction(front, geo, img, moving, j, quality_stop, visibility, sin_margin) {
                img[j] = add(front.node_pos[j], scale(c, front.node_step[j]));
                changed.push((j, c));
                break;
            }
        }
    }
    if front
        .node_faces
        .row(i)
        .iter()
        .all(|&f| face_passes(front, geo, img, moving, f as usize, quality_stop, visibility))
    {
        return true;
    }
    match repair_direction(front, geo, img, moving, i, quality_stop, visibility, sin_margin) {
        Some(d) => {
            img[i] = add(front.node_pos[i], scale(d, front.node_step[i]));
            changed.push((i, d));
            true
        }
        None => {
            // all or nothing: the node stops, and its neighbours keep their directions
            for &(j, _) in changed.iter() {
                img[j] = add(front.node_pos[j], scale(front.node_dir[j], front.node_step[j]));
            }
            changed.clear();
            false
        }
    }
}

/// A direction for the moving node `i` (step `front.node_step[i]` from `front.node_pos[i]`)
/// for which every cell of its faces passes the layer loop's element checks, given the other
/// nodes' images `img` (module docs): the unit direction, or `None` when no candidate passes.
/// `sin_margin` is the sine of the visibility margin every face of the node must see the
/// candidate at; `visibility` the per-node visibility sines of the removal threshold.
#[allow(clippy::too_many_arguments)]
fn repair_direction(
    front: &Front,
    geo: &FrontGeometry,
    img: &[[f64; 3]],
    moving: &[bool],
    i: usize,
    quality_stop: f64,
    visibility: &[f64],
    sin_margin: f64,
) -> Option<[f64; 3]> {
    let d = front.node_dir[i];
    let u = perpendicular(d)?;
    let v = cross(d, u);
    let (pos, step) = (front.node_pos[i], front.node_step[i]);
    if !(step > 0.0 && step.is_finite()) {
        return None;
    }
    let faces = front.node_faces.row(i);
    for tilt in REPAIR_TILTS_DEG {
        let (st, ct) = tilt.to_radians().sin_cos();
        let mut best: Option<([f64; 3], f64)> = None;
        for k in 0..REPAIR_AZIMUTHS {
            let (sp, cp) = (std::f64::consts::TAU * k as f64 / REPAIR_AZIMUTHS as f64).sin_cos();
            let Some(c) = normalize(add(scale(d, ct), add(scale(u, st * cp), scale(v, st * sp)))) else { continue };
            if faces.iter().any(|&f| dot(c, geo.face_normal[f as usize]) < sin_margin) {
                continue;
            }
            let img_i = add(pos, scale(c, step));
            if let Some(w) = cells_pass(front, geo, img, moving, i, img_i, quality_stop, visibility) {
                if best.is_none_or(|(_, b)| w > b) {
                    best = Some((c, w));
                }
            }
        }
        if let Some((c, _)) = best {
            return Some(c);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quality::prism_valid;
    use strata_mesh::geom::sub;
    use strata_mesh::shapes::from_indexed;

    /// The wall triangle `(pts[0], pts[1], pts[2])` closed into a tetrahedron by `pts[3]`, the
    /// other three faces farfield: a front of that one triangle, with its nodes for the
    /// points 0, 1, 2.
    fn one_wall_triangle(pts: Vec<[f64; 3]>) -> (Front, [usize; 3]) {
        let mut s = from_indexed(pts, &[[0, 1, 2], [1, 0, 3], [2, 1, 3], [0, 2, 3]]);
        s.patches.push(strata_mesh::Patch::new("body", strata_mesh::BoundaryKind::Farfield));
        for t in 1..4 {
            s.tri_patch[t] = strata_mesh::PatchId(1);
        }
        let front = Front::build(&s, &[true, false], 1e-3).unwrap();
        let node = |v: usize| front.node_base.iter().position(|b| b.idx() == v).unwrap();
        let nodes = [node(0), node(1), node(2)];
        (front, nodes)
    }

    /// A needle triangle at the apex of a thin convex wedge (the tip trailing-edge corner of
    /// ONERA M6 fine, moved to the origin: a 0.28 × 5.8 mm sliver whose apex is the corner).
    /// The corner may only march about 9.5° above the needle's plane (the wedge's other side
    /// faces the other way), its lateral edge runs across the needle, and the needle's base
    /// corners rise along their own smoothed directions: the prism has a negative
    /// sub-tetrahedron at any step of the corner. The repair turns a base corner towards the
    /// corner's direction until the prism is valid and above the removal threshold, and
    /// changes nothing else.
    #[test]
    fn needle_at_a_wedge_tip_is_repaired_by_turning_its_base() {
        let o = [1144.1098921581145, -1196.3231872322883, -0.42564224991502514];
        let p = |q: [f64; 3]| sub(q, o);
        let pts = vec![
            p(o),
            p([1145.127487071973, -1190.6089701954293, -3.818068039800522e-6]),
            p([1144.3904874451482, -1196.3067668818312, -0.38035980163507943]),
        ];
        // closed by a far point on the body side, whose faces are not wall: the front is the
        // needle alone
        let mut pts = pts;
        pts.push([0.0, 0.0, 100.0]);
        let (mut front, [n0, n1, n2]) = one_wall_triangle(pts);
        let dirs = [
            [0.7282430317369939, -0.1598100176468631, -0.6664254234242728],
            [0.9612753252978633, 0.27558402057502884, -0.00178789742131966],
            [0.6268474589144516, -0.17841273736372554, -0.7584399504238138],
        ];
        let steps = [0.08425031164035356, 0.07410017448635721, 0.09073496823101636];
        for (k, n) in [n0, n1, n2].into_iter().enumerate() {
            front.node_dir[n] = normalize(dirs[k]).unwrap();
            front.node_step[n] = steps[k];
        }
        let mut geo = FrontGeometry::default();
        FrontGeometry::compute_for_layer(&front, &mut geo, 20.0);
        let nb = geo.face_normal[0];
        // the corner's direction is 9.5° above the needle's plane, the others well visible
        assert!((dot(front.node_dir[n1], nb) - 0.1648).abs() < 1e-3);
        let moving = vec![true; 3];
        let mut img: Vec<[f64; 3]> =
            (0..3).map(|n| add(front.node_pos[n], scale(front.node_dir[n], front.node_step[n]))).collect();
        let prism = |img: &[[f64; 3]]| {
            let c = front.faces[0].map(|n| n.idx());
            let mut q = [[0.0; 3]; 6];
            for k in 0..3 {
                q[k] = front.node_pos[c[k]];
                q[k + 3] = img[c[k]];
            }
            q
        };
        assert!(!prism_valid(&prism(&img)), "the needle's prism is invalid as marched");
        // any step of the corner along its direction: still invalid
        for f in [0.1, 0.5, 2.0] {
            let mut im = img.clone();
            im[n1] = add(front.node_pos[n1], scale(front.node_dir[n1], f * steps[1]));
            assert!(!prism_valid(&prism(&im)), "corner step × {f}");
        }
        let vis = vec![1.0; 3];
        let mut changed = Vec::new();
        let before = img.clone();
        assert!(repair_node(&front, &geo, &mut img, &moving, n1, 0.1, &vis, 0.0349, &[false; 3], &mut changed));
        assert!(prism_valid(&prism(&img)));
        assert!(face_passes(&front, &geo, &img, &moving, 0, 0.1, &vis));
        // one base corner turned towards the corner's direction, the corner kept
        assert_eq!(changed.len(), 1, "{changed:?}");
        let (j, d) = changed[0];
        assert!(j == n0 || j == n2);
        assert!(dot(d, front.node_dir[n1]) > dot(front.node_dir[j], front.node_dir[n1]));
        assert!(dot(d, nb) >= 0.0349);
        for n in 0..3 {
            if n != j {
                assert_eq!(img[n], before[n]);
            }
        }
    }

    /// A cell that no turn of its other corners towards the failing node mends: a unit right
    /// triangle whose node `i` marches straight up while its corners `j` and `k` lean away from
    /// each other (by 66° and 66°, one step nearly the size of the triangle), so that the top
    /// triangle is sheared far past the removal threshold. Turning `j` or `k` towards `i`'s
    /// direction leaves the other one leaning: every blend fails. Another turn of `j`, found
    /// by the search of [`repair_direction`] on `j`'s cells, makes the cell pass, and the
    /// repair takes it before turning `i`: `i`'s image is kept.
    #[test]
    fn a_corner_is_turned_anywhere_before_the_node_turns() {
        let pts = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, 0.3, -5.0]];
        let (mut front, [ni, nj, nk]) = one_wall_triangle(pts);
        let dirs = [[-0.05, 0.005, 0.999], [-0.013, -0.916, 0.401], [0.639, 0.653, 0.407]];
        for (k, n) in [ni, nj, nk].into_iter().enumerate() {
            front.node_dir[n] = normalize(dirs[k]).unwrap();
            front.node_step[n] = 0.947;
        }
        let mut geo = FrontGeometry::default();
        FrontGeometry::compute_for_layer(&front, &mut geo, 20.0);
        let (q, vis, margin) = (0.1, vec![1.0; 3], 0.0349);
        let moving = vec![true; 3];
        let mut img: Vec<[f64; 3]> =
            (0..3).map(|n| add(front.node_pos[n], scale(front.node_dir[n], front.node_step[n]))).collect();
        assert!(!face_passes(&front, &geo, &img, &moving, 0, q, &vis), "the cell fails as marched");
        // no blend of another corner towards i's direction mends it
        for j in [nj, nk] {
            for t in REPAIR_BLENDS {
                let c = slerp(front.node_dir[j], front.node_dir[ni], t).unwrap();
                let img_j = add(front.node_pos[j], scale(c, front.node_step[j]));
                assert!(cells_pass(&front, &geo, &img, &moving, j, img_j, q, &vis).is_none(), "blend {t} of {j}");
            }
        }
        let before = img.clone();
        let mut changed = Vec::new();
        assert!(repair_node(&front, &geo, &mut img, &moving, ni, q, &vis, margin, &[false; 3], &mut changed));
        assert!(face_passes(&front, &geo, &img, &moving, 0, q, &vis));
        assert_eq!(changed.len(), 1, "{changed:?}");
        let (j, d) = changed[0];
        assert_ne!(j, ni);
        assert_eq!(img[ni], before[ni], "the failing node keeps its direction");
        assert!(dot(d, geo.face_normal[0]) >= margin);
        let c = front.faces[0].map(|n| n.idx());
        let mut prism = [[0.0; 3]; 6];
        for k in 0..3 {
            prism[k] = front.node_pos[c[k]];
            prism[k + 3] = img[c[k]];
        }
        assert!(prism_valid(&prism));
    }
}
