//! Local re-tetrahedralizations: a generic "replace these tets by those" with adjacency rebuilt
//! by face matching, the 2-3 flip, and edge removal (n-to-2n-4 flips, which include 3-2 and
//! 4-4) by Shewchuk's dynamic program over triangulations of the edge's ring polygon
//! (J. R. Shewchuk, "Two discrete optimization algorithms for the topological improvement of
//! tetrahedral meshes", 2002; B. Joe, "Construction of three-dimensional improved-quality
//! triangulations using local transformations", SISC 16(6), 1995).
//!
//! Topology (matching, linking) never reads coordinates; validity of a candidate is decided by
//! exact `orient3d` before anything is changed.

use crate::tds::*;
use crate::TetError;
use rustc_hash::FxHashMap;
use strata_predicates::orient3d_filtered;
use strata_predicates::Sign;

/// Sorted-face key.
#[inline]
pub(crate) fn face_key(mut f: [u32; 3]) -> [u32; 3] {
    f.sort_unstable();
    f
}

/// Sorted-edge key.
#[inline]
pub(crate) fn edge_key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Quality of a tet for flip decisions: a scale-free shape measure in `(0, 1]` for positive
/// tets (normalized volume over cubed RMS edge length), negative if inverted.
pub fn tet_quality(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    let v = tet_volume(a, b, c, d);
    let l2 = |p: &[f64; 3], q: &[f64; 3]| {
        let e = sub(p, q);
        dot(&e, &e)
    };
    let s = l2(a, b) + l2(a, c) + l2(a, d) + l2(b, c) + l2(b, d) + l2(c, d);
    let rms = (s / 6.0).sqrt();
    if rms == 0.0 {
        return -1.0;
    }
    // regular tet: V = l^3 / (6 sqrt 2)
    v * 6.0 * std::f64::consts::SQRT_2 / (rms * rms * rms)
}

impl Tetrahedralization {
    /// Exact orientation of a tet given by vertex ids (no ghosts).
    #[inline]
    pub(crate) fn orient_ids(&self, v: &[u32; 4]) -> Sign {
        let p = |i: usize| &self.points[v[i] as usize];
        orient3d_filtered(p(0), p(1), p(2), p(3))
    }

    /// Quality of a tet given by ids.
    #[inline]
    pub(crate) fn quality_ids(&self, v: &[u32; 4]) -> f64 {
        let p = |i: usize| &self.points[v[i] as usize];
        tet_quality(p(0), p(1), p(2), p(3))
    }

    /// Replaces the live tets `old` by tets with the vertex rows `new` (each positively
    /// oriented, finite or ghost). The boundary faces of both sets must match as vertex sets;
    /// outer adjacency and constraint flags on the outer faces are kept. New internal faces
    /// listed in `cons` (sorted keys) are flagged constrained. Returns the new tet ids, or
    /// `Ok(None)` (nothing changed) when the boundaries do not match.
    pub fn replace(
        &mut self,
        old: &[u32],
        new: &[[u32; 4]],
        cons: &FxHashMap<[u32; 3], u32>,
    ) -> Result<Option<Vec<u32>>, TetError> {
        let m = self.new_mark();
        for &t in old {
            self.mark[t as usize] = m;
        }
        // outer faces of old
        let mut outer: FxHashMap<[u32; 3], (u32, bool)> = FxHashMap::default();
        for &t in old {
            for f in 0..4 {
                let q = self.tet_adj[t as usize][f];
                if self.mark[ptet(q) as usize] == m {
                    continue;
                }
                outer.insert(face_key(self.face_vertices(t, f)), (q, self.is_constrained(t, f)));
            }
        }
        // boundary of new
        let mut inner: FxHashMap<[u32; 3], usize> = FxHashMap::default();
        let mut bnd: FxHashMap<[u32; 3], usize> = FxHashMap::default();
        for (k, v) in new.iter().enumerate() {
            for f in 0..4 {
                let fv = FACE_VERTS[f];
                let key = face_key([v[fv[0]], v[fv[1]], v[fv[2]]]);
                if bnd.remove(&key).is_some() {
                    inner.insert(key, k);
                } else {
                    bnd.insert(key, k * 4 + f);
                }
            }
        }
        if bnd.len() != outer.len() || !bnd.keys().all(|k| outer.contains_key(k)) {
            return Ok(None);
        }
        for &t in old {
            self.release(t);
        }
        let mut ids = Vec::with_capacity(new.len());
        for v in new {
            ids.push(self.alloc(*v)?);
        }
        let mut pending: FxHashMap<[u32; 3], u32> = FxHashMap::default();
        for (k, &t) in ids.iter().enumerate() {
            for f in 0..4 {
                let key = face_key(self.face_vertices(t, f));
                if let Some(&(q, c)) = outer.get(&key) {
                    self.link(t, f, ptet(q), pface(q));
                    if c {
                        self.tet_flags[t as usize] |= 1 << f;
                    }
                } else if let Some(p) = pending.remove(&key) {
                    self.link(t, f, ptet(p), pface(p));
                    if cons.contains_key(&key) {
                        self.set_constrained(t, f, true);
                    }
                } else {
                    pending.insert(key, pack(t, f));
                }
            }
            for &x in &new[k] {
                if x != GHOST {
                    self.vertex_tet[x as usize] = t;
                }
            }
        }
        if !pending.is_empty() {
            return Err(TetError::Internal("replace: unmatched internal faces"));
        }
        Ok(Some(ids))
    }

    /// [`Tetrahedralization::edge_ring`] that gives up (false) once the ring has more than `max`
    /// tets, for callers that have no use for longer rings.
    pub(crate) fn edge_ring_at_most(&self, a: u32, b: u32, t0: u32, max: usize, out: &mut Vec<(u32, u32)>) -> bool {
        out.clear();
        let mut t = t0;
        while out.len() < max {
            let v = self.tet_v[t as usize];
            let (mut ia, mut ib) = (4, 4);
            for (k, &x) in v.iter().enumerate() {
                if x == a {
                    ia = k;
                } else if x == b {
                    ib = k;
                }
            }
            if ia == 4 || ib == 4 {
                return false;
            }
            let (c, d) = other_two(ia, ib);
            // orient(a, b, c, d) positive iff the permutation (ia, ib, c, d) is even
            let c = if perm_even([ia, ib, c, d]) { c } else { d };
            out.push((t, v[c]));
            t = self.neighbor(t, c);
            if t == t0 {
                return true;
            }
        }
        false
    }

    /// The 2-3 flip of face `f` of tet `t`: the rows of the three tets around the edge joining
    /// the two apexes, if all are positive and the face is unconstrained and finite.
    pub(crate) fn flip23_rows(&self, t: u32, f: usize) -> Option<([u32; 2], [[u32; 4]; 3])> {
        if self.is_constrained(t, f) {
            return None;
        }
        let q = self.tet_adj[t as usize][f];
        let (u, g) = (ptet(q), pface(q));
        let a = self.tet_v[t as usize][f];
        let b = self.tet_v[u as usize][g];
        let [x, y, z] = self.face_vertices(t, f);
        if a == GHOST || b == GHOST || x == GHOST || y == GHOST || z == GHOST {
            return None;
        }
        let rows = [[x, y, b, a], [y, z, b, a], [z, x, b, a]];
        if rows.iter().all(|r| self.orient_ids(r) == Sign::Positive) {
            Some(([t, u], rows))
        } else {
            None
        }
    }

    /// Edge removal of the edge `ab` (contained in tet `t0`): the ring tets and the best
    /// replacement rows, chosen by `score` on each candidate triangle of the ring polygon (the
    /// DP maximizes the lexicographic pair `(−Σ cost, min quality)` over triangulations whose
    /// tets are all positive). `cost(i, j, k)` is charged per ring triangle, with ring vertex
    /// ids. Returns `None` if the edge touches the ghost, the ring is longer than `max_ring`, or
    /// no valid triangulation exists.
    pub(crate) fn edge_removal_rows(
        &self,
        a: u32,
        b: u32,
        t0: u32,
        max_ring: usize,
        cost: &mut dyn FnMut(u32, u32, u32) -> u32,
    ) -> Option<(Vec<u32>, Vec<[u32; 4]>, u32, f64)> {
        let mut ring = Vec::new();
        if !self.edge_ring(a, b, t0, &mut ring) {
            return None;
        }
        self.edge_removal_rows_in_ring(a, b, &ring, max_ring, cost, f64::NEG_INFINITY)
    }

    /// [`Self::edge_removal_rows`] on the ring `ring` of the edge `ab` as
    /// [`Tetrahedralization::edge_ring`] gives it, considering only the ring triangles whose two
    /// tets have a quality above `floor`. For a caller that keeps a result only when its quality
    /// exceeds `floor` and charges no cost, this is the same result (the triangulations left out
    /// all have quality at most `floor`; the dynamic program keeps the first best split), found
    /// without the orientation tests of the triangles below the floor.
    pub(crate) fn edge_removal_rows_in_ring(
        &self,
        a: u32,
        b: u32,
        ring: &[(u32, u32)],
        max_ring: usize,
        cost: &mut dyn FnMut(u32, u32, u32) -> u32,
        floor: f64,
    ) -> Option<(Vec<u32>, Vec<[u32; 4]>, u32, f64)> {
        let n = ring.len();
        if n < 3 || n > max_ring || a == GHOST || b == GHOST {
            return None;
        }
        if ring.iter().any(|&(t, r)| r == GHOST || self.is_ghost(t)) {
            return None;
        }
        for &(t, _) in ring {
            // removing the edge removes the faces around it: they must be unconstrained
            let v = self.tet_v[t as usize];
            for f in 0..4 {
                if v[f] != a && v[f] != b && self.is_constrained(t, f) {
                    return None;
                }
            }
        }
        let r: Vec<u32> = ring.iter().map(|&(_, r)| r).collect();
        // tet i of the ring is (a, b, r_i, r_{i+1}) positive. For a triangle (ri, rj, rk) with
        // i<j<k of the polygon, the new tets are (ri, rj, rk, a)?? orientation: the polygon
        // winds positively around ab seen from a..b; tet (a, b, r_i, r_j) positive means
        // (r_i, r_j, r_k) seen with normal toward ... decide by exact test per triangle.
        const NEG: f64 = f64::NEG_INFINITY;
        // best[i * n + j] = (cost, quality, k) for the sub-polygon r_i..r_j (j > i + 1)
        let mut best = vec![(u32::MAX, NEG, usize::MAX); n * n];
        let tri_rows =
            |i: usize, j: usize, k: usize| -> [[u32; 4]; 2] { [[r[i], r[j], r[k], b], [r[i], r[k], r[j], a]] };
        for len in 2..n {
            for i in 0..n - len {
                let j = i + len;
                for k in i + 1..j {
                    let (c1, q1) = if k == i + 1 { (0, f64::INFINITY) } else { (best[i * n + k].0, best[i * n + k].1) };
                    let (c2, q2) = if j == k + 1 { (0, f64::INFINITY) } else { (best[k * n + j].0, best[k * n + j].1) };
                    if c1 == u32::MAX || c2 == u32::MAX {
                        continue;
                    }
                    let rows = tri_rows(i, k, j);
                    let qa = self.quality_ids(&rows[0]);
                    if qa <= floor || self.orient_ids(&rows[0]) != Sign::Positive {
                        continue;
                    }
                    let qb = self.quality_ids(&rows[1]);
                    if qb <= floor || self.orient_ids(&rows[1]) != Sign::Positive {
                        continue;
                    }
                    let q = qa.min(qb);
                    let c = c1.saturating_add(c2).saturating_add(cost(r[i], r[k], r[j]));
                    let qq = q.min(q1).min(q2);
                    let cur = best[i * n + j];
                    if c < cur.0 || (c == cur.0 && qq > cur.1) {
                        best[i * n + j] = (c, qq, k);
                    }
                }
            }
        }
        let (c, q, _) = best[n - 1];
        if c == u32::MAX {
            return None;
        }
        let mut rows = Vec::with_capacity(2 * (n - 2));
        let mut stack = vec![(0usize, n - 1)];
        while let Some((i, j)) = stack.pop() {
            if j < i + 2 {
                continue;
            }
            let k = best[i * n + j].2;
            rows.extend_from_slice(&tri_rows(i, k, j));
            stack.push((i, k));
            stack.push((k, j));
        }
        Some((ring.iter().map(|&(t, _)| t).collect(), rows, c, q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hilbert::SplitMix;

    /// Random valid 2-3 flips and edge removals keep the structure valid and the volume fixed.
    #[test]
    fn random_flips_keep_the_mesh_valid() {
        let mut rng = SplitMix(11);
        let cons = FxHashMap::default();
        for case in 0..40 {
            let pts: Vec<[f64; 3]> = (0..40).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
            let mut t = crate::delaunay(&pts).unwrap();
            let vol0: f64 = t.finite_tets().map(|x| t.volume(x)).sum();
            let mut applied = 0;
            for _ in 0..200 {
                let n = t.tet_v.len() as u32;
                let x = rng.below(n as usize) as u32;
                if !t.is_live(x) || t.is_ghost(x) {
                    continue;
                }
                if rng.below(2) == 0 {
                    let f = rng.below(4);
                    if t.is_ghost(t.neighbor(x, f)) {
                        continue;
                    }
                    if let Some((old, rows)) = t.flip23_rows(x, f) {
                        assert!(t.replace(&old, &rows, &cons).unwrap().is_some());
                        applied += 1;
                    }
                } else {
                    let [i, j] = EDGES[rng.below(6)];
                    let v = t.tet_v[x as usize];
                    if let Some((old, rows, _, _)) = t.edge_removal_rows(v[i], v[j], x, 8, &mut |_, _, _| 0) {
                        assert!(t.replace(&old, &rows, &cons).unwrap().is_some());
                        applied += 1;
                    }
                }
                t.check(false).unwrap_or_else(|e| panic!("case {case}: {e}"));
            }
            let vol1: f64 = t.finite_tets().map(|x| t.volume(x)).sum();
            assert!((vol0 - vol1).abs() < 1e-12, "case {case}");
            assert!(applied > 0);
        }
    }
}
