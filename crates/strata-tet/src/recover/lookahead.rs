//! Flip sequences for the stalls of the recovery's greedy flip search: when no single flip
//! reduces the tets meeting a missing triangle or edge, a short depth-first search over the
//! flips that reduce nothing finds a sequence whose last flip makes the sum reduce (the
//! depth-first n-to-m flip search of Si, ACM TOMS 41(2), 2015, and the shell transformation of
//! Chen et al., Appl. Math. Model. 51, 2017; ideas only, over the recovery's own moves: 2-3
//! flips and edge removals chosen by the dynamic program of [`crate::flips`]). The needle
//! strips folded back and forth between other parts of the surface a layer height away are
//! recovered this way without the cavities that cannot be filled around them. Every flip of a
//! failed branch is undone, so a failed search leaves the same tets (rows) as before it.

use super::Recovery;
use crate::tds::*;
use crate::TetError;

/// A flip of [`Recovery::best_flip`]: the change in the number of tets meeting the disk, the
/// worst quality of the new tets, the tets replaced and the new rows.
pub(super) struct FlipMove {
    pub delta: i64,
    pub quality: f64,
    pub old: Vec<u32>,
    pub old_rows: Vec<[u32; 4]>,
    pub rows: Vec<[u32; 4]>,
}

/// Flips that reduce nothing [`Recovery::flip_sequence`] tries at each level.
const MAX_LOOKAHEAD_FLIPS: usize = 64;

/// Flips one sequence of [`Recovery::flip_sequence`] may chain before the one that reduces.
const MAX_LOOKAHEAD_DEPTH: usize = 4;

/// Flips one search of [`Recovery::flip_sequence`] may try, over all its levels.
const MAX_LOOKAHEAD_NODES: usize = 2000;

impl Recovery<'_> {
    /// A sequence of flips whose sum reduces the tets meeting `tris` and `segs` when no single
    /// flip does: a depth-first search, at most [`MAX_LOOKAHEAD_DEPTH`] flips deep, over the
    /// flips that reduce nothing (`others`, fewest added tets first, then best quality, at
    /// most [`MAX_LOOKAHEAD_FLIPS`] per level), ending at the first sequence whose last flip
    /// makes the sum negative. Every flip of a failed branch is undone (the replaced rows made
    /// again). The depth-first search of n-to-m flips of Si (ACM TOMS 41(2), 2015) and the
    /// shell transformation of Chen et al. (Appl. Math. Model. 51, 2017), over our moves.
    /// On success `cav` is the new set of touched tets; on failure the mesh and `cav` hold
    /// the same rows as before.
    pub(super) fn flip_sequence(
        &mut self,
        cav: &mut Vec<u32>,
        others: Vec<FlipMove>,
        tris: &[[u32; 3]],
        segs: &[(u32, u32)],
    ) -> Result<bool, TetError> {
        let mut nodes = 0usize;
        let done = self.flip_search(cav.clone(), others, 0, MAX_LOOKAHEAD_DEPTH, &mut nodes, tris, segs)?;
        *cav = self.touched_tets(tris, segs);
        Ok(done)
    }

    /// One level of [`Self::flip_sequence`]: `acc` is the change the flips above made.
    #[allow(clippy::too_many_arguments)]
    fn flip_search(
        &mut self,
        cav: Vec<u32>,
        mut others: Vec<FlipMove>,
        acc: i64,
        depth: usize,
        nodes: &mut usize,
        tris: &[[u32; 3]],
        segs: &[(u32, u32)],
    ) -> Result<bool, TetError> {
        // stable: equal keys keep the order they were found in
        others.sort_by(|a, b| a.delta.cmp(&b.delta).then(b.quality.total_cmp(&a.quality)));
        for first in others.into_iter().take(MAX_LOOKAHEAD_FLIPS) {
            *nodes += 1;
            if *nodes > MAX_LOOKAHEAD_NODES {
                return Ok(false);
            }
            // the flip is stale when an undone flip before it renumbered one of its tets
            let tds = &*self.tds;
            if first.old.iter().zip(&first.old_rows).any(|(&t, r)| !tds.is_live(t) || tds.tet_v[t as usize] != *r) {
                continue;
            }
            let Some(ids) = self.tds.replace(&first.old, &first.rows, &self.cons.face_map)? else { continue };
            let mut next = cav.clone();
            self.update_touched(&mut next, &first.old, ids, tris, segs);
            let acc1 = acc + first.delta;
            let mut deeper = (depth > 1).then(Vec::new);
            if let Some(second) = self.best_flip(&next, tris, segs, deeper.as_mut()) {
                if acc1 + second.delta < 0 {
                    if self.tds.replace(&second.old, &second.rows, &self.cons.face_map)?.is_some() {
                        return Ok(true);
                    }
                } else if let Some(d) = deeper.as_mut() {
                    d.push(second);
                }
            }
            if let Some(d) = deeper {
                if self.flip_search(next, d, acc1, depth - 1, nodes, tris, segs)? {
                    return Ok(true);
                }
            }
            // undo: the rows the flip made, wherever the failed branch left them, replaced by
            // the rows it replaced
            let Some(made) = self.tets_with_rows(&first.rows) else {
                return Err(TetError::Internal("a flip of the recovery could not be undone"));
            };
            if self.tds.replace(&made, &first.old_rows, &self.cons.face_map)?.is_none() {
                return Err(TetError::Internal("a flip of the recovery could not be undone"));
            }
        }
        Ok(false)
    }

    /// The live tets with the vertex sets of `rows` (found in the vertex stars), in order.
    fn tets_with_rows(&mut self, rows: &[[u32; 4]]) -> Option<Vec<u32>> {
        let mut out = Vec::with_capacity(rows.len());
        let mut star = Vec::new();
        for r in rows {
            let mut key = *r;
            key.sort_unstable();
            let v = *r.iter().find(|&&x| x != GHOST)?;
            self.tds.vertex_star(v, &mut star);
            let t = star.iter().copied().find(|&t| {
                let mut k = self.tds.tet_v[t as usize];
                k.sort_unstable();
                k == key
            })?;
            out.push(t);
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{recover_boundary, Constraints};
    use super::*;
    use crate::flips::face_key;
    use strata_predicates::{orient3d, Sign};

    /// Schönhardt's twisted prism (bottom triangle at z = 0, top at z = 1 turned by 30°, each
    /// side quad split by its reflex diagonal) inside the corners of a box: its 8 triangles and
    /// the 14 points.
    fn schonhardt() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let ring = |z: f64, turn: f64| -> Vec<[f64; 3]> {
            (0..3)
                .map(|i| {
                    let t = turn + 2.0 * std::f64::consts::PI * i as f64 / 3.0;
                    [t.cos(), t.sin(), z]
                })
                .collect()
        };
        let mut pts = ring(0.0, 0.0);
        pts.extend(ring(1.0, std::f64::consts::PI / 6.0));
        for k in 0..8 {
            pts.push([0, 1, 2].map(|i| if k & (1 << i) != 0 { 3.0 } else { -3.0 }));
        }
        // the sides of the prism's other vertices
        let side = |p: &[[f64; 3]], f: [u32; 3]| -> Vec<Sign> {
            (0..6u32)
                .filter(|v| !f.contains(v))
                .map(|v| orient3d(&p[f[0] as usize], &p[f[1] as usize], &p[f[2] as usize], &p[v as usize]))
                .collect()
        };
        let mut tris = vec![[0, 2, 1], [3, 4, 5]];
        for i in 0..3u32 {
            let (a0, a1, b0, b1) = (i, (i + 1) % 3, 3 + i, 3 + (i + 1) % 3);
            // the diagonal whose triangles do not have the other vertices on one side (reflex)
            let hull = |f: [u32; 3]| {
                let s = side(&pts, f);
                s.iter().all(|&x| x != Sign::Negative) || s.iter().all(|&x| x != Sign::Positive)
            };
            let (t, u) = ([a0, a1, b1], [a0, b1, b0]);
            if hull(t) && hull(u) {
                tris.extend([[a0, a1, b0], [a1, b1, b0]]);
            } else {
                tris.extend([t, u]);
            }
        }
        (pts, tris)
    }

    fn sorted_rows(tds: &Tetrahedralization) -> Vec<[u32; 4]> {
        let mut rows: Vec<[u32; 4]> = (0..tds.tet_v.len() as u32)
            .filter(|&t| tds.is_live(t))
            .map(|t| {
                let mut r = tds.tet_v[t as usize];
                r.sort_unstable();
                r
            })
            .collect();
        rows.sort_unstable();
        rows
    }

    /// On the Schönhardt prism no sequence of flips makes the side triangles faces (the prism
    /// has no tetrahedralization without a new point): a failed search leaves the same tets;
    /// the recovery with the lookahead then recovers every triangle with interior points only,
    /// every tet positive by exact `orient3d` and every triangle a face of exactly two tets.
    #[test]
    fn failed_flip_sequences_are_undone_and_the_prism_is_recovered() {
        let (pts, tris) = schonhardt();
        let cons = Constraints::new(tris.clone());
        let mut tds = crate::delaunay::delaunay(&pts).expect("delaunay");
        tds.rebuild_vertex_tet();
        {
            let mut rec = Recovery::new(&mut tds, &cons, 16);
            rec.lookahead = true;
            rec.tds.mark_constraints(rec.cons);
            let missing: Vec<[u32; 3]> =
                tris.iter().copied().filter(|&t| rec.tds.find_face(t, &mut Vec::new()).is_none()).collect();
            assert!(!missing.is_empty(), "the Delaunay tetrahedralization has the whole prism");
            let mut segs: Vec<(u32, u32)> = Vec::new();
            for t in &tris {
                for e in 0..3 {
                    let (a, b) = crate::flips::edge_key(t[e], t[(e + 1) % 3]);
                    if !segs.contains(&(a, b)) && rec.tds.find_edge(a, b, &mut Vec::new()).is_none() {
                        segs.push((a, b));
                    }
                }
            }
            rec.recover_by_flips(&missing, &segs).expect("flips");
            // at the stall: every sequence fails and is undone
            let mut cav = rec.touched_tets(&missing, &segs);
            let mut others = Vec::new();
            if !cav.is_empty() && rec.best_flip(&cav, &missing, &segs, Some(&mut others)).is_none() {
                let before = sorted_rows(rec.tds);
                if !rec.flip_sequence(&mut cav, others, &missing, &segs).expect("sequence") {
                    assert_eq!(sorted_rows(rec.tds), before);
                }
            }
            rec.tds.check(false).expect("valid after the searches");
        }
        let mut tds = crate::delaunay::delaunay(&pts).expect("delaunay");
        tds.rebuild_vertex_tet();
        let stats = recover_boundary(&mut tds, &cons, 16, true).expect("recovered");
        assert!(stats.num_steiner_interior >= 1, "{stats:?}");
        tds.check(false).expect("valid");
        let mut count = std::collections::HashMap::new();
        for t in tds.finite_tets() {
            let v = tds.tet_v[t as usize];
            let p = v.map(|x| tds.points[x as usize]);
            assert_eq!(orient3d(&p[0], &p[1], &p[2], &p[3]), Sign::Positive, "{v:?}");
            for f in FACE_VERTS {
                *count.entry(face_key(f.map(|i| v[i]))).or_insert(0) += 1;
            }
        }
        for t in &tris {
            assert_eq!(count.get(&face_key(*t)), Some(&2), "triangle {t:?}");
        }
        // the new points lie strictly inside the prism (none on its boundary)
        for q in &tds.points[pts.len()..] {
            for t in &tris {
                let [a, b, c] = t.map(|x| tds.points[x as usize]);
                assert_eq!(orient3d(&a, &c, &b, q), Sign::Positive, "{q:?} against {t:?}");
            }
        }
    }
}
