//! Advancing-front tetrahedralization of a cavity around a missing disk: the fallback of
//! [`super::Recovery`] for the disks whose cavity no pair of apexes can cone.
//!
//! The front starts as the cavity's boundary plus every triangle of the disk twice, once in
//! each orientation, so the disk is a two-sided wall inside the region; every front face is
//! oriented with the unfilled region on its positive side (`orient3d(face, x) > 0`). Each step
//! cuts one tet off the region: a front face and a front vertex in front of it ("ear"), taken
//! only when exact tests show the tet meets the front in nothing but its own faces, edges and
//! vertices; with no ear anywhere, a new interior point close in front of one face makes one
//! (Lo, "Finite Element Mesh Generation", CRC 2015, ch. 6, for the advancing front in 3D; the
//! interior point plays the part of the kernel point of George, Borouchaki, Saltel, IJNME 58,
//! 2003, for a region with no kernel). The region ends filled and the disk's triangles are
//! faces of its tets. No point is added on the boundary.
//!
//! Every decision is an exact predicate; the new points are floating-point constructions whose
//! tets are checked exactly before they are taken.

use super::{o3d, row_touched};
use crate::flips::{edge_key, tet_quality};
use crate::tds::*;
use rustc_hash::{FxHashMap, FxHashSet};
use strata_predicates::Sign;

/// Heights tried for a new point above the face it is made for: the first is the apex of a
/// regular tet on the face's mean edge (√(2/3) ≈ 0.816 of it), each next one half the last,
/// for faces with other walls close in front (a wedge of angle θ beside a needle of width w
/// has room at about θ·w).
const NEW_POINT_HALVINGS: usize = 40;

/// Vertices tried as the ear of one face, best tets first: the test of each is linear in the
/// front, and a face whose best tets all meet the front is usually better left for later.
const MAX_EAR_CANDIDATES: usize = 16;

/// A region filled by [`fill_region`]: tets over the caller's vertex ids, where the ids from
/// the caller's `base` on are the new interior points `points`, in order.
pub(super) struct Filled {
    pub rows: Vec<[u32; 4]>,
    pub points: Vec<[f64; 3]>,
}

/// Fills the region bounded by `faces` (caller's vertex ids into `pts`; every face oriented
/// with the region on its positive side; a face may appear in both orientations, then it is a
/// wall inside the region) with positive tets, using at most `max_points` new interior points
/// and at most `max_tets` tets. `Err` with the number of tets cut when no face has an ear or
/// room for a new point, or a budget runs out.
pub(super) fn fill_region(
    pts: &[[f64; 3]],
    faces: &[[u32; 3]],
    base: u32,
    max_points: usize,
    max_tets: usize,
) -> Result<Filled, usize> {
    let mut fr = Front::new(pts, faces);
    let mut rows: Vec<[u32; 4]> = Vec::new();
    let mut stalled = 0usize;
    while rows.len() < max_tets {
        let Some(f) = fr.next_face() else {
            return Ok(fr.into_filled(rows, base));
        };
        if let Some(v) = fr.best_ear(f) {
            rows.push(fr.cut(f, v));
            stalled = 0;
            continue;
        }
        fr.defer(f);
        stalled += 1;
        if stalled > fr.num_live() {
            // no face has an ear: a new point in front of one makes one
            if fr.num_new() >= max_points {
                return Err(rows.len());
            }
            let Some((g, v)) = fr.new_point_for(f).map(|v| (f, v)).or_else(|| fr.new_point()) else {
                return Err(rows.len());
            };
            rows.push(fr.cut(g, v));
            stalled = 0;
        }
    }
    Err(rows.len())
}

/// The front: local vertices (the caller's first, new points after), the live faces in a
/// queue, and the lookup of live faces by their rotation-normalized vertex triple.
struct Front {
    /// Local coordinates; `ids[i]` is the caller's id of local vertex `i < ids.len()`.
    xyz: Vec<[f64; 3]>,
    ids: Vec<u32>,
    /// Faces ever on the front (local ids); `live[i]` while face `i` is on it.
    faces: Vec<[u32; 3]>,
    live: Vec<bool>,
    /// Live face index by [`rot`] of its triple.
    by_rot: FxHashMap<[u32; 3], usize>,
    /// Live faces in the order they are visited.
    queue: std::collections::VecDeque<usize>,
    /// Live faces using each local vertex.
    use_count: Vec<u32>,
    num_new: usize,
}

/// The triple rotated so its smallest id comes first (orientation kept).
fn rot(f: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&i| f[i]).unwrap_or(0);
    [f[k], f[(k + 1) % 3], f[(k + 2) % 3]]
}

/// The triple reversed (opposite orientation).
fn rev(f: [u32; 3]) -> [u32; 3] {
    [f[0], f[2], f[1]]
}

/// `lo <= hi` bounding boxes overlap (closed; exact comparisons).
fn boxes_meet(a: &([f64; 3], [f64; 3]), b: &([f64; 3], [f64; 3])) -> bool {
    (0..3).all(|k| a.0[k] <= b.1[k] && b.0[k] <= a.1[k])
}

impl Front {
    fn new(pts: &[[f64; 3]], faces: &[[u32; 3]]) -> Self {
        let mut local: FxHashMap<u32, u32> = FxHashMap::default();
        let mut ids = Vec::new();
        let mut xyz = Vec::new();
        let mut lf = Vec::with_capacity(faces.len());
        for f in faces {
            lf.push(f.map(|v| {
                *local.entry(v).or_insert_with(|| {
                    ids.push(v);
                    xyz.push(pts[v as usize]);
                    ids.len() as u32 - 1
                })
            }));
        }
        let mut fr = Front {
            use_count: vec![0; xyz.len()],
            xyz,
            ids,
            faces: Vec::new(),
            live: Vec::new(),
            by_rot: FxHashMap::default(),
            queue: Default::default(),
            num_new: 0,
        };
        for f in lf {
            fr.push_face(f);
        }
        fr
    }

    fn num_live(&self) -> usize {
        self.by_rot.len()
    }

    fn num_new(&self) -> usize {
        self.num_new
    }

    fn push_face(&mut self, f: [u32; 3]) {
        let i = self.faces.len();
        self.faces.push(f);
        self.live.push(true);
        self.by_rot.insert(rot(f), i);
        self.queue.push_back(i);
        for v in f {
            self.use_count[v as usize] += 1;
        }
    }

    fn remove_face(&mut self, i: usize) {
        self.live[i] = false;
        self.by_rot.remove(&rot(self.faces[i]));
        for v in self.faces[i] {
            self.use_count[v as usize] -= 1;
        }
    }

    /// The next live face of the queue (it stays queued until cut or deferred).
    fn next_face(&mut self) -> Option<usize> {
        while let Some(&i) = self.queue.front() {
            if self.live[i] {
                return Some(i);
            }
            self.queue.pop_front();
        }
        None
    }

    /// Moves face `i` (the queue's head) to the back.
    fn defer(&mut self, i: usize) {
        if self.queue.front() == Some(&i) {
            self.queue.pop_front();
            self.queue.push_back(i);
        }
    }

    fn p(&self, v: u32) -> &[f64; 3] {
        &self.xyz[v as usize]
    }

    /// The best ear on face `i`: among the [`MAX_EAR_CANDIDATES`] live vertices strictly in
    /// front of it that make the best tets (quality, ties by id), the first whose tet is free
    /// ([`Self::tet_is_free`]).
    fn best_ear(&self, i: usize) -> Option<u32> {
        let [a, b, c] = self.faces[i];
        let mut cand: Vec<(f64, u32)> = (0..self.xyz.len() as u32)
            .filter(|&v| self.use_count[v as usize] > 0 && v != a && v != b && v != c)
            .filter(|&v| o3d(self.p(a), self.p(b), self.p(c), self.p(v)) == Sign::Positive)
            .map(|v| (tet_quality(self.p(a), self.p(b), self.p(c), self.p(v)), v))
            .collect();
        cand.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        cand.into_iter().take(MAX_EAR_CANDIDATES).map(|(_, v)| v).find(|&v| self.tet_is_free(i, v))
    }

    /// True when the tet of face `i` and vertex `v` (positive) meets the front only in its
    /// own faces, edges and vertices: no front vertex in the closed tet, no front edge through
    /// one of its faces or across one of its edges, no edge of it through a front face, no
    /// face of it overlapping a coplanar front face, and none of its faces a front face seen
    /// from behind.
    fn tet_is_free(&self, i: usize, v: u32) -> bool {
        let [a, b, c] = self.faces[i];
        let tet = [a, b, c, v];
        // a face of the tet already on the front must face into the tet
        for (k, fv) in FACE_VERTS.iter().enumerate() {
            if k == 3 {
                continue; // face (a, b, c) itself
            }
            let f = fv.map(|j| tet[j]);
            if !self.by_rot.contains_key(&rot(f)) && self.by_rot.contains_key(&rot(rev(f))) {
                return false;
            }
        }
        let bb = self.bbox(&tet);
        // front vertices in the closed tet
        for w in 0..self.xyz.len() as u32 {
            if self.use_count[w as usize] == 0 || tet.contains(&w) || !boxes_meet(&bb, &self.bbox(&[w])) {
                continue;
            }
            let inside = FACE_VERTS.iter().all(|fv| {
                let f = fv.map(|j| self.p(tet[j]));
                o3d(f[0], f[1], f[2], self.p(w)) != Sign::Negative
            });
            if inside {
                return false;
            }
        }
        // front faces and edges near the tet
        let mut tris: Vec<[u32; 3]> = Vec::new();
        let mut segs: FxHashSet<(u32, u32)> = FxHashSet::default();
        for (&_, &j) in self.by_rot.iter() {
            let f = self.faces[j];
            if !boxes_meet(&bb, &self.bbox(&f)) {
                continue;
            }
            tris.push(f);
            for e in 0..3 {
                segs.insert(edge_key(f[e], f[(e + 1) % 3]));
            }
        }
        tris.sort_unstable();
        let mut segs: Vec<(u32, u32)> = segs.into_iter().collect();
        segs.sort_unstable();
        !row_touched(&self.xyz, &tet, &tris, &segs)
    }

    /// The bounding box of some local vertices.
    fn bbox(&self, vs: &[u32]) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &v in vs {
            for k in 0..3 {
                lo[k] = lo[k].min(self.p(v)[k]);
                hi[k] = hi[k].max(self.p(v)[k]);
            }
        }
        (lo, hi)
    }

    /// A new local vertex in front of one live face, with that face: the faces tried by
    /// decreasing shape (area over squared mean edge, ties by index), so the point goes where
    /// the region has room rather than beside a needle; `None` when no face has room.
    fn new_point(&mut self) -> Option<(usize, u32)> {
        let mut order: Vec<(f64, usize)> = self
            .by_rot
            .values()
            .map(|&j| {
                let [a, b, c] = self.faces[j].map(|x| *self.p(x));
                let l = (norm(&sub(&b, &a)) + norm(&sub(&c, &b)) + norm(&sub(&a, &c))) / 3.0;
                (norm(&cross(&sub(&b, &a), &sub(&c, &a))) / (l * l), j)
            })
            .collect();
        order.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        order.into_iter().find_map(|(_, j)| self.new_point_for(j).map(|v| (j, v)))
    }

    /// A new local vertex in front of face `i` whose tet with it is free: above the face's
    /// centroid along its normal, at the height of a regular tet's apex, halved until free.
    fn new_point_for(&mut self, i: usize) -> Option<u32> {
        let [a, b, c] = self.faces[i];
        let (pa, pb, pc) = (*self.p(a), *self.p(b), *self.p(c));
        let n = cross(&sub(&pb, &pa), &sub(&pc, &pa));
        let ln = norm(&n);
        if ln.is_nan() || ln <= 0.0 {
            return None;
        }
        let mean_edge = (norm(&sub(&pb, &pa)) + norm(&sub(&pc, &pb)) + norm(&sub(&pa, &pc))) / 3.0;
        let centre = [0, 1, 2].map(|k| (pa[k] + pb[k] + pc[k]) / 3.0);
        let v = self.xyz.len() as u32;
        self.xyz.push(centre);
        self.use_count.push(0);
        let mut h = (2.0f64 / 3.0).sqrt() * mean_edge;
        for _ in 0..NEW_POINT_HALVINGS {
            let q = [0, 1, 2].map(|k| centre[k] + h / ln * n[k]);
            self.xyz[v as usize] = q;
            // the new point is on no face yet, so it is not among the vertices checked
            if o3d(&pa, &pb, &pc, &q) == Sign::Positive && self.tet_is_free(i, v) {
                self.num_new += 1;
                return Some(v);
            }
            h *= 0.5;
        }
        self.xyz.pop();
        self.use_count.pop();
        None
    }

    /// Cuts the tet of face `i` and vertex `v` off the region: its faces already on the front
    /// (facing into it) leave the front, the others join it facing away from it. Returns the
    /// tet (local ids).
    fn cut(&mut self, i: usize, v: u32) -> [u32; 4] {
        let [a, b, c] = self.faces[i];
        let tet = [a, b, c, v];
        self.remove_face(i);
        for fv in &FACE_VERTS[..3] {
            let f = fv.map(|j| tet[j]);
            match self.by_rot.get(&rot(f)) {
                Some(&j) => self.remove_face(j),
                None => self.push_face(rev(f)),
            }
        }
        tet
    }

    /// The tets over the caller's ids, new points numbered from `base`.
    fn into_filled(self, rows: Vec<[u32; 4]>, base: u32) -> Filled {
        let n_old = self.ids.len() as u32;
        let id = |v: u32| if v < n_old { self.ids[v as usize] } else { base + (v - n_old) };
        Filled { rows: rows.iter().map(|t| t.map(id)).collect(), points: self.xyz[n_old as usize..].to_vec() }
    }
}

/// Tets per initial front face [`fill_region`] may cut before it gives up: an advancing front
/// that closes cuts one to three tets per face of the region, and one that keeps adding
/// points without closing is better stopped early (the next pass tries again, on a mesh the
/// other disks' recovery has changed).
const TETS_PER_FACE: usize = 8;

/// Largest cavity boundary (faces) the front takes: each ear's test is linear in the front.
const MAX_FRONT_FACES: usize = 256;

impl super::Recovery<'_> {
    /// Recovery of the missing disk `disk` (triangle ids) by an advancing-front fill of its
    /// cavity (the tets meeting it, closed over the constraint triangles they swallow) with the
    /// disk as a two-sided wall inside ([`fill_region`]). The fill takes new interior points
    /// wherever the region has no ear, so it needs no apex to see a whole sheet: the disks that
    /// bend around an edge, whose sheets hold constrained faces facing opposite ways, are
    /// filled as well as the flat ones.
    pub(super) fn recover_disk_by_front(&mut self, disk: &[u32]) -> Result<bool, crate::TetError> {
        if self.budget == 0 {
            return Err(crate::TetError::BudgetExceeded { stage: "boundary recovery" });
        }
        self.budget -= 1;
        let Some((parts, cav)) = self.closed_disk_cavity(disk) else { return Ok(false) };
        let Some(mut faces) = self.cavity_faces(&cav) else { return Ok(false) };
        if faces.len() > MAX_FRONT_FACES || self.front_tets_left == 0 {
            return Ok(false);
        }
        // a disk triangle already a face of the cavity's boundary is on the front once, facing
        // into the cavity; the others are walls inside it, faced from both sides
        let on_boundary: FxHashSet<[u32; 3]> = faces.iter().map(|f| crate::flips::face_key(*f)).collect();
        for t in &parts.tris {
            if !on_boundary.contains(&crate::flips::face_key(*t)) {
                faces.push(*t);
                faces.push(rev(*t));
            }
        }
        let room = self.max_steiner.saturating_sub(self.stats.num_steiner_interior);
        let base = self.tds.points.len() as u32;
        let max_tets = (TETS_PER_FACE * faces.len() + 100).min(self.front_tets_left);
        match fill_region(&self.tds.points, &faces, base, room, max_tets) {
            Ok(filled) => {
                self.front_tets_left -= filled.rows.len();
                Ok(matches!(self.commit_cavity(&cav, &filled.rows, &filled.points)?, super::Attempt::Done))
            }
            Err(cut) => {
                self.front_tets_left -= cut;
                Ok(false)
            }
        }
    }

    /// The boundary faces of the cavity `cav`, oriented into it; `None` when one is a hull
    /// face (the cavity reaches the ghost).
    fn cavity_faces(&mut self, cav: &[u32]) -> Option<Vec<[u32; 3]>> {
        let m = self.tds.new_mark();
        for &t in cav {
            self.tds.mark[t as usize] = m;
        }
        let mut faces = Vec::new();
        for &t in cav {
            for f in 0..4 {
                if self.tds.mark[self.tds.neighbor(t, f) as usize] != m {
                    let fv = self.tds.face_vertices(t, f);
                    if fv.contains(&GHOST) {
                        return None;
                    }
                    faces.push(fv);
                }
            }
        }
        Some(faces)
    }
}
