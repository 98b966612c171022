//! Interior points graded from the boundary sizes (algorithms.md §7.6, option A: edge
//! saturation as in gmsh's `edgeBasedRefinement`, ideas only).
//!
//! Size field: each surface vertex gets the mean length of its incident surface edges,
//! ignoring edges shorter than [`TetParams::short_edge_ratio`] times the longest edge of their
//! triangle (the short lateral edges of stretched transition triangles would otherwise seed a
//! needlessly fine mesh). The field is the largest one that honours these sizes and the
//! gradation, `h(x) = min_v (h_v + (g - 1)|x - v|)` over the surface vertices `v`
//! (`g` = [`TetParams::size_growth`]), evaluated exactly at the surface and recovery points by
//! a pruned k-d tree search ([`SizeField`]), which also names the site attaining it. (Interpolating the sizes along the edges of the boundary-only mesh, as
//! before, put the tiny sizes of a trailing edge on chords across the whole domain: ONERA M6
//! got 5x more points than its field asks for.) Refinement regions
//! ([`crate::size_regions`]) lower it: every size is the minimum of this field and theirs.
//!
//! Rounds: every interior edge longer than about 1.4 in size units gets evenly spaced
//! candidates; they are shuffled and Hilbert-sorted (BRIO); a candidate closer than 0.7 of its
//! size to an interior point already accepted (a hash grid of those points, bucketed by size,
//! answers first: about 3 candidates in 4 go there, before any walk) or to a vertex of its
//! conflict region is rejected; the others are inserted by constrained Bowyer–Watson (the
//! cavity never crosses a constrained face, so no boundary triangle is ever broken). An
//! accepted point gets the smallest value `h_o + (g - 1)|p - o|` over the sites `o` owning the
//! vertices of its region, and the site attaining it: an upper bound of the field, mostly its
//! value (the site owning p owns a vertex near it; on the sphere 9 % of the points get more,
//! at most 4.4 % more), with no search of the tree (which cost a third of the cavity
//! searches: with the small slope g - 1 it prunes little).

use crate::delaunay::{Inserter, Location};
use crate::flips::edge_key;
use crate::hilbert::brio_order;
use crate::recover::Constraints;
use crate::size_regions::region_size;
use crate::tds::*;
use crate::{TetError, TetParams};
use rustc_hash::FxHashSet;
use strata_predicates::{orient3d_filtered, Sign};

/// Nodal sizes of the surface vertices (0 for vertices without a usable edge).
pub fn surface_sizes(points: &[[f64; 3]], tris: &[[u32; 3]], n: usize, short_ratio: f64) -> Vec<f64> {
    let mut sum = vec![0.0f64; n];
    let mut cnt = vec![0u32; n];
    let mut seen: FxHashSet<(u32, u32)> = FxHashSet::default();
    for t in tris {
        let l: Vec<f64> =
            (0..3).map(|e| norm(&sub(&points[t[e] as usize], &points[t[(e + 1) % 3] as usize]))).collect();
        let lmax = l.iter().cloned().fold(0.0, f64::max);
        for e in 0..3 {
            if l[e] < short_ratio * lmax {
                continue;
            }
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if !seen.insert(edge_key(a, b)) {
                continue;
            }
            for v in [a, b] {
                sum[v as usize] += l[e];
                cnt[v as usize] += 1;
            }
        }
    }
    (0..n).map(|i| if cnt[i] > 0 { sum[i] / cnt[i] as f64 } else { 0.0 }).collect()
}

/// A candidate closer than this fraction of its size to an existing vertex is rejected.
const EXCLUSION: f64 = 0.7;

/// Exclusion test of a candidate `p` on one tet `t` of its conflict region, accumulating the
/// bounds of [`CavityScan`]: false as soon as a vertex of `t` is closer than `r` or a
/// constrained face of `t` (a boundary face of the region) closer than `rf`. In a Delaunay
/// mesh the nearest vertex of `p` is a vertex of its region (the tets around the tet holding
/// `p` alone missed points just inserted nearby on fanning edges).
struct CavityScan<'a> {
    /// Per vertex: its size, its site and its stamp.
    vi: &'a mut [VInfo],
    field: &'a SizeField,
    stamp: u32,
    s: f64,
    p: [f64; 3],
    r2: f64,
    rf: f64,
    /// Squared distance to the nearest region vertex.
    dv2: f64,
    /// Distance to the nearest boundary face of the region.
    df: f64,
    /// `min over the region vertices x of h_o + s|p - o|`, `o` the site owning `x` (or
    /// `h[x] + s|p - x|` when `x` has no known site): the size given to `p` (an upper bound of
    /// the field at p, mostly its value: the site owning p owns a vertex near it).
    upper: f64,
    /// The site attaining `upper`.
    upper_site: u32,
}

impl CavityScan<'_> {
    #[inline]
    fn visit(&mut self, tds: &Tetrahedralization, t: u32) -> bool {
        let p = &self.p;
        for &x in &tds.tet_v[t as usize] {
            if x == GHOST {
                continue;
            }
            let xi = &mut self.vi[x as usize];
            if xi.seen != self.stamp {
                xi.seen = self.stamp;
                let (hx, o) = (xi.h, xi.owner);
                let d = sub(&tds.points[x as usize], p);
                let d2 = dot(&d, &d);
                if d2 < self.r2 {
                    return false;
                }
                if d2 < self.dv2 {
                    self.dv2 = d2;
                }
                let u = if o != NONE { self.field.site_value(o, p) } else { hx + self.s * d2.sqrt() };
                if u < self.upper {
                    self.upper = u;
                    self.upper_site = o;
                }
            }
        }
        if tds.tet_flags[t as usize] & FLAG_FACES != 0 {
            for f in 0..4 {
                if tds.is_constrained(t, f) {
                    // the new tet on this boundary face must not be flat: p not near the face
                    let [a, b, c] = tds.face_vertices(t, f);
                    let d = point_triangle_dist(
                        p,
                        &tds.points[a as usize],
                        &tds.points[b as usize],
                        &tds.points[c as usize],
                    );
                    if d < self.rf {
                        return false;
                    }
                    self.df = self.df.min(d);
                }
            }
        }
        true
    }
}

/// Per-vertex data of [`refine`], side by side so that the cavity scan reads one cache line
/// per vertex: the size, the site of the field attaining it ([`NONE`]: unknown), the stamp of
/// the last [`CavityScan`] that looked at the vertex.
#[derive(Clone, Copy, Debug)]
struct VInfo {
    h: f64,
    owner: u32,
    seen: u32,
}

/// Euclidean distance from `p` to the closed triangle `abc`
/// ([`strata_mesh::geom::closest_point_on_triangle`]).
pub fn point_triangle_dist(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> f64 {
    let q = strata_mesh::geom::closest_point_on_triangle(*p, *a, *b, *c);
    norm(&sub(p, &q))
}

/// The interior points (refinement points and interior recovery Steiner points) bucketed by
/// their size: point `x` of size `h_x` in `[2^L, 2^(L+1))` goes to the cell of side `2^(L+1)`
/// of level `L` that holds it. A candidate at distance `r` from `x` then finds `x` among the
/// cells of its level that meet the ball of radius `r` (a few cells as long as `r` is below
/// the cell side). A cheap prefilter of the exclusion test: a candidate too close to one of
/// these points is dropped without a walk or a cavity search (most candidates are: they sit on
/// the edges fanning out of the same vertex). Surface points are not in it (a point across a
/// thin wall must not exclude a candidate; the cavity scan tests the surface vertices it sees).
struct PointGrid {
    /// Packed `(level, cell)` key ([`grid_key`]) -> last entry of the cell, the entries of a
    /// cell chained through `next`.
    cells: rustc_hash::FxHashMap<u64, u32>,
    /// Entries in insertion order: coordinates (beside the chain, so that a query reads them
    /// in the order the nearby points were inserted) and the previous entry of the same cell.
    pts: Vec<[f64; 3]>,
    next: Vec<u32>,
    /// Range of the levels present.
    levels: (i32, i32),
}

/// Level of size `h` in [`PointGrid`] (`h` positive and finite).
#[inline]
fn grid_level(h: f64) -> i32 {
    (h.log2().floor() as i32).clamp(-1000, 1000)
}

#[inline]
fn grid_cell(p: &[f64; 3], side: f64) -> [i64; 3] {
    // saturating casts: far out of range cells merge, which only slows a query down
    [(p[0] / side).floor() as i64, (p[1] / side).floor() as i64, (p[2] / side).floor() as i64]
}

/// The hash key of cell `c` of level `l`: the cell coordinates modulo 2^19 and the level
/// modulo 2^7 (distinct cells that share a key share a chain, which only slows a query down:
/// every entry is tested by its distance).
#[inline]
fn grid_key(l: i32, c: [i64; 3]) -> u64 {
    const M: u64 = (1 << 19) - 1;
    ((l as u64) & 0x7f) << 57 | (c[0] as u64 & M) << 38 | (c[1] as u64 & M) << 19 | (c[2] as u64 & M)
}

#[inline]
fn level_side(l: i32) -> f64 {
    2f64.powi(l + 1)
}

impl PointGrid {
    fn new() -> Self {
        PointGrid { cells: Default::default(), pts: Vec::new(), next: Vec::new(), levels: (i32::MAX, i32::MIN) }
    }

    /// Adds a point at `p` with size `h` (ignored unless `h` is positive and finite).
    fn insert(&mut self, p: &[f64; 3], h: f64) {
        if !(h > 0.0 && h.is_finite()) {
            return;
        }
        let l = grid_level(h);
        self.levels = (self.levels.0.min(l), self.levels.1.max(l));
        let e = self.pts.len() as u32;
        let head = self.cells.entry(grid_key(l, grid_cell(p, level_side(l)))).or_insert(NONE);
        self.next.push(*head);
        self.pts.push(*p);
        *head = e;
    }

    /// True when a point of size in `[hlo, hhi]` lies strictly closer than `r` to `p` (also
    /// true for some other points closer than `r`).
    fn any_within(&self, p: &[f64; 3], r: f64, hlo: f64, hhi: f64) -> bool {
        if r.is_nan() || r <= 0.0 || self.levels.0 > self.levels.1 {
            return false;
        }
        let l0 = if hlo > 0.0 { grid_level(hlo).max(self.levels.0) } else { self.levels.0 };
        let l1 = if hhi.is_finite() { grid_level(hhi).min(self.levels.1) } else { self.levels.1 };
        let r2 = r * r;
        for l in l0..=l1 {
            let side = level_side(l);
            let lo = grid_cell(&[p[0] - r, p[1] - r, p[2] - r], side);
            let hi = grid_cell(&[p[0] + r, p[1] + r, p[2] + r], side);
            if (0..3).any(|k| hi[k].saturating_sub(lo[k]) > 3) {
                continue; // a point this much smaller than its neighbours: the cavity scan decides
            }
            for i in lo[0]..=hi[0] {
                for j in lo[1]..=hi[1] {
                    for k in lo[2]..=hi[2] {
                        let Some(&head) = self.cells.get(&grid_key(l, [i, j, k])) else { continue };
                        let mut x = head;
                        while x != NONE {
                            let d = sub(&self.pts[x as usize], p);
                            if dot(&d, &d) < r2 {
                                return true;
                            }
                            x = self.next[x as usize];
                        }
                    }
                }
            }
        }
        false
    }
}

/// Local vertex numbers of a cavity boundary above this go to the hash table of [`Inserter`]
/// instead of the directed edge table of [`Lean`] (`MAX_LOCAL^2` entries).
const LOCAL_BITS: u32 = 6;
const MAX_LOCAL: u32 = 1 << LOCAL_BITS;
const ETAB_LEN: usize = 1 << (2 * LOCAL_BITS);

/// Index of the directed edge between local vertices `a` and `b` (both `< MAX_LOCAL`).
#[inline(always)]
fn etab_index(a: u32, b: u32) -> usize {
    (((a as usize) << LOCAL_BITS) | b as usize) & (ETAB_LEN - 1)
}

/// The commit of a constrained Bowyer–Watson insertion of one refinement point, leaner than
/// the general [`Tetrahedralization::commit_cavity`] it mirrors (same new tets in the same
/// slots, same links, same `vertex_tet` updates: the same mesh, slot for slot), on the region
/// [`Tetrahedralization::find_cavity`] left in the [`Inserter`]: the cavity is star-shaped
/// from `p` when every boundary face sees `p` strictly (the test of `repair_cavity`'s first
/// pass); then it is filled at once, the new tets linked through a table of directed boundary
/// edges over small local vertex numbers (no hashing; each edge of the closed, oriented
/// boundary appears once in each direction), as in [`crate::bulk`]. A cavity that is not
/// star-shaped (rare) goes to [`Tetrahedralization::commit_cavity`], whose repair shrinks it.
#[derive(Default)]
struct Lean {
    /// The boundary faces in fill order: the new tet (the cavity tet with slot `f` replaced by
    /// the point), the outer face, `f`, constrained.
    bnd: Vec<([u32; 4], u32, u8, bool)>,
    /// Local numbers of the boundary faces' vertices (in [`FACE_VERTS`] order).
    loc: Vec<[u32; 3]>,
    new_tets: Vec<u32>,
    etab: Vec<u32>,
    /// Per-vertex stamp and local number of the current boundary.
    vloc: Vec<(u32, u32)>,
    stamp: u32,
}

impl Lean {
    /// Inserts `pi` into the region of the last [`Tetrahedralization::find_cavity`] (from
    /// `t0`, constrained, held by `ins`): `Ok(true)` with
    /// the new tets in `self.new_tets`, `Ok(false)` (mesh unchanged) when `t0` would have to
    /// go, as [`Tetrahedralization::commit_cavity`].
    #[inline(never)]
    fn commit(&mut self, tds: &mut Tetrahedralization, pi: u32, t0: u32, ins: &mut Inserter) -> Result<bool, TetError> {
        let in_cav = ins.marks.0;
        self.bnd.clear();
        self.loc.clear();
        // local numbers of the boundary vertices, given as the faces are collected
        if self.vloc.len() < tds.points.len() {
            self.vloc.resize(tds.points.len(), (0, 0));
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.vloc.iter_mut().for_each(|x| *x = (0, 0));
            self.stamp = 1;
        }
        let stamp = self.stamp;
        let mut nloc = 0u32;
        let mut star = true;
        'scan: for &t in &ins.cavity {
            let v = tds.tet_v[t as usize];
            if v.contains(&GHOST) {
                star = false;
                break;
            }
            let (adj, fl) = (tds.tet_adj[t as usize], tds.tet_flags[t as usize]);
            for f in 0..4 {
                let q = adj[f];
                if tds.mark[ptet(q) as usize] == in_cav {
                    continue;
                }
                let w: [u32; 4] = std::array::from_fn(|k| if k == f { pi } else { v[k] });
                let c = |k: usize| &tds.points[w[k] as usize];
                if orient3d_filtered(c(0), c(1), c(2), c(3)) != Sign::Positive {
                    star = false;
                    break 'scan;
                }
                self.bnd.push((w, q, f as u8, fl & (1 << f) != 0));
                let fv = FACE_VERTS[f];
                let mut l = [0u32; 3];
                for i in 0..3 {
                    let e = &mut self.vloc[w[fv[i]] as usize];
                    if e.0 != stamp {
                        *e = (stamp, nloc);
                        nloc += 1;
                    }
                    l[i] = e.1;
                }
                self.loc.push(l);
            }
        }
        if !star {
            // the general path: the same region, repaired
            if !tds.commit_cavity(pi, t0, ins, true)? {
                return Ok(false);
            }
            self.new_tets.clear();
            self.new_tets.extend_from_slice(ins.new_tets());
            return Ok(true);
        }
        ins.num_cavity_tets += ins.cavity.len() as u64;
        for &t in &ins.cavity {
            tds.release(t);
        }
        // the new tets, in the order and slots of `fill_cavity` (`Tetrahedralization::alloc`)
        self.new_tets.clear();
        for &(w, q, f, cons) in &self.bnd {
            let nt = match tds.free.pop() {
                Some(nt) => {
                    let i = nt as usize;
                    tds.tet_v[i] = w;
                    tds.tet_flags[i] = 0;
                    nt
                }
                None => tds.alloc(w)?,
            };
            tds.mark[nt as usize] = 0;
            tds.link(nt, f as usize, ptet(q), pface(q));
            if cons {
                tds.tet_flags[nt as usize] |= 1 << f;
            }
            for &x in &w {
                tds.vertex_tet[x as usize] = nt;
            }
            self.new_tets.push(nt);
        }
        // the faces through pi: the edge (fv[i], fv[i + 1]) of the boundary face lies on the
        // new tet's face opposite fv[i + 2]; its neighbour has the reverse directed edge
        if nloc <= MAX_LOCAL {
            if self.etab.len() != ETAB_LEN {
                self.etab = vec![NONE; ETAB_LEN];
            }
            let mut open = 0i64;
            let mut dup = false;
            for (k, &(_, _, f, _)) in self.bnd.iter().enumerate() {
                let nt = self.new_tets[k];
                let fv = FACE_VERTS[f as usize];
                let l = self.loc[k];
                for i in 0..3 {
                    let (a, b) = (l[i], l[(i + 1) % 3]);
                    let j = fv[(i + 2) % 3];
                    let r = etab_index(b, a);
                    let other = self.etab[r];
                    if other != NONE {
                        self.etab[r] = NONE;
                        open -= 1;
                        tds.link(nt, j, ptet(other), pface(other));
                    } else {
                        let e = &mut self.etab[etab_index(a, b)];
                        dup |= *e != NONE;
                        *e = pack(nt, j);
                        open += 1;
                    }
                }
            }
            if open != 0 || dup {
                self.etab.iter_mut().for_each(|e| *e = NONE);
                return Err(TetError::Internal("cavity boundary is not a closed surface"));
            }
        } else {
            ins.edge_map.clear(self.bnd.len() * 3 / 2 + 8);
            for (k, &(w, _, f, _)) in self.bnd.iter().enumerate() {
                let nt = self.new_tets[k];
                for j in 0..4 {
                    if j == f as usize {
                        continue;
                    }
                    let (a, b) = other_two(f as usize, j);
                    let (x, y) = (w[a], w[b]);
                    let key = if x < y { ((x as u64) << 32) | y as u64 } else { ((y as u64) << 32) | x as u64 };
                    if let Some(other) = ins.edge_map.take_or_insert(key, pack(nt, j)) {
                        tds.link(nt, j, ptet(other), pface(other));
                    }
                }
            }
            if !ins.edge_map.is_empty() {
                return Err(TetError::Internal("cavity boundary is not a closed surface"));
            }
        }
        ins.hint = *self.new_tets.last().unwrap_or(&ins.hint);
        Ok(true)
    }
}

/// Most pieces a long edge is cut into per round: a very long edge is split again in later
/// rounds (evenly spaced points far beyond the local size mostly fell within the exclusion
/// distance of the points inserted on the edges fanning out of the same vertex: ONERA M6 had
/// 7 candidates per inserted point with 64).
const MAX_SEGMENTS: usize = 4;

/// A candidate closer than this fraction of its size to a boundary face of its conflict
/// region is rejected (the tet on that face would be flat).
const FACE_EXCLUSION: f64 = 0.5;

/// Edges longer than this many times the mean size of their ends get candidates.
const LONG_EDGE: f64 = 1.4;

/// Leaf size of the [`SizeField`] tree.
const KD_LEAF: usize = 8;

/// `h(x) = min_v (h_v + s |x - v|)` over weighted sites `(v, h_v)`, with `s = g - 1 >= 0`: a
/// k-d tree (median splits, boxes and the smallest `h_v` per node) searched depth first,
/// nearest child first, pruning a node when `min h + s * dist(x, box)` cannot beat the best.
pub struct SizeField {
    pts: Vec<[f64; 3]>,
    h: Vec<f64>,
    /// Nodes: `(lo, hi, min h, first, end, children)`; `children == [0, 0]` for a leaf
    /// holding `pts[first..end]`.
    nodes: Vec<([f64; 3], [f64; 3], f64, u32, u32, [u32; 2])>,
    slope: f64,
    /// Site id of each input point ([`NONE`] for an ignored one).
    site_of: Vec<u32>,
}

impl SizeField {
    /// The field of the sites `pts` with sizes `h` (sites with `h <= 0` or non-finite are
    /// ignored) and gradation slope `slope = g - 1`.
    pub fn new(pts: &[[f64; 3]], h: &[f64], slope: f64) -> Self {
        let mut idx: Vec<u32> =
            (0..pts.len() as u32).filter(|&i| h[i as usize] > 0.0 && h[i as usize].is_finite()).collect();
        let mut f = SizeField {
            pts: Vec::new(),
            h: Vec::new(),
            nodes: Vec::new(),
            slope: slope.max(0.0),
            site_of: vec![NONE; pts.len()],
        };
        if !idx.is_empty() {
            f.build(&mut idx, pts, h, 0);
        }
        for (k, &i) in idx.iter().enumerate() {
            f.site_of[i as usize] = k as u32;
        }
        // store the sites in tree order so that leaves are contiguous
        f.pts = idx.iter().map(|&i| pts[i as usize]).collect();
        f.h = idx.iter().map(|&i| h[i as usize]).collect();
        f
    }

    fn build(&mut self, idx: &mut [u32], pts: &[[f64; 3]], h: &[f64], first: usize) -> u32 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut hmin = f64::INFINITY;
        for &i in idx.iter() {
            let p = pts[i as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            hmin = hmin.min(h[i as usize]);
        }
        let id = self.nodes.len() as u32;
        self.nodes.push((lo, hi, hmin, first as u32, (first + idx.len()) as u32, [0, 0]));
        if idx.len() > KD_LEAF {
            let axis = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap_or(0);
            let mid = idx.len() / 2;
            idx.select_nth_unstable_by(mid, |&a, &b| {
                pts[a as usize][axis].total_cmp(&pts[b as usize][axis]).then(a.cmp(&b))
            });
            let (l, r) = idx.split_at_mut(mid);
            let cl = self.build(l, pts, h, first);
            let cr = self.build(r, pts, h, first + mid);
            self.nodes[id as usize].5 = [cl, cr];
        }
        id
    }

    /// Squared distance from `x` to the box of node `n`.
    #[inline]
    fn box_dist2(&self, n: usize, x: &[f64; 3]) -> f64 {
        let (lo, hi) = (self.nodes[n].0, self.nodes[n].1);
        let mut d2 = 0.0;
        for k in 0..3 {
            let e = (lo[k] - x[k]).max(x[k] - hi[k]).max(0.0);
            d2 += e * e;
        }
        d2
    }

    /// `min(upper, h(x))`: `upper` is any known upper bound of `h(x)` (it speeds up the
    /// search; pass infinity when there is none).
    pub fn eval(&self, x: &[f64; 3], upper: f64) -> f64 {
        self.eval_site(x, upper).0
    }

    /// The number of sites (their ids for [`Self::site_value`] are `0..num_sites()`).
    pub fn num_sites(&self) -> usize {
        self.pts.len()
    }

    /// `h_v + s|x - v|` for site `v` (an upper bound of `h(x)`).
    #[inline]
    pub fn site_value(&self, v: u32, x: &[f64; 3]) -> f64 {
        self.h[v as usize] + self.slope * norm(&sub(&self.pts[v as usize], x))
    }

    /// `(min(upper, h(x)), site)`: the site attaining `h(x)` when it is below `upper`,
    /// [`NONE`] otherwise.
    pub fn eval_site(&self, x: &[f64; 3], upper: f64) -> (f64, u32) {
        let mut best = upper;
        let mut site = NONE;
        if self.nodes.is_empty() {
            return (best, site);
        }
        // `h + s d < best` is tested on squares first (no square root): `s^2 d^2` above
        // `(best - h)^2 (1 + PRUNE_SLACK)` means `h + s d` is above `best` beyond any rounding,
        // so only sites that may win are evaluated, by the exact expression
        let s2 = self.slope * self.slope;
        let beyond = |gap: f64, d2: f64| gap <= 0.0 || s2 * d2 >= gap * gap * (1.0 + PRUNE_SLACK);
        // depth first, nearer child first: the nearer child is visited next without a trip
        // through the stack, the farther one waits there with its box distance (each box
        // distance is computed once)
        let mut stack = [(0u32, 0.0f64); 64];
        let mut sp = 0usize;
        let mut cur = Some((0u32, self.box_dist2(0, x)));
        loop {
            let (n, d2) = match cur.take() {
                Some(c) => c,
                None if sp > 0 => {
                    sp -= 1;
                    stack[sp]
                }
                None => break,
            };
            let node = &self.nodes[n as usize];
            // (again: the best may have dropped since it was pushed)
            if beyond(best - node.2, d2) {
                continue;
            }
            if node.5 == [0, 0] || sp + 1 > stack.len() {
                for i in node.3 as usize..node.4 as usize {
                    let d = sub(&self.pts[i], x);
                    let d2 = dot(&d, &d);
                    if beyond(best - self.h[i], d2) {
                        continue;
                    }
                    let v = self.h[i] + self.slope * d2.sqrt();
                    if v < best {
                        best = v;
                        site = i as u32;
                    }
                }
                continue;
            }
            // the children that may hold a winner, the nearer box searched first
            let [a, b] = node.5;
            let (da, db) = (self.box_dist2(a as usize, x), self.box_dist2(b as usize, x));
            let (first, df, second, ds) = if da <= db { (a, da, b, db) } else { (b, db, a, da) };
            if !beyond(best - self.nodes[second as usize].2, ds) {
                stack[sp] = (second, ds);
                sp += 1;
            }
            if !beyond(best - self.nodes[first as usize].2, df) {
                cur = Some((first, df));
            }
        }
        (best, site)
    }
}

/// Relative slack of the squared pruning test of [`SizeField::eval_site`] (far above the
/// rounding of the squares, far below any meaningful size difference).
const PRUNE_SLACK: f64 = 1e-9;

/// The graded size field of the surface `(points, tris)` and its value `h_v` at every surface
/// point (the surface sizes of [`surface_sizes`] graded by [`TetParams::size_growth`]), and the
/// largest surface size.
fn size_field(points: &[[f64; 3]], tris: &[[u32; 3]], params: &TetParams) -> (SizeField, Vec<f64>, Vec<u32>, f64) {
    let g = params.size_growth.max(1.0 + 1e-6);
    let n = points.len();
    let mut h = surface_sizes(points, tris, n, params.short_edge_ratio);
    let hmax = h.iter().cloned().fold(0.0, f64::max);
    let field = SizeField::new(points, &h, g - 1.0);
    let mut owner = vec![NONE; n];
    for (i, x) in h.iter_mut().enumerate() {
        let (v, o) = field.eval_site(&points[i], if *x > 0.0 { *x } else { hmax });
        // not beaten: a site of its own (h > 0) attains it
        owner[i] = if o == NONE && *x > 0.0 { field.site_of[i] } else { o };
        *x = v.min(region_size(&params.regions, g - 1.0, &points[i]));
    }
    (field, h, owner, hmax)
}

/// The nodal sizes `h_v` that [`refine`] uses at the surface points `points` of the closed
/// surface `tris` (the graded field of [`SizeField`] at each point), e.g. to give another
/// mesher the same sizing.
pub fn nodal_sizes(points: &[[f64; 3]], tris: &[[u32; 3]], params: &TetParams) -> Vec<f64> {
    size_field(points, tris, params).1
}

/// Runs the edge-saturation refinement on the carved tetrahedralization.
pub fn refine(
    tds: &mut Tetrahedralization,
    cons: &Constraints,
    n_surf: usize,
    params: &TetParams,
    ins: &mut Inserter,
) -> Result<(), TetError> {
    let g = params.size_growth.max(1.0 + 1e-6);
    let (field, mut h, mut owner, hmax) = size_field(&tds.points[..n_surf], &cons.tris, params);
    // the 8 box corners and recovery Steiner points: the field's value (large)
    for i in n_surf..tds.points.len() {
        let (v, o) = field.eval_site(&tds.points[i], hmax);
        h.push(v.min(region_size(&params.regions, g - 1.0, &tds.points[i])));
        owner.push(o);
    }
    let mut vi: Vec<VInfo> = h.iter().zip(&owner).map(|(&h, &owner)| VInfo { h, owner, seen: 0 }).collect();
    drop((h, owner));
    let mut stamp = 0u32;
    let mut lean = Lean::default();
    // interior points present now (recovery Steiner points in the domain)
    let mut grid = PointGrid::new();
    {
        let mut inside = vec![false; tds.points.len()];
        for t in tds.finite_tets() {
            if tds.tet_flags[t as usize] & FLAG_EXTERIOR == 0 {
                for &x in &tds.tet_v[t as usize] {
                    inside[x as usize] = true;
                }
            }
        }
        for i in n_surf..tds.points.len() {
            if inside[i] {
                grid.insert(&tds.points[i], vi[i].h);
            }
        }
    }
    let s = g - 1.0;
    let surf_edges: FxHashSet<(u32, u32)> =
        cons.tris.iter().flat_map(|t| (0..3).map(move |e| edge_key(t[e], t[(e + 1) % 3]))).collect();
    let budget_pts = params.max_interior_points;
    let mut fresh: Option<Vec<u32>> = None;
    let mut seen: FxHashSet<(u32, u32)> = FxHashSet::default();
    let mut added = 0usize;
    for round in 0..40 {
        // candidates from interior edges (deduplicated by sorting, deterministic order)
        // (round 0 scans every tet, later rounds the tets created by the previous one: the
        // long edges of the others had their candidates, rejected for a vertex or face that
        // is still there)
        let mut edges: Vec<(u32, u32, u32)> = Vec::new();
        let scan: Vec<u32> = match fresh.take() {
            None => (0..tds.tet_v.len() as u32).collect(),
            Some(f) => {
                // the live tets among those created in the last round, once each (a tet
                // slot freed and reused again is listed twice)
                let m = tds.new_mark();
                let mut out = Vec::with_capacity(f.len());
                for t in f {
                    if tds.is_live(t) && tds.mark[t as usize] != m {
                        tds.mark[t as usize] = m;
                        out.push(t);
                    }
                }
                out
            }
        };
        let mut next_fresh: Vec<u32> = Vec::new();
        // long edges, each once, in scan order (deterministic)
        seen.clear();
        for t in scan {
            if !tds.is_live(t) || tds.tet_flags[t as usize] & FLAG_EXTERIOR != 0 || tds.is_ghost(t) {
                continue;
            }
            let v = tds.tet_v[t as usize];
            for [i, j] in EDGES {
                let (a, b) = edge_key(v[i], v[j]);
                let d = sub(&tds.points[a as usize], &tds.points[b as usize]);
                let lim = LONG_EDGE * 0.5 * (vi[a as usize].h + vi[b as usize].h);
                if dot(&d, &d) > lim * lim && seen.insert((a, b)) {
                    edges.push((a, b, t));
                }
            }
        }
        let mut cand: Vec<([f64; 3], u32, u32, u32)> = Vec::new();
        for &(a, b, t) in &edges {
            if surf_edges.contains(&(a, b)) {
                continue;
            }
            let (pa, pb) = (tds.points[a as usize], tds.points[b as usize]);
            let (ha, hb) = (vi[a as usize].h, vi[b as usize].h);
            let l = norm(&sub(&pa, &pb)) * 2.0 / (ha + hb);
            // a short chord between two surface vertices hugs the (curved) surface: points on
            // it would make slivers against the boundary
            if (a as usize) < n_surf && (b as usize) < n_surf && norm(&sub(&pa, &pb)) < 3.0 * ha.min(hb) {
                continue;
            }
            let m = (l.round() as usize).clamp(2, MAX_SEGMENTS);
            for s in 1..m {
                let s = s as f64 / m as f64;
                let p = [pa[0] + s * (pb[0] - pa[0]), pa[1] + s * (pb[1] - pa[1]), pa[2] + s * (pb[2] - pa[2])];
                cand.push((p, t, a, b));
            }
        }
        if cand.is_empty() {
            break;
        }
        let cpts: Vec<[f64; 3]> = cand.iter().map(|c| c.0).collect();
        // the candidates in insertion order, read sequentially (read through the order, they
        // were a cache miss each)
        let cand: Vec<([f64; 3], u32, u32, u32)> =
            brio_order(&cpts, 0xabc0 + round as u64).iter().map(|&ci| cand[ci as usize]).collect();
        drop(cpts);
        let mut inserted = 0usize;
        for &(p, t_hint, ea, eb) in &cand {
            if added >= budget_pts {
                break;
            }
            // prefilter: the ends of the candidate's edge bound the field at p
            // (h[x] - s|p-x| <= h(p) <= h[x] + s|p-x|); a grid point closer than EXCLUSION
            // times the lower bound excludes it for sure
            {
                let (pa, pb) = (&tds.points[ea as usize], &tds.points[eb as usize]);
                let (da, db) = (norm(&sub(pa, &p)), norm(&sub(pb, &p)));
                let (ha, hb) = (vi[ea as usize].h, vi[eb as usize].h);
                let lower = (ha - s * da).max(hb - s * db);
                let upper = (ha + s * da).min(hb + s * db);
                let r = EXCLUSION * lower;
                if r > 0.0 && grid.any_within(&p, r, lower - s * r, upper + s * r) {
                    continue;
                }
            }
            // the tet the candidate's edge came from, while it still has that edge, holds the
            // candidate on its edge (up to rounding, which the star-shaped repair of the
            // cavity absorbs): no walk. Otherwise walk from a tet at the edge's first end.
            let t0 = if tds.is_live(t_hint) && {
                let v = &tds.tet_v[t_hint as usize];
                v.contains(&ea) && v.contains(&eb)
            } {
                t_hint
            } else {
                // from a tet at an end of the candidate's edge (the candidate is a fraction of
                // the edge away from it), else from the last insertion
                let start = tds.vertex_tet[ea as usize];
                let start = if start != NONE && tds.is_live(start) { start } else { ins.hint };
                match tds.locate_counted(&p, start, &mut ins.rng) {
                    Ok((Location::Tet(t), steps)) => {
                        ins.num_walk_steps += steps as u64;
                        t
                    }
                    Ok((Location::Vertex(_), _)) => continue,
                    Err(TetError::BudgetExceeded { .. }) => continue,
                    Err(e) => return Err(e),
                }
            };
            ins.hint = t0;
            if tds.is_ghost(t0) || tds.tet_flags[t0 as usize] & FLAG_EXTERIOR != 0 {
                continue;
            }
            // exclusion: no vertex of the conflict region closer than EXCLUSION * hq and no
            // boundary face closer than FACE_EXCLUSION * hq, hq the field at p; the
            // region's vertices x bound it (the field is (g-1)-Lipschitz):
            // h[x] - (g-1)|p-x| <= hq <= h[x] + (g-1)|p-x|, so most rejections need no field
            // evaluation
            let mut lower = 0.0f64;
            for &x in &tds.tet_v[t0 as usize] {
                if x != GHOST {
                    lower = lower.max(vi[x as usize].h - s * norm(&sub(&tds.points[x as usize], &p)));
                }
            }
            let id = tds.points.len() as u32;
            tds.points.push(p);
            tds.vertex_tet.push(NONE);
            // one walk over the conflict region: the exclusion tests as it grows, then the
            // insertion of the same region (no second search)
            let r = EXCLUSION * lower;
            stamp = stamp.wrapping_add(1);
            if stamp == 0 {
                vi.iter_mut().for_each(|x| x.seen = 0);
                stamp = 1;
            }
            let mut scan = CavityScan {
                vi: &mut vi,
                field: &field,
                stamp,
                s,
                p,
                r2: r * r,
                rf: FACE_EXCLUSION * lower,
                dv2: f64::INFINITY,
                df: f64::INFINITY,
                upper: f64::INFINITY,
                upper_site: NONE,
            };
            let found = tds.find_cavity(id, t0, ins, true, &mut |tds, t| scan.visit(tds, t));
            // the size of p: the bound its region's vertices give (no field evaluation; on
            // the sphere 9 % of the values are above the exact field, by at most 4.4 %)
            let hq = if found {
                let (dv, df) = (scan.dv2.sqrt(), scan.df);
                let hq = scan.upper.min(region_size(&params.regions, s, &p));
                (hq.is_finite() && dv >= EXCLUSION * hq && df >= FACE_EXCLUSION * hq).then_some((hq, scan.upper_site))
            } else {
                None
            };
            let Some((hq, o)) = hq else {
                tds.points.pop();
                tds.vertex_tet.pop();
                continue;
            };
            if lean.commit(tds, id, t0, ins)? {
                next_fresh.extend_from_slice(&lean.new_tets);
                grid.insert(&p, hq);
                vi.push(VInfo { h: hq, owner: o, seen: 0 });
                inserted += 1;
                added += 1;
            } else {
                tds.points.pop();
                tds.vertex_tet.pop();
            }
        }
        // stop when only the stubborn (always too close) candidates are left
        params.progress.report("fill: refinement points", added as u64, 0);
        if inserted == 0 || added >= budget_pts || (round >= 4 && inserted * 200 < cand.len()) {
            break;
        }
        fresh = Some(next_fresh);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hilbert::SplitMix;

    fn brute(pts: &[[f64; 3]], h: &[f64], s: f64, x: &[f64; 3]) -> f64 {
        pts.iter()
            .zip(h)
            .filter(|(_, &hv)| hv > 0.0)
            .map(|(p, &hv)| hv + s * norm(&sub(p, x)))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn eval_site_is_exact_and_names_the_site() {
        let mut rng = SplitMix(7);
        let pts: Vec<[f64; 3]> = (0..500).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
        let h: Vec<f64> = (0..500).map(|i| if i % 17 == 0 { 0.0 } else { 0.01 + 0.1 * rng.unit() }).collect();
        let f = SizeField::new(&pts, &h, 0.2);
        for _ in 0..200 {
            let x = [3.0 * rng.unit() - 1.0, 3.0 * rng.unit() - 1.0, 3.0 * rng.unit() - 1.0];
            let want = brute(&pts, &h, 0.2, &x);
            let (v, site) = f.eval_site(&x, f64::INFINITY);
            assert_eq!(v, want);
            assert_ne!(site, NONE);
            assert_eq!(f.site_value(site, &x), v);
            // an upper bound attained by a site: the same value, the site may stay unnamed
            let (v2, s2) = f.eval_site(&x, f.site_value(site, &x));
            assert_eq!(v2, want);
            assert!(s2 == NONE || f.site_value(s2, &x) == want);
            // ignored sites have no id
            assert_eq!(f.site_of[0], NONE);
            assert_ne!(f.site_of[1], NONE);
        }
    }

    #[test]
    fn point_grid_finds_every_close_point() {
        let mut rng = SplitMix(11);
        let s = 0.2;
        let n = 2000;
        let pts: Vec<[f64; 3]> = (0..n).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
        // sizes spanning several levels, 0 for some (never inserted)
        let h: Vec<f64> = (0..n).map(|i| if i % 50 == 0 { 0.0 } else { 0.002 * 2f64.powf(6.0 * rng.unit()) }).collect();
        let mut g = PointGrid::new();
        for i in 0..n {
            g.insert(&pts[i], h[i]);
        }
        for _ in 0..2000 {
            let p = [rng.unit(), rng.unit(), rng.unit()];
            let hp = 0.002 * 2f64.powf(6.0 * rng.unit());
            let r = EXCLUSION * hp;
            let (lo, hi) = (hp - s * r, hp + s * r);
            let got = g.any_within(&p, r, lo, hi);
            let close = (0..n).any(|i| h[i] >= lo && h[i] <= hi && norm(&sub(&pts[i], &p)) < r);
            // every close point of a size in range is found; a hit is always a real close point
            if close {
                assert!(got);
            }
            if got {
                assert!((0..n).any(|i| h[i] > 0.0 && norm(&sub(&pts[i], &p)) < r));
            }
        }
        assert!(!g.any_within(&[0.5; 3], 0.0, 0.1, 0.2));
        assert!(!PointGrid::new().any_within(&[0.5; 3], 1.0, 0.1, 0.2));
    }
}
