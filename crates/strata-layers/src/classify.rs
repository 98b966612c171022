//! Per-layer front geometry and node classification flat / convex / concave / saddle
//! (Ye et al. 2020 §4.2; algorithms.md §1.1).
//!
//! The paper's β is read as a *signed* dihedral angle measured through the fluid: for the two
//! faces `f1, f2` on front edge `(p, q)`, with `θ = ∠(n1, n2)` and `r2` the third vertex of `f2`,
//! the fluid angle is `180° − θ` when `r2` lies on the fluid side of `f1` (concave) and
//! `180° + θ` otherwise (convex). β of a node is the mean over its edges; min and max are kept
//! to detect saddles, which the mean hides.

use strata_mesh::geom::{add, cross, dot, norm, sub};

use crate::front::{Front, NodeClass, NodeState};
use crate::params::LayerTuning;

/// Geometry of the current front, recomputed every layer.
#[derive(Clone, Debug, Default)]
pub struct FrontGeometry {
    /// Unit normal of each front face (zero for a degenerate face).
    pub face_normal: Vec<[f64; 3]>,
    /// Triangle shape `4√3·A/Σl²` of each front face.
    pub face_shape: Vec<f64>,
    /// Squared edge lengths `[|b − a|², |c − b|², |a − c|²]` of each front face `(a, b, c)`, as
    /// [`tri_shape_normal`] computes them for the shape (the element checks' bottom edges).
    pub face_l2: Vec<[f64; 3]>,
    /// Mean fluid angle β per node (degrees).
    pub beta: Vec<f64>,
    /// Smallest incident fluid angle per node (degrees).
    pub phi_min: Vec<f64>,
    /// Largest incident fluid angle per node (degrees).
    pub phi_max: Vec<f64>,
    /// Mean incident front edge length per node (the local spacing `S_i`).
    pub spacing: Vec<f64>,
    /// Per node: active and flat ([`is_flat`] of its face normals with the flat angle given
    /// to [`FrontGeometry::compute_for_layer`]; all `false` after [`FrontGeometry::compute`]).
    pub flat: Vec<bool>,
    /// Per node after [`FrontGeometry::compute_for_layer`]: the normalised mean of its face
    /// normals (summed in `node_faces` order, as [`crate::directions::mean_normal`] sums them),
    /// the direction [`crate::directions::marching_direction`] gives a flat node; `[0; 3]` where
    /// `mean_normal` rejects the sum, and at a flat node with a zero face normal (degenerate
    /// face), and at the stopped nodes. Meaningful at the active flat nodes; unset (stale)
    /// after [`FrontGeometry::compute`].
    pub flat_dir: Vec<[f64; 3]>,
    /// Per node: [`crate::directions::min_dot`] of [`FrontGeometry::flat_dir`] with its face
    /// normals, or `-inf` where `flat_dir` is `[0; 3]` for the reasons above. Meaningful at the
    /// active flat nodes; unset (stale) after [`FrontGeometry::compute`].
    pub flat_min_dot: Vec<f64>,
    /// Per node after [`FrontGeometry::compute_for_layer`]: active with a zero face normal (a
    /// degenerate face); unset (stale) after [`FrontGeometry::compute`].
    pub degenerate: Vec<bool>,
    /// Whether some face normal is `[0; 3]` (a degenerate face), from the face pass.
    any_zero_normal: bool,
    /// Work arrays of the per-layer computation, kept across layers (no per-layer allocation).
    needs_angles: Vec<bool>,
    count: Vec<u32>,
    angle_edges: Vec<u32>,
}

/// Triangle shape quality `4√3·Area / (l1² + l2² + l3²)` ∈ [0, 1] (1 for equilateral) and unit
/// normal (zero vector when degenerate).
#[inline]
pub fn tri_shape_normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> (f64, [f64; 3]) {
    let (q, n, _) = tri_shape_normal_lengths(a, b, c);
    (q, n)
}

/// [`tri_shape_normal`] and the squared edge lengths `|b − a|², |c − b|², |a − c|²` it sums.
#[inline]
fn tri_shape_normal_lengths(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> (f64, [f64; 3], [f64; 3]) {
    let n = cross(sub(b, a), sub(c, a));
    let l = norm(n);
    let l2 = [dot(sub(b, a), sub(b, a)), dot(sub(c, b), sub(c, b)), dot(sub(a, c), sub(a, c))];
    let s = l2[0] + l2[1] + l2[2];
    if !(l > 0.0 && s > 0.0 && l.is_finite()) {
        return (0.0, [0.0; 3], l2);
    }
    // Area = l/2, so 4√3·A/Σl² = 2√3·l/Σl².
    (2.0 * 3f64.sqrt() * l / s, [n[0] / l, n[1] / l, n[2] / l], l2)
}

/// Signed fluid angle (degrees) of the edge `(p, ·)` between faces with unit normals `n1`, `n2`,
/// where `r2` is the vertex of face 2 off the edge.
#[inline]
pub fn fluid_angle(p: [f64; 3], r2: [f64; 3], n1: [f64; 3], n2: [f64; 3]) -> f64 {
    let theta = dot(n1, n2).clamp(-1.0, 1.0).acos().to_degrees();
    let s = dot(sub(r2, p), n1);
    if s > 0.0 {
        180.0 - theta
    } else {
        180.0 + theta
    }
}

impl FrontGeometry {
    /// Computes face normals, shapes, and per-node fluid angles and spacing from `front.node_pos`.
    pub fn compute(front: &Front, out: &mut FrontGeometry) {
        Self::compute_impl(front, out, None);
    }

    /// [`FrontGeometry::compute`] for the layer loop: also [`FrontGeometry::flat`] (with
    /// `flat_deg`), and the fluid angles only where they can matter. An active flat node is
    /// classified [`NodeClass::Flat`] whatever its angles, and every edge at it has its two
    /// faces within `flat_deg` of each other, so its `phi_min` stays above `180° − flat_deg`;
    /// a stopped node's class is not computed. An edge with no active non-flat end gets no
    /// fluid angle (one `acos` less): `beta`, `phi_min` and `phi_max` of the active non-flat
    /// nodes are exactly those of [`FrontGeometry::compute`]; those of the other nodes only
    /// keep `phi_min ≥ 180° − flat_deg` for the active flat ones. Normals, shapes and
    /// spacing are the same for every node.
    pub fn compute_for_layer(front: &Front, out: &mut FrontGeometry, flat_deg: f64) {
        Self::compute_impl(front, out, Some(flat_deg));
    }

    fn compute_impl(front: &Front, out: &mut FrontGeometry, flat_deg: Option<f64>) {
        let nn = front.num_nodes();
        let mut count = std::mem::take(&mut out.count);
        Self::faces_and_spacing(front, out, &mut count);
        // whether a node needs its fluid angles (see compute_for_layer)
        let mut needs_angles = std::mem::take(&mut out.needs_angles);
        needs_angles.clear();
        needs_angles.resize(nn, true);
        out.flat.clear();
        out.flat.resize(nn, false);
        if let Some(deg) = flat_deg {
            Self::flat_nodes(front, out, &mut needs_angles, deg);
        }
        Self::fluid_angles(front, out, &needs_angles);
        for v in 0..nn {
            let c = count[v].max(1) as f64;
            out.beta[v] = if count[v] > 0 { out.beta[v] / c } else { 180.0 };
            out.spacing[v] /= c;
        }
        out.needs_angles = needs_angles;
        out.count = count;
    }

    /// One pass in face order: the normal and shape of each face, and the lengths of the
    /// interior edges summed into `spacing` (each edge from its lower face, in (face, edge)
    /// order) with their number per node in `count`.
    fn faces_and_spacing(front: &Front, out: &mut FrontGeometry, count: &mut Vec<u32>) {
        let nf = front.num_faces();
        let nn = front.num_nodes();
        let pos = &front.node_pos;
        out.face_normal.resize(nf, [0.0; 3]);
        out.face_shape.resize(nf, 0.0);
        out.face_l2.resize(nf, [0.0; 3]);
        out.spacing.clear();
        out.spacing.resize(nn, 0.0);
        count.clear();
        count.resize(nn, 0);
        let spacing = &mut out.spacing;
        let mut any_zero = false;
        let outs = out.face_normal.iter_mut().zip(out.face_shape.iter_mut()).zip(out.face_l2.iter_mut());
        let rows = front.faces.iter().zip(&front.face_adj).zip(outs);
        for (f, ((t, adj), ((normal, shape), face_l2))) in rows.enumerate() {
            let v = [t[0].idx(), t[1].idx(), t[2].idx()];
            let (q, n, l2) = tri_shape_normal_lengths(pos[v[0]], pos[v[1]], pos[v[2]]);
            *shape = q;
            *normal = n;
            *face_l2 = l2;
            any_zero |= is_zero(n);
            // Edge `e` joins `v[e]` and `v[e + 1]`: its length is the root of `l2[e]` (the
            // same products as `|v[e] − v[e + 1]|`, the difference only negated). It is the
            // face's own when interior and the neighbour's index is higher (`adj / 3 > f`,
            // i.e. `adj ≥ 3f + 3`). An edge not counted here adds `+0.0`, which leaves the
            // sums (never `−0.0`) as they are: no branch on the edge.
            let first_higher = 3 * f as u64 + 3;
            for e in 0..3 {
                let own = adj[e] != u32::MAX && adj[e] as u64 >= first_higher;
                let len = l2[e].sqrt();
                let len = if own { len } else { 0.0 };
                let (a, b) = (v[e], v[(e + 1) % 3]);
                spacing[a] += len;
                spacing[b] += len;
                count[a] += own as u32;
                count[b] += own as u32;
            }
        }
        out.any_zero_normal = any_zero;
    }

    /// The layer variant's flat test, per active node from its row of face normals (in
    /// `node_faces` order, ascending, as [`crate::directions::mean_normal`] sums them): the
    /// normalised mean (`flat_dir`), its `min_dot` with the normals (`flat_min_dot`), and
    /// [`is_flat`] with the half-angle shortcut on that `min_dot`. Stopped nodes are not
    /// flat and get `[0; 3]` and `-inf`.
    fn flat_nodes(front: &Front, out: &mut FrontGeometry, needs_angles: &mut [bool], deg: f64) {
        let nn = front.num_nodes();
        let cos_flat = flat_deg_cos(deg);
        let cos_half = flat_half_cos(deg);
        out.flat_dir.clear();
        out.flat_dir.resize(nn, [0.0; 3]);
        out.flat_min_dot.clear();
        out.flat_min_dot.resize(nn, f64::NEG_INFINITY);
        out.degenerate.clear();
        out.degenerate.resize(nn, false);
        let normals = &out.face_normal;
        let any_zero = out.any_zero_normal;
        let rows = front.node_faces.offsets.windows(2).zip(&front.node_state);
        let outs = out.flat.iter_mut().zip(out.flat_dir.iter_mut().zip(out.flat_min_dot.iter_mut()));
        let rows = rows.zip(needs_angles.iter_mut().zip(out.degenerate.iter_mut()));
        for (((w, state), (needs, degenerate)), (flat, (dir, md))) in rows.zip(outs) {
            if *state != NodeState::Active {
                *needs = false;
                continue;
            }
            let row = &front.node_faces.data[w[0] as usize..w[1] as usize];
            let mut sum = [0.0; 3];
            for &f in row {
                sum = add(sum, normals[f as usize]);
            }
            // a zero normal at the node: looked for only when the face pass found one
            let zero = any_zero && row.iter().any(|&f| is_zero(normals[f as usize]));
            // the mean (as `mean_normal`: undefined for a tiny sum) and its `min_dot`, folded
            // in row order; `[0; 3]` and `-inf` where undefined
            let (d, m) = match crate::directions::unit_of_sum(sum) {
                Some(d) => (d, row.iter().fold(f64::INFINITY, |m, &f| m.min(dot(d, normals[f as usize])))),
                None => ([0.0; 3], f64::NEG_INFINITY),
            };
            // All normals within the half angle of their mean: flat without the pairs
            // (a zero normal or an undefined mean never passes). Otherwise the pairs.
            let is_flat = m > cos_half || is_flat_cos_row(normals, row, cos_flat);
            *flat = is_flat;
            *needs = !is_flat;
            *degenerate = zero;
            // a flat node with a zero normal: what `marching_direction`'s callers reject
            if !(is_flat && zero) {
                *dir = d;
                *md = m;
            }
        }
    }

    /// The fluid angles of the interior edges with an end that needs them, in (face, edge)
    /// order, folded into `beta` (the sums), `phi_min` and `phi_max`: first the list of those
    /// edges (written without a branch per edge), then the angles.
    fn fluid_angles(front: &Front, out: &mut FrontGeometry, needs_angles: &[bool]) {
        let nf = front.num_faces();
        let nn = front.num_nodes();
        let pos = &front.node_pos;
        out.beta.clear();
        out.beta.resize(nn, 0.0);
        out.phi_min.clear();
        out.phi_min.resize(nn, 180.0);
        out.phi_max.clear();
        out.phi_max.resize(nn, 180.0);
        let mut list = std::mem::take(&mut out.angle_edges);
        if list.len() < 3 * nf {
            list.resize(3 * nf, 0);
        }
        let mut k = 0;
        for (f, (t, adj)) in front.faces.iter().zip(&front.face_adj).enumerate() {
            let v = [t[0].idx(), t[1].idx(), t[2].idx()];
            let need = [needs_angles[v[0]], needs_angles[v[1]], needs_angles[v[2]]];
            if !(need[0] | need[1] | need[2]) {
                continue;
            }
            let first_higher = 3 * f as u64 + 3;
            for e in 0..3 {
                // an interior edge, taken at its lower face, with an end that needs the angle
                let own = adj[e] != u32::MAX && adj[e] as u64 >= first_higher;
                list[k] = (3 * f + e) as u32;
                k += (own & (need[e] | need[(e + 1) % 3])) as usize;
            }
        }
        for &c in &list[..k] {
            let (f, e) = ((c / 3) as usize, (c % 3) as usize);
            let t = front.faces[f];
            let (a, b) = (t[e].idx(), t[(e + 1) % 3].idx());
            let adj = front.face_adj[f][e];
            let (g, eg) = ((adj / 3) as usize, (adj % 3) as usize);
            let r2 = front.faces[g][(eg + 2) % 3].idx();
            let phi = fluid_angle(pos[a], pos[r2], out.face_normal[f], out.face_normal[g]);
            for v in [a, b] {
                out.beta[v] += phi;
                out.phi_min[v] = out.phi_min[v].min(phi);
                out.phi_max[v] = out.phi_max[v].max(phi);
            }
        }
        out.angle_edges = list;
    }
}

/// `n == [0; 3]` (also for `-0.0` components), without the slice comparison.
#[inline(always)]
fn is_zero(n: [f64; 3]) -> bool {
    (n[0] == 0.0) & (n[1] == 0.0) & (n[2] == 0.0)
}

/// [`is_flat_cos`] of the normals of the faces `row`.
#[inline]
fn is_flat_cos_row(normals: &[[f64; 3]], row: &[u32], c: f64) -> bool {
    for (i, &f) in row.iter().enumerate() {
        let n = normals[f as usize];
        for &g in &row[i + 1..] {
            if dot(n, normals[g as usize]) <= c {
                return false;
            }
        }
    }
    true
}

/// True when every pair of the normals is within `flat_deg` (the paper's 5° flat test).
pub fn is_flat(normals: &[[f64; 3]], flat_deg: f64) -> bool {
    is_flat_cos(normals, flat_deg_cos(flat_deg))
}

/// The cosine [`is_flat`] compares with (computed once per layer by the layer loop).
#[inline]
fn flat_deg_cos(flat_deg: f64) -> f64 {
    flat_deg.to_radians().cos()
}

/// Shrink of the half flat angle in [`flat_half_cos`], relative.
const FLAT_HALF_SHRINK: f64 = 1e-3;

/// Cosine of a bit less than half the flat angle: normals all closer than that to one unit
/// vector (one of them, or their normalised mean) are pairwise closer than
/// `(1 − FLAT_HALF_SHRINK) · flat_deg`, so [`is_flat`] holds, the margin
/// (`sin(flat)·flat·1e-3` on the cosine, 7.6e-6 at 5°) far above the rounding of the dot
/// products. `2.0` (never passes) for a flat angle below 0.1° or above 90°.
#[inline]
pub(crate) fn flat_half_cos(flat_deg: f64) -> f64 {
    if (0.1..=90.0).contains(&flat_deg) {
        (0.5 * flat_deg * (1.0 - FLAT_HALF_SHRINK)).to_radians().cos()
    } else {
        2.0
    }
}

/// [`is_flat`] with the cosine of the flat angle given.
#[inline]
fn is_flat_cos(normals: &[[f64; 3]], c: f64) -> bool {
    for i in 0..normals.len() {
        for j in i + 1..normals.len() {
            if dot(normals[i], normals[j]) <= c {
                return false;
            }
        }
    }
    true
}

/// Classifies a node from its manifold normals and fluid angles (degrees).
pub fn classify(normals: &[[f64; 3]], beta: f64, phi_min: f64, phi_max: f64, t: &LayerTuning) -> NodeClass {
    classify_with_flat(is_flat(normals, t.flat_angle_deg), beta, phi_min, phi_max, t)
}

/// [`classify`] with the flat test ([`is_flat`]) already done.
pub fn classify_with_flat(flat: bool, beta: f64, phi_min: f64, phi_max: f64, t: &LayerTuning) -> NodeClass {
    if flat {
        return NodeClass::Flat;
    }
    let d = t.class_tolerance_deg;
    if phi_min < 180.0 - d && phi_max > 180.0 + d {
        NodeClass::Saddle
    } else if beta < 180.0 - d {
        NodeClass::Concave
    } else if beta > 180.0 + d {
        NodeClass::Convex
    } else {
        NodeClass::Flat
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::front::Front;

    #[test]
    fn fluid_angles_of_box_edges() {
        // Convex: top face z=1 (normal +z) and side face x=1 (normal +x), edge along y at x=1,z=1.
        let p = [1.0, 0.0, 1.0];
        let phi = fluid_angle(p, [1.0, 0.5, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        assert!((phi - 270.0).abs() < 1e-9);
        // Concave: floor z=0 (normal +z) and wall x=0 (normal +x) meeting along y.
        let phi = fluid_angle([0.0, 0.0, 0.0], [0.0, 0.5, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        assert!((phi - 90.0).abs() < 1e-9);
    }

    #[test]
    fn classes() {
        let t = LayerTuning::default();
        let z = [0.0, 0.0, 1.0];
        let x = [1.0, 0.0, 0.0];
        assert_eq!(classify(&[z, z, z], 180.0, 180.0, 180.0, &t), NodeClass::Flat);
        assert_eq!(classify(&[z, x], 225.0, 180.0, 270.0, &t), NodeClass::Convex);
        assert_eq!(classify(&[z, x], 135.0, 90.0, 180.0, &t), NodeClass::Concave);
        assert_eq!(classify(&[z, x], 180.0, 90.0, 270.0, &t), NodeClass::Saddle);
    }

    /// The half-angle shortcut only says "flat" where the pairwise test does, around the first
    /// normal and around the mean (the layer pass's centre): random normal sets spread around
    /// the flat angle, many of them right at its edge.
    #[test]
    fn flat_half_angle_shortcut_implies_flat() {
        let mut rnd = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15);
        let (mut fast, mut fast_mean, mut flat) = (0, 0, 0);
        for deg in [5.0, 0.5, 30.0] {
            let (c, ch) = (flat_deg_cos(deg), flat_half_cos(deg));
            for _ in 0..20_000 {
                let k = 2 + (rnd() * 8.0) as usize;
                let spread = (deg * (0.3 + 0.4 * rnd())).to_radians();
                let axis = strata_mesh::geom::normalize([rnd() - 0.5, rnd() - 0.5, rnd() - 0.5]).unwrap();
                let normals: Vec<[f64; 3]> = (0..k)
                    .map(|_| {
                        let p = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
                        let t = strata_mesh::geom::normalize(cross(axis, p)).unwrap();
                        let a = spread * rnd();
                        strata_mesh::geom::normalize(strata_mesh::geom::add(
                            strata_mesh::geom::scale(axis, a.cos()),
                            strata_mesh::geom::scale(t, a.sin()),
                        ))
                        .unwrap()
                    })
                    .collect();
                let f = is_flat_cos(&normals, c);
                flat += f as usize;
                if normals.iter().all(|n| dot(normals[0], *n) > ch) {
                    fast += 1;
                    assert!(f, "{deg} {normals:?}");
                }
                // the layer pass's centre: the mean normal
                if let Some(m) = crate::directions::mean_normal(&normals) {
                    if crate::directions::min_dot(m, &normals) > ch {
                        fast_mean += 1;
                        assert!(f, "{deg} {normals:?}");
                    }
                }
            }
        }
        assert!(fast > 5_000 && flat > fast, "{fast} {flat}");
        assert!(fast_mean > fast && flat > fast_mean, "{fast_mean} {fast} {flat}");
    }

    #[test]
    fn shape_of_equilateral() {
        let (q, n) = tri_shape_normal([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 3f64.sqrt() / 2.0, 0.0]);
        assert!((q - 1.0).abs() < 1e-12);
        assert!((n[2] - 1.0).abs() < 1e-12);
    }

    /// The layer variant gives every node the same normals, shapes and spacing, the exact
    /// angles of every active non-flat node, `phi_min ≥ 180° − flat` at the active flat
    /// ones, and the flat flags of [`is_flat`].
    #[test]
    fn layer_geometry_matches_the_full_one_where_used() {
        use strata_mesh::shapes::{box_surface, l_block};
        let t = LayerTuning::default();
        let (mut flat, mut curved, mut degenerate) = (0, 0, 0);
        for (s, collapse) in [
            (box_surface([0.0; 3], [1.0; 3], 5), false),
            (l_block(), false),
            (box_surface([0.0; 3], [1.0; 3], 5), true),
        ] {
            let mut front = Front::build(&s, &[true], 1e-3).unwrap();
            // a bumpy front, some nodes stopped
            for i in 0..front.num_nodes() {
                let k = (i * 7919) % 13;
                front.node_pos[i][k % 3] += 0.004 * (k as f64 - 6.0) * if k % 4 == 0 { 1.0 } else { 0.0 };
                if k == 5 {
                    front.node_state[i] = crate::front::NodeState::Stopped(crate::front::StopReason::Quality);
                }
            }
            if collapse {
                // an edge of length zero, at active nodes: its two faces have zero normals
                let [a, b, _] = front.faces[0];
                front.node_pos[b.idx()] = front.node_pos[a.idx()];
                front.node_state[a.idx()] = crate::front::NodeState::Active;
                front.node_state[b.idx()] = crate::front::NodeState::Active;
            }
            let (mut full, mut layer) = (FrontGeometry::default(), FrontGeometry::default());
            FrontGeometry::compute(&front, &mut full);
            FrontGeometry::compute_for_layer(&front, &mut layer, t.flat_angle_deg);
            assert_eq!(full.face_normal, layer.face_normal);
            assert_eq!(full.face_shape, layer.face_shape);
            assert_eq!(full.face_l2, layer.face_l2);
            for (f, t) in front.faces.iter().enumerate() {
                let p = t.map(|v| front.node_pos[v.idx()]);
                let want = [sub(p[1], p[0]), sub(p[2], p[1]), sub(p[0], p[2])].map(|e| dot(e, e));
                assert_eq!(layer.face_l2[f].map(f64::to_bits), want.map(f64::to_bits), "face {f}");
            }
            assert_eq!(full.spacing, layer.spacing);
            for i in 0..front.num_nodes() {
                let normals: Vec<[f64; 3]> =
                    front.node_faces.row(i).iter().map(|&f| full.face_normal[f as usize]).collect();
                let want_flat = front.is_active(i) && is_flat(&normals, t.flat_angle_deg);
                assert_eq!(layer.flat[i], want_flat, "node {i}");
                if front.is_active(i) {
                    // the mean and its `min_dot` as the direction pass computes them, but
                    // cleared at a flat node with a zero normal
                    let zero = normals.contains(&[0.0; 3]);
                    assert_eq!(layer.degenerate[i], zero, "node {i}");
                    degenerate += zero as usize;
                    let (d, md) = match crate::directions::mean_normal(&normals) {
                        Some(d) if !(want_flat && zero) => (d, crate::directions::min_dot(d, &normals)),
                        _ => ([0.0; 3], f64::NEG_INFINITY),
                    };
                    assert_eq!(layer.flat_dir[i].map(f64::to_bits), d.map(f64::to_bits), "node {i}");
                    assert_eq!(layer.flat_min_dot[i].to_bits(), md.to_bits(), "node {i}");
                }
                if want_flat {
                    flat += 1;
                    assert!(layer.phi_min[i] >= 180.0 - t.flat_angle_deg, "node {i}");
                } else if front.is_active(i) {
                    curved += 1;
                    assert_eq!(
                        (full.beta[i].to_bits(), full.phi_min[i].to_bits(), full.phi_max[i].to_bits()),
                        (layer.beta[i].to_bits(), layer.phi_min[i].to_bits(), layer.phi_max[i].to_bits()),
                        "node {i}"
                    );
                }
            }
        }
        assert!(flat > 0 && curved > 0 && degenerate > 0, "{flat} {curved} {degenerate}");
    }
}
