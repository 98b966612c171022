//! Incremental Delaunay tetrahedralization: walking point location and Bowyer–Watson cavity
//! insertion.
//!
//! A. Bowyer, "Computing Dirichlet tessellations", Comput. J. 24(2), 1981,
//! doi:10.1093/comjnl/24.2.162; D. F. Watson, "Computing the n-dimensional Delaunay
//! tessellation with application to Voronoi polytopes", Comput. J. 24(2), 1981,
//! doi:10.1093/comjnl/24.2.167. Every decision is an exact predicate of `strata-predicates`:
//! the in-sphere test is symbolically perturbed (Devillers & Teillaud 2011), so no cospherical
//! tie reaches the combinatorics. Hull tets use a ghost vertex; a ghost tet conflicts with `p`
//! when `p` lies strictly beyond its finite face, or on the face's plane and inside the
//! circumsphere of the finite tet behind it (the circle of the face), as in geogram's
//! `Delaunay3d`.
//!
//! The walk is the visibility walk (O. Devillers, S. Pion, M. Teillaud, "Walking in a
//! triangulation", IJFCS 13(2), 2002) with a rotating start face to avoid cycles.
//!
//! In *constrained* mode (after boundary recovery) the cavity never crosses a constrained face
//! nor enters an exterior tet, and it is shrunk until it is star-shaped from `p` (so that every
//! new tet is positive, even though the mesh is no longer Delaunay).

use crate::filters::insphere_filter;
use crate::hilbert::{brio_order, SplitMix};
use crate::tds::*;
use crate::TetError;
use rustc_hash::FxHashMap;
use strata_predicates::insphere_sos;
use strata_predicates::{orient3d, Sign};

/// Result of a point location.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// `p` lies in the closed finite tet, or beyond the finite face of this ghost tet.
    Tet(u32),
    /// `p` coincides with this existing vertex.
    Vertex(u32),
}

/// Scratch state reused between insertions.
#[derive(Debug)]
pub struct Inserter {
    pub(crate) cavity: Vec<u32>,
    pub(crate) stack: Vec<u32>,
    /// Scratch of the cavity repair.
    reach: Vec<u32>,
    pub(crate) bnd: Vec<([u32; 4], u32, bool)>,
    new_tets: Vec<u32>,
    pub(crate) edge_map: EdgeTable,
    pub(crate) rng: SplitMix,
    /// The `(in cavity, rejected)` marks of the last [`Tetrahedralization::find_cavity`].
    pub(crate) marks: (u32, u32),
    /// Last created tet (walk start).
    pub hint: u32,
    /// Keep `vertex_tet` current on every insertion (true). The bulk construction turns it off
    /// and rebuilds `vertex_tet` once at the end.
    pub track_vertices: bool,
    /// Statistics: total walk steps.
    pub num_walk_steps: u64,
    /// Statistics: total cavity tets.
    pub num_cavity_tets: u64,
    /// Statistics: total conflict tests of the cavity searches.
    pub num_conflict_tests: u64,
}

/// A small open-addressing map `edge key -> packed face`, cleared in O(1) by a generation
/// counter (replaces a general hash map in the cavity linking, a measured hot spot).
#[derive(Debug, Default)]
pub(crate) struct EdgeTable {
    /// (key, value, generation); value `NONE` is a tombstone.
    slots: Vec<(u64, u32, u32)>,
    gen: u32,
    len: usize,
    /// Probe mask (`need - 1` of the last [`Self::clear`]).
    mask: usize,
}

impl EdgeTable {
    pub(crate) fn clear(&mut self, expected: usize) {
        let need = (expected * 4).next_power_of_two().max(64);
        if self.slots.len() < need || self.gen == u32::MAX {
            self.slots = vec![(0, 0, 0); need.max(self.slots.len())];
            self.gen = 0;
        }
        // probe only the first `need` slots: after one huge cavity the table stays large, and
        // hashing small cavities over all of it made every probe a cache miss
        self.mask = need - 1;
        self.gen += 1;
        self.len = 0;
    }
    /// Removes and returns the value under `key`, or inserts `val`.
    #[inline]
    pub(crate) fn take_or_insert(&mut self, key: u64, val: u32) -> Option<u32> {
        let mask = self.mask;
        let mut i = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & mask;
        loop {
            let s = &mut self.slots[i];
            if s.2 != self.gen {
                *s = (key, val, self.gen);
                self.len += 1;
                return None;
            }
            if s.0 == key && s.1 != NONE {
                let v = s.1;
                s.1 = NONE; // tombstone
                self.len -= 1;
                return Some(v);
            }
            i = (i + 1) & mask;
        }
    }
    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Inserter {
    /// The tets created by the last successful insertion.
    pub fn new_tets(&self) -> &[u32] {
        &self.new_tets
    }
}

impl Default for Inserter {
    fn default() -> Self {
        Inserter {
            cavity: Vec::new(),
            stack: Vec::new(),
            reach: Vec::new(),
            bnd: Vec::new(),
            new_tets: Vec::new(),
            edge_map: EdgeTable::default(),
            rng: SplitMix::default(),
            marks: (0, 0),
            hint: 0,
            track_vertices: true,
            num_walk_steps: 0,
            num_cavity_tets: 0,
            num_conflict_tests: 0,
        }
    }
}

impl Default for SplitMix {
    fn default() -> Self {
        SplitMix(0x5eed)
    }
}

impl Tetrahedralization {
    /// Builds the first tet from four affinely independent points and the four ghost tets.
    pub(crate) fn init_first(&mut self, v: [u32; 4]) -> Result<u32, TetError> {
        let p = |i: usize| self.points[v[i] as usize];
        let mut v = v;
        if orient3d(&p(0), &p(1), &p(2), &p(3)) == Sign::Negative {
            v.swap(0, 1);
        }
        let t0 = self.alloc(v)?;
        // Ghost tet across face f: the finite face with reversed orientation + GHOST.
        for f in 0..4 {
            let fv = self.face_vertices(t0, f);
            // face_vertices is oriented into t0; the ghost tet needs it oriented outward with
            // GHOST in the slot of the opposite vertex: [a, c, b, GHOST] places the face
            // normal away from t0 (toward the ghost side) as face 3.
            let g = self.alloc([fv[0], fv[2], fv[1], GHOST])?;
            self.link(t0, f, g, 3);
        }
        // Link ghost tets to each other around the hull edges.
        let ghosts: Vec<u32> = (0..4).map(|f| self.neighbor(t0, f)).collect();
        self.link_by_faces(&ghosts);
        for &x in &v {
            self.vertex_tet[x as usize] = t0;
        }
        Ok(t0)
    }

    /// Recomputes `vertex_tet` from the live tets.
    pub fn rebuild_vertex_tet(&mut self) {
        self.vertex_tet.iter_mut().for_each(|x| *x = NONE);
        for t in 0..self.tet_v.len() {
            if self.tet_flags[t] & FLAG_DELETED != 0 {
                continue;
            }
            for &x in &self.tet_v[t] {
                if x != GHOST {
                    self.vertex_tet[x as usize] = t as u32;
                }
            }
        }
    }

    /// Links the still-unlinked faces of `tets` that share the same vertex set.
    pub(crate) fn link_by_faces(&mut self, tets: &[u32]) {
        let mut map: FxHashMap<[u32; 3], u32> = FxHashMap::default();
        for &t in tets {
            for f in 0..4 {
                if self.tet_adj[t as usize][f] != NONE {
                    continue;
                }
                let mut k = self.face_vertices(t, f);
                k.sort_unstable();
                if let Some(q) = map.remove(&k) {
                    self.link(t, f, ptet(q), pface(q));
                } else {
                    map.insert(k, pack(t, f));
                }
            }
        }
    }

    /// Orientation of tet `t` with vertex slot `i` replaced by point `p` (ghost-free result
    /// expected: slot `i` of a ghost tet must be the ghost).
    #[inline]
    pub(crate) fn orient_replace(&self, t: u32, i: usize, p: &[f64; 3]) -> Sign {
        let v = self.tet_v[t as usize];
        let mut q = [[0.0f64; 3]; 4];
        for k in 0..4 {
            q[k] = if k == i { *p } else { self.points[v[k] as usize] };
        }
        crate::recover::o3d(&q[0], &q[1], &q[2], &q[3])
    }

    /// Visibility walk from `start` toward `p`.
    pub fn locate(&self, p: &[f64; 3], start: u32, rng: &mut SplitMix) -> Result<Location, TetError> {
        self.locate_counted(p, start, rng).map(|x| x.0)
    }

    /// [`Self::locate`], also returning the number of steps.
    pub fn locate_counted(&self, p: &[f64; 3], start: u32, rng: &mut SplitMix) -> Result<(Location, usize), TetError> {
        let mut t = start;
        if !self.is_live(t) {
            t = (0..self.tet_v.len() as u32).find(|&x| self.is_live(x)).ok_or(TetError::Internal("empty mesh"))?;
        }
        if let Some(g) = self.local_index(t, GHOST) {
            t = self.neighbor(t, g);
        }
        let mut prev = NONE;
        let budget = 64 + 4 * self.tet_v.len();
        for step in 0..budget {
            let off = (rng.next_u64() & 3) as usize;
            let mut moved = false;
            let mut zeros = 0;
            let mut positive_face = 4;
            for k in 0..4 {
                let f = (k + off) & 3;
                let u = self.neighbor(t, f);
                let s = self.orient_replace(t, f, p);
                match s {
                    Sign::Negative => {
                        if u == prev {
                            // p is behind the face we came through: cannot happen in exact
                            // arithmetic unless degenerate; keep looking at other faces.
                            continue;
                        }
                        if self.is_ghost(u) {
                            return Ok((Location::Tet(u), step));
                        }
                        prev = t;
                        t = u;
                        moved = true;
                        break;
                    }
                    Sign::Zero => zeros += 1,
                    Sign::Positive => positive_face = f,
                }
            }
            if !moved {
                // Check the face we skipped (came through) too.
                if prev != NONE {
                    for f in 0..4 {
                        if self.neighbor(t, f) == prev && self.orient_replace(t, f, p) == Sign::Negative {
                            prev = NONE;
                            let u = self.neighbor(t, f);
                            if self.is_ghost(u) {
                                return Ok((Location::Tet(u), step));
                            }
                            t = u;
                            moved = true;
                            break;
                        }
                    }
                    if moved {
                        continue;
                    }
                }
                if zeros >= 3 {
                    return Ok((Location::Vertex(self.tet_v[t as usize][positive_face]), step));
                }
                return Ok((Location::Tet(t), step));
            }
        }
        Err(TetError::BudgetExceeded { stage: "point location walk" })
    }

    /// True when tet `t` conflicts with point `p` (id `pi`): `p` is inside its perturbed
    /// circumsphere (finite tet), or beyond / on the circle of its finite face (ghost tet).
    #[inline]
    pub(crate) fn in_conflict(&self, t: u32, p: &[f64; 3], pi: u32) -> bool {
        let v = self.tet_v[t as usize];
        // GHOST is the largest id: one comparison sends the finite tets to the filter
        if v[0].max(v[1]).max(v[2]).max(v[3]) != GHOST {
            return self.finite_conflict(t, p, pi);
        }
        let g = v.iter().position(|&x| x == GHOST).unwrap_or(3);
        match self.orient_replace(t, g, p) {
            Sign::Positive => true,
            Sign::Negative => false,
            Sign::Zero => {
                let u = self.neighbor(t, g);
                self.finite_conflict(u, p, pi)
            }
        }
    }

    #[inline]
    fn finite_conflict(&self, t: u32, p: &[f64; 3], pi: u32) -> bool {
        let v = self.tet_v[t as usize];
        let q = |i: usize| &self.points[v[i] as usize];
        let s = match insphere_filter(q(0), q(1), q(2), q(3), p) {
            Some(s) => s,
            None => {
                // symbolic perturbation keyed by the caller's (original) ids
                let id = |x: u32| if self.sos_ids.is_empty() { x } else { self.sos_ids[x as usize] };
                insphere_sos(q(0), q(1), q(2), q(3), p, id(v[0]), id(v[1]), id(v[2]), id(v[3]), id(pi))
            }
        };
        s == Sign::Positive
    }

    /// Inserts vertex `pi` (already in `points`) by Bowyer–Watson. `constrained` stops the
    /// cavity at constrained faces and exterior tets and repairs it to be star-shaped.
    /// Returns `Ok(false)` when the point was not inserted (duplicate, or, in constrained mode,
    /// no valid cavity).
    pub fn insert_vertex(&mut self, pi: u32, ins: &mut Inserter, constrained: bool) -> Result<bool, TetError> {
        let p = self.points[pi as usize];
        let (loc, steps) = self.locate_counted(&p, ins.hint, &mut ins.rng)?;
        ins.num_walk_steps += steps as u64;
        let t0 = match loc {
            Location::Vertex(_) => return Ok(false),
            Location::Tet(t) => t,
        };
        if constrained && self.tet_flags[t0 as usize] & FLAG_EXTERIOR != 0 {
            return Ok(false);
        }
        self.insert_in_tet(pi, t0, ins, constrained)
    }

    /// Bowyer–Watson insertion of `pi` starting from conflicting tet `t0`.
    pub(crate) fn insert_in_tet(
        &mut self,
        pi: u32,
        t0: u32,
        ins: &mut Inserter,
        constrained: bool,
    ) -> Result<bool, TetError> {
        if !self.find_cavity(pi, t0, ins, constrained, &mut |_, _| true) {
            return Ok(false);
        }
        self.commit_cavity(pi, t0, ins, constrained)
    }

    /// First half of a Bowyer–Watson insertion: grows the conflict region of `pi` from `t0`
    /// into [`Inserter::cavity`] without changing the mesh (in `constrained` mode it never
    /// crosses a constrained face nor enters an exterior tet). `visit(tds, t)` is called for
    /// every tet as it joins the region (`t0` first); returning false abandons the insertion
    /// (the result is then false and the mesh unchanged). On true the caller may inspect the
    /// region and then call [`Self::commit_cavity`] (with no other insertion or marking in
    /// between) or simply drop it.
    pub(crate) fn find_cavity<F: FnMut(&Tetrahedralization, u32) -> bool>(
        &mut self,
        pi: u32,
        t0: u32,
        ins: &mut Inserter,
        constrained: bool,
        visit: &mut F,
    ) -> bool {
        let p = self.points[pi as usize];
        let in_cav = self.new_mark();
        let rejected = self.new_mark();
        ins.marks = (in_cav, rejected);
        ins.cavity.clear();
        ins.stack.clear();
        if !visit(self, t0) {
            return false;
        }
        self.mark[t0 as usize] = in_cav;
        ins.cavity.push(t0);
        ins.stack.push(t0);
        while let Some(t) = ins.stack.pop() {
            let (adj, flags) = (self.tet_adj[t as usize], self.tet_flags[t as usize]);
            for f in 0..4 {
                if constrained && flags & (1 << f) != 0 {
                    continue;
                }
                let u = ptet(adj[f]);
                let mu = self.mark[u as usize];
                if mu == in_cav || mu == rejected {
                    continue;
                }
                if constrained && self.tet_flags[u as usize] & FLAG_EXTERIOR != 0 {
                    self.mark[u as usize] = rejected;
                    continue;
                }
                ins.num_conflict_tests += 1;
                if self.in_conflict(u, &p, pi) {
                    if !visit(self, u) {
                        return false;
                    }
                    self.mark[u as usize] = in_cav;
                    ins.cavity.push(u);
                    ins.stack.push(u);
                } else {
                    self.mark[u as usize] = rejected;
                }
            }
        }
        true
    }

    /// Second half of a Bowyer–Watson insertion: replaces the region found by the last
    /// [`Self::find_cavity`] for `pi` from `t0` by the cone of its boundary to `pi` (in
    /// `constrained` mode after shrinking it to be star-shaped from `pi`; `Ok(false)`, mesh
    /// unchanged, when `t0` itself would have to go).
    pub(crate) fn commit_cavity(
        &mut self,
        pi: u32,
        t0: u32,
        ins: &mut Inserter,
        constrained: bool,
    ) -> Result<bool, TetError> {
        let p = self.points[pi as usize];
        let (in_cav, rejected) = ins.marks;
        if constrained && !self.repair_cavity(&p, t0, ins, in_cav, rejected)? {
            return Ok(false);
        }
        ins.num_cavity_tets += ins.cavity.len() as u64;
        self.fill_cavity(pi, ins, in_cav)?;
        Ok(true)
    }

    /// Shrinks the cavity until every boundary face sees `p` strictly and the cavity is
    /// connected through unconstrained faces from `t0`. Returns false if `t0` itself must go.
    fn repair_cavity(
        &mut self,
        p: &[f64; 3],
        t0: u32,
        ins: &mut Inserter,
        in_cav: u32,
        rejected: u32,
    ) -> Result<bool, TetError> {
        for _ in 0..10_000 {
            let mut changed = true;
            let mut removed = false;
            while changed {
                changed = false;
                let mut k = 0;
                while k < ins.cavity.len() {
                    let t = ins.cavity[k];
                    let mut bad = false;
                    for f in 0..4 {
                        let u = self.neighbor(t, f);
                        if self.mark[u as usize] == in_cav {
                            continue;
                        }
                        if self.tet_v[t as usize][f] == GHOST || self.orient_replace(t, f, p) != Sign::Positive {
                            bad = true;
                            break;
                        }
                    }
                    if bad {
                        if t == t0 {
                            return Ok(false);
                        }
                        self.mark[t as usize] = rejected;
                        ins.cavity.swap_remove(k);
                        changed = true;
                        removed = true;
                    } else {
                        k += 1;
                    }
                }
            }
            if !removed {
                // nothing removed: the region is still connected from t0 across unconstrained
                // faces (find_cavity grew it so, or the last pass below kept only that part)
                return Ok(true);
            }
            let reach = self.new_mark();
            ins.stack.clear();
            ins.stack.push(t0);
            let mut reached = std::mem::take(&mut ins.reach);
            reached.clear();
            reached.push(t0);
            self.mark[t0 as usize] = reach;
            while let Some(t) = ins.stack.pop() {
                for f in 0..4 {
                    if self.is_constrained(t, f) {
                        continue;
                    }
                    let u = self.neighbor(t, f);
                    if self.mark[u as usize] == in_cav {
                        self.mark[u as usize] = reach;
                        reached.push(u);
                        ins.stack.push(u);
                    }
                }
            }
            for &t in &ins.cavity {
                if self.mark[t as usize] == in_cav {
                    self.mark[t as usize] = rejected;
                }
            }
            for &t in &reached {
                self.mark[t as usize] = in_cav;
            }
            let same = reached.len() == ins.cavity.len();
            std::mem::swap(&mut ins.cavity, &mut reached);
            ins.reach = reached;
            if same {
                return Ok(true);
            }
        }
        Err(TetError::BudgetExceeded { stage: "cavity repair" })
    }

    /// Replaces the cavity (tets marked `in_cav`, listed in `ins.cavity`) by the cone of its
    /// boundary faces to `pi`.
    fn fill_cavity(&mut self, pi: u32, ins: &mut Inserter, in_cav: u32) -> Result<(), TetError> {
        ins.bnd.clear();
        for &t in &ins.cavity {
            for f in 0..4 {
                let q = self.tet_adj[t as usize][f];
                let u = ptet(q);
                if self.mark[u as usize] == in_cav {
                    continue;
                }
                let mut v = self.tet_v[t as usize];
                v[f] = pi;
                ins.bnd.push((v, q, self.is_constrained(t, f)));
            }
        }
        for &t in &ins.cavity {
            self.release(t);
        }
        ins.new_tets.clear();
        ins.edge_map.clear(ins.bnd.len() * 3 / 2 + 8);
        for k in 0..ins.bnd.len() {
            let (v, q, cons) = ins.bnd[k];
            let nt = self.alloc(v)?;
            self.mark[nt as usize] = 0;
            let f = v.iter().position(|&x| x == pi).unwrap_or(0);
            let (u, g) = (ptet(q), pface(q));
            self.link(nt, f, u, g);
            if cons {
                self.tet_flags[nt as usize] |= 1 << f;
            }
            for j in 0..4 {
                if j == f {
                    continue;
                }
                // face j contains pi and the edge of the two other non-pi vertices
                let (a, b) = other_two(f, j);
                let (x, y) = (v[a], v[b]);
                let key = if x < y { ((x as u64) << 32) | y as u64 } else { ((y as u64) << 32) | x as u64 };
                if let Some(other) = ins.edge_map.take_or_insert(key, pack(nt, j)) {
                    self.link(nt, j, ptet(other), pface(other));
                }
            }
            if ins.track_vertices {
                for &x in &v {
                    if x != GHOST {
                        self.vertex_tet[x as usize] = nt;
                    }
                }
            }
            ins.new_tets.push(nt);
        }
        if !ins.edge_map.is_empty() {
            return Err(TetError::Internal("cavity boundary is not a closed surface"));
        }
        ins.hint = *ins.new_tets.last().unwrap_or(&ins.hint);
        Ok(())
    }
}

/// Delaunay tetrahedralization of `points` (BRIO + Hilbert order, exact predicates with
/// symbolic perturbation).
///
/// Errors: [`TetError::NonFinitePoint`], [`TetError::DuplicatePoint`],
/// [`TetError::DegenerateInput`] (fewer than four affinely independent points).
pub fn delaunay(points: &[[f64; 3]]) -> Result<Tetrahedralization, TetError> {
    delaunay_with_stats(points).map(|x| x.0)
}

/// [`delaunay`], also returning the inserter with its statistics.
pub fn delaunay_with_stats(points: &[[f64; 3]]) -> Result<(Tetrahedralization, Inserter), TetError> {
    for (i, p) in points.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(TetError::NonFinitePoint { vertex: i as u32 });
        }
    }
    if points.len() >= (u32::MAX - 1) as usize {
        return Err(TetError::CapacityExceeded);
    }
    // Build over the points renumbered in insertion order (cache locality: consecutive
    // insertions touch nearby memory), with the symbolic perturbation keyed by the original
    // ids, then map the ids back.
    let order = brio_order(points, 0x0123_4567_89ab_cdef);
    let local: Vec<[f64; 3]> = order.iter().map(|&i| points[i as usize]).collect();
    let mut tds = Tetrahedralization::with_points(local);
    tds.sos_ids = order.clone();
    let mut ins = Inserter::default();
    tds.tet_v.reserve(7 * points.len());
    tds.tet_adj.reserve(7 * points.len());
    tds.tet_flags.reserve(7 * points.len());
    tds.mark.reserve(7 * points.len());
    let seq: Vec<u32> = (0..points.len() as u32).collect();
    ins.track_vertices = false;
    // the bulk kernel also renames the vertices back to the caller's ids and sets vertex_tet
    let built = crate::bulk::build_bulk(&mut tds, &seq, &mut ins, &order);
    ins.track_vertices = true;
    match built {
        Ok(()) => {}
        Err(TetError::DuplicatePoint { a, b }) => {
            let (x, y) = (order[a as usize], order[b as usize]);
            return Err(TetError::DuplicatePoint { a: x.min(y), b: x.max(y) });
        }
        Err(e) => return Err(e),
    }
    tds.points = points.to_vec();
    tds.sos_ids = Vec::new();
    Ok((tds, ins))
}

/// Inserts the vertices of `order` (all ids into `tds.points`) into an empty `tds`.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn build_into(tds: &mut Tetrahedralization, order: &[u32], ins: &mut Inserter) -> Result<(), TetError> {
    let first = initial_simplex(&tds.points, order)?;
    let t0 = tds.init_first(first)?;
    ins.hint = t0;
    for &pi in order {
        if first.contains(&pi) {
            continue;
        }
        let ok = tds.insert_vertex(pi, ins, false)?;
        if !ok {
            // duplicate: find which vertex
            let p = tds.points[pi as usize];
            if let Location::Vertex(v) = tds.locate(&p, ins.hint, &mut ins.rng)? {
                let (a, b) = if v < pi { (v, pi) } else { (pi, v) };
                return Err(TetError::DuplicatePoint { a, b });
            }
            return Err(TetError::Internal("insertion failed"));
        }
    }
    Ok(())
}

/// Four affinely independent points, searched in insertion order.
pub(crate) fn initial_simplex(points: &[[f64; 3]], order: &[u32]) -> Result<[u32; 4], TetError> {
    let n = order.len();
    if n < 4 {
        return Err(TetError::DegenerateInput);
    }
    let a = order[0];
    let pa = points[a as usize];
    let b = *order.iter().find(|&&i| points[i as usize] != pa).ok_or(TetError::DegenerateInput)?;
    let pb = points[b as usize];
    let c = *order
        .iter()
        .find(|&&i| {
            let pc = points[i as usize];
            // not collinear: some projection has nonzero orientation
            let pr = |p: &[f64; 3], k: usize| [p[(k + 1) % 3], p[(k + 2) % 3]];
            (0..3).any(|k| strata_predicates::orient2d(pr(&pa, k), pr(&pb, k), pr(&pc, k)) != Sign::Zero)
        })
        .ok_or(TetError::DegenerateInput)?;
    let pc = points[c as usize];
    let d = *order
        .iter()
        .find(|&&i| orient3d(&pa, &pb, &pc, &points[i as usize]) != Sign::Zero)
        .ok_or(TetError::DegenerateInput)?;
    Ok([a, b, c, d])
}
