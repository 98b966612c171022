//! Boundary recovery: make every constraint triangle a face of the tetrahedralization without
//! adding any point on the boundary.
//!
//! Strategy (algorithms.md §7.3–7.4, our reading):
//! 1. Faces that the Delaunay tetrahedralization already has are flagged constrained.
//! 2. **Flips** ([`crate::flips`]): for a missing face whose edges exist, the mesh edges that
//!    cross it are removed by edge-removal flips chosen by a dynamic program that minimizes the
//!    remaining crossings (in the spirit of the shell transformation of Chen, Zheng, Zheng, Si,
//!    Hassan, Morgan, Appl. Math. Model. 51, 2017, and of TetGen's flip search; H. Si, ACM TOMS
//!    41(2), 2015; ideas only), and 2-3 flips of crossed faces. With the lookahead
//!    ([`recover_boundary`]), a search that no single flip advances takes a short sequence of
//!    flips that together do ([`Recovery::flip_sequence`]); the entry point runs the recovery
//!    with it, from the Delaunay tetrahedralization again, when the recovery without it fails.
//! 3. **Cavity re-tetrahedralization** for what remains: the missing triangles are grouped into
//!    disks `D` (connected through missing edges; the disk's border edges exist in the mesh).
//!    The tets whose interiors meet `D` form a cavity whose boundary the border loop of `D`
//!    splits into an upper and a lower sheet; each sheet closed by `D` is a polyhedron, which
//!    is re-tetrahedralized as a cone from one of its vertices when one sees all its faces,
//!    otherwise as a cone from a new point strictly inside its kernel. This is the
//!    ball-re-triangulation step of George, Borouchaki, Saltel ("'Ultimate' robustness in
//!    meshing an arbitrary polyhedron", IJNME 58, 2003) applied directly to the cavity, so the
//!    Steiner point is born in the interior and never lies on the boundary. A constraint
//!    triangle the cavity swallows (its face between two cavity tets, or a border edge with
//!    every tet around it in the cavity) joins the disk. What remains is filled by a cavity
//!    grown to be star-shaped from two chosen apexes, one on each side, each moved off the
//!    disk's normal when it must see walls the cavity cannot grow across.
//! 4. **Advancing front** ([`front`]), for the disks no pair of apexes cones (disks bent around
//!    an edge, whose sheets hold constrained faces facing opposite ways): the cavity is filled
//!    tet by tet from its boundary, with the disk as a two-sided wall inside and interior
//!    Steiner points wherever the front has no ear.
//! 5. A face that cannot be recovered is reported by [`crate::TetError::UnrecoverableFace`].

mod apex;
mod exact;
mod front;
mod lookahead;

use crate::flips::{edge_key, face_key};
use crate::tds::*;
use crate::TetError;
use apex::{apex_seeing, chebyshev_center, deepest_point, face_plane};
pub use exact::seg_cross_tri;
#[cfg(test)]
use exact::{coplanar_overlap, seg_cross_seg, seg_hits_tri_closed};
pub(crate) use exact::{o3d, row_touched};
use lookahead::FlipMove;
use rustc_hash::{FxHashMap, FxHashSet};
use strata_predicates::orient3d_filtered;
use strata_predicates::Sign;

/// The constraint triangles and their lookup maps.
#[derive(Debug, Default)]
pub struct Constraints {
    /// Triangles, oriented with normal into the domain.
    pub tris: Vec<[u32; 3]>,
    /// Sorted vertex key -> triangle.
    pub face_map: FxHashMap<[u32; 3], u32>,
    /// Sorted edge -> the (up to two) triangles using it.
    pub edge_tris: FxHashMap<(u32, u32), Vec<u32>>,
}

impl Constraints {
    /// Builds the maps.
    pub fn new(tris: Vec<[u32; 3]>) -> Self {
        let mut face_map = FxHashMap::default();
        let mut edge_tris: FxHashMap<(u32, u32), Vec<u32>> = FxHashMap::default();
        for (i, t) in tris.iter().enumerate() {
            face_map.insert(face_key(*t), i as u32);
            for e in 0..3 {
                edge_tris.entry(edge_key(t[e], t[(e + 1) % 3])).or_default().push(i as u32);
            }
        }
        Constraints { tris, face_map, edge_tris }
    }
}

/// Statistics of the recovery.
#[derive(Debug, Default, Clone, Copy)]
pub struct RecoveryStats {
    /// Faces present right after the Delaunay step.
    pub num_present_initially: usize,
    /// Faces recovered by flips.
    pub num_by_flips: usize,
    /// Faces recovered by cavity re-tetrahedralization (cone from a vertex or kernel point).
    pub num_by_cavity: usize,
    /// Faces recovered by a cavity grown to fit two chosen interior apexes.
    pub num_by_apex_cavity: usize,
    /// Faces recovered by an advancing-front fill of their cavity ([`front`]).
    pub num_by_front: usize,
    /// Constraint edges recovered by the flips of the edge phase.
    pub num_edges_by_flips: usize,
    /// Interior Steiner points added.
    pub num_steiner_interior: usize,
    /// Flip sequences of the lookahead ([`Recovery::flip_sequence`]) that reduced a stall.
    pub num_flip_sequences: usize,
    /// The recovery was made again with the lookahead after the one without it failed.
    pub lookahead_restart: bool,
}

impl Tetrahedralization {
    /// The live tet and local face holding the face `{a, b, c}`, if present.
    pub fn find_face(&mut self, tri: [u32; 3], scratch: &mut Vec<u32>) -> Option<(u32, usize)> {
        self.vertex_star(tri[0], scratch);
        for &t in scratch.iter() {
            let v = self.tet_v[t as usize];
            if v.contains(&tri[1]) && v.contains(&tri[2]) {
                let f = (0..4).find(|&i| !tri.contains(&v[i]))?;
                return Some((t, f));
            }
        }
        None
    }

    /// Flags every present constraint face; returns how many are present.
    pub fn mark_constraints(&mut self, cons: &Constraints) -> usize {
        let mut n = 0;
        for t in 0..self.tet_v.len() as u32 {
            if !self.is_live(t) {
                continue;
            }
            for f in 0..4 {
                let key = face_key(self.face_vertices(t, f));
                if cons.face_map.contains_key(&key) {
                    if !self.is_constrained(t, f) {
                        self.set_constrained(t, f, true);
                    }
                    n += 1;
                }
            }
        }
        n / 2
    }
}

/// Recovers the boundary `cons` in `tds` (the Delaunay tetrahedralization of the points),
/// with at most `max_steiner` interior Steiner points, by [`Recovery::run`]; with `lookahead`
/// every flip search passes its stalls by sequences of flips ([`Recovery::flip_sequence`]).
pub fn recover_boundary(
    tds: &mut Tetrahedralization,
    cons: &Constraints,
    max_steiner: usize,
    lookahead: bool,
) -> Result<RecoveryStats, TetError> {
    let mut rec = Recovery::new(tds, cons, max_steiner);
    rec.lookahead = lookahead;
    rec.run()?;
    Ok(rec.stats)
}

/// Outcome of one cavity attempt.
enum Attempt {
    Done,
    Fail,
    Grow(Vec<u32>),
}

/// A missing disk: its triangles (oriented), its border edges (used by one of its triangles;
/// present in the mesh when the disk is a maximal set joined through missing edges) and its
/// inner edges missing from the mesh.
struct DiskParts {
    tris: Vec<[u32; 3]>,
    border: FxHashSet<(u32, u32)>,
    segs: Vec<(u32, u32)>,
}

/// The boundary of a cavity around a disk, split along the disk's border loop.
struct Sheets {
    /// The cavity's tets (possibly grown to close pinched edges).
    cav: Vec<u32>,
    /// The boundary faces, oriented into the cavity.
    faces: Vec<[u32; 3]>,
    /// The cavity tet and local face of each boundary face.
    face_at: Vec<(u32, usize)>,
    /// The sheet (0 or 1) of each boundary face.
    group: Vec<u8>,
    /// +1 when the disk's triangles, as given, face into sheet `g`'s polyhedron; −1 when
    /// reversed.
    sign: [i8; 2],
}

impl Sheets {
    /// The closed polyhedron of sheet `g`: its faces and the disk oriented into it.
    fn polyhedron(&self, g: u8, tris: &[[u32; 3]]) -> Vec<[u32; 3]> {
        let mut poly: Vec<[u32; 3]> =
            self.faces.iter().zip(&self.group).filter(|(_, &gg)| gg == g).map(|(f, _)| *f).collect();
        for t in tris {
            poly.push(if self.sign[g as usize] > 0 { *t } else { [t[0], t[2], t[1]] });
        }
        poly
    }
}

/// Heights of the apexes of [`Recovery::recover_disk_by_apexes`] above the disk, in units of
/// the disk's radius (largest distance of a disk vertex from its centroid). The first six,
/// lowest first: a low apex needs the smallest cavity; a higher one still sees a disk curved
/// more strongly. The last five are for needle strips (a few triangles of aspect up to 1e4
/// side by side, as on a long cylinder's fan-tessellated side): the radius is half the
/// strip's length, and an apex sees the whole strip and fits in the thin slab of tets around
/// it only at a height of the order of the strip's width, down to 1e-4 of its length. They
/// come after the others so that a disk the others recover is recovered as by them alone.
const APEX_HEIGHTS: [f64; 11] = [0.05, 0.15, 0.4, 1.0, 2.5, 6.0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2];

/// Passes of the phases of [`Recovery::run`] without the advancing front.
const MAX_PASSES: usize = 8;

/// Passes with the advancing front after [`MAX_PASSES`]: a front that cannot close (a surface
/// that crosses itself has no fill) costs far more than a cone, and the pipeline's layer retry
/// is the cheaper answer to what two passes leave.
const MAX_FRONT_PASSES: usize = 2;

/// Tets per constraint triangle all advancing fronts of one recovery may cut: the fronts that
/// close cut about a tet per face of their cavity, a few cavities per input; a surface that
/// crosses itself makes fronts that never close, and this keeps them about as cheap as the
/// cone attempts before them.
const FRONT_TETS_PER_TRIANGLE: usize = 2;

/// Growth steps of one apex attempt before it is given up.
const MAX_APEX_GROWTH: usize = 64;

/// Largest cavity (tets) a cavity re-tetrahedralization may take.
const MAX_CAVITY_TETS: usize = 20_000;

/// Largest disk (triangles) the cavity stage takes at once.
const MAX_DISK_TRIS: usize = 4096;

/// Rounds of [`Recovery::closed_disk_cavity`]: each adds the constraint triangles the cavity of
/// the disk so far swallows.
const MAX_DISK_CLOSURE: usize = 8;

/// Largest disk (triangles) the flip search of the disk phase takes: every candidate flip is
/// scored against every triangle of the disk, and larger disks, when flips do not already
/// recover their edges one by one, are the cavity's.
const MAX_FLIP_DISK_TRIS: usize = 64;

/// The centroid of the disk `tris` (area-weighted), its mean unit normal (area-weighted, the
/// triangles' own orientation) and its radius (the largest distance of one of its vertices
/// from the centroid); `None` when the normals cancel out (not a disk one point above sees).
fn disk_frame(pts: &[[f64; 3]], tris: &[[u32; 3]]) -> Option<([f64; 3], [f64; 3], f64)> {
    let mut n = [0.0; 3];
    let mut c = [0.0; 3];
    let mut area = 0.0;
    for t in tris {
        let (a, b, d) = (&pts[t[0] as usize], &pts[t[1] as usize], &pts[t[2] as usize]);
        let m = cross(&sub(b, a), &sub(d, a));
        let w = norm(&m);
        for k in 0..3 {
            n[k] += m[k];
            c[k] += w * (a[k] + b[k] + d[k]) / 3.0;
        }
        area += w;
    }
    let l = norm(&n);
    if !(l > 0.0 && area > 0.0) {
        return None;
    }
    let c = c.map(|x| x / area);
    let n = n.map(|x| x / l);
    let r = tris.iter().flatten().map(|&v| norm(&sub(&pts[v as usize], &c))).fold(0.0, f64::max);
    (r > 0.0).then_some((c, n, r))
}

/// Work state for the recovery.
pub(crate) struct Recovery<'a> {
    pub tds: &'a mut Tetrahedralization,
    pub cons: &'a Constraints,
    pub stats: RecoveryStats,
    scratch: Vec<u32>,
    /// Budget of cavity/flip operations.
    pub budget: usize,
    /// Maximum number of interior Steiner points.
    pub max_steiner: usize,
    /// The phases end with the advancing-front fill ([`front`]) instead of the apex cavities.
    use_front: bool,
    /// Tets the advancing fronts may still cut, over all their attempts, failed ones included.
    front_tets_left: usize,
    /// The flip searches pass a stall by a sequence of flips ([`Recovery::flip_sequence`]).
    lookahead: bool,
}

impl<'a> Recovery<'a> {
    pub fn new(tds: &'a mut Tetrahedralization, cons: &'a Constraints, max_steiner: usize) -> Self {
        let budget = 50 * cons.tris.len() + 1000;
        Recovery {
            tds,
            cons,
            stats: RecoveryStats::default(),
            scratch: Vec::new(),
            budget,
            max_steiner,
            use_front: false,
            front_tets_left: FRONT_TETS_PER_TRIANGLE * cons.tris.len(),
            lookahead: false,
        }
    }

    fn edge_present(&mut self, a: u32, b: u32) -> bool {
        self.tds.find_edge(a, b, &mut self.scratch).is_some()
    }

    fn face_present(&mut self, tri: [u32; 3]) -> bool {
        self.tds.find_face(tri, &mut self.scratch).is_some()
    }

    /// Runs the whole recovery. On failure names a missing face.
    ///
    /// Each pass takes, in turn: the missing constraint edges, one segment at a time, by flips
    /// ([`Self::recover_edges_by_flips`]); the missing triangles whose three edges are present
    /// ([`Self::recover_closed_faces`]); the disks of missing triangles joined through missing
    /// edges ([`Self::recover_open_disks`]). The fallbacks within a phase go from the most local
    /// (flips) to the widest (a cavity grown to fit chosen interior apexes); when
    /// [`MAX_PASSES`] passes leave triangles missing, [`MAX_FRONT_PASSES`] more take the advancing-front
    /// fill of the disk's cavity ([`Self::recover_disk_by_front`]) in place of the apexes,
    /// which have failed on those disks already.
    pub fn run(&mut self) -> Result<(), TetError> {
        self.stats.num_present_initially = self.tds.mark_constraints(self.cons);
        // the advancing-front fill only once the cones have done what they can, so the inputs
        // they recover are recovered as before, at the same cost
        for (use_front, n) in [(false, MAX_PASSES), (true, MAX_FRONT_PASSES)] {
            self.use_front = use_front;
            if self.passes(n)? {
                return Ok(());
            }
        }
        let first = (0..self.cons.tris.len() as u32).find(|&i| !self.face_present(self.cons.tris[i as usize]));
        match first {
            None => Ok(()),
            Some(tri) => Err(TetError::UnrecoverableFace { tri }),
        }
    }

    /// Up to `n` passes of the three phases of [`Self::run`]; true once no triangle is missing.
    fn passes(&mut self, n: usize) -> Result<bool, TetError> {
        let ntri = self.cons.tris.len();
        let mut last: Option<Vec<u32>> = None;
        for _pass in 0..n {
            let missing: Vec<u32> =
                (0..ntri as u32).filter(|&i| !self.face_present(self.cons.tris[i as usize])).collect();
            if missing.is_empty() {
                return Ok(true);
            }
            // a pass that recovered no triangle has tried every disk left with every fallback
            // of its phases; the passes after it would try them again on a mesh only its
            // failed flip searches changed, and fail on the same disks at the same cost
            if last.as_ref() == Some(&missing) {
                return Ok(false);
            }
            self.recover_edges_by_flips(&missing)?;
            let open = self.recover_closed_faces(&missing)?;
            self.recover_open_disks(&open)?;
            last = Some(missing);
        }
        Ok((0..ntri as u32).all(|i| self.face_present(self.cons.tris[i as usize])))
    }

    /// The edge phase: every missing edge of the missing triangles `missing`, in key order, as a
    /// lone segment by the flips of [`Self::recover_by_flips`]. A missing face's edges are then
    /// mostly present, which keeps the disks of the later phases small: the long edges of
    /// needle strips cross many tets but are removed by flips, while a disk joined through them
    /// would chain whole strips together.
    fn recover_edges_by_flips(&mut self, missing: &[u32]) -> Result<(), TetError> {
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for &f in missing {
            let t = self.cons.tris[f as usize];
            for e in 0..3 {
                edges.push(edge_key(t[e], t[(e + 1) % 3]));
            }
        }
        edges.sort_unstable();
        edges.dedup();
        for (a, b) in edges {
            if !self.edge_present(a, b) && self.recover_by_flips(&[], &[(a, b)])? {
                self.stats.num_edges_by_flips += 1;
            }
        }
        Ok(())
    }

    /// The triangles of `missing` whose three edges are present: flips, then the cavity of the
    /// triangle coned from a vertex or kernel point, then the cavity grown to chosen apexes.
    /// Returns the triangles still missing that have a missing edge.
    fn recover_closed_faces(&mut self, missing: &[u32]) -> Result<Vec<u32>, TetError> {
        let mut open = Vec::new();
        for &f in missing {
            let tri = self.cons.tris[f as usize];
            if self.face_present(tri) {
                continue;
            }
            if !(0..3).all(|e| self.edge_present(tri[e], tri[(e + 1) % 3])) {
                open.push(f);
                continue;
            }
            if self.recover_by_flips(&[tri], &[])? && self.face_present(tri) {
                self.stats.num_by_flips += 1;
            } else if self.recover_disk(&[f])? {
                self.stats.num_by_cavity += 1;
            } else if !self.use_front && self.recover_disk_by_apexes(&[f])? {
                self.stats.num_by_apex_cavity += 1;
            } else if self.use_front && self.recover_disk_by_front(&[f])? {
                self.stats.num_by_front += 1;
            }
        }
        Ok(open)
    }

    /// The triangles of `open` (each with a missing edge), in disks joined through missing
    /// edges: flips on small disks, then the disk's cavity coned from a vertex or kernel point,
    /// then the cavity grown to chosen apexes.
    fn recover_open_disks(&mut self, open: &[u32]) -> Result<(), TetError> {
        let mut done: FxHashSet<u32> = FxHashSet::default();
        for &f in open {
            if done.contains(&f) || self.face_present(self.cons.tris[f as usize]) {
                continue;
            }
            let disk = self.disk_of(f);
            done.extend(disk.iter().copied());
            let tris: Vec<[u32; 3]> = disk.iter().map(|&g| self.cons.tris[g as usize]).collect();
            if disk.len() <= MAX_FLIP_DISK_TRIS {
                let segs = self.missing_inner_edges(&tris);
                if self.recover_by_flips(&tris, &segs)? && tris.iter().all(|&t| self.face_present(t)) {
                    self.stats.num_by_flips += disk.len();
                    continue;
                }
            }
            if self.recover_disk(&disk)? {
                self.stats.num_by_cavity += disk.len();
            } else if !self.use_front && self.recover_disk_by_apexes(&disk)? {
                self.stats.num_by_apex_cavity += disk.len();
            } else if self.use_front && self.recover_disk_by_front(&disk)? {
                self.stats.num_by_front += disk.len();
            }
        }
        Ok(())
    }

    /// The interior edges of the disk `tris` that are missing from the mesh.
    fn missing_inner_edges(&mut self, tris: &[[u32; 3]]) -> Vec<(u32, u32)> {
        let mut ecount: FxHashMap<(u32, u32), u32> = FxHashMap::default();
        for t in tris {
            for e in 0..3 {
                *ecount.entry(edge_key(t[e], t[(e + 1) % 3])).or_insert(0) += 1;
            }
        }
        let mut keys: Vec<(u32, u32)> = ecount.iter().filter(|(_, &c)| c > 1).map(|(k, _)| *k).collect();
        keys.sort_unstable();
        keys.retain(|&(a, b)| !self.edge_present(a, b));
        keys
    }

    /// The missing triangles connected to `f` through missing edges.
    fn disk_of(&mut self, f: u32) -> Vec<u32> {
        let mut disk = vec![f];
        let mut seen: FxHashSet<u32> = FxHashSet::default();
        seen.insert(f);
        let mut k = 0;
        while k < disk.len() && disk.len() < MAX_DISK_TRIS {
            let t = self.cons.tris[disk[k] as usize];
            k += 1;
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                if self.edge_present(a, b) {
                    continue;
                }
                if let Some(list) = self.cons.edge_tris.get(&edge_key(a, b)) {
                    for &g in list {
                        if seen.insert(g) {
                            disk.push(g);
                        }
                    }
                }
            }
        }
        disk
    }

    /// Greedy flip search: repeatedly applies the 2-3 flip or edge removal (n-to-2n-4, DP
    /// over the ring) that most reduces the number of tets meeting the missing disk `tris`
    /// (and its missing edges `segs`), until none is left (recovered) or no flip reduces it.
    /// With [`Recovery::lookahead`], a stall is passed by a short sequence of flips that
    /// together reduce it ([`Self::flip_sequence`]).
    fn recover_by_flips(&mut self, tris: &[[u32; 3]], segs: &[(u32, u32)]) -> Result<bool, TetError> {
        // the tets meeting the disk, kept current through the flips: a flip changes only the
        // tets it replaces (the search from the vertex stars at every step was 90% of the
        // recovery's time)
        let mut cav = self.touched_tets(tris, segs);
        for _iter in 0..256 {
            if self.budget == 0 {
                return Err(TetError::BudgetExceeded { stage: "boundary recovery" });
            }
            self.budget -= 1;
            if cav.is_empty() {
                return Ok(true);
            }
            if cav.len() > 400 {
                return Ok(false);
            }
            let mut others = self.lookahead.then(Vec::new);
            match self.best_flip(&cav, tris, segs, others.as_mut()) {
                Some(FlipMove { old, rows, .. }) => match self.tds.replace(&old, &rows, &self.cons.face_map)? {
                    None => return Ok(false),
                    Some(ids) => self.update_touched(&mut cav, &old, ids, tris, segs),
                },
                None => {
                    let Some(others) = others else { return Ok(false) };
                    if !self.flip_sequence(&mut cav, others, tris, segs)? {
                        return Ok(false);
                    }
                    self.stats.num_flip_sequences += 1;
                }
            }
        }
        Ok(false)
    }

    /// The flip (a 2-3 flip of a face of a tet of `cav`, or the removal of an edge of one) that
    /// most reduces the number of tets meeting `tris` and `segs`, ties by the quality of its
    /// tets, then the first found. The flips that reduce nothing are pushed onto `others`.
    fn best_flip(
        &mut self,
        cav: &[u32],
        tris: &[[u32; 3]],
        segs: &[(u32, u32)],
        mut others: Option<&mut Vec<FlipMove>>,
    ) -> Option<FlipMove> {
        let pts = &self.tds.points;
        let cnt = |rows: &[[u32; 4]]| rows.iter().filter(|r| row_touched(pts, r, tris, segs)).count() as i64;
        let mut best: Option<FlipMove> = None;
        let mut tried: FxHashSet<(u32, u32)> = FxHashSet::default();
        // the rows a flip replaces, for undoing it: only the lookahead's flips need them
        let keep_rows = others.is_some();
        let rows_of = |old: &[u32]| -> Vec<[u32; 4]> {
            if keep_rows {
                old.iter().map(|&x| self.tds.tet_v[x as usize]).collect()
            } else {
                Vec::new()
            }
        };
        let mut offer = |m: FlipMove, best: &mut Option<FlipMove>| {
            if m.delta < 0 {
                if best.as_ref().map_or(true, |b| (m.delta, -m.quality) < (b.delta, -b.quality)) {
                    *best = Some(m);
                }
            } else if let Some(o) = others.as_mut() {
                o.push(m);
            }
        };
        for &t in cav {
            for f in 0..4 {
                if let Some((old, rows)) = self.tds.flip23_rows(t, f) {
                    let before =
                        old.iter().filter(|&&x| row_touched(pts, &self.tds.tet_v[x as usize], tris, segs)).count()
                            as i64;
                    let delta = cnt(&rows) - before;
                    if delta >= 0 && !keep_rows {
                        continue; // neither the best nor kept for the lookahead
                    }
                    let quality = rows.iter().map(|r| self.tds.quality_ids(r)).fold(f64::INFINITY, f64::min);
                    let old_rows = rows_of(&old);
                    offer(FlipMove { delta, quality, old: old.to_vec(), old_rows, rows: rows.to_vec() }, &mut best);
                }
            }
            let v = self.tds.tet_v[t as usize];
            for [i, j] in EDGES {
                let (a, b) = (v[i], v[j]);
                let key = edge_key(a, b);
                if a == GHOST || b == GHOST || self.cons.edge_tris.contains_key(&key) || !tried.insert(key) {
                    continue;
                }
                let mut cost = |x: u32, y: u32, z: u32| -> u32 {
                    (row_touched(pts, &[x, y, z, b], tris, segs) as u32)
                        + (row_touched(pts, &[x, z, y, a], tris, segs) as u32)
                };
                if let Some((old, rows, c, quality)) = self.tds.edge_removal_rows(a, b, t, 10, &mut cost) {
                    let before =
                        old.iter().filter(|&&x| row_touched(pts, &self.tds.tet_v[x as usize], tris, segs)).count()
                            as i64;
                    let old_rows = rows_of(&old);
                    offer(FlipMove { delta: c as i64 - before, quality, old, old_rows, rows }, &mut best);
                }
            }
        }
        best
    }

    /// `cav` (the tets meeting `tris` and `segs`) after the tets `old` were replaced by `ids`.
    fn update_touched(&self, cav: &mut Vec<u32>, old: &[u32], ids: Vec<u32>, tris: &[[u32; 3]], segs: &[(u32, u32)]) {
        cav.retain(|t| !old.contains(t));
        let tds = &*self.tds;
        cav.extend(
            ids.into_iter()
                .filter(|&t| !tds.is_ghost(t) && row_touched(&tds.points, &tds.tet_v[t as usize], tris, segs)),
        );
    }

    /// Tets (finite, live) whose interior meets one of the triangles `tris` or one of the
    /// segments `segs`, found by BFS from the stars of their vertices (and the segments' ends)
    /// across unconstrained faces.
    fn touched_tets(&mut self, tris: &[[u32; 3]], segs: &[(u32, u32)]) -> Vec<u32> {
        let mut verts: Vec<u32> = tris.iter().flat_map(|t| t.iter().copied()).collect();
        verts.extend(segs.iter().flat_map(|&(a, b)| [a, b]));
        verts.sort_unstable();
        verts.dedup();
        let tds = &mut *self.tds;
        let touched = |tds: &Tetrahedralization, t: u32| -> bool {
            !tds.is_ghost(t) && row_touched(&tds.points, &tds.tet_v[t as usize], tris, segs)
        };
        let mut out = Vec::new();
        let mut star = Vec::new();
        for &v in &verts {
            tds.vertex_star(v, &mut star);
            for &t in &star {
                if touched(tds, t) {
                    out.push(t);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        // vertex_star uses marks: re-mark our set with a fresh stamp
        let m = tds.new_mark();
        for &t in &out {
            tds.mark[t as usize] = m;
        }
        let rej = tds.new_mark();
        let mut k = 0;
        while k < out.len() {
            let t = out[k];
            k += 1;
            for f in 0..4 {
                if tds.is_constrained(t, f) {
                    continue;
                }
                let u = tds.neighbor(t, f);
                let mu = tds.mark[u as usize];
                if mu == m || mu == rej {
                    continue;
                }
                if touched(tds, u) {
                    tds.mark[u as usize] = m;
                    out.push(u);
                } else {
                    tds.mark[u as usize] = rej;
                }
            }
            if out.len() > 20_000 {
                break;
            }
        }
        out
    }

    /// The triangles of the disk `disk` (triangle ids), its border edges (used by one of its
    /// triangles) and its inner edges missing from the mesh.
    fn disk_parts(&mut self, disk: &[u32]) -> DiskParts {
        let tris: Vec<[u32; 3]> = disk.iter().map(|&f| self.cons.tris[f as usize]).collect();
        let mut ecount: FxHashMap<(u32, u32), u32> = FxHashMap::default();
        for t in &tris {
            for e in 0..3 {
                *ecount.entry(edge_key(t[e], t[(e + 1) % 3])).or_insert(0) += 1;
            }
        }
        let mut border: FxHashSet<(u32, u32)> = FxHashSet::default();
        let mut segs = Vec::new();
        let mut ekeys: Vec<(u32, u32)> = ecount.keys().copied().collect();
        ekeys.sort_unstable();
        for e in ekeys {
            if ecount[&e] == 1 {
                border.insert(e);
            } else if !self.edge_present(e.0, e.1) {
                segs.push(e);
            }
        }
        DiskParts { tris, border, segs }
    }

    /// The disk `disk` closed over the constraint triangles its cavity swallows, its parts and
    /// the cavity (the tets meeting it): a constraint triangle whose face lies between two
    /// cavity tets, or that shares with the disk a border edge around which every tet is in the
    /// cavity, cannot keep its face once the cavity is re-tetrahedralized, so it joins the disk
    /// and is made again with it (near a nearly flat or folded disk the tets meeting it reach
    /// across its neighbours). `None` when the cavity is empty or too large.
    fn closed_disk_cavity(&mut self, disk: &[u32]) -> Option<(DiskParts, Vec<u32>)> {
        let mut disk = disk.to_vec();
        for _ in 0..MAX_DISK_CLOSURE {
            let parts = self.disk_parts(&disk);
            let cav = self.touched_tets(&parts.tris, &parts.segs);
            if cav.is_empty() || cav.len() > MAX_CAVITY_TETS || disk.len() > MAX_DISK_TRIS {
                return None;
            }
            // with its pinched edges closed, as the sheets will see it
            let (cav, ..) = self.cavity_boundary(cav)?;
            let swallowed = self.swallowed_triangles(&disk, &parts.border, &cav);
            if swallowed.is_empty() {
                return Some((parts, cav));
            }
            disk.extend(swallowed);
        }
        None
    }

    /// The constraint triangles outside `disk` that the cavity `cav` swallows (see
    /// [`Self::closed_disk_cavity`]), sorted.
    fn swallowed_triangles(&mut self, disk: &[u32], border: &FxHashSet<(u32, u32)>, cav: &[u32]) -> Vec<u32> {
        let m = self.tds.new_mark();
        for &t in cav {
            self.tds.mark[t as usize] = m;
        }
        let mut out = Vec::new();
        for &t in cav {
            for f in 0..4 {
                if self.tds.is_constrained(t, f) && self.tds.mark[self.tds.neighbor(t, f) as usize] == m {
                    if let Some(&g) = self.cons.face_map.get(&face_key(self.tds.face_vertices(t, f))) {
                        out.push(g);
                    }
                }
            }
        }
        let mut edges: Vec<(u32, u32)> = border.iter().copied().collect();
        edges.sort_unstable();
        let mut ring = Vec::new();
        for (a, b) in edges {
            let Some(t0) = cav.iter().copied().find(|&t| {
                let v = self.tds.tet_v[t as usize];
                v.contains(&a) && v.contains(&b)
            }) else {
                continue;
            };
            if self.tds.edge_ring(a, b, t0, &mut ring) && ring.iter().all(|&(t, _)| self.tds.mark[t as usize] == m) {
                out.extend(self.cons.edge_tris.get(&(a, b)).into_iter().flatten().copied());
            }
        }
        out.sort_unstable();
        out.dedup();
        out.retain(|g| !disk.contains(g));
        out
    }

    /// Cavity re-tetrahedralization of the missing disk `disk` (triangle ids).
    fn recover_disk(&mut self, disk: &[u32]) -> Result<bool, TetError> {
        if self.budget == 0 {
            return Err(TetError::BudgetExceeded { stage: "boundary recovery" });
        }
        self.budget -= 1;
        let Some((DiskParts { tris, border, .. }, mut cav)) = self.closed_disk_cavity(disk) else { return Ok(false) };
        // try; when a sheet's polyhedron has no usable cone apex, grow the cavity by the tets
        // beyond that sheet and try again
        for _grow in 0..6 {
            match self.try_cavity(&tris, &border, cav)? {
                Attempt::Done => return Ok(true),
                Attempt::Fail => return Ok(false),
                Attempt::Grow(c) => cav = c,
            }
        }
        Ok(false)
    }

    /// The boundary of the cavity `cav` around the disk `tris`, split along the disk's border
    /// loop `border` into its two sheets ([`Sheets`]). A pinched (non-manifold) edge of the
    /// boundary is closed by adding the tets around it, except across the gaps of its ring that
    /// hold a constrained face ([`Self::ring_gaps_to_fill`]); an edge the cavity still meets in
    /// several wedges then has, in each wedge, the two boundary faces that wedge's run of tets
    /// begins and ends with as twins. `None` when the boundary is not a closed surface split by
    /// the loop into two disks, each meeting every border edge once (the cavity cannot be
    /// re-tetrahedralized around the disk as it is), or a constrained face lies inside it.
    fn cavity_sheets(
        &mut self,
        tris: &[[u32; 3]],
        border: &FxHashSet<(u32, u32)>,
        cav: Vec<u32>,
    ) -> Result<Option<Sheets>, TetError> {
        let Some((cav, faces, face_at, pinched)) = self.cavity_boundary(cav) else { return Ok(None) };
        let m = self.tds.new_mark();
        for &t in &cav {
            self.tds.mark[t as usize] = m;
        }
        // a constrained face between two cavity tets would be lost
        for &t in &cav {
            for f in 0..4 {
                if self.tds.is_constrained(t, f) && self.tds.mark[self.tds.neighbor(t, f) as usize] == m {
                    return Ok(None);
                }
            }
        }
        let Some(twin) = self.boundary_twins(&cav, &faces, &face_at, &pinched, m) else { return Ok(None) };
        let mut on_boundary: FxHashSet<(u32, u32)> = FxHashSet::default();
        for f in &faces {
            for e in 0..3 {
                on_boundary.insert(edge_key(f[e], f[(e + 1) % 3]));
            }
        }
        if border.iter().any(|e| !on_boundary.contains(e) || pinched.contains(e)) {
            return Ok(None); // border edge not on the cavity boundary, or met in several wedges
        }
        let Some(group) = split_at_border(&faces, &twin, border) else { return Ok(None) };
        let Some(sign) = disk_signs(tris, border, &faces, &group) else { return Ok(None) };
        Ok(Some(Sheets { cav, faces, face_at, group, sign }))
    }

    /// The boundary faces of the cavity `cav` (oriented into it) and the tets and local faces
    /// they belong to, after closing pinched edges where [`Self::ring_gaps_to_fill`] allows;
    /// with the (sorted) edges still pinched. `None` when the cavity reaches a ghost tet.
    #[allow(clippy::type_complexity)]
    fn cavity_boundary(
        &mut self,
        mut cav: Vec<u32>,
    ) -> Option<(Vec<u32>, Vec<[u32; 3]>, Vec<(u32, usize)>, FxHashSet<(u32, u32)>)> {
        let mut ring = Vec::new();
        for _fix in 0..16 {
            let m = self.tds.new_mark();
            for &t in &cav {
                self.tds.mark[t as usize] = m;
            }
            let mut faces: Vec<[u32; 3]> = Vec::new();
            let mut face_at: Vec<(u32, usize)> = Vec::new();
            for &t in &cav {
                for f in 0..4 {
                    let u = self.tds.neighbor(t, f);
                    if self.tds.mark[u as usize] != m {
                        let fv = self.tds.face_vertices(t, f);
                        if fv.contains(&GHOST) {
                            return None;
                        }
                        faces.push(fv);
                        face_at.push((t, f));
                    }
                }
            }
            // a directed edge used twice is a pinched (non-manifold) edge
            let mut dir: FxHashSet<(u32, u32)> = FxHashSet::default();
            let mut pinched: Vec<(u32, u32)> = Vec::new();
            for f in &faces {
                for e in 0..3 {
                    if !dir.insert((f[e], f[(e + 1) % 3])) {
                        pinched.push(edge_key(f[e], f[(e + 1) % 3]));
                    }
                }
            }
            pinched.sort_unstable();
            pinched.dedup();
            let mut grown = false;
            for &(a, b) in &pinched {
                let t0 = cav.iter().copied().find(|&t| {
                    let v = self.tds.tet_v[t as usize];
                    v.contains(&a) && v.contains(&b)
                })?;
                if !self.tds.edge_ring(a, b, t0, &mut ring) {
                    return None;
                }
                for t in self.ring_gaps_to_fill(&ring, m)? {
                    if self.tds.mark[t as usize] != m {
                        self.tds.mark[t as usize] = m;
                        cav.push(t);
                        grown = true;
                    }
                }
            }
            if !grown {
                return Some((cav, faces, face_at, pinched.into_iter().collect()));
            }
        }
        None
    }

    /// For each boundary face and local edge `e` (from `f[e]` to `f[e + 1]`), the boundary face
    /// across that edge: the one face with the reversed directed edge, or at a `pinched` edge
    /// the face that ends or begins the same run of cavity tets (marked `m`) around the edge.
    /// `None` when some edge has no twin (the boundary is not closed).
    fn boundary_twins(
        &self,
        cav: &[u32],
        faces: &[[u32; 3]],
        face_at: &[(u32, usize)],
        pinched: &FxHashSet<(u32, u32)>,
        m: u32,
    ) -> Option<Vec<[usize; 3]>> {
        let mut dir: FxHashMap<(u32, u32), usize> = FxHashMap::default();
        for (i, f) in faces.iter().enumerate() {
            for e in 0..3 {
                if !pinched.contains(&edge_key(f[e], f[(e + 1) % 3])) {
                    dir.insert((f[e], f[(e + 1) % 3]), i);
                }
            }
        }
        let at: FxHashMap<(u32, usize), usize> = face_at.iter().enumerate().map(|(i, &k)| (k, i)).collect();
        // pinched edges: twins (face, face) from the runs of each ring
        let mut pair: FxHashMap<(usize, (u32, u32)), usize> = FxHashMap::default();
        let mut ring = Vec::new();
        let mut keys: Vec<(u32, u32)> = pinched.iter().copied().collect();
        keys.sort_unstable();
        for (a, b) in keys {
            let t0 = cav.iter().copied().find(|&t| {
                let v = self.tds.tet_v[t as usize];
                v.contains(&a) && v.contains(&b)
            })?;
            if !self.tds.edge_ring(a, b, t0, &mut ring) {
                return None;
            }
            let n = ring.len();
            let in_cav = |i: usize| self.tds.mark[ring[i % n].0 as usize] == m;
            for i in 0..n {
                if !in_cav(i) || in_cav(i + n - 1) {
                    continue;
                }
                let j = (i..i + n).find(|&j| !in_cav(j + 1))?;
                let (ti, ci) = ring[i];
                let (tj, cj) = ring[j % n];
                let vi = self.tds.tet_v[ti as usize];
                let li = (0..4).find(|&k| vi[k] != a && vi[k] != b && vi[k] != ci)?;
                let lj = self.tds.local_index(tj, cj)?;
                let (fi, fj) = (*at.get(&(ti, li))?, *at.get(&(tj, lj))?);
                pair.insert((fi, (a, b)), fj);
                pair.insert((fj, (a, b)), fi);
            }
        }
        let mut twin = vec![[usize::MAX; 3]; faces.len()];
        for (i, f) in faces.iter().enumerate() {
            for e in 0..3 {
                let (x, y) = (f[e], f[(e + 1) % 3]);
                twin[i][e] = if pinched.contains(&edge_key(x, y)) {
                    *pair.get(&(i, edge_key(x, y)))?
                } else {
                    *dir.get(&(y, x))?
                };
            }
        }
        Some(twin)
    }

    /// The tets that close the gaps of `ring` (as [`Tetrahedralization::edge_ring`] gives it)
    /// between runs of cavity tets (the tets marked `m`): the ring alternates runs and gaps, and
    /// every gap holding no constrained face is filled (filling one that holds a constrained face
    /// would put the face inside the cavity); with no such gap, all but the longest are filled,
    /// so the cavity meets the edge in one wedge. `None` when a gap to fill has a ghost tet.
    fn ring_gaps_to_fill(&self, ring: &[(u32, u32)], m: u32) -> Option<Vec<u32>> {
        let n = ring.len();
        let in_cav: Vec<bool> = ring.iter().map(|&(t, _)| self.tds.mark[t as usize] == m).collect();
        // the face between ring[i] and ring[i + 1] is the face of ring[i] opposite ring[i].1
        let cons_after: Vec<bool> = ring
            .iter()
            .map(|&(t, c)| self.tds.local_index(t, c).is_some_and(|lc| self.tds.is_constrained(t, lc)))
            .collect();
        let start = in_cav.iter().position(|&c| c)?;
        // gaps: (first index, length), scanning from a cavity tet
        let mut gaps: Vec<(usize, usize)> = Vec::new();
        let mut k = 1;
        while k <= n {
            let i = (start + k) % n;
            if in_cav[i] {
                k += 1;
                continue;
            }
            let mut len = 0;
            while !in_cav[(start + k + len) % n] {
                len += 1;
            }
            gaps.push((i, len));
            k += len;
        }
        // a gap [i, i + len) is blocked when a face from (i − 1 | i) to (i + len − 1 | i + len)
        // is constrained, or a tet of the gap has a constrained face toward the cavity
        let toward_cavity = |t: u32| {
            (0..4).any(|f| self.tds.is_constrained(t, f) && self.tds.mark[self.tds.neighbor(t, f) as usize] == m)
        };
        let blocked = |&(i, len): &(usize, usize)| {
            (0..=len).any(|j| cons_after[(i + n - 1 + j) % n]) || (0..len).any(|j| toward_cavity(ring[(i + j) % n].0))
        };
        let longest = (0..gaps.len()).max_by_key(|&g| (gaps[g].1, std::cmp::Reverse(g)))?;
        let any_blocked = gaps.iter().any(blocked);
        let mut fill = Vec::new();
        for (g, &(i, len)) in gaps.iter().enumerate() {
            if if any_blocked { blocked(&gaps[g]) } else { g == longest } {
                continue;
            }
            for j in 0..len {
                let t = ring[(i + j) % n].0;
                if self.tds.is_ghost(t) {
                    return None;
                }
                fill.push(t);
            }
        }
        Some(fill)
    }

    /// One attempt at re-tetrahedralizing the cavity `cav` around the disk `tris`: each sheet's
    /// polyhedron as a cone from one of its vertices or from a point of its kernel
    /// ([`Self::cone_polyhedron`]); a sheet with neither makes the cavity grow across that sheet.
    fn try_cavity(
        &mut self,
        tris: &[[u32; 3]],
        border: &FxHashSet<(u32, u32)>,
        cav: Vec<u32>,
    ) -> Result<Attempt, TetError> {
        let Some(sh) = self.cavity_sheets(tris, border, cav)? else { return Ok(Attempt::Fail) };
        let mut rows: Vec<[u32; 4]> = Vec::new();
        let mut new_points: Vec<[f64; 3]> = Vec::new();
        for g in 0..2u8 {
            let poly = sh.polyhedron(g, tris);
            let base = self.tds.points.len() as u32 + new_points.len() as u32;
            match self.cone_polyhedron(&poly, base)? {
                Some((r, p)) => {
                    rows.extend(r);
                    if let Some(p) = p {
                        new_points.push(p);
                    }
                }
                None => {
                    // grow across this sheet's unconstrained faces
                    let m = self.tds.new_mark();
                    for &t in &sh.cav {
                        self.tds.mark[t as usize] = m;
                    }
                    let mut grown = sh.cav.clone();
                    for (i, &(t, f)) in sh.face_at.iter().enumerate() {
                        let u = self.tds.neighbor(t, f);
                        if sh.group[i] != g
                            || self.tds.mark[u as usize] == m
                            || self.tds.is_constrained(t, f)
                            || self.tds.is_ghost(u)
                        {
                            continue;
                        }
                        self.tds.mark[u as usize] = m;
                        grown.push(u);
                    }
                    if grown.len() == sh.cav.len() {
                        return Ok(Attempt::Fail);
                    }
                    return Ok(Attempt::Grow(grown));
                }
            }
        }
        self.commit_cavity(&sh.cav, &rows, &new_points)
    }

    /// Replaces the cavity `cav` by `rows`, whose new vertices are `new_points` (ids from the
    /// current point count on), within the Steiner budget.
    fn commit_cavity(&mut self, cav: &[u32], rows: &[[u32; 4]], new_points: &[[f64; 3]]) -> Result<Attempt, TetError> {
        if self.stats.num_steiner_interior + new_points.len() > self.max_steiner {
            return Ok(Attempt::Fail);
        }
        for p in new_points {
            self.tds.points.push(*p);
            self.tds.vertex_tet.push(NONE);
        }
        match self.tds.replace(cav, rows, &self.cons.face_map)? {
            Some(_) => {
                self.stats.num_steiner_interior += new_points.len();
                Ok(Attempt::Done)
            }
            None => {
                for _ in new_points {
                    self.tds.points.pop();
                    self.tds.vertex_tet.pop();
                }
                Ok(Attempt::Fail)
            }
        }
    }

    /// Cavity re-tetrahedralization of the disk `disk` with the apexes chosen first: on each
    /// side, a new interior point at height `h` above the disk's centroid along the disk's
    /// mean normal (as the sheet sees it), for the heights of [`APEX_HEIGHTS`] in turn, and
    /// the cavity grown across every sheet face that point does not strictly see until the
    /// sheet's polyhedron is star-shaped from it (never across a constrained face). This is the
    /// ball re-triangulation of George, Borouchaki, Saltel (IJNME 58, 2003) with the ball made
    /// to fit the point rather than the point searched in a given ball's kernel, which may be
    /// empty: near a flat or needle disk the touched tets rarely have a common kernel, while a
    /// point above a nearly flat disk sees all of it, and growing a cavity toward faces that
    /// point cannot see ends, for a point inside the region, at a star-shaped cavity.
    fn recover_disk_by_apexes(&mut self, disk: &[u32]) -> Result<bool, TetError> {
        let Some((parts, cav0)) = self.closed_disk_cavity(disk) else { return Ok(false) };
        let Some((centre, normal, radius)) = disk_frame(&self.tds.points, &parts.tris) else { return Ok(false) };
        for &h in &APEX_HEIGHTS {
            if self.budget == 0 {
                return Err(TetError::BudgetExceeded { stage: "boundary recovery" });
            }
            self.budget -= 1;
            let apex = |s: f64| {
                let d = s * h * radius;
                [centre[0] + d * normal[0], centre[1] + d * normal[1], centre[2] + d * normal[2]]
            };
            if let Attempt::Done = self.grow_to_apexes(&parts.tris, &parts.border, cav0.clone(), apex, h * radius)? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// The apex phase of [`Self::recover_disk_by_apexes`] for one height `h` (a length):
    /// `apex(±1)` is the first point tried on the side of the disk's normal (+1) or the other
    /// (−1). Each side's apex must see strictly the disk and every constrained face of its
    /// sheet (the cavity cannot grow across those); when it does not, it moves to the point
    /// deepest inside all their planes, up to depth `h` ([`apex_seeing`]).
    fn grow_to_apexes(
        &mut self,
        tris: &[[u32; 3]],
        border: &FxHashSet<(u32, u32)>,
        mut cav: Vec<u32>,
        apex: impl Fn(f64) -> [f64; 3],
        h: f64,
    ) -> Result<Attempt, TetError> {
        // the apex of each side, by side (0: against the disk's normal, 1: along it)
        let mut by_side: [Option<[f64; 3]>; 2] = [None, None];
        // unconstrained faces the cavity cannot grow across either (the tet beyond would put a
        // constrained face inside the cavity): the apexes must see them as well
        let mut must_see: FxHashSet<[u32; 3]> = FxHashSet::default();
        for _grow in 0..MAX_APEX_GROWTH {
            let Some(sh) = self.cavity_sheets(tris, border, cav)? else { return Ok(Attempt::Fail) };
            let mut q = [[0.0; 3]; 2];
            for g in 0..2 {
                let side = (sh.sign[g] > 0) as usize;
                let start = by_side[side].unwrap_or_else(|| apex(sh.sign[g] as f64));
                let Some(p) = self.sheet_apex(&sh, g, tris, &must_see, start, h) else { return Ok(Attempt::Fail) };
                by_side[side] = Some(p);
                q[g] = p;
            }
            let num_must_see = must_see.len();
            let Some(grown) = self.grow_toward_apexes(&sh, &q, &mut must_see) else { return Ok(Attempt::Fail) };
            if must_see.len() > num_must_see {
                cav = grown;
                continue;
            }
            if grown.len() == sh.cav.len() {
                // star-shaped from both apexes: the two cones
                let base = self.tds.points.len() as u32;
                let mut rows = Vec::with_capacity(sh.faces.len() + 2 * tris.len());
                for g in 0..2u8 {
                    for f in sh.polyhedron(g, tris) {
                        rows.push([f[0], f[1], f[2], base + g as u32]);
                    }
                }
                return self.commit_cavity(&sh.cav, &rows, &q);
            }
            if grown.len() > MAX_CAVITY_TETS {
                return Ok(Attempt::Fail);
            }
            cav = grown;
        }
        Ok(Attempt::Fail)
    }

    /// The apex of sheet `g` of `sh`: a point that sees strictly the disk `tris` (as the
    /// sheet's polyhedron holds it) and every face of the sheet the cavity cannot grow across
    /// (constrained, or in `must_see`), from `start` ([`apex_seeing`], depth up to `h`).
    fn sheet_apex(
        &self,
        sh: &Sheets,
        g: usize,
        tris: &[[u32; 3]],
        must_see: &FxHashSet<[u32; 3]>,
        start: [f64; 3],
        h: f64,
    ) -> Option<[f64; 3]> {
        let mut keep: Vec<[u32; 3]> =
            tris.iter().map(|t| if sh.sign[g] > 0 { *t } else { [t[0], t[2], t[1]] }).collect();
        for (i, f) in sh.faces.iter().enumerate() {
            let (t, lf) = sh.face_at[i];
            if sh.group[i] as usize == g && (self.tds.is_constrained(t, lf) || must_see.contains(&face_key(*f))) {
                keep.push(*f);
            }
        }
        apex_seeing(&self.tds.points, &keep, start, h)
    }

    /// The cavity of `sh` grown by the tet beyond each sheet face its apex (`q[group]`) does not
    /// strictly see. A face whose tet beyond has a constrained face toward the cavity is not
    /// crossed but added to `must_see`. `None` when a hidden face is constrained or has the
    /// ghost beyond.
    fn grow_toward_apexes(
        &mut self,
        sh: &Sheets,
        q: &[[f64; 3]; 2],
        must_see: &mut FxHashSet<[u32; 3]>,
    ) -> Option<Vec<u32>> {
        let pts = &self.tds.points;
        let hidden: Vec<usize> = (0..sh.faces.len())
            .filter(|&i| {
                let f = &sh.faces[i];
                let g = sh.group[i] as usize;
                o3d(&pts[f[0] as usize], &pts[f[1] as usize], &pts[f[2] as usize], &q[g]) != Sign::Positive
            })
            .collect();
        let mut grown = sh.cav.clone();
        let m = self.tds.new_mark();
        for &t in &sh.cav {
            self.tds.mark[t as usize] = m;
        }
        for i in hidden {
            let (t, lf) = sh.face_at[i];
            let u = self.tds.neighbor(t, lf);
            if self.tds.is_constrained(t, lf) || self.tds.is_ghost(u) {
                return None;
            }
            if self.tds.mark[u as usize] == m {
                continue;
            }
            if (0..4).any(|f| self.tds.is_constrained(u, f) && self.tds.mark[self.tds.neighbor(u, f) as usize] == m) {
                must_see.insert(face_key(sh.faces[i]));
                continue;
            }
            self.tds.mark[u as usize] = m;
            grown.push(u);
        }
        Some(grown)
    }

    /// Tetrahedralizes the closed polyhedron `poly` (faces oriented inward) as a cone from a
    /// vertex that sees every other face strictly, or else from a new kernel point (returned;
    /// it will get id `new_id`).
    fn cone_polyhedron(
        &self,
        poly: &[[u32; 3]],
        new_id: u32,
    ) -> Result<Option<(Vec<[u32; 4]>, Option<[f64; 3]>)>, TetError> {
        let mut verts: Vec<u32> = poly.iter().flat_map(|f| f.iter().copied()).collect();
        verts.sort_unstable();
        verts.dedup();
        let pts = &self.tds.points;
        let mut best: Option<(f64, u32)> = None;
        for &v in &verts {
            let mut ok = true;
            let mut qmin = f64::INFINITY;
            for f in poly {
                if f.contains(&v) {
                    continue;
                }
                let row = [f[0], f[1], f[2], v];
                if self.tds.orient_ids(&row) != Sign::Positive {
                    ok = false;
                    break;
                }
                qmin = qmin.min(self.tds.quality_ids(&row));
            }
            if ok && best.map_or(true, |(q, _)| qmin > q) {
                best = Some((qmin, v));
            }
        }
        if let Some((_, v)) = best {
            let rows = poly.iter().filter(|f| !f.contains(&v)).map(|f| [f[0], f[1], f[2], v]).collect();
            return Ok(Some((rows, None)));
        }
        // kernel point: maximize the minimum normalized signed distance to the face planes
        let planes: Vec<([f64; 3], f64)> = poly.iter().map(|f| face_plane(pts, f)).collect();
        let mut q = [0.0; 3];
        for &v in &verts {
            for k in 0..3 {
                q[k] += pts[v as usize][k] / verts.len() as f64;
            }
        }
        let mut diam: f64 = 0.0;
        for &v in &verts {
            diam = diam.max(norm(&sub(&pts[v as usize], &q)));
        }
        let (mut best_q, best_d) = deepest_point(&planes, q, 0.25 * diam, f64::INFINITY);
        if best_d <= 0.0 {
            match chebyshev_center(&planes, &best_q, diam) {
                Some((c, d)) if d > 0.0 => best_q = c,
                _ => return Ok(None),
            }
        }
        // exact verification
        let q = best_q;
        for f in poly {
            let s = orient3d_filtered(&pts[f[0] as usize], &pts[f[1] as usize], &pts[f[2] as usize], &q);
            if s != Sign::Positive {
                return Ok(None);
            }
        }
        let rows = poly.iter().map(|f| [f[0], f[1], f[2], new_id]).collect();
        Ok(Some((rows, Some(q))))
    }
}

/// The two sheets of a closed cavity boundary cut along the disk's border loop: the group of
/// each face (0 or 1), by flood fill across the edges that are not border edges. `None` unless
/// there are exactly two.
fn split_at_border(faces: &[[u32; 3]], twin: &[[usize; 3]], border: &FxHashSet<(u32, u32)>) -> Option<Vec<u8>> {
    let mut group = vec![u8::MAX; faces.len()];
    let mut ngroups = 0u8;
    for s in 0..faces.len() {
        if group[s] != u8::MAX {
            continue;
        }
        if ngroups == 2 {
            return None;
        }
        group[s] = ngroups;
        let mut stack = vec![s];
        while let Some(i) = stack.pop() {
            let f = faces[i];
            for e in 0..3 {
                if border.contains(&edge_key(f[e], f[(e + 1) % 3])) {
                    continue;
                }
                let j = twin[i][e];
                if group[j] == u8::MAX {
                    group[j] = group[i];
                    stack.push(j);
                }
            }
        }
        ngroups += 1;
    }
    (ngroups == 2).then_some(group)
}

/// The orientation of the disk `tris` in each sheet's polyhedron ([`Sheets::sign`]): opposite
/// to the sheet along every border edge. `None` when a sheet meets a border edge in both
/// directions or the border edges disagree.
fn disk_signs(tris: &[[u32; 3]], border: &FxHashSet<(u32, u32)>, faces: &[[u32; 3]], group: &[u8]) -> Option<[i8; 2]> {
    let mut dir: FxHashMap<(u32, u32), [bool; 2]> = FxHashMap::default();
    for (f, &g) in faces.iter().zip(group) {
        for e in 0..3 {
            if border.contains(&edge_key(f[e], f[(e + 1) % 3])) {
                dir.entry((f[e], f[(e + 1) % 3])).or_default()[g as usize] = true;
            }
        }
    }
    let mut sign = [0i8; 2];
    for g in 0..2 {
        for t in tris {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                if !border.contains(&edge_key(a, b)) {
                    continue;
                }
                let fab = dir.get(&(a, b)).is_some_and(|d| d[g]);
                let fba = dir.get(&(b, a)).is_some_and(|d| d[g]);
                let s = match (fab, fba) {
                    (true, false) => -1, // the sheet goes a->b, the disk must go b->a
                    (false, true) => 1,
                    _ => return None,
                };
                if sign[g] != 0 && sign[g] != s {
                    return None;
                }
                sign[g] = s;
            }
        }
    }
    Some(sign)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hilbert::SplitMix;

    /// `coplanar_overlap`: shared interiors only; a shared edge or vertex is no overlap, in
    /// any axis plane and in a tilted one.
    #[test]
    fn coplanar_overlap_needs_a_shared_interior() {
        for tilt in [0.0, 0.37] {
            let p = |x: f64, y: f64| [x, y, tilt * (x + 2.0 * y)];
            let pts = vec![p(0.0, 0.0), p(4.0, 0.0), p(0.0, 4.0), p(4.0, 4.0), p(1.0, 1.0), p(3.0, 3.0), p(-1.0, 1.0)];
            assert!(coplanar_overlap(&pts, &[0, 1, 2], &[4, 5, 1])); // crosses the diagonal
            assert!(!coplanar_overlap(&pts, &[0, 1, 2], &[1, 3, 2])); // shares the edge 1-2
            assert!(coplanar_overlap(&pts, &[0, 1, 2], &[0, 4, 2])); // inside, sharing an edge
            assert!(!coplanar_overlap(&pts, &[0, 1, 2], &[0, 2, 6])); // outside, sharing an edge
            assert!(!coplanar_overlap(&pts, &[0, 1, 2], &[5, 3, 1])); // touches at vertex 1 only
        }
    }

    /// `row_touched` on segments agrees with the plain edge-by-edge and face-by-face tests
    /// (`seg_cross_seg`, `seg_hits_tri_closed`), on grid points (many coplanar and collinear
    /// configurations) and on random ones.
    #[test]
    fn row_touched_segments_match_the_reference() {
        let mut rng = SplitMix(5);
        let reference = |pts: &[[f64; 3]], v: &[u32; 4], a: u32, b: u32| {
            let p = |x: u32| &pts[x as usize];
            EDGES.iter().any(|&[i, j]| {
                let (x, y) = (v[i], v[j]);
                !(x == a || x == b || y == a || y == b) && seg_cross_seg(p(a), p(b), p(x), p(y))
            }) || FACE_VERTS.iter().any(|f| {
                let fv = [v[f[0]], v[f[1]], v[f[2]]];
                !(fv.contains(&a) || fv.contains(&b)) && seg_hits_tri_closed(p(a), p(b), p(fv[0]), p(fv[1]), p(fv[2]))
            })
        };
        let mut hits = 0;
        for grid in [true, false] {
            let pts: Vec<[f64; 3]> = (0..40)
                .map(|_| {
                    if grid {
                        [rng.below(3) as f64, rng.below(3) as f64, rng.below(3) as f64]
                    } else {
                        [rng.unit(), rng.unit(), rng.unit()]
                    }
                })
                .collect();
            for _ in 0..20_000 {
                let mut v = [0u32; 4];
                for k in 0..4 {
                    v[k] = rng.below(pts.len()) as u32;
                }
                let (a, b) = (rng.below(pts.len()) as u32, rng.below(pts.len()) as u32);
                let distinct = |xs: &[u32]| xs.iter().enumerate().all(|(i, x)| !xs[..i].contains(x));
                if !distinct(&v) || a == b || pts[a as usize] == pts[b as usize] {
                    continue;
                }
                let want = reference(&pts, &v, a, b);
                hits += want as usize;
                assert_eq!(row_touched(&pts, &v, &[], &[(a, b)]), want, "{v:?} {a} {b}");
            }
        }
        assert!(hits > 100, "{hits}");
    }
}
