//! Quality improvement and dihedral-angle statistics (algorithms.md §7.7).
//!
//! Rounds of (1) edge removal on the edges of bad tets (Shewchuk 2002 dynamic program in
//! [`crate::flips`]), accepted when the worst quality around the edge improves, (2) 2-3 flips
//! of the faces of bad tets under the same rule, and (3) smoothing of interior vertices
//! (boundary vertices never move): the vertex moves toward the centroid of its star when that
//! raises the star's worst quality and every tet stays positive by the exact predicate.
//! Constrained faces are never flipped and exterior tets never touched.

use crate::delaunay::{Inserter, Location};
use crate::recover::Constraints;
use crate::tds::*;
use crate::TetError;
use strata_mesh::VertexId;
use strata_predicates::orient3d_filtered;
use strata_predicates::Sign;

/// Cosines of the six dihedral angles of the tet `p` (edge order of [`EDGES`]).
#[inline]
pub fn dihedral_cosines(p: &[[f64; 3]; 4]) -> [f64; 6] {
    // the angle at edge (i, j) is the one between the two faces through it, the faces
    // opposite the other two vertices k and l: cos = -n_k·n_l / (|n_k||n_l|) for the face
    // normals n_f (all pointing inward, or all outward). Four cross products instead of twelve.
    let mut n = [[0.0f64; 3]; 4];
    let mut len = [0.0f64; 4];
    for f in 0..4 {
        let [a, b, c] = FACE_VERTS[f];
        n[f] = cross(&sub(&p[b], &p[a]), &sub(&p[c], &p[a]));
        len[f] = norm(&n[f]);
    }
    let mut out = [0.0; 6];
    for (e, [i, j]) in EDGES.iter().enumerate() {
        let (k, l) = other_two(*i, *j);
        out[e] = (-dot(&n[k], &n[l]) / (len[k] * len[l]).max(f64::MIN_POSITIVE)).clamp(-1.0, 1.0);
    }
    out
}

/// Dihedral angles (degrees) of the tet `p`.
pub fn dihedral_angles(p: &[[f64; 3]; 4]) -> [f64; 6] {
    dihedral_cosines(p).map(|c| c.acos().to_degrees())
}

/// `(min, max)` dihedral angle (degrees) of the tet `p` (two `acos` only).
#[inline]
pub fn dihedral_min_max(p: &[[f64; 3]; 4]) -> (f64, f64) {
    let c = dihedral_cosines(p);
    let cmax = c.iter().cloned().fold(-1.0, f64::max);
    let cmin = c.iter().cloned().fold(1.0, f64::min);
    (cmax.acos().to_degrees(), cmin.acos().to_degrees())
}

/// `(min, max, number of tets with an angle below 5°)` over `tets`.
pub fn dihedral_stats(points: &[[f64; 3]], tets: &[[VertexId; 4]]) -> (f64, f64, usize) {
    let mut s = DihedralStats::default();
    for t in tets {
        s.add(&[points[t[0].idx()], points[t[1].idx()], points[t[2].idx()], points[t[3].idx()]]);
    }
    s.finish()
}

/// The accumulator of [`dihedral_stats`], for a caller visiting the tets itself: on the
/// cosines (`acos` is decreasing), so two `acos` in all; the result does not depend on the
/// order of the tets.
#[derive(Clone, Copy, Debug)]
pub struct DihedralStats {
    cmax: f64,
    cmin: f64,
    bad: usize,
    count: usize,
    cos5: f64,
}

impl Default for DihedralStats {
    fn default() -> Self {
        DihedralStats { cmax: -1.0, cmin: 1.0, bad: 0, count: 0, cos5: 5.0f64.to_radians().cos() }
    }
}

impl DihedralStats {
    /// Adds the tet `p`.
    #[inline]
    pub fn add(&mut self, p: &[[f64; 3]; 4]) {
        let c = dihedral_cosines(p);
        let hi = c.iter().cloned().fold(-1.0, f64::max);
        let lo = c.iter().cloned().fold(1.0, f64::min);
        self.cmax = self.cmax.max(hi);
        self.cmin = self.cmin.min(lo);
        if hi > self.cos5 {
            self.bad += 1;
        }
        self.count += 1;
    }

    /// `(min, max, number of tets with an angle below 5°)`, degrees; zeros for no tets.
    pub fn finish(&self) -> (f64, f64, usize) {
        if self.count == 0 {
            return (0.0, 0.0, 0);
        }
        (self.cmax.acos().to_degrees(), self.cmin.acos().to_degrees(), self.bad)
    }
}

/// Minimum dihedral angle (degrees) of tet `t`.
fn min_dihedral(tds: &Tetrahedralization, t: u32) -> f64 {
    max_dihedral_cos(tds, t).acos().to_degrees()
}

/// The largest dihedral-angle cosine of tet `t` (the cosine of its minimum dihedral angle).
#[inline]
fn max_dihedral_cos(tds: &Tetrahedralization, t: u32) -> f64 {
    let v = tds.tet_v[t as usize];
    let p =
        [tds.points[v[0] as usize], tds.points[v[1] as usize], tds.points[v[2] as usize], tds.points[v[3] as usize]];
    dihedral_cosines(&p).iter().cloned().fold(-1.0, f64::max)
}

#[inline]
fn interior(tds: &Tetrahedralization, t: u32) -> bool {
    tds.is_live(t) && tds.tet_flags[t as usize] & FLAG_EXTERIOR == 0 && !tds.is_ghost(t)
}

/// Circumcenter of the tet `p` (floating point), `None` when it is flat.
pub fn circumcenter(p: &[[f64; 3]; 4]) -> Option<[f64; 3]> {
    let a = sub(&p[1], &p[0]);
    let b = sub(&p[2], &p[0]);
    let c = sub(&p[3], &p[0]);
    let det = 2.0 * dot(&a, &cross(&b, &c));
    if det.abs() < f64::MIN_POSITIVE {
        return None;
    }
    let (la, lb, lc) = (dot(&a, &a), dot(&b, &b), dot(&c, &c));
    let bc = cross(&b, &c);
    let ca = cross(&c, &a);
    let ab = cross(&a, &b);
    let x = [
        (la * bc[0] + lb * ca[0] + lc * ab[0]) / det,
        (la * bc[1] + lb * ca[1] + lc * ab[1]) / det,
        (la * bc[2] + lb * ca[2] + lc * ab[2]) / det,
    ];
    let r = [p[0][0] + x[0], p[0][1] + x[1], p[0][2] + x[2]];
    r.iter().all(|v| v.is_finite()).then_some(r)
}

/// Improves the interior tets; vertices below `first_movable` never move. Tets whose minimum
/// dihedral angle is below 15° are treated by flips, then (away from the boundary) by inserting
/// their circumcenter by constrained Bowyer–Watson (Delaunay refinement; the new point is then
/// smoothed), then by smoothing. Near the boundary the insertion measured worse (new slivers
/// against the fixed boundary faces), so there only flips and smoothing act.
pub fn improve(
    tds: &mut Tetrahedralization,
    cons: &Constraints,
    first_movable: usize,
    ins: &mut Inserter,
) -> Result<(), TetError> {
    const TARGET_DEG: f64 = 15.0;
    // rounds of flips, collapses, insertions and smoothing (each on the tets changed by the last)
    const MAX_ROUNDS: usize = 16;
    // circumcenter insertion (interior slivers only, see above)
    const INSERT_CIRCUMCENTERS: bool = true;
    // point insertion in a small cavity around the tets still bad after flips and collapses
    const LOCAL_INSERT: bool = true;
    const LOCAL_INSERT_DEG: f64 = 5.0;
    let mut inserted_total = 0usize;
    let max_insert = tds.points.len() / 4 + 100;
    // tets to look at in the next round (all of them in the first): the bad ones and every
    // tet created or moved since
    let mut dirty: Option<Vec<u32>> = None;
    let mut vmark: Vec<u32> = Vec::new();
    for round in 0..MAX_ROUNDS {
        let mut changed = 0;
        let mut next: Vec<u32> = Vec::new();
        // flips
        let scan: Vec<u32> = match dirty.take() {
            None => (0..tds.tet_v.len() as u32).collect(),
            Some(mut d) => {
                d.sort_unstable();
                d.dedup();
                d
            }
        };
        let cos_target = TARGET_DEG.to_radians().cos();
        let mut bad: Vec<(f64, u32)> = scan
            .into_iter()
            .filter(|&t| (t as usize) < tds.tet_v.len() && interior(tds, t))
            .map(|t| (max_dihedral_cos(tds, t), t))
            .filter(|x| x.0 > cos_target)
            .map(|(c, t)| (c.acos().to_degrees(), t))
            .filter(|x| x.0 < TARGET_DEG)
            .collect();
        bad.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut new_pts: Vec<u32> = Vec::new();
        let mut star = Vec::new();
        for &(_, t) in &bad {
            if !interior(tds, t) {
                continue;
            }
            if let Some(ids) = flip_bad(tds, cons, t)? {
                changed += 1;
                next.extend(ids);
                continue;
            }
            if let Some(ids) = collapse_bad(tds, cons, t, first_movable, &mut star)? {
                changed += 1;
                next.extend(ids);
                continue;
            }
            if LOCAL_INSERT && inserted_total < max_insert && min_dihedral(tds, t) < LOCAL_INSERT_DEG {
                if let Some((ids, id)) = insert_local(tds, cons, t)? {
                    changed += 1;
                    inserted_total += 1;
                    next.extend(ids);
                    new_pts.push(id);
                }
            }
        }
        // circumcenter insertion for the ones still bad (from round 1 on, so that flips go first)
        if INSERT_CIRCUMCENTERS && round + 1 < MAX_ROUNDS {
            let still: Vec<u32> =
                bad.iter().map(|x| x.1).filter(|&t| interior(tds, t) && min_dihedral(tds, t) < TARGET_DEG).collect();
            for t in still {
                if inserted_total >= max_insert {
                    break;
                }
                if !interior(tds, t) {
                    continue;
                }
                let v = tds.tet_v[t as usize];
                if v.iter().any(|&x| (x as usize) < first_movable) {
                    continue; // near the boundary a new point only makes new slivers
                }
                let p = [
                    tds.points[v[0] as usize],
                    tds.points[v[1] as usize],
                    tds.points[v[2] as usize],
                    tds.points[v[3] as usize],
                ];
                let c = match circumcenter(&p) {
                    Some(c) => c,
                    None => continue,
                };
                let loc = match tds.locate(&c, t, &mut ins.rng) {
                    Ok(Location::Tet(u)) => u,
                    _ => continue,
                };
                if !interior(tds, loc) || tds.tet_v[loc as usize].iter().any(|&x| (x as usize) < first_movable) {
                    continue;
                }
                // not too close to an existing vertex (a fraction of the circumradius)
                let r = norm(&sub(&c, &p[0]));
                let w = tds.tet_v[loc as usize];
                if w.iter().any(|&x| norm(&sub(&tds.points[x as usize], &c)) < 0.3 * r) {
                    continue;
                }
                let id = tds.points.len() as u32;
                tds.points.push(c);
                tds.vertex_tet.push(NONE);
                if tds.insert_in_tet(id, loc, ins, true)? {
                    next.extend_from_slice(ins.new_tets());
                    inserted_total += 1;
                    changed += 1;
                    new_pts.push(id);
                } else {
                    tds.points.pop();
                    tds.vertex_tet.pop();
                }
            }
        }
        // smoothing of movable vertices of bad tets and of the new points
        // (the tets bad at the start of the round that are still alive, plus the new points)
        let mut verts: Vec<u32> = Vec::new();
        for &(_, t) in &bad {
            if interior(tds, t) && min_dihedral(tds, t) < TARGET_DEG {
                verts.extend(tds.tet_v[t as usize].iter().copied().filter(|&x| x as usize >= first_movable));
            }
        }
        verts.extend(new_pts);
        verts.sort_unstable();
        verts.dedup();
        for &v in &verts {
            if smooth_vertex(tds, v, &mut star) {
                changed += 1;
                next.extend_from_slice(&star);
            }
        }
        if changed == 0 {
            break;
        }
        // the bad tets of this round again, but only those with a vertex on a tet created or
        // moved in it: every operation on a tet reads only tets through its vertices (edge
        // rings, vertex stars, the two layers of neighbours), so one that failed on a tet
        // whose vertices' tets did not change fails again
        let stamp = round as u32 + 1;
        vmark.resize(tds.points.len(), 0);
        for &t in &next {
            for &x in &tds.tet_v[t as usize] {
                if x != GHOST {
                    vmark[x as usize] = stamp;
                }
            }
        }
        for &(_, t) in &bad {
            if interior(tds, t) && tds.tet_v[t as usize].iter().any(|&x| x != GHOST && vmark[x as usize] == stamp) {
                next.push(t);
            }
        }
        dirty = Some(next);
    }
    Ok(())
}

/// The best edge removal or 2-3 flip around the bad tet `t`, applied when it raises the local
/// worst quality by at least 5%.
fn flip_bad(tds: &mut Tetrahedralization, cons: &Constraints, t: u32) -> Result<Option<Vec<u32>>, TetError> {
    let q0 = tds.quality_ids(&tds.tet_v[t as usize]);
    let v = tds.tet_v[t as usize];
    let mut ring = Vec::new();
    let mut best: Option<(f64, Vec<u32>, Vec<[u32; 4]>)> = None;
    for [i, j] in EDGES {
        let (a, b) = (v[i], v[j]);
        // (edge removal takes rings of at most 9 tets)
        if !tds.edge_ring_at_most(a, b, t, 9, &mut ring) || ring.iter().any(|&(u, _)| !interior(tds, u)) {
            continue;
        }
        let worst = ring.iter().map(|&(u, _)| tds.quality_ids(&tds.tet_v[u as usize])).fold(f64::INFINITY, f64::min);
        // only a result above this floor is kept: the dynamic program leaves the rest out
        let floor = worst.min(q0) * 1.05 + 1e-12;
        if let Some((old, rows, _, q)) = tds.edge_removal_rows_in_ring(a, b, &ring, 9, &mut |_, _, _| 0, floor) {
            let gain = q / worst.min(q0).max(1e-300);
            if q > floor && best.as_ref().map_or(true, |b| gain > b.0) {
                best = Some((gain, old, rows));
            }
        }
    }
    for f in 0..4 {
        let u = tds.neighbor(t, f);
        if !interior(tds, u) {
            continue;
        }
        if let Some((old, rows)) = tds.flip23_rows(t, f) {
            let worst = tds.quality_ids(&tds.tet_v[u as usize]).min(q0);
            let q = rows.iter().map(|r| tds.quality_ids(r)).fold(f64::INFINITY, f64::min);
            let gain = q / worst.max(1e-300);
            if q > worst * 1.05 + 1e-12 && best.as_ref().map_or(true, |b| gain > b.0) {
                best = Some((gain, old.to_vec(), rows.to_vec()));
            }
        }
    }
    match best {
        Some((_, old, rows)) => tds.replace(&old, &rows, &cons.face_map),
        None => Ok(None),
    }
}

/// Removes an interior vertex (id `>= first_movable`) of the bad tet `t` by collapsing it onto
/// one of its neighbours (every tet of its star gets the neighbour instead, the tets with both
/// disappear), when every new tet is positive (exact) and the worst quality of the star rises
/// by at least 5%. The star's boundary is kept, so no constrained face changes.
fn collapse_bad(
    tds: &mut Tetrahedralization,
    cons: &Constraints,
    t: u32,
    first_movable: usize,
    star: &mut Vec<u32>,
) -> Result<Option<Vec<u32>>, TetError> {
    let v4 = tds.tet_v[t as usize];
    let mut best: Option<(f64, Vec<u32>, Vec<[u32; 4]>, u32)> = None;
    let mut nbrs: Vec<u32> = Vec::new();
    let mut rows: Vec<[u32; 4]> = Vec::new();
    for &v in &v4 {
        if (v as usize) < first_movable || v == GHOST {
            continue;
        }
        tds.vertex_star(v, star);
        if star.len() > MAX_STAR || star.iter().any(|&u| !interior(tds, u)) {
            continue;
        }
        let q_old = star.iter().map(|&u| tds.quality_ids(&tds.tet_v[u as usize])).fold(f64::INFINITY, f64::min);
        nbrs.clear();
        for &u in star.iter() {
            nbrs.extend(tds.tet_v[u as usize].iter().copied().filter(|&x| x != v));
        }
        nbrs.sort_unstable();
        nbrs.dedup();
        // a collapse is kept only above this quality (and above the best one so far): the
        // evaluation of a candidate stops at its first tet at or below it
        let floor = q_old * 1.05 + 1e-12;
        for &w in &nbrs {
            rows.clear();
            let mut q = f64::INFINITY;
            for &u in star.iter() {
                let r = tds.tet_v[u as usize];
                if r.contains(&w) {
                    continue;
                }
                let r = r.map(|x| if x == v { w } else { x });
                q = q.min(tds.quality_ids(&r));
                if q <= floor || best.as_ref().map_or(false, |b| q <= b.0) {
                    break;
                }
                if tds.orient_ids(&r) != Sign::Positive {
                    q = f64::NEG_INFINITY;
                    break;
                }
                rows.push(r);
            }
            if q > floor && best.as_ref().map_or(true, |b| q > b.0) {
                best = Some((q, star.clone(), rows.clone(), v));
            }
        }
    }
    match best {
        Some((_, old, rows, v)) => {
            let r = tds.replace(&old, &rows, &cons.face_map)?;
            if r.is_some() {
                tds.vertex_tet[v as usize] = NONE;
            }
            Ok(r)
        }
        None => Ok(None),
    }
}

/// Largest vertex star [`collapse_bad`] considers.
const MAX_STAR: usize = 200;

/// Inserts a new interior point in a small cavity around the bad tet `t`: the tet alone, with
/// its unconstrained neighbours (one or two layers), or the ring of one of its edges. The
/// cavity is re-tetrahedralized as the cone from the point over its boundary. Start points:
/// the circumcenter and centroid of `t`, the centroid of the cavity, the apex of a regular tet
/// over each constrained face of `t`, and points above the midpoints of `t`'s edges (along the
/// normal of its constrained faces); the best valid one is then improved by a pattern search.
/// Applied when every cone tet is positive (exact; so the point is strictly inside the cavity,
/// never on the boundary) and the worst quality rises by at least 5%.
fn insert_local(tds: &mut Tetrahedralization, cons: &Constraints, t: u32) -> Result<Option<(Vec<u32>, u32)>, TetError> {
    let v = tds.tet_v[t as usize];
    let p4 = v.map(|x| tds.points[x as usize]);
    let cen = |ps: &[[f64; 3]]| {
        let n = ps.len() as f64;
        let mut c = [0.0; 3];
        for q in ps {
            for k in 0..3 {
                c[k] += q[k] / n;
            }
        }
        c
    };
    let mut base: Vec<[f64; 3]> = Vec::new();
    if let Some(c) = circumcenter(&p4) {
        base.push(c);
    }
    base.push(cen(&p4));
    // normals (into t, unit) of the constrained faces
    let mut normals: Vec<[f64; 3]> = Vec::new();
    let mut lsum = 0.0;
    for [i, j] in EDGES {
        lsum += norm(&sub(&p4[i], &p4[j])) / 6.0;
    }
    for f in 0..4 {
        if !tds.is_constrained(t, f) {
            continue;
        }
        let [a, b, c] = tds.face_vertices(t, f).map(|x| tds.points[x as usize]);
        let n = cross(&sub(&b, &a), &sub(&c, &a));
        let nn = norm(&n);
        if nn == 0.0 {
            continue;
        }
        let n = [n[0] / nn, n[1] / nn, n[2] / nn];
        normals.push(n);
        let l = (norm(&sub(&b, &a)) + norm(&sub(&c, &b)) + norm(&sub(&a, &c))) / 3.0;
        let m = cen(&[a, b, c]);
        for hfac in [0.8165, 0.5, 0.3] {
            base.push([m[0] + hfac * l * n[0], m[1] + hfac * l * n[1], m[2] + hfac * l * n[2]]);
        }
    }
    let mut edge_pts: Vec<[f64; 3]> = Vec::new();
    for [i, j] in EDGES {
        let m = cen(&[p4[i], p4[j]]);
        edge_pts.push(m);
        for n in &normals {
            for hfac in [0.05, 0.15, 0.3] {
                edge_pts.push([m[0] + hfac * lsum * n[0], m[1] + hfac * lsum * n[1], m[2] + hfac * lsum * n[2]]);
            }
        }
    }
    // cavities, each with its start points
    let mut cavs: Vec<(Vec<u32>, Vec<[f64; 3]>)> = vec![(vec![t], base.clone())];
    let mut big = vec![t];
    for f in 0..4 {
        let u = tds.neighbor(t, f);
        if !tds.is_constrained(t, f) && interior(tds, u) {
            big.push(u);
        }
    }
    if big.len() > 1 {
        // and one more layer (tets across the unconstrained faces of the first ring)
        let mut big2 = big.clone();
        for &u in &big[1..] {
            for f in 0..4 {
                let w = tds.neighbor(u, f);
                if !tds.is_constrained(u, f) && interior(tds, w) && !big2.contains(&w) {
                    big2.push(w);
                }
            }
        }
        let c1 =
            cen(&big.iter().flat_map(|&u| tds.tet_v[u as usize].map(|x| tds.points[x as usize])).collect::<Vec<_>>());
        let c2 =
            cen(&big2.iter().flat_map(|&u| tds.tet_v[u as usize].map(|x| tds.points[x as usize])).collect::<Vec<_>>());
        let mut b1 = base.clone();
        b1.push(c1);
        let mut b2 = base.clone();
        b2.push(c2);
        cavs.push((big, b1));
        cavs.push((big2, b2));
    }
    let mut ring = Vec::new();
    for (e, [i, j]) in EDGES.iter().enumerate() {
        if tds.edge_ring(v[*i], v[*j], t, &mut ring) && ring.len() <= 12 && ring.iter().all(|&(u, _)| interior(tds, u))
        {
            let k = 1 + normals.len() * 3;
            cavs.push((ring.iter().map(|x| x.0).collect(), edge_pts[e * k..(e + 1) * k].to_vec()));
        }
    }
    let id = tds.points.len() as u32;
    tds.points.push([0.0; 3]);
    tds.vertex_tet.push(NONE);
    let mut best: Option<(f64, usize, [f64; 3])> = None;
    let mut rows: Vec<[u32; 4]> = Vec::new();
    // worst quality of the cone from p over the cavity's boundary (-inf if a tet is not positive);
    // once it is at most `floor` the rest is not looked at (the caller only wants to know whether
    // it beats `floor`; `-inf` for the full evaluation). `rows`: the cone's rows, `id` for p,
    // from [`cone_rows`] (`None`: the cavity touches the ghost)
    let cone = |tds: &mut Tetrahedralization, rows: &[[u32; 4]], p: [f64; 3], floor: f64| -> f64 {
        if !p.iter().all(|x| x.is_finite()) {
            return f64::NEG_INFINITY;
        }
        tds.points[id as usize] = p;
        let mut q = f64::INFINITY;
        for r in rows {
            // a tet at or below the floor ends the evaluation whether it is positive or not
            q = q.min(tds.quality_ids(r));
            if q <= floor {
                return q;
            }
            if tds.orient_ids(r) != Sign::Positive {
                return f64::NEG_INFINITY;
            }
        }
        q
    };
    for (ci, (cav, starts)) in cavs.iter().enumerate() {
        let Some(()) = cone_rows(tds, cav, id, &mut rows) else { continue };
        let q_old = cav.iter().map(|&u| tds.quality_ids(&tds.tet_v[u as usize])).fold(f64::INFINITY, f64::min);
        let mut cur: Option<(f64, [f64; 3])> = None;
        for &p in starts {
            let q = cone(tds, &rows, p, cur.map_or(f64::NEG_INFINITY, |c| c.0));
            if q > f64::NEG_INFINITY && cur.map_or(true, |c| q > c.0) {
                cur = Some((q, p));
            }
        }
        let Some((mut q, mut p)) = cur else { continue };
        // pattern search on the worst quality
        let mut step = 0.1 * lsum;
        for _ in 0..LOCAL_SEARCH_STEPS {
            let mut moved = false;
            for k in 0..6 {
                let mut x = p;
                x[k / 2] += if k % 2 == 0 { step } else { -step };
                let qx = cone(tds, &rows, x, q);
                if qx > q {
                    q = qx;
                    p = x;
                    moved = true;
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        if q > q_old * 1.05 + 1e-12 && best.map_or(true, |b| q > b.0) {
            best = Some((q, ci, p));
        }
    }
    if let Some((_, ci, p)) = best {
        let cav = &cavs[ci].0;
        if cone_rows(tds, cav, id, &mut rows).is_some() && cone(tds, &rows, p, f64::NEG_INFINITY) > f64::NEG_INFINITY {
            if let Some(ids) = tds.replace(cav, &rows, &cons.face_map)? {
                return Ok(Some((ids, id)));
            }
        }
    }
    tds.points.pop();
    tds.vertex_tet.pop();
    Ok(None)
}

/// The rows of the cone from the point `id` over the boundary of the cavity `cav` (the tets
/// of `cav` with the vertex opposite each boundary face replaced by `id`), in cavity order then
/// face order; `None` when one of them has the ghost vertex.
fn cone_rows(tds: &Tetrahedralization, cav: &[u32], id: u32, rows: &mut Vec<[u32; 4]>) -> Option<()> {
    rows.clear();
    for &u in cav {
        for f in 0..4 {
            let w = tds.neighbor(u, f);
            if cav.contains(&w) {
                continue;
            }
            let mut r = tds.tet_v[u as usize];
            r[f] = id;
            if r.contains(&GHOST) {
                return None;
            }
            rows.push(r);
        }
    }
    Some(())
}

/// Pattern-search iterations of [`insert_local`].
const LOCAL_SEARCH_STEPS: usize = 24;

/// Moves vertex `v` to raise the worst quality of its star (Laplacian candidates and a few
/// steps along the numerical gradient of the worst tet), keeping every tet positive (exact).
fn smooth_vertex(tds: &mut Tetrahedralization, v: u32, star: &mut Vec<u32>) -> bool {
    if tds.vertex_tet[v as usize] == NONE {
        return false;
    }
    tds.vertex_star(v, star);
    if star.iter().any(|&t| !interior(tds, t)) {
        return false;
    }
    let valid = |tds: &Tetrahedralization, star: &[u32]| {
        star.iter().all(|&t| {
            let w = tds.tet_v[t as usize];
            let q = |i: usize| &tds.points[w[i] as usize];
            orient3d_filtered(q(0), q(1), q(2), q(3)) == Sign::Positive
        })
    };
    // the worst quality of the star with `v` where it is now and (the first of) the tets that
    // have it, or `None` as soon as it is at most `floor` (a position kept only when it beats
    // `floor` needs no more)
    let worst_above = |tds: &Tetrahedralization, star: &[u32], first: u32, floor: f64| -> Option<(f64, u32)> {
        if first != NONE && tds.quality_ids(&tds.tet_v[first as usize]) <= floor {
            return None;
        }
        let mut w = (f64::INFINITY, NONE);
        for &t in star {
            let q = tds.quality_ids(&tds.tet_v[t as usize]);
            if q <= floor {
                return None;
            }
            if q < w.0 {
                w = (q, t);
            }
        }
        Some(w)
    };
    let Some((q0, t0)) = worst_above(tds, star, NONE, f64::NEG_INFINITY) else { return false };
    if q0 > 0.6 {
        return false;
    }
    let old = tds.points[v as usize];
    let mut c = [0.0; 3];
    let mut n = 0.0;
    let mut lmin = f64::INFINITY;
    for &t in star.iter() {
        for &x in &tds.tet_v[t as usize] {
            if x != v {
                let px = tds.points[x as usize];
                for k in 0..3 {
                    c[k] += px[k];
                }
                n += 1.0;
                lmin = lmin.min(norm(&sub(&px, &old)));
            }
        }
    }
    let c = [c[0] / n, c[1] / n, c[2] / n];
    // (worst quality, position, the star's worst tet there)
    let mut best = (q0, old, t0);
    for s in [1.0, 0.5, 0.25] {
        let p = [old[0] + s * (c[0] - old[0]), old[1] + s * (c[1] - old[1]), old[2] + s * (c[2] - old[2])];
        tds.points[v as usize] = p;
        // kept when valid and better: the quality first (it stops early), validity only then
        if let Some((q, tw)) = worst_above(tds, star, NONE, best.0) {
            if valid(tds, star) {
                best = (q, p, tw);
            }
        }
    }
    // gradient steps on the worst tet's quality
    let mut cur = best.1;
    // the star's worst tet at `cur` (first in star order among equal qualities)
    let mut tw = best.2;
    let mut step = 0.2 * lmin;
    for _ in 0..20 {
        if tw == NONE {
            break;
        }
        let h = 1e-3 * lmin;
        let mut g = [0.0; 3];
        for (k, gk) in g.iter_mut().enumerate() {
            let mut p = cur;
            p[k] += h;
            tds.points[v as usize] = p;
            let qp = tds.quality_ids(&tds.tet_v[tw as usize]);
            p[k] -= 2.0 * h;
            tds.points[v as usize] = p;
            let qm = tds.quality_ids(&tds.tet_v[tw as usize]);
            *gk = (qp - qm) / (2.0 * h);
        }
        let gn = norm(&g);
        if gn == 0.0 {
            break;
        }
        let p = [cur[0] + step * g[0] / gn, cur[1] + step * g[1] / gn, cur[2] + step * g[2] / gn];
        tds.points[v as usize] = p;
        match worst_above(tds, star, tw, best.0) {
            Some((q, t)) if valid(tds, star) => {
                best = (q, p, t);
                cur = p;
                tw = t;
            }
            _ => step *= 0.5,
        }
    }
    tds.points[v as usize] = best.1;
    best.1 != old
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dihedral_cosines_match_strata_mesh() {
        let tets = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            [[0.1, -0.3, 0.2], [2.0, 0.1, -0.4], [0.3, 1.7, 0.5], [0.2, 0.4, 0.01]],
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, 1e-3]],
        ];
        for p in &tets {
            // per edge (i, j): the angle between the half-planes from the edge to k and to l
            let c = dihedral_cosines(p);
            for (n, [i, j]) in EDGES.iter().enumerate() {
                let (k, l) = other_two(*i, *j);
                let e = sub(&p[*j], &p[*i]);
                let n1 = cross(&e, &sub(&p[k], &p[*i]));
                let n2 = cross(&e, &sub(&p[l], &p[*i]));
                let want = dot(&n1, &n2) / (norm(&n1) * norm(&n2));
                assert!((c[n] - want).abs() < 1e-9, "edge {n}: {} vs {want}", c[n]);
            }
            let mut a = dihedral_angles(p);
            let mut b = strata_mesh::quality::tet_dihedral_angles(p);
            a.sort_by(f64::total_cmp);
            b.sort_by(f64::total_cmp);
            for k in 0..6 {
                assert!((a[k] - b[k]).abs() < 1e-9, "{a:?} vs {b:?}");
            }
        }
    }
}
