//! Cell quality measures, defined once (architecture.md §5, algorithms.md §5.2–5.3).
//!
//! - [`prism_scaled_aspect_ratio`] ρ ∈ [−1, 1] with its node-wise values [`prism_corner_rho`]:
//!   the shape `q = 4√3·A/Σl²` of the end triangle at a corner times the cosine between the
//!   lateral edge at that corner and that triangle's unit normal; min over the six corners.
//!   Our reconstruction of the measure of Dyedov et al., IJNME 79(8), 2009,
//!   doi:10.1002/nme.2588 (the paper's ref. 23; its exact formula was not available).
//! - [`equiangle_skewness`] (Fluent/Pointwise): max over faces of
//!   `max((θmax−θe)/(180−θe), (θe−θmin)/θe)`, `θe` = 60° for triangles, 90° for quads.
//! - [`scaled_jacobian`]: min over the corners of `(e0×e1)·e2 / (|e0||e1||e2|)` on the corner
//!   frames of [`crate::cell`], divided by the value at the ideal cell's corner (so the regular
//!   tet, the equilateral pyramid, the right equilateral prism and the cube give 1), clamped to
//!   [−1, 1]. The pyramid apex has four neighbours `a0..a3`: it gets the four frames
//!   `(a_i, a_{i+1}, a_{i+2})`, i.e. the apex corners of both diagonal splits.
//! - [`tet_dihedral_angles`] in degrees.
//! - [`is_valid_cell`]: every corner tetrahedron `(corner, n0, n1, n2)` positive by **exact**
//!   `orient3d`. These corner tetrahedra are the sub-tetrahedra of the validity rule: for a
//!   tet its one orientation; for a pyramid the four base-corner tets (the tets of both
//!   diagonal splits of a possibly non-planar base) plus the four apex frames; for a prism its
//!   six corner tets plus the six [`PRISM_CROSS_TETS`] (all tets of all its decompositions);
//!   for a hex its eight corner tets.
//!
//! [`summarize`] reduces a whole [`VolumeMesh`] to a [`QualitySummary`]. Cells with an
//! out-of-range vertex id or a non-finite point are skipped and counted, never a panic.

use crate::cell::{descriptor, CellKind, PYRAMID_APEX_NEIGHBOURS};
use crate::geom::{cross, dot, norm, normalize, scale, sub};
use crate::volume::{CellRef, VolumeMesh};
use rayon::prelude::*;
use strata_predicates::{orient3d, orient3d_all_positive, Sign};

/// `sin 60° = √3/2`: the ideal prism corner Jacobian (equilateral triangle, right angle).
pub const SIN_60: f64 = 0.866_025_403_784_438_6;
/// `√2/2`: the corner Jacobian of the regular tetrahedron and of the equilateral pyramid.
pub const HALF_SQRT_2: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// Prisms with ρ below this count as low quality (paper §6.4 reports their share).
pub const RHO_LOW: f64 = 0.2;
/// Cells with equiangle skewness above this count as poor (Pointwise/Fluent guidance).
pub const SKEWNESS_POOR: f64 = 0.9;
/// Number of bins of every [`Histogram`] in a [`QualitySummary`].
pub const NUM_BINS: usize = 20;
/// At most this many offending cells are listed in a summary (all are counted).
pub const MAX_LISTED: usize = 100;

/// Largest vertex count of a supported cell (hex).
const MAX_CELL_VERTICES: usize = 8;

/// Shape of triangle `(a, b, c)`: `4√3·Area / (l1² + l2² + l3²)` ∈ [0, 1], 1 for equilateral,
/// 0 for degenerate.
pub fn tri_shape(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
    let l2 = dot(sub(b, a), sub(b, a)) + dot(sub(c, b), sub(c, b)) + dot(sub(a, c), sub(a, c));
    if l2 > 0.0 && l2.is_finite() {
        (4.0 * 3f64.sqrt() * area / l2).min(1.0)
    } else {
        0.0
    }
}

/// Node-wise scaled aspect ratio ρ(p) at the six corners of prism `p` (cell::PRISM numbering):
/// `ρ(p_k) = q(T_b)·(ê_k·n_b)`, `ρ(p_{k+3}) = q(T_t)·(ê_k·n_t)` with `T_b = (p0,p1,p2)`,
/// `T_t = (p3,p4,p5)` (same vertex order), `ê_k` the unit lateral edge `p_{k+3} − p_k`.
/// A degenerate triangle or lateral edge gives 0 at the corners concerned.
pub fn prism_corner_rho(p: &[[f64; 3]; 6]) -> [f64; 6] {
    let mut out = [0.0; 6];
    let ends = [(0usize, tri_shape(p[0], p[1], p[2])), (3usize, tri_shape(p[3], p[4], p[5]))];
    for (base, q) in ends {
        let n = normalize(cross(sub(p[base + 1], p[base]), sub(p[base + 2], p[base])));
        for k in 0..3 {
            let e = normalize(sub(p[k + 3], p[k]));
            if let (Some(n), Some(e)) = (n, e) {
                out[base + k] = q * dot(e, n).clamp(-1.0, 1.0);
            }
        }
    }
    out
}

/// Prism scaled aspect ratio ρ = min of [`prism_corner_rho`]: 1 for a right prism on an
/// equilateral triangle, negative for an inverted prism.
pub fn prism_scaled_aspect_ratio(p: &[[f64; 3]; 6]) -> f64 {
    prism_corner_rho(p).into_iter().fold(f64::INFINITY, f64::min)
}

/// Equiangle skewness of one planar or non-planar polygon face (3D corner angles):
/// `max((θmax−θe)/(180−θe), (θe−θmin)/θe)` with `θe = 180·(n−2)/n` (60° for a triangle, 90° for
/// a quad). 1 when an edge has zero length.
pub fn face_skewness(pts: &[[f64; 3]]) -> f64 {
    match face_cos_range(pts) {
        Some((cmin, cmax)) => skewness_from_cos_range(pts.len(), cmin, cmax),
        None => 1.0,
    }
}

/// `(min, max)` of the corner-angle cosines of polygon `pts`, `None` when it has fewer than 3
/// points or more than 4, or an edge of zero length. Each edge is normalised once: the corner
/// at `i` takes `−ê_{i−1}·ê_i`, which equals the cosine between the normalised vectors to its
/// two neighbours bit for bit (negation is exact).
fn face_cos_range(pts: &[[f64; 3]]) -> Option<(f64, f64)> {
    let n = pts.len();
    if !(3..=4).contains(&n) {
        return if n < 3 { None } else { face_cos_range_slow(pts) };
    }
    let mut e = [[0.0; 3]; 4];
    for i in 0..n {
        e[i] = normalize(sub(pts[(i + 1) % n], pts[i]))?;
    }
    let (mut cmin, mut cmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let u = e[(i + n - 1) % n];
        let c = dot([-u[0], -u[1], -u[2]], e[i]).clamp(-1.0, 1.0);
        cmin = cmin.min(c);
        cmax = cmax.max(c);
    }
    Some((cmin, cmax))
}

/// [`face_cos_range`] for polygons of any size (no fixed buffer).
fn face_cos_range_slow(pts: &[[f64; 3]]) -> Option<(f64, f64)> {
    let n = pts.len();
    let (mut cmin, mut cmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let p = pts[i];
        let u = normalize(sub(pts[(i + n - 1) % n], p))?;
        let w = normalize(sub(pts[(i + 1) % n], p))?;
        let c = dot(u, w).clamp(-1.0, 1.0);
        cmin = cmin.min(c);
        cmax = cmax.max(c);
    }
    Some((cmin, cmax))
}

/// The skewness of an `n`-gon from the extreme cosines of its corner angles. acos is
/// decreasing: the smallest angle has the largest cosine and the largest angle the smallest,
/// so two acos give the same values as one per corner.
fn skewness_from_cos_range(n: usize, cmin: f64, cmax: f64) -> f64 {
    let theta_e = 180.0 * (n as f64 - 2.0) / n as f64;
    let (tmin, tmax) = (cmax.acos().to_degrees(), cmin.acos().to_degrees());
    ((tmax - theta_e) / (180.0 - theta_e)).max((theta_e - tmin) / theta_e).clamp(0.0, 1.0)
}

/// Equiangle skewness of a cell: max of [`face_skewness`] over its faces. `p` holds the cell's
/// points in its reference numbering; 1 if `p` is too short. The skewness of a face rises
/// with its largest angle and falls with its smallest, so the faces with the same vertex count
/// are reduced to their extreme cosines first: two acos per face size instead of two per face,
/// the same value.
pub fn equiangle_skewness(kind: CellKind, p: &[[f64; 3]]) -> f64 {
    let d = descriptor(kind);
    if p.len() < d.num_vertices {
        return 1.0;
    }
    // [triangles, quads]: (cmin, cmax, seen)
    let mut range = [(f64::INFINITY, f64::NEG_INFINITY, false); 2];
    let mut buf = [[0.0; 3]; 4];
    for f in d.faces {
        for (k, &lv) in f.iter().enumerate() {
            buf[k] = p[lv];
        }
        let Some((cmin, cmax)) = face_cos_range(&buf[..f.len()]) else { return 1.0 };
        let r = &mut range[f.len() - 3];
        *r = (r.0.min(cmin), r.1.max(cmax), true);
    }
    let mut s: f64 = 0.0;
    for (g, &(cmin, cmax, seen)) in range.iter().enumerate() {
        if seen {
            s = s.max(skewness_from_cos_range(g + 3, cmin, cmax));
        }
    }
    s
}

/// Calls `visit(corner, [n0, n1, n2])` for every corner frame of `kind`: the frames of
/// [`crate::cell::CellDescriptor::corner_frames`] plus, for a pyramid, the four apex frames
/// `(a_i, a_{i+1}, a_{i+2})` of [`PYRAMID_APEX_NEIGHBOURS`]. Each frame is right-handed in a
/// valid cell.
pub fn for_each_corner_frame(kind: CellKind, mut visit: impl FnMut(usize, [usize; 3])) {
    let d = descriptor(kind);
    for (c, fr) in d.corner_frames.iter().enumerate() {
        visit(c, *fr);
    }
    if kind == CellKind::Pyramid {
        let a = PYRAMID_APEX_NEIGHBOURS;
        for i in 0..4 {
            visit(4, [a[i], a[(i + 1) % 4], a[(i + 2) % 4]]);
        }
    }
}

/// The corner Jacobian of the ideal cell of `kind` (divisor of the scaled Jacobian).
pub fn ideal_corner_jacobian(kind: CellKind) -> f64 {
    match kind {
        CellKind::Tet | CellKind::Pyramid => HALF_SQRT_2,
        CellKind::Prism => SIN_60,
        CellKind::Hex => 1.0,
    }
}

/// Raw corner Jacobian `(e0×e1)·e2 / (|e0||e1||e2|)`, 0 when an edge has zero length.
fn corner_jacobian(c: [f64; 3], a: [f64; 3], b: [f64; 3], d: [f64; 3]) -> f64 {
    let (e0, e1, e2) = (sub(a, c), sub(b, c), sub(d, c));
    let l = norm(e0) * norm(e1) * norm(e2);
    if l > 0.0 && l.is_finite() {
        dot(cross(e0, e1), e2) / l
    } else {
        0.0
    }
}

/// Scaled Jacobian of every corner frame (see [`for_each_corner_frame`] for the order),
/// normalised by [`ideal_corner_jacobian`] but not clamped. Empty if `p` is too short.
pub fn corner_scaled_jacobians(kind: CellKind, p: &[[f64; 3]]) -> Vec<f64> {
    let mut out = Vec::with_capacity(12);
    if p.len() < descriptor(kind).num_vertices {
        return out;
    }
    let ideal = ideal_corner_jacobian(kind);
    for_each_corner_frame(kind, |c, [a, b, d]| out.push(corner_jacobian(p[c], p[a], p[b], p[d]) / ideal));
    out
}

/// Scaled Jacobian of a cell: min over its corner frames, clamped to [−1, 1]; 1 for the
/// ideal cell, ≤ 0 for a degenerate or inverted one. −1 if `p` is too short.
pub fn scaled_jacobian(kind: CellKind, p: &[[f64; 3]]) -> f64 {
    if p.len() < descriptor(kind).num_vertices {
        return -1.0;
    }
    let ideal = ideal_corner_jacobian(kind);
    let mut m = f64::INFINITY;
    for_each_corner_frame(kind, |c, [a, b, d]| m = m.min(corner_jacobian(p[c], p[a], p[b], p[d]) / ideal));
    m.clamp(-1.0, 1.0)
}

/// Number of corner frames whose tetrahedron `(corner, n0, n1, n2)` is not strictly positive,
/// by exact `orient3d`. 0 means valid. Counts every frame as bad if `p` is too short.
pub fn num_bad_corners(kind: CellKind, p: &[[f64; 3]]) -> usize {
    let mut bad = 0;
    let short = p.len() < descriptor(kind).num_vertices;
    for_each_corner_frame(kind, |c, [a, b, d]| {
        if short || orient3d(&p[c], &p[a], &p[b], &p[d]) != Sign::Positive {
            bad += 1;
        }
    });
    bad
}

/// The six prism sub-tetrahedra with two bottom and two top vertices that are not corner
/// tetrahedra (every 4-subset of the prism's vertices other than a lateral quad is either a
/// corner tet or one of these), positively oriented in the reference prism. With the six
/// corner tets they are all tets of all six 3-tet decompositions of the prism; strata-layers
/// uses the same twelve.
pub const PRISM_CROSS_TETS: [[usize; 4]; 6] =
    [[0, 3, 1, 5], [0, 4, 1, 5], [0, 2, 3, 4], [0, 4, 2, 5], [1, 2, 3, 4], [1, 2, 3, 5]];

/// Validity: every corner Jacobian and every sub-tetrahedron strictly positive, decided exactly
/// by `orient3d`: the corner tets of [`for_each_corner_frame`] for every kind, plus for prisms
/// the [`PRISM_CROSS_TETS`], so that every tetrahedral decomposition of a valid prism is
/// positive even when its lateral quads are twisted.
///
/// All the sub-tetrahedra go through [`orient3d_all_positive`]: one semi-static error bound
/// from the cell's bounding box decides most signs, the exact `orient3d` the rest (the same
/// verdict as testing each with `orient3d`).
pub fn is_valid_cell(kind: CellKind, p: &[[f64; 3]]) -> bool {
    if p.len() < descriptor(kind).num_vertices {
        return false;
    }
    let mut tets = [[0usize; 4]; 16];
    let mut n = 0;
    for_each_corner_frame(kind, |c, [a, b, d]| {
        tets[n] = [c, a, b, d];
        n += 1;
    });
    if kind == CellKind::Prism {
        for t in PRISM_CROSS_TETS {
            tets[n] = t;
            n += 1;
        }
    }
    orient3d_all_positive(p, &tets[..n])
}

/// The six dihedral angles of tetrahedron `p` in degrees, at edges `01, 12, 20, 03, 13, 23`
/// (the order of [`crate::cell::TET`]`.edges`). A degenerate face gives 0 at its edges.
pub fn tet_dihedral_angles(p: &[[f64; 3]; 4]) -> [f64; 6] {
    // outward unit normals of the faces opposite each vertex
    let nrm: Vec<Option<[f64; 3]>> =
        crate::cell::TET.faces.iter().map(|f| normalize(cross(sub(p[f[1]], p[f[0]]), sub(p[f[2]], p[f[0]])))).collect();
    let mut out = [0.0; 6];
    for (k, e) in crate::cell::TET.edges.iter().enumerate() {
        // the two faces containing edge (i, j) are those opposite the other two vertices
        let mut others = (0..4).filter(|v| *v != e[0] && *v != e[1]);
        let (fa, fb) = (others.next().unwrap_or(0), others.next().unwrap_or(0));
        if let (Some(a), Some(b)) = (nrm[fa], nrm[fb]) {
            out[k] = 180.0 - dot(a, b).clamp(-1.0, 1.0).acos().to_degrees();
        }
    }
    out
}

/// `(min, max)` of [`tet_dihedral_angles`], degrees. The dihedral angle `180° − acos(n_a·n_b)`
/// rises with the dot product of the two outward normals, so only the extreme dot products
/// are turned into angles: two acos instead of six, the same values.
pub fn tet_dihedral_min_max(p: &[[f64; 3]; 4]) -> (f64, f64) {
    let f = &crate::cell::TET.faces;
    let mut nrm = [[0.0; 3]; 4];
    for (k, fv) in f.iter().enumerate() {
        match normalize(cross(sub(p[fv[1]], p[fv[0]]), sub(p[fv[2]], p[fv[0]]))) {
            Some(n) => nrm[k] = n,
            None => {
                let a = tet_dihedral_angles(p);
                return a.into_iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
            }
        }
    }
    dihedral_range(&nrm)
}

/// `(min, max)` dihedral angle in degrees from the four outward unit face normals of a tet
/// (faces of [`crate::cell::TET`]): the edge between faces a and b has `180° − acos(n_a·n_b)`.
fn dihedral_range(nrm: &[[f64; 3]; 4]) -> (f64, f64) {
    let (mut dmin, mut dmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for e in crate::cell::TET.edges.iter() {
        let mut others = (0..4).filter(|v| *v != e[0] && *v != e[1]);
        let (fa, fb) = (others.next().unwrap_or(0), others.next().unwrap_or(0));
        let d = dot(nrm[fa], nrm[fb]).clamp(-1.0, 1.0);
        dmin = dmin.min(d);
        dmax = dmax.max(d);
    }
    (180.0 - dmin.acos().to_degrees(), 180.0 - dmax.acos().to_degrees())
}

/// The directed edge `(i, j)` of an edge list as `(k, s)`: `p_j − p_i = s·(p_b − p_a)` for
/// edge `k = (a, b)`, `s = ±1` (compile-time tables; a pair that is no edge fails the build).
const fn directed(edges: &[[usize; 2]], i: usize, j: usize) -> (usize, f64) {
    let mut k = 0;
    while k < edges.len() {
        if edges[k][0] == i && edges[k][1] == j {
            return (k, 1.0);
        }
        if edges[k][0] == j && edges[k][1] == i {
            return (k, -1.0);
        }
        k += 1;
    }
    panic!("not an edge")
}

/// The corner frames of a descriptor as directed edges from the corner.
const fn frame_edges<const C: usize>(edges: &[[usize; 2]], frames: &[[usize; 3]]) -> [[(usize, f64); 3]; C] {
    let mut t = [[(0, 1.0); 3]; C];
    let mut c = 0;
    while c < C {
        let mut i = 0;
        while i < 3 {
            t[c][i] = directed(edges, c, frames[c][i]);
            i += 1;
        }
        c += 1;
    }
    t
}

/// The faces with `N` vertices of a descriptor, in descriptor order, as their directed edges
/// `(f_i, f_{i+1})`.
const fn face_edges<const N: usize, const F: usize>(
    edges: &[[usize; 2]],
    faces: &[&[usize]],
) -> [[(usize, f64); N]; F] {
    let mut t = [[(0, 1.0); N]; F];
    let (mut f, mut out) = (0, 0);
    while f < faces.len() {
        if faces[f].len() == N {
            let mut i = 0;
            while i < N {
                t[out][i] = directed(edges, faces[f][i], faces[f][(i + 1) % N]);
                i += 1;
            }
            out += 1;
        }
        f += 1;
    }
    assert!(out == F, "face count");
    t
}

const TET_FRAMES: [[(usize, f64); 3]; 4] = frame_edges::<4>(crate::cell::TET.edges, crate::cell::TET.corner_frames);
const TET_TRIS: [[(usize, f64); 3]; 4] = face_edges::<3, 4>(crate::cell::TET.edges, crate::cell::TET.faces);
const PRISM_FRAMES: [[(usize, f64); 3]; 6] =
    frame_edges::<6>(crate::cell::PRISM.edges, crate::cell::PRISM.corner_frames);
const PRISM_TRIS: [[(usize, f64); 3]; 2] = face_edges::<3, 2>(crate::cell::PRISM.edges, crate::cell::PRISM.faces);
const PRISM_QUADS: [[(usize, f64); 4]; 3] = face_edges::<4, 3>(crate::cell::PRISM.edges, crate::cell::PRISM.faces);

/// The edges of one cell, each subtracted, measured and normalised once. The measures below
/// read the vector `p_j − p_i` of a directed edge as `±e_k`; subtraction is exactly
/// antisymmetric and negation exact, so every value equals the one of the per-corner and
/// per-face functions ([`scaled_jacobian`], [`equiangle_skewness`], [`prism_corner_rho`],
/// [`tet_dihedral_min_max`]) bit for bit, with a third of the square roots.
struct CellEdges<const E: usize> {
    v: [[f64; 3]; E],
    d2: [f64; E],
    len: [f64; E],
    /// `normalize(v)`, zero where that is `None` (see `all_unit`).
    unit: [[f64; 3]; E],
    /// Every edge has a positive finite length.
    all_unit: bool,
}

impl<const E: usize> CellEdges<E> {
    #[inline(always)]
    fn new<const V: usize>(p: &[[f64; 3]; V], edges: &[[usize; 2]]) -> Self {
        let mut e = CellEdges { v: [[0.0; 3]; E], d2: [0.0; E], len: [0.0; E], unit: [[0.0; 3]; E], all_unit: true };
        for (k, &[a, b]) in edges.iter().enumerate().take(E) {
            let v = sub(p[b], p[a]);
            let d2 = dot(v, v);
            let n = d2.sqrt();
            e.v[k] = v;
            e.d2[k] = d2;
            e.len[k] = n;
            // `normalize`, with the length already known
            if n > 0.0 && n.is_finite() {
                e.unit[k] = scale(v, 1.0 / n);
            } else {
                e.all_unit = false;
            }
        }
        e
    }

    /// `p_j − p_i` of directed edge `(k, s)`.
    #[inline(always)]
    fn vec(&self, (k, s): (usize, f64)) -> [f64; 3] {
        scale(self.v[k], s)
    }

    /// [`scaled_jacobian`] over corner frames given as directed edges (tets and prisms: every
    /// frame runs along edges).
    #[inline(always)]
    fn scaled_jacobian<const C: usize>(&self, frames: &[[(usize, f64); 3]; C], ideal: f64) -> f64 {
        let mut m = f64::INFINITY;
        for [a, b, d] in frames {
            let l = self.len[a.0] * self.len[b.0] * self.len[d.0];
            let j =
                if l > 0.0 && l.is_finite() { dot(cross(self.vec(*a), self.vec(*b)), self.vec(*d)) / l } else { 0.0 };
            m = m.min(j / ideal);
        }
        m.clamp(-1.0, 1.0)
    }

    /// `(min, max)` corner cosine over faces of `N` vertices given as directed edges (every
    /// edge has a unit vector).
    #[inline(always)]
    fn cos_range<const N: usize, const F: usize>(&self, faces: &[[(usize, f64); N]; F]) -> (f64, f64) {
        let (mut cmin, mut cmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for f in faces {
            for i in 0..N {
                let (u, w) = (f[(i + N - 1) % N], f[i]);
                // −ê_{i−1}·ê_i
                let c = dot(scale(self.unit[u.0], -u.1), scale(self.unit[w.0], w.1)).clamp(-1.0, 1.0);
                cmin = cmin.min(c);
                cmax = cmax.max(c);
            }
        }
        (cmin, cmax)
    }
}

/// [`prism_scaled_aspect_ratio`] from the shared edges.
#[inline(always)]
fn prism_rho(e: &CellEdges<9>) -> f64 {
    // end triangles (0, 1, 2) and (3, 4, 5): edges (a, b), (b, c), (c, a) are 0, 1, 2 and
    // 3, 4, 5, all forward; c − a is the reverse of edge (c, a); laterals 6, 7, 8
    let mut out = [0.0; 6];
    for (base, k0) in [(0usize, 0usize), (3, 3)] {
        // tri_shape(p_a, p_b, p_c) and the normal of the same cross product
        let x = cross(e.v[k0], scale(e.v[k0 + 2], -1.0));
        let nx = norm(x);
        let area = 0.5 * nx;
        let l2 = e.d2[k0] + e.d2[k0 + 1] + e.d2[k0 + 2];
        let q = if l2 > 0.0 && l2.is_finite() { (4.0 * 3f64.sqrt() * area / l2).min(1.0) } else { 0.0 };
        if nx > 0.0 && nx.is_finite() {
            let n = scale(x, 1.0 / nx);
            for k in 0..3 {
                let l = e.len[6 + k];
                if l > 0.0 && l.is_finite() {
                    out[base + k] = q * dot(e.unit[6 + k], n).clamp(-1.0, 1.0);
                }
            }
        }
    }
    out.into_iter().fold(f64::INFINITY, f64::min)
}

/// [`tet_dihedral_min_max`] from the shared edges (the general function when a face is
/// degenerate).
#[inline(always)]
fn tet_dihedrals(e: &CellEdges<6>, p: &[[f64; 3]; 4]) -> (f64, f64) {
    let mut nrm = [[0.0; 3]; 4];
    for (k, f) in TET_TRIS.iter().enumerate() {
        // the face's (f0, f1) and (f0, f2) = −(f2, f0)
        let (a, c) = (f[0], f[2]);
        match normalize(cross(e.vec(a), scale(e.vec(c), -1.0))) {
            Some(n) => nrm[k] = n,
            None => return tet_dihedral_min_max(p),
        }
    }
    dihedral_range(&nrm)
}

/// All measures of one cell.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CellQuality {
    /// [`scaled_jacobian`].
    pub scaled_jacobian: f64,
    /// [`equiangle_skewness`].
    pub skewness: f64,
    /// [`is_valid_cell`].
    pub valid: bool,
    /// Prisms only: [`prism_scaled_aspect_ratio`].
    pub rho: Option<f64>,
    /// Tets only: [`tet_dihedral_min_max`] in degrees.
    pub dihedral_deg: Option<(f64, f64)>,
}

/// Every measure of a cell of `kind` with points `p` (reference numbering).
pub fn cell_quality(kind: CellKind, p: &[[f64; 3]]) -> CellQuality {
    cell_quality_given_validity(kind, p, is_valid_cell(kind, p))
}

/// [`cell_quality`] with [`is_valid_cell`] already decided.
fn cell_quality_given_validity(kind: CellKind, p: &[[f64; 3]], valid: bool) -> CellQuality {
    // tets and prisms, nearly all cells of a hybrid mesh: each edge measured once
    if let (CellKind::Prism, Ok(q)) = (kind, <&[[f64; 3]; 6]>::try_from(p)) {
        let e = CellEdges::<9>::new(q, crate::cell::PRISM.edges);
        let skewness = if e.all_unit {
            let (t0, t1) = e.cos_range(&PRISM_TRIS);
            let (q0, q1) = e.cos_range(&PRISM_QUADS);
            0f64.max(skewness_from_cos_range(3, t0, t1)).max(skewness_from_cos_range(4, q0, q1))
        } else {
            1.0
        };
        return CellQuality {
            scaled_jacobian: e.scaled_jacobian(&PRISM_FRAMES, SIN_60),
            skewness,
            valid,
            rho: Some(prism_rho(&e)),
            dihedral_deg: None,
        };
    }
    if let (CellKind::Tet, Ok(q)) = (kind, <&[[f64; 3]; 4]>::try_from(p)) {
        let e = CellEdges::<6>::new(q, crate::cell::TET.edges);
        let skewness = if e.all_unit {
            let (t0, t1) = e.cos_range(&TET_TRIS);
            0f64.max(skewness_from_cos_range(3, t0, t1))
        } else {
            1.0
        };
        return CellQuality {
            scaled_jacobian: e.scaled_jacobian(&TET_FRAMES, HALF_SQRT_2),
            skewness,
            valid,
            rho: None,
            dihedral_deg: Some(tet_dihedrals(&e, q)),
        };
    }
    cell_quality_separately(kind, p, valid)
}

/// [`cell_quality_given_validity`] measure by measure, each with its own function (the
/// reference of the fused tet and prism paths).
fn cell_quality_separately(kind: CellKind, p: &[[f64; 3]], valid: bool) -> CellQuality {
    let rho = match (kind, <&[[f64; 3]; 6]>::try_from(p.get(..6).unwrap_or(&[]))) {
        (CellKind::Prism, Ok(q)) => Some(prism_scaled_aspect_ratio(q)),
        _ => None,
    };
    let dihedral_deg = match (kind, <&[[f64; 3]; 4]>::try_from(p.get(..4).unwrap_or(&[]))) {
        (CellKind::Tet, Ok(q)) => Some(tet_dihedral_min_max(q)),
        _ => None,
    };
    CellQuality {
        scaled_jacobian: scaled_jacobian(kind, p),
        skewness: equiangle_skewness(kind, p),
        valid,
        rho,
        dihedral_deg,
    }
}

/// The points of cell `c` in reference numbering, copied into a fixed buffer; `None` when the
/// cell index or a vertex id is out of range or a point is not finite.
pub fn gather_cell_points(mesh: &VolumeMesh, c: CellRef) -> Option<([[f64; 3]; MAX_CELL_VERTICES], usize)> {
    let vs: &[crate::id::VertexId] = match c.kind {
        CellKind::Tet => mesh.tets.get(c.index as usize)?,
        CellKind::Pyramid => mesh.pyramids.get(c.index as usize)?,
        CellKind::Prism => mesh.prisms.get(c.index as usize)?,
        CellKind::Hex => mesh.hexes.get(c.index as usize)?,
    };
    let mut buf = [[0.0; 3]; MAX_CELL_VERTICES];
    for (k, v) in vs.iter().enumerate() {
        let q = *mesh.points.get(v.idx())?;
        if !q.iter().all(|x| x.is_finite()) {
            return None;
        }
        buf[k] = q;
    }
    Some((buf, vs.len()))
}

/// A fixed-range histogram; values outside `[lo, hi]` go to the end bins, NaN is not counted.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    /// Lower end of the first bin.
    pub lo: f64,
    /// Upper end of the last bin.
    pub hi: f64,
    /// Counts of the [`NUM_BINS`] equal-width bins.
    pub counts: Vec<u64>,
}

impl Histogram {
    /// Adds the counts of `o` (same range and bins).
    fn merge(&mut self, o: &Histogram) {
        for (a, b) in self.counts.iter_mut().zip(&o.counts) {
            *a += b;
        }
    }
    /// An empty histogram of [`NUM_BINS`] bins over `[lo, hi]`.
    pub fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi, counts: vec![0; NUM_BINS] }
    }
    /// Adds one value.
    pub fn add(&mut self, v: f64) {
        if v.is_nan() || self.counts.is_empty() {
            return;
        }
        let n = self.counts.len();
        let t = ((v - self.lo) / (self.hi - self.lo) * n as f64).floor();
        let b = if t < 0.0 { 0 } else { (t as usize).min(n - 1) };
        self.counts[b] += 1;
    }
}

/// Count, range, mean and histogram of one measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    /// Number of (non-NaN) values.
    pub count: usize,
    /// Smallest value (`+∞` when empty).
    pub min: f64,
    /// Largest value (`−∞` when empty).
    pub max: f64,
    /// Sum of values.
    pub sum: f64,
    /// Distribution.
    pub histogram: Histogram,
}

impl Stats {
    /// Empty statistics with a histogram over `[lo, hi]`.
    pub fn new(lo: f64, hi: f64) -> Self {
        Self { count: 0, min: f64::INFINITY, max: f64::NEG_INFINITY, sum: 0.0, histogram: Histogram::new(lo, hi) }
    }
    /// Adds one value (NaN ignored).
    pub fn add(&mut self, v: f64) {
        if v.is_nan() {
            return;
        }
        self.count += 1;
        self.min = self.min.min(v);
        self.max = self.max.max(v);
        self.sum += v;
        self.histogram.add(v);
    }
    /// Adds the values counted in `o` (same histogram range).
    fn merge(&mut self, o: &Stats) {
        self.count += o.count;
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
        self.sum += o.sum;
        self.histogram.merge(&o.histogram);
    }
    /// Mean, or NaN when empty.
    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            self.sum / self.count as f64
        }
    }
}

/// Quality of the cells of one kind.
#[derive(Clone, Debug, PartialEq)]
pub struct KindSummary {
    /// Number of cells of this kind (including skipped ones).
    pub count: usize,
    /// Invalid cells (see [`is_valid_cell`]).
    pub inverted: usize,
    /// [`scaled_jacobian`] over `[−1, 1]`.
    pub scaled_jacobian: Stats,
    /// [`equiangle_skewness`] over `[0, 1]`.
    pub skewness: Stats,
}

impl KindSummary {
    fn new() -> Self {
        Self { count: 0, inverted: 0, scaled_jacobian: Stats::new(-1.0, 1.0), skewness: Stats::new(0.0, 1.0) }
    }
    fn merge(&mut self, o: &KindSummary) {
        self.count += o.count;
        self.inverted += o.inverted;
        self.scaled_jacobian.merge(&o.scaled_jacobian);
        self.skewness.merge(&o.skewness);
    }
}

/// Quality of a whole mesh; see [`summarize`].
#[derive(Clone, Debug, PartialEq)]
pub struct QualitySummary {
    /// Tetrahedra.
    pub tet: KindSummary,
    /// Pyramids.
    pub pyramid: KindSummary,
    /// Prisms.
    pub prism: KindSummary,
    /// Hexahedra.
    pub hex: KindSummary,
    /// Prism scaled aspect ratio ρ over `[−1, 1]`.
    pub prism_rho: Stats,
    /// Prisms with ρ < [`RHO_LOW`].
    pub prism_rho_low: usize,
    /// `prism_rho_low / prisms` (0 without prisms).
    pub prism_rho_low_fraction: f64,
    /// Prisms with skewness > [`SKEWNESS_POOR`].
    pub prism_skew_poor: usize,
    /// `prism_skew_poor / prisms` (0 without prisms).
    pub prism_skew_poor_fraction: f64,
    /// Per-tet smallest dihedral angle, degrees over `[0, 180]`.
    pub tet_dihedral_min_deg: Stats,
    /// Per-tet largest dihedral angle, degrees over `[0, 180]`.
    pub tet_dihedral_max_deg: Stats,
    /// Total invalid cells.
    pub num_inverted: usize,
    /// The first [`MAX_LISTED`] invalid cells, in global order.
    pub inverted: Vec<CellRef>,
    /// Cells skipped because of an out-of-range vertex id or a non-finite point.
    pub num_skipped: usize,
}

impl QualitySummary {
    /// Total number of cells.
    pub fn num_cells(&self) -> usize {
        self.tet.count + self.pyramid.count + self.prism.count + self.hex.count
    }
    /// The summary of one kind.
    pub fn kind(&self, kind: CellKind) -> &KindSummary {
        match kind {
            CellKind::Tet => &self.tet,
            CellKind::Pyramid => &self.pyramid,
            CellKind::Prism => &self.prism,
            CellKind::Hex => &self.hex,
        }
    }
}

/// Computes every measure of every cell of `mesh` (in parallel over fixed chunks, the same
/// result for any thread count; about a few hundred nanoseconds per cell).
pub fn summarize(mesh: &VolumeMesh) -> QualitySummary {
    // Fixed chunks of the global cell order, summarized in parallel and merged in chunk order:
    // the same sums (hence the same bytes) for any thread count.
    let cells: Vec<CellRef> = mesh.cells().collect();
    let parts: Vec<QualitySummary> =
        cells.par_chunks(SUMMARY_CHUNK).map(|chunk| summarize_cells(mesh, chunk.iter().copied())).collect();
    merge_summaries(&parts)
}

/// Cells per parallel task of [`summarize`] (fixed, so the result does not depend on threads).
pub(crate) const SUMMARY_CHUNK: usize = 1 << 14;

pub(crate) fn empty_summary() -> QualitySummary {
    QualitySummary {
        tet: KindSummary::new(),
        pyramid: KindSummary::new(),
        prism: KindSummary::new(),
        hex: KindSummary::new(),
        prism_rho: Stats::new(-1.0, 1.0),
        prism_rho_low: 0,
        prism_rho_low_fraction: 0.0,
        prism_skew_poor: 0,
        prism_skew_poor_fraction: 0.0,
        tet_dihedral_min_deg: Stats::new(0.0, 180.0),
        tet_dihedral_max_deg: Stats::new(0.0, 180.0),
        num_inverted: 0,
        inverted: Vec::new(),
        num_skipped: 0,
    }
}

impl QualitySummary {
    /// Adds the cells summarized in `o`, which come after those of `self` in the global order.
    fn merge(&mut self, o: &QualitySummary) {
        self.tet.merge(&o.tet);
        self.pyramid.merge(&o.pyramid);
        self.prism.merge(&o.prism);
        self.hex.merge(&o.hex);
        self.prism_rho.merge(&o.prism_rho);
        self.prism_rho_low += o.prism_rho_low;
        self.prism_skew_poor += o.prism_skew_poor;
        self.tet_dihedral_min_deg.merge(&o.tet_dihedral_min_deg);
        self.tet_dihedral_max_deg.merge(&o.tet_dihedral_max_deg);
        self.num_inverted += o.num_inverted;
        let room = MAX_LISTED.saturating_sub(self.inverted.len());
        self.inverted.extend(o.inverted.iter().take(room).copied());
        self.num_skipped += o.num_skipped;
    }
}

/// The summary of `cells` (fractions left at 0; [`summarize`] sets them).
fn summarize_cells(mesh: &VolumeMesh, cells: impl Iterator<Item = CellRef>) -> QualitySummary {
    let mut s = empty_summary();
    for c in cells {
        match gather_cell_points(mesh, c) {
            Some((buf, n)) => {
                let p = &buf[..n];
                add_cell(&mut s, c, Some((p, is_valid_cell(c.kind, p))));
            }
            None => add_cell(&mut s, c, None),
        }
    }
    s
}

/// Adds cell `c` to `s`: `pv` = its points and [`is_valid_cell`] of them, `None` for a skipped
/// cell (out-of-range vertex id or non-finite point). Shared with the fused pass of
/// [`crate::check::check_volume_with_quality`], which decides validity once for both.
pub(crate) fn add_cell(s: &mut QualitySummary, c: CellRef, pv: Option<(&[[f64; 3]], bool)>) {
    let ks = match c.kind {
        CellKind::Tet => &mut s.tet,
        CellKind::Pyramid => &mut s.pyramid,
        CellKind::Prism => &mut s.prism,
        CellKind::Hex => &mut s.hex,
    };
    ks.count += 1;
    let Some((p, valid)) = pv else {
        s.num_skipped += 1;
        return;
    };
    let q = cell_quality_given_validity(c.kind, p, valid);
    ks.scaled_jacobian.add(q.scaled_jacobian);
    ks.skewness.add(q.skewness);
    if !q.valid {
        ks.inverted += 1;
        s.num_inverted += 1;
        if s.inverted.len() < MAX_LISTED {
            s.inverted.push(c);
        }
    }
    if c.kind == CellKind::Prism && q.skewness > SKEWNESS_POOR {
        s.prism_skew_poor += 1;
    }
    if let Some(r) = q.rho {
        s.prism_rho.add(r);
        if r < RHO_LOW {
            s.prism_rho_low += 1;
        }
    }
    if let Some((lo, hi)) = q.dihedral_deg {
        s.tet_dihedral_min_deg.add(lo);
        s.tet_dihedral_max_deg.add(hi);
    }
}

/// Merges per-chunk summaries (in global cell order) and sets the fractions.
pub(crate) fn merge_summaries(parts: &[QualitySummary]) -> QualitySummary {
    let mut s = empty_summary();
    for p in parts {
        s.merge(p);
    }
    if s.prism.count > 0 {
        s.prism_rho_low_fraction = s.prism_rho_low as f64 / s.prism.count as f64;
        s.prism_skew_poor_fraction = s.prism_skew_poor as f64 / s.prism.count as f64;
    }
    s
}

impl std::fmt::Display for QualitySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "cells: {} (skipped {}), inverted: {}", self.num_cells(), self.num_skipped, self.num_inverted)?;
        for (name, k) in [("tet", &self.tet), ("pyramid", &self.pyramid), ("prism", &self.prism), ("hex", &self.hex)] {
            if k.count == 0 {
                continue;
            }
            writeln!(
                f,
                "  {name:8} {:>10}  inverted {:>6}  scaled Jacobian min {:.4}  skewness max {:.4}",
                k.count, k.inverted, k.scaled_jacobian.min, k.skewness.max
            )?;
        }
        if self.prism.count > 0 {
            writeln!(
                f,
                "  prism ρ min {:.4} mean {:.4}; ρ < {RHO_LOW}: {:.3} %; skewness > {SKEWNESS_POOR}: {:.3} %",
                self.prism_rho.min,
                self.prism_rho.mean(),
                100.0 * self.prism_rho_low_fraction,
                100.0 * self.prism_skew_poor_fraction
            )?;
        }
        if self.tet.count > 0 {
            writeln!(
                f,
                "  tet dihedral min {:.2}°, max {:.2}°",
                self.tet_dihedral_min_deg.min, self.tet_dihedral_max_deg.max
            )?;
        }
        for c in &self.inverted {
            writeln!(f, "  inverted: {c}")?;
        }
        if self.num_inverted > self.inverted.len() {
            writeln!(f, "  … and {} more", self.num_inverted - self.inverted.len())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::id::VertexId;

    const TOL: f64 = 1e-12;
    const S3: f64 = 0.866_025_403_784_438_6;

    fn right_prism(h: f64) -> [[f64; 3]; 6] {
        let b = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, S3, 0.0]];
        [b[0], b[1], b[2], [b[0][0], b[0][1], h], [b[1][0], b[1][1], h], [b[2][0], b[2][1], h]]
    }

    fn regular_tet() -> [[f64; 3]; 4] {
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, S3, 0.0], [0.5, S3 / 3.0, (2.0f64 / 3.0).sqrt()]]
    }

    fn pyramid() -> [[f64; 3]; 5] {
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, HALF_SQRT_2]]
    }

    fn cube() -> [[f64; 3]; 8] {
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ]
    }

    /// Uniform numbers in [0, 1) from the xorshift64 generator with non-zero state `x`.
    fn xorshift(mut x: u64) -> impl FnMut() -> f64 {
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The reference: skewness face by face, one normalisation per corner.
    fn skewness_face_by_face(kind: CellKind, p: &[[f64; 3]]) -> f64 {
        let mut s: f64 = 0.0;
        for f in descriptor(kind).faces {
            let pts: Vec<[f64; 3]> = f.iter().map(|&lv| p[lv]).collect();
            let v = match face_cos_range_slow(&pts) {
                Some((cmin, cmax)) => skewness_from_cos_range(pts.len(), cmin, cmax),
                None => 1.0,
            };
            s = s.max(v);
        }
        s
    }

    #[test]
    fn grouped_skewness_and_two_acos_dihedrals_equal_the_per_face_values_bit_for_bit() {
        let mut rnd = xorshift(0x9E37_79B9_7F4A_7C15);
        let kinds = [CellKind::Tet, CellKind::Pyramid, CellKind::Prism, CellKind::Hex];
        let refs: [Vec<[f64; 3]>; 4] =
            [regular_tet().to_vec(), pyramid().to_vec(), right_prism(0.3).to_vec(), cube().to_vec()];
        for trial in 0..4000 {
            let k = trial % 4;
            let amp = [0.01, 0.3, 1.0][trial % 3];
            let p: Vec<[f64; 3]> = refs[k]
                .iter()
                .map(|q| [q[0] + amp * (rnd() - 0.5), q[1] + amp * (rnd() - 0.5), q[2] + amp * (rnd() - 0.5)])
                .collect();
            let a = equiangle_skewness(kinds[k], &p);
            let b = skewness_face_by_face(kinds[k], &p);
            assert_eq!(a.to_bits(), b.to_bits(), "{:?} {p:?}", kinds[k]);
            if kinds[k] == CellKind::Tet {
                let q: [[f64; 3]; 4] = [p[0], p[1], p[2], p[3]];
                let (lo, hi) = tet_dihedral_min_max(&q);
                let all = tet_dihedral_angles(&q);
                let (rlo, rhi) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
                assert_eq!((lo.to_bits(), hi.to_bits()), (rlo.to_bits(), rhi.to_bits()));
            }
        }
        // a zero-length edge: skewness 1; a degenerate tet face: angles 0 at its edges
        let mut p = right_prism(0.3).to_vec();
        p[1] = p[0];
        assert_eq!(equiangle_skewness(CellKind::Prism, &p), 1.0);
        let flat = [[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 1.0]];
        assert_eq!(tet_dihedral_min_max(&flat).0, 0.0);
    }

    /// The fused tet and prism paths give every measure of the separate functions bit for
    /// bit: random, nearly degenerate, inverted and degenerate cells (zero-length edges, flat
    /// faces, coincident top and bottom).
    #[test]
    fn fused_cell_measures_equal_the_separate_ones_bit_for_bit() {
        let mut rnd = xorshift(0x2545_F491_4F6C_DD1D);
        let bits = |q: CellQuality| {
            (
                q.scaled_jacobian.to_bits(),
                q.skewness.to_bits(),
                q.valid,
                q.rho.map(f64::to_bits),
                q.dihedral_deg.map(|(a, b)| (a.to_bits(), b.to_bits())),
            )
        };
        let refs: [(CellKind, Vec<[f64; 3]>); 2] =
            [(CellKind::Tet, regular_tet().to_vec()), (CellKind::Prism, right_prism(0.05).to_vec())];
        let mut cases: Vec<(CellKind, Vec<[f64; 3]>)> = Vec::new();
        for trial in 0..6000 {
            let (kind, r) = &refs[trial % 2];
            let amp = [1e-9, 0.01, 0.3, 2.0][trial % 4];
            let mut p: Vec<[f64; 3]> = r
                .iter()
                .map(|q| [q[0] + amp * (rnd() - 0.5), q[1] + amp * (rnd() - 0.5), q[2] + amp * (rnd() - 0.5)])
                .collect();
            match trial % 7 {
                // a zero-length edge
                0 => p[1] = p[0],
                // a flat end face or a flat tet
                1 => p[2] = [0.5 * (p[0][0] + p[1][0]), 0.5 * (p[0][1] + p[1][1]), 0.5 * (p[0][2] + p[1][2])],
                // a collapsed lateral edge
                2 if *kind == CellKind::Prism => p[3] = p[0],
                _ => {}
            }
            cases.push((*kind, p));
        }
        for (kind, p) in &cases {
            let valid = is_valid_cell(*kind, p);
            let fused = cell_quality_given_validity(*kind, p, valid);
            let separate = cell_quality_separately(*kind, p, valid);
            assert_eq!(bits(fused), bits(separate), "{kind:?} {p:?}");
        }
        // the reference path for the other kinds
        let q = cell_quality(CellKind::Pyramid, &pyramid());
        assert_eq!(bits(q), bits(cell_quality_separately(CellKind::Pyramid, &pyramid(), q.valid)));
    }

    #[test]
    fn ideal_cells_score_one() {
        let p = right_prism(1.0);
        assert!((prism_scaled_aspect_ratio(&p) - 1.0).abs() < TOL);
        // a thin boundary-layer prism is still ideal for ρ (shape × orthogonality)
        assert!((prism_scaled_aspect_ratio(&right_prism(1e-6)) - 1.0).abs() < TOL);
        assert!((scaled_jacobian(CellKind::Prism, &p) - 1.0).abs() < TOL);
        assert!(equiangle_skewness(CellKind::Prism, &p) < TOL);
        assert!(is_valid_cell(CellKind::Prism, &p));
        let t = regular_tet();
        assert!((scaled_jacobian(CellKind::Tet, &t) - 1.0).abs() < 1e-9);
        assert!(equiangle_skewness(CellKind::Tet, &t) < 1e-9);
        let (lo, hi) = tet_dihedral_min_max(&t);
        let ideal = (1.0f64 / 3.0).acos().to_degrees();
        assert!((lo - ideal).abs() < 1e-9 && (hi - ideal).abs() < 1e-9);
        let y = pyramid();
        assert!((scaled_jacobian(CellKind::Pyramid, &y) - 1.0).abs() < 1e-9);
        assert!(equiangle_skewness(CellKind::Pyramid, &y) < 1e-9);
        assert!(is_valid_cell(CellKind::Pyramid, &y));
        assert_eq!(corner_scaled_jacobians(CellKind::Pyramid, &y).len(), 8);
        let h = cube();
        assert!((scaled_jacobian(CellKind::Hex, &h) - 1.0).abs() < TOL);
        assert!(equiangle_skewness(CellKind::Hex, &h) < TOL);
        assert!(is_valid_cell(CellKind::Hex, &h));
    }

    #[test]
    fn sheared_and_inverted_prisms() {
        // lateral edges tilted by 45°: ρ = cos 45° at every corner
        let mut p = right_prism(1.0);
        for q in &mut p[3..6] {
            q[0] += 1.0;
        }
        assert!((prism_scaled_aspect_ratio(&p) - HALF_SQRT_2).abs() < 1e-12);
        assert!(is_valid_cell(CellKind::Prism, &p));
        assert!(equiangle_skewness(CellKind::Prism, &p) > 0.4);
        // one top node pushed through the bottom plane
        let mut p = right_prism(1.0);
        p[4][2] = -0.5;
        assert!(prism_corner_rho(&p)[1] < 0.0);
        assert!(prism_scaled_aspect_ratio(&p) < 0.0);
        assert!(!is_valid_cell(CellKind::Prism, &p));
        assert!(scaled_jacobian(CellKind::Prism, &p) < 0.0);
        // top triangle flipped (nodes 4 and 5 swapped)
        let mut p = right_prism(1.0);
        p.swap(4, 5);
        assert!(prism_scaled_aspect_ratio(&p) < 0.0);
        assert!(!is_valid_cell(CellKind::Prism, &p));
        // zero-height prism: degenerate, not valid, ρ = 0 not NaN
        let p = right_prism(0.0);
        assert_eq!(prism_scaled_aspect_ratio(&p), 0.0);
        assert!(!is_valid_cell(CellKind::Prism, &p));
    }

    #[test]
    fn prism_sub_tets() {
        let p = right_prism(1.0);
        for t in PRISM_CROSS_TETS {
            assert_eq!(orient3d(&p[t[0]], &p[t[1]], &p[t[2]], &p[t[3]]), Sign::Positive, "{t:?}");
        }
        // a twisted prism: top rotated by 70° about the axis; corners still positive, but a
        // cross tet is not
        let c = [0.5, S3 / 3.0];
        let (s, co) = 70f64.to_radians().sin_cos();
        let mut q = p;
        for r in &mut q[3..6] {
            let (x, y) = (r[0] - c[0], r[1] - c[1]);
            r[0] = c[0] + co * x - s * y;
            r[1] = c[1] + s * x + co * y;
        }
        assert_eq!(num_bad_corners(CellKind::Prism, &q), 0);
        assert!(!is_valid_cell(CellKind::Prism, &q));
    }

    #[test]
    fn pyramid_non_planar_and_apex_below() {
        let mut y = pyramid();
        y[4][2] = -0.3;
        assert!(!is_valid_cell(CellKind::Pyramid, &y));
        // twisted base: one base corner lifted above the apex plane side, makes a diagonal split
        // tet negative although the apex is high
        let mut y = pyramid();
        y[2][2] = 2.0;
        assert!(num_bad_corners(CellKind::Pyramid, &y) > 0);
        // mildly non-planar base is still valid
        let mut y = pyramid();
        y[2][2] = 0.05;
        assert!(is_valid_cell(CellKind::Pyramid, &y));
    }

    #[test]
    fn tet_sliver() {
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 1e-3], [0.0, 1.0, 0.0]];
        let (lo, hi) = tet_dihedral_min_max(&t);
        assert!(lo < 1.0 && hi > 179.0);
        assert!(scaled_jacobian(CellKind::Tet, &t) < 0.01);
        let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(!is_valid_cell(CellKind::Tet, &flat));
        assert!(!is_valid_cell(CellKind::Tet, &flat[..3]));
        assert_eq!(scaled_jacobian(CellKind::Tet, &flat[..2]), -1.0);
    }

    #[test]
    fn summary_counts() {
        let p = right_prism(0.1);
        let mut mesh = VolumeMesh { points: p.to_vec(), ..Default::default() };
        mesh.points.push([0.5, S3 / 3.0, 0.4]);
        let v = |i: u32| VertexId(i);
        mesh.prisms.push([v(0), v(1), v(2), v(3), v(4), v(5)]);
        mesh.tets.push([v(3), v(4), v(5), v(6)]);
        mesh.tets.push([v(3), v(5), v(4), v(6)]); // inverted
        mesh.prisms.push([v(0), v(1), v(2), v(3), v(4), v(99)]); // out of range
        let s = summarize(&mesh);
        assert_eq!((s.tet.count, s.prism.count, s.num_cells()), (2, 2, 4));
        assert_eq!(s.num_skipped, 1);
        assert_eq!(s.num_inverted, 1);
        assert_eq!(s.inverted, vec![CellRef { kind: CellKind::Tet, index: 1 }]);
        assert!((s.prism_rho.min - 1.0).abs() < TOL);
        assert_eq!(s.prism_rho_low, 0);
        assert_eq!(s.tet_dihedral_min_deg.count, 2);
        assert_eq!(s.prism_rho.histogram.counts.iter().sum::<u64>(), 1);
        assert_eq!(*s.prism_rho.histogram.counts.last().unwrap(), 1);
        let text = s.to_string();
        assert!(text.contains("inverted: tet 1"));
    }
}
