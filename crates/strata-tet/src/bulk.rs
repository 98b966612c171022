//! Bulk (unconstrained) Delaunay construction over flat tet arrays.
//!
//! The same algorithm as [`crate::delaunay`] (visibility walk, Bowyer–Watson cavity, exact and
//! symbolically perturbed predicates), so the result is the same triangulation (the perturbed
//! Delaunay triangulation is unique), but tuned for building from scratch, after HXT
//! (C. Marot, J. Pellerin, J.-F. Remacle, "One machine, one minute, three billion
//! tetrahedra", IJNME 117(9), 2019, doi:10.1002/nme.5987):
//!
//! * a tet's four vertices and its four neighbour faces are 16-byte aligned rows of two
//!   arrays (one cache line each), its cavity mark one byte of a third; the vertex and
//!   neighbour arrays become [`Tetrahedralization::tet_v`] and `tet_adj` as they are, so there
//!   is no copy (and no second allocation) at the end;
//! * the cavity search (breadth first over the cavity list) collects the boundary faces as it
//!   goes, branch-free on the outcome of each conflict test (each tested face is written to
//!   both the cavity list and the boundary list, one count advances); the marks it sets
//!   (in cavity / rejected) are cleared as the new tets are linked;
//! * the static insphere determinant is evaluated on four-wide AVX2 registers when the CPU
//!   has them ([`avx`]; the insertion loop is compiled twice, one run-time check), with the
//!   same value as the scalar expression, so the same signs either way;
//! * the new tets take the cavity's slots first;
//! * the new tets are linked through a table of directed boundary edges indexed by small local
//!   vertex numbers (each boundary edge appears once in each direction on the closed, oriented
//!   cavity boundary), without hashing; the numbering is branch-free and the 16 KiB table is
//!   emptied as it is read, so it stays in L1;
//! * a static floating-point filter (Shewchuk's error bound, with the permanent bounded once by
//!   the bounding box, see [`StaticBounds`]) runs in front of the semi-static filters of
//!   [`crate::filters`] and the exact predicates;
//! * the walk does not re-test the face it just crossed, and starts from the last new tet.
//!
//! The slot arrays become the [`Tetrahedralization`] arrays at the end, in place.

use crate::delaunay::{Inserter, Location};
use crate::filters::insphere_filter;
use crate::hilbert::SplitMix;
use crate::tds::*;
use crate::TetError;
use strata_predicates::orient3d_with_static_bound;
use strata_predicates::{insphere_sos, orient3d, Sign};

/// [`Kernel::marks`]: a free slot.
const DEAD: u8 = 3;
/// [`Kernel::marks`]: in the current cavity.
const IN_CAV: u8 = 1;
/// [`Kernel::marks`]: tested against the current point, not in conflict.
const REJECTED: u8 = 2;

/// Cavities with more boundary vertices than this link through the hash table of
/// [`Inserter`] instead of the directed edge table (which has `n^2` entries).
const MAX_LOCAL: u32 = 1 << LOCAL_BITS;
const LOCAL_BITS: u32 = 6;
const ETAB_LEN: usize = 1 << (2 * LOCAL_BITS);

/// One face of the cavity boundary: the new tet `w` (the old tet with slot `f` replaced by the
/// new point), the outer neighbour face `q`, the local numbers of `w`'s vertices, and the new
/// tet's slot `t`.
#[derive(Clone, Copy, Debug)]
struct Bnd {
    w: [u32; 4],
    /// Local numbers of the face's vertices, in the order of [`FACE_VERTS`]`[f]`.
    loc: [u32; 3],
    q: u32,
    f: u32,
    /// The new tet's slot.
    t: u32,
}

const BND0: Bnd = Bnd { w: [0; 4], loc: [0; 3], q: 0, f: 0, t: 0 };

const EPS: f64 = f64::EPSILON * 0.5; // 2^-53, Shewchuk's epsilon
const O3D_BOUND_A: f64 = (7.0 + 56.0 * EPS) * EPS;
const ISP_BOUND_A: f64 = (16.0 + 224.0 * EPS) * EPS;

/// Static error bounds for the orient3d and insphere determinants over one point set.
///
/// Shewchuk's stage-A test (as in [`crate::filters`]) certifies the sign when
/// `|det| > BOUND_A * perm`, where `perm` is the floating-point permanent of the absolute
/// values of the coordinate differences. Every difference of two points of the set is, in
/// absolute value, at most the rounded bounding-box extent of its axis (rounding is monotone),
/// and the permanent is a sum of products of non-negative terms, so evaluating the same
/// expression in the same order with each difference replaced by its axis extent bounds the
/// computed permanent from above (monotonicity again). Then `|det| > BOUND_A * perm_box`
/// implies `|det| > BOUND_A * perm`, and the sign is certain. The bound is only enabled when
/// the extents are far from underflow and overflow (Shewchuk's analysis assumes neither
/// happens); otherwise it is `INFINITY` and every test goes to the semi-static filter.
#[derive(Clone, Copy, Debug)]
struct StaticBounds {
    o3d: f64,
    isp: f64,
}

impl StaticBounds {
    fn new(pts: &[[f64; 3]]) -> Self {
        let (lo, hi) = strata_mesh::geom::bounding_box(pts).unwrap_or(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]));
        let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let off = StaticBounds { o3d: f64::INFINITY, isp: f64::INFINITY };
        if !d.iter().all(|&x| x.is_finite() && (1e-30..=1e30).contains(&x)) {
            return off;
        }
        let (dx, dy, dz) = (d[0], d[1], d[2]);
        // orient3d permanent (strata_predicates::orient3d_filtered), every |difference| replaced by its extent
        let xy = dx * dy;
        let o_perm = (xy + xy) * dz + (xy + xy) * dz + (xy + xy) * dz;
        // insphere permanent (filters::insphere_filter), likewise
        let lift = dx * dx + dy * dy + dz * dz;
        let g = ((xy + xy) * dz + (xy + xy) * dz + (xy + xy) * dz) * lift;
        let i_perm = g + g + g + g;
        // a relative margin far above any rounding of the two products below
        let margin = 1.0 + 1e-12;
        StaticBounds { o3d: O3D_BOUND_A * o_perm * margin, isp: ISP_BOUND_A * i_perm * margin }
    }
}

/// `orient3d` (strata convention) with the kernel's static filter in front of
/// [`strata_predicates::orient3d_filtered`].
#[inline(always)]
fn orient_s(bounds: &StaticBounds, a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> Sign {
    orient3d_with_static_bound(a, b, c, d, bounds.o3d)
}

/// The sign of `insphere` (strata convention) when the static filter certifies it. With
/// `AVX`, the determinant is [`avx::insphere_det`] (the caller runs with AVX2 enabled).
#[inline(always)]
fn insphere_s<const AVX: bool>(
    bounds: &StaticBounds,
    pa: &Pt,
    pb: &Pt,
    pc: &Pt,
    pd: &Pt,
    e: &[f64; 3],
) -> Option<Sign> {
    let (a, b, c, d) = (&pa.c, &pb.c, &pc.c, &pd.c);
    #[cfg(target_arch = "x86_64")]
    let det = if AVX {
        // SAFETY: `AVX` is true only under `Kernel::run_avx2`, which requires AVX2
        #[allow(unsafe_code)]
        unsafe {
            avx::insphere_det(pa, pb, pc, pd, e)
        }
    } else {
        insphere_det(a, b, c, d, e)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let det = insphere_det(a, b, c, d, e);
    // Shewchuk's insphere is positive inside for his positive orientation (our negative).
    // One (well predicted) branch on certainty; the sign itself, a coin flip in the cavity
    // search, is a value (`det > bound` and `-det > bound` are `|det| > bound` and the sign
    // of det; bound >= 0 and a NaN fails both).
    if det.abs() > bounds.isp {
        Some(std::hint::select_unpredictable(det > 0.0, Sign::Negative, Sign::Positive))
    } else {
        insphere_filter(a, b, c, d, e)
    }
}

/// Shewchuk's stage-A insphere determinant (the expression of [`crate::filters`]), written
/// as the scalar reference for the test of [`insphere_det`].
#[cfg(test)]
fn insphere_det_scalar(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    let aex = a[0] - e[0];
    let bex = b[0] - e[0];
    let cex = c[0] - e[0];
    let dex = d[0] - e[0];
    let aey = a[1] - e[1];
    let bey = b[1] - e[1];
    let cey = c[1] - e[1];
    let dey = d[1] - e[1];
    let aez = a[2] - e[2];
    let bez = b[2] - e[2];
    let cez = c[2] - e[2];
    let dez = d[2] - e[2];
    let ab = aex * bey - bex * aey;
    let bc = bex * cey - cex * bey;
    let cd = cex * dey - dex * cey;
    let da = dex * aey - aex * dey;
    let ac = aex * cey - cex * aey;
    let bd = bex * dey - dex * bey;
    let abc = aez * bc - bez * ac + cez * ab;
    let bcd = bez * cd - cez * bd + dez * bc;
    let cda = cez * da + dez * ac + aez * cd;
    let dab = dez * ab + aez * bd + bez * da;
    let alift = aex * aex + aey * aey + aez * aez;
    let blift = bex * bex + bey * bey + bez * bez;
    let clift = cex * cex + cey * cey + cez * cez;
    let dlift = dex * dex + dey * dey + dez * dez;
    (dlift * abc - clift * dab) + (blift * cda - alift * bcd)
}

type P2 = [f64; 2];
#[inline(always)]
fn sub2(x: P2, y: P2) -> P2 {
    [x[0] - y[0], x[1] - y[1]]
}
#[inline(always)]
fn add2(x: P2, y: P2) -> P2 {
    [x[0] + y[0], x[1] + y[1]]
}
#[inline(always)]
fn mul2(x: P2, y: P2) -> P2 {
    [x[0] * y[0], x[1] * y[1]]
}

/// The same determinant as the scalar stage-A expression, bit for bit (every operation is
/// the same IEEE operation on the same operands, in the same tree; `x - (-y)` is `x + y`
/// exactly), evaluated on pairs so that the compiler emits two-wide SSE2 arithmetic.
#[inline(always)]
fn insphere_det(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    let exy = [e[0], e[1]];
    let pa = sub2([a[0], a[1]], exy); // (aex, aey)
    let pb = sub2([b[0], b[1]], exy);
    let pc = sub2([c[0], c[1]], exy);
    let pd = sub2([d[0], d[1]], exy);
    let (aez, bez, cez, dez) = (a[2] - e[2], b[2] - e[2], c[2] - e[2], d[2] - e[2]);
    let x_ac = [pa[0], pc[0]];
    let x_bd = [pb[0], pd[0]];
    let y_ac = [pa[1], pc[1]];
    let y_bd = [pb[1], pd[1]];
    let x_ab = [pa[0], pb[0]];
    let x_cd = [pc[0], pd[0]];
    let y_ab = [pa[1], pb[1]];
    let y_cd = [pc[1], pd[1]];
    // (ab, cd) = (aex bey - bex aey, cex dey - dex cey)
    let ab_cd = sub2(mul2(x_ac, y_bd), mul2(x_bd, y_ac));
    // (bc, da) = (bex cey - cex bey, dex aey - aex dey)
    let bc_da = sub2(mul2(x_bd, [pc[1], pa[1]]), mul2([pc[0], pa[0]], y_bd));
    // (ac, bd) = (aex cey - cex aey, bex dey - dex bey)
    let ac_bd = sub2(mul2(x_ab, y_cd), mul2(x_cd, y_ab));
    let (ab, cd) = (ab_cd[0], ab_cd[1]);
    let (ac, bd) = (ac_bd[0], ac_bd[1]);
    // (abc, cda) = (aez bc - bez ac + cez ab, cez da + dez ac + aez cd)
    let abc_cda = add2(sub2(mul2([aez, cez], bc_da), mul2([bez, -dez], [ac, ac])), mul2([cez, aez], [ab, cd]));
    // (bcd, dab) = (bez cd - cez bd + dez bc, dez ab + aez bd + bez da)
    let bcd_dab = add2(sub2(mul2([bez, dez], [cd, ab]), mul2([cez, -aez], [bd, bd])), mul2([dez, bez], bc_da));
    // (alift, clift), (blift, dlift)
    let z_ac = [aez, cez];
    let z_bd = [bez, dez];
    let l_ac = add2(add2(mul2(x_ac, x_ac), mul2(y_ac, y_ac)), mul2(z_ac, z_ac));
    let l_bd = add2(add2(mul2(x_bd, x_bd), mul2(y_bd, y_bd)), mul2(z_bd, z_bd));
    // (dlift abc - clift dab, blift cda - alift bcd)
    let h = sub2(mul2([l_bd[1], l_bd[0]], abc_cda), mul2([l_ac[1], l_ac[0]], [bcd_dab[1], bcd_dab[0]]));
    h[0] + h[1]
}

/// A point with the kernel's per-insertion scratch beside it: its local number on the current
/// cavity boundary is read right after its coordinates were used by the conflict tests, so
/// it is in the same (hot) cache line. 32 bytes, so a point never straddles two lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct Pt {
    c: [f64; 3],
    /// Stamp of the insertion that numbered `loc`.
    stamp: u32,
    loc: u32,
}

struct Kernel<'a> {
    pts: Vec<Pt>,
    sos: &'a [u32],
    bounds: StaticBounds,
    /// Four vertices per tet slot (becomes [`Tetrahedralization::tet_v`]).
    tv: Vec<[u32; 4]>,
    /// Four packed neighbour faces per tet slot (becomes [`Tetrahedralization::tet_adj`]).
    tadj: Vec<[u32; 4]>,
    /// Per tet slot: 0, [`IN_CAV`] or [`REJECTED`] (during an insertion, which clears the
    /// marks it set), or [`DEAD`] for a free slot. One byte, so that the neighbour marks read
    /// by the cavity search (four random slots per cavity tet) hit the cache more often than
    /// four-byte stamps did.
    marks: Vec<u8>,
    /// Slots `0..used` of the three arrays are in use; the rest are zero pages.
    used: usize,
    free: Vec<u32>,
    cur: u32,
    /// Scratch of [`Kernel::insert`], used as fixed-size buffers (their lengths are their
    /// capacities): the cavity tets, the boundary faces.
    cav: Vec<u32>,
    bnd: Vec<Bnd>,
    /// Directed boundary edges `(a, b)` at [`etab_index`]: the packed face of the new tet
    /// that has the edge (in the boundary's orientation), [`NONE`] when empty (each insertion
    /// empties the entries it used). 16 KiB, so it stays in the L1 cache.
    etab: Box<[u32; ETAB_LEN]>,
}

/// `SIDES[f]`: for a new tet whose slot `f` holds the new point, its three other faces `j`
/// with the slots `a`, `b` of the edge they share with the cavity boundary, ordered so that
/// `(f, a, b)` is the cyclic order of [`FACE_VERTS`]`[j]`: the tet across face `j` sees the same
/// face as `(f, b, a)`.
const SIDES: [[(usize, usize, usize); 3]; 4] = sides();

const fn sides() -> [[(usize, usize, usize); 3]; 4] {
    let mut out = [[(0, 0, 0); 3]; 4];
    let mut f = 0;
    while f < 4 {
        let mut k = 0;
        let mut j = 0;
        while j < 4 {
            if j != f {
                let fv = FACE_VERTS[j];
                let (a, b) = if fv[0] == f {
                    (fv[1], fv[2])
                } else if fv[1] == f {
                    (fv[2], fv[0])
                } else {
                    (fv[0], fv[1])
                };
                out[f][k] = (j, a, b);
                k += 1;
            }
            j += 1;
        }
        f += 1;
    }
    out
}

impl Kernel<'_> {
    #[inline]
    fn alloc(&mut self, v: [u32; 4]) -> Result<u32, TetError> {
        if let Some(t) = self.free.pop() {
            self.tv[t as usize] = v;
            self.tadj[t as usize] = [NONE; 4];
            self.marks[t as usize] = 0;
            return Ok(t);
        }
        self.push_row(v, [NONE; 4])
    }

    #[inline]
    fn push_row(&mut self, v: [u32; 4], adj: [u32; 4]) -> Result<u32, TetError> {
        let t = self.used;
        self.grow_to(t + 1)?;
        self.tv[t] = v;
        self.tadj[t] = adj;
        self.marks[t] = 0;
        Ok(t as u32)
    }

    /// Makes `0..used` (`used >= self.used`) the slots in use; the new ones are uninitialized
    /// (the caller writes them).
    #[inline]
    fn grow_to(&mut self, used: usize) -> Result<(), TetError> {
        if used > MAX_TETS - 1 {
            return Err(TetError::CapacityExceeded);
        }
        if used > self.tv.len() {
            // past the initial estimate (not for random points): grow geometrically
            let len = used.max(self.tv.len() + self.tv.len() / 2).min(MAX_TETS);
            self.tv.resize(len, [0; 4]);
            self.tadj.resize(len, [0; 4]);
            self.marks.resize(len, 0);
        }
        self.used = used;
        Ok(())
    }

    #[inline]
    fn link(&mut self, t: u32, f: usize, u: u32, g: usize) {
        self.tadj[t as usize][f] = pack(u, g);
        self.tadj[u as usize][g] = pack(t, f);
    }

    /// A new stamp for the local numbering of [`Pt`].
    fn new_mark(&mut self) -> u32 {
        if self.cur >= u32::MAX - 4 {
            self.pts.iter_mut().for_each(|x| x.stamp = 0);
            self.cur = 0;
        }
        self.cur += 1;
        self.cur
    }

    #[inline(always)]
    fn orient_replace(&self, v: &[u32; 4], i: usize, p: &[f64; 3]) -> Sign {
        let q = |k: usize| if k == i { p } else { &self.pts[v[k] as usize].c };
        orient_s(&self.bounds, q(0), q(1), q(2), q(3))
    }

    #[inline]
    fn is_ghost(&self, t: u32) -> bool {
        self.tv[t as usize].contains(&GHOST)
    }

    fn init_first(&mut self, v: [u32; 4]) -> Result<u32, TetError> {
        let p = |i: usize| self.pts[v[i] as usize].c;
        let mut v = v;
        if orient3d(&p(0), &p(1), &p(2), &p(3)) == Sign::Negative {
            v.swap(0, 1);
        }
        let t0 = self.alloc(v)?;
        let mut ghosts = [0u32; 4];
        for (f, gf) in ghosts.iter_mut().enumerate() {
            let fv = FACE_VERTS[f].map(|k| v[k]);
            let g = self.alloc([fv[0], fv[2], fv[1], GHOST])?;
            self.link(t0, f, g, 3);
            *gf = g;
        }
        // each ghost-ghost face (a hull edge + the ghost) is shared by exactly two ghosts
        for a in 0..4 {
            for fa in 0..3 {
                if self.tadj[ghosts[a] as usize][fa] != NONE {
                    continue;
                }
                let mut ka = FACE_VERTS[fa].map(|k| self.tv[ghosts[a] as usize][k]);
                ka.sort_unstable();
                'found: for &gb in &ghosts[a + 1..] {
                    for fb in 0..3 {
                        let mut kb = FACE_VERTS[fb].map(|k| self.tv[gb as usize][k]);
                        kb.sort_unstable();
                        if ka == kb && self.tadj[gb as usize][fb] == NONE {
                            self.link(ghosts[a], fa, gb, fb);
                            break 'found;
                        }
                    }
                }
            }
        }
        Ok(t0)
    }

    /// Visibility walk from `start` (the random start face of [`crate::delaunay`]); the face
    /// through which a tet was entered is not tested again (`p` lies strictly on its inner side).
    #[inline(always)]
    fn locate(&self, p: &[f64; 3], start: u32, rng: &mut SplitMix) -> Result<(Location, usize), TetError> {
        let mut t = start;
        if self.marks[t as usize] == DEAD {
            t = (0..self.used as u32)
                .find(|&x| self.marks[x as usize] != DEAD)
                .ok_or(TetError::Internal("empty mesh"))?;
        }
        if let Some(g) = self.tv[t as usize].iter().position(|&x| x == GHOST) {
            t = ptet(self.tadj[t as usize][g]);
        }
        let mut entered = 4;
        let budget = 64 + 4 * self.used;
        'walk: for step in 0..budget {
            let off = (rng.next_u64() & 3) as usize;
            let (v, adj) = (self.tv[t as usize], self.tadj[t as usize]);
            let mut zeros = 0;
            let mut positive_face = entered;
            for k in 0..4 {
                let f = (k + off) & 3;
                if f == entered {
                    continue;
                }
                match self.orient_replace(&v, f, p) {
                    Sign::Negative => {
                        let u = ptet(adj[f]);
                        if self.is_ghost(u) {
                            return Ok((Location::Tet(u), step));
                        }
                        entered = pface(adj[f]);
                        t = u;
                        continue 'walk;
                    }
                    Sign::Zero => zeros += 1,
                    Sign::Positive => positive_face = f,
                }
            }
            if zeros >= 3 && positive_face < 4 {
                return Ok((Location::Vertex(v[positive_face]), step));
            }
            return Ok((Location::Tet(t), step));
        }
        Err(TetError::BudgetExceeded { stage: "point location walk" })
    }

    #[inline(always)]
    fn insert<const AVX: bool>(&mut self, pi: u32, t0: u32, ins: &mut Inserter) -> Result<(), TetError> {
        let stamp = self.new_mark();
        let (in_cav, rejected) = (IN_CAV, REJECTED);
        // the cavity list and the boundary faces are written branch-free: each tested face
        // is stored in both, and only one of the two counts moves on (whether a neighbour
        // conflicts is a coin flip, the branch on it was the most mispredicted one)
        let mut cav = std::mem::take(&mut self.cav);
        let mut bnd = std::mem::take(&mut self.bnd);
        if cav.is_empty() || bnd.is_empty() {
            // (only after an error return left them taken)
            cav.resize(256, 0);
            bnd.resize(256, BND0);
        }
        let (mut ncav, mut nb) = (1, 0);
        {
            // local slices: the compiler keeps their bases in registers across the stores
            let p = self.pts[pi as usize].c;
            let geo = Geo { pts: &self.pts, bounds: self.bounds, sos: self.sos };
            let tv: &[[u32; 4]] = &self.tv;
            let tadj: &[[u32; 4]] = &self.tadj;
            let marks: &mut [u8] = &mut self.marks;
            marks[t0 as usize] = in_cav;
            cav[0] = t0;
            // breadth-first search (the cavity list is the queue) of the conflict zone; a face to a non-conflicting tet is a
            // face of the cavity boundary (each is met exactly once, from its cavity side)
            let mut next = 0;
            while next < ncav {
                let t = cav[next];
                next += 1;
                // room for the at most four entries this tet adds
                if ncav + 4 > cav.len() || nb + 4 > bnd.len() {
                    cav.resize(2 * cav.len(), 0);
                    bnd.resize(2 * bnd.len(), BND0);
                }
                let (v, adj) = (tv[t as usize], tadj[t as usize]);
                // the four neighbour stamps are loaded up front: independent misses overlap
                let mus = adj.map(|q| marks[ptet(q) as usize]);
                // the faces to neighbours not in the cavity yet, as a bit set, visited in
                // increasing order: whether a neighbour is in the cavity is an unpredictable
                // branch per face, the loop over set bits mispredicts once (at its exit)
                let mut todo = 0u32;
                for (f, &mu) in mus.iter().enumerate() {
                    todo |= ((mu != in_cav) as u32) << f;
                }
                while todo != 0 {
                    let f = todo.trailing_zeros() as usize & 3;
                    todo &= todo - 1;
                    let q = adj[f];
                    let u = ptet(q) as usize;
                    let c = mus[f] != rejected && geo.in_conflict::<AVX>(tv, tadj, u, &p, pi);
                    // opaque, or the compiler threads the paths of the test to two copies of
                    // the code below, i.e. branches on the coin flip again
                    let c = std::hint::black_box(c);
                    marks[u] = std::hint::select_unpredictable(c, in_cav, rejected);
                    cav[ncav] = u as u32;
                    ncav += c as usize;
                    // v with pi in slot f, by selects: a store into slot f of a copy and the
                    // reload of the whole row stalled on store forwarding
                    let w: [u32; 4] = std::array::from_fn(|k| if k == f { pi } else { v[k] });
                    // (loc and t are written by the linking below)
                    let b = &mut bnd[nb];
                    (b.w, b.q, b.f) = (w, q, f as u32);
                    nb += !c as usize;
                }
            }
        }
        let cavity = &cav[..ncav];
        let bnd_all = &mut bnd;
        let bnd = &mut bnd_all[..nb];
        ins.num_cavity_tets += cavity.len() as u64;
        // the new tets, in the cavity's slots first, then the free ones, then new slots (grown
        // here, so that the loops below work on plain slices whose bases stay in registers)
        let grow = bnd.len().saturating_sub(cavity.len() + self.free.len());
        let first_new = self.used;
        if grow > 0 {
            self.grow_to(first_new + grow)?;
        }
        let Kernel { pts, tv, tadj, marks, free, etab, .. } = self;
        let (tv, tadj, marks, pts): (&mut [[u32; 4]], &mut [[u32; 4]], &mut [u8], &mut [Pt]) = (tv, tadj, marks, pts);
        let etab: &mut [u32; ETAB_LEN] = etab;
        // number the boundary vertices and enter each new tet's three directed boundary edges
        // in the table. The loop is branch-free but for the slot choice: a vertex met for the
        // first time in this cavity gets the next local number by selects, and a directed
        // edge entered twice (an open cavity boundary, an internal error) is accumulated in
        // `dup` and reported after the loop.
        let mut nloc = 0u32;
        let mut next_new = first_new as u32;
        let mut small = true;
        // faces whose edges are in the table (all of them while `small`)
        let mut entered = 0;
        let mut dup = false;
        let ghost = pts.len() - 1;
        for (k, b) in bnd.iter_mut().enumerate() {
            let f = b.f as usize;
            let fv = FACE_VERTS[f];
            // (in registers, then stored whole: reloading the row after three narrow
            // stores stalled on store forwarding)
            let mut l = [0u32; 3];
            for (i, &kk) in fv.iter().enumerate() {
                // the ghost vertex has the last row of `pts`
                let q = &mut pts[(b.w[kk] as usize).min(ghost)];
                let fresh = q.stamp != stamp;
                // a select, not a branch: whether a vertex is met for the first time is
                // unpredictable (a third of the time)
                l[i] = std::hint::select_unpredictable(fresh, nloc, q.loc);
                nloc += fresh as u32;
                q.stamp = stamp;
                q.loc = l[i];
            }
            b.loc = l;
            let nt = if let Some(&t) = cavity.get(k) {
                t
            } else if let Some(t) = free.pop() {
                t
            } else {
                next_new += 1;
                next_new - 1
            };
            // clear the marks of the search: the new tet's slot (a cavity tet, a free one, or
            // a new one, zero already) and the outer tet (rejected)
            marks[nt as usize] = 0;
            marks[ptet(b.q) as usize] = 0;
            tv[nt as usize] = b.w;
            b.t = nt;
            tadj[ptet(b.q) as usize][pface(b.q)] = pack(nt, f);
            small &= nloc <= MAX_LOCAL;
            if small {
                // the edge (fv[i], fv[i + 1]) of the boundary face lies on the new tet's face
                // opposite fv[i + 2]
                for i in 0..3 {
                    let e = &mut etab[etab_index(l[i], l[(i + 1) % 3])];
                    dup |= *e != NONE;
                    *e = pack(nt, fv[(i + 2) % 3]);
                }
                entered = k + 1;
            }
        }
        if dup {
            return Err(TetError::Internal("cavity boundary is not a closed surface"));
        }
        if !small {
            // empty the entries made before the boundary outgrew the table
            for b in &bnd[..entered] {
                let l = b.loc;
                for i in 0..3 {
                    etab[etab_index(l[i], l[(i + 1) % 3])] = NONE;
                }
            }
        }
        for &t in cavity.iter().skip(bnd.len()) {
            marks[t as usize] = DEAD;
            free.push(t);
        }
        if small {
            // each directed edge (a, b) meets its reverse (b, a): the neighbour across the face
            // (and empties the entry)
            let mut open = false;
            for b in bnd.iter() {
                let f = b.f as usize;
                let fv = FACE_VERTS[f];
                let l = b.loc;
                let row = &mut tadj[b.t as usize];
                row[f] = b.q;
                for i in 0..3 {
                    let e = std::mem::replace(&mut etab[etab_index(l[(i + 1) % 3], l[i])], NONE);
                    open |= e == NONE;
                    row[fv[(i + 2) % 3]] = e;
                }
            }
            if open {
                return Err(TetError::Internal("cavity boundary is not a closed surface"));
            }
        } else {
            ins.edge_map.clear(bnd.len() * 3 / 2 + 8);
            for b in bnd.iter() {
                let nt = b.t;
                let row = &mut tadj[nt as usize];
                *row = [NONE; 4];
                row[b.f as usize] = b.q;
            }
            for b in bnd.iter() {
                let nt = b.t;
                for &(j, a, c) in &SIDES[b.f as usize] {
                    let (x, y) = (b.w[a], b.w[c]);
                    let key = if x < y { ((x as u64) << 32) | y as u64 } else { ((y as u64) << 32) | x as u64 };
                    if let Some(other) = ins.edge_map.take_or_insert(key, pack(nt, j)) {
                        let (u, g) = (ptet(other), pface(other));
                        tadj[nt as usize][j] = pack(u, g);
                        tadj[u as usize][g] = pack(nt, j);
                    }
                }
            }
            if !ins.edge_map.is_empty() {
                return Err(TetError::Internal("cavity boundary is not a closed surface"));
            }
        }
        if let Some(b) = bnd.last() {
            ins.hint = b.t;
        }
        self.bnd = std::mem::take(bnd_all);
        self.cav = cav;
        Ok(())
    }
}

impl Kernel<'_> {
    /// Inserts the points of `order` but `first` (the initial simplex).
    #[inline(always)]
    fn run<const AVX: bool>(&mut self, order: &[u32], first: [u32; 4], ins: &mut Inserter) -> Result<(), TetError> {
        for &pi in order {
            if first.contains(&pi) {
                continue;
            }
            let p = self.pts[pi as usize].c;
            let (loc, steps) = self.locate(&p, ins.hint, &mut ins.rng)?;
            ins.num_walk_steps += steps as u64;
            match loc {
                Location::Vertex(v) => {
                    let (a, b) = if v < pi { (v, pi) } else { (pi, v) };
                    return Err(TetError::DuplicatePoint { a, b });
                }
                Location::Tet(t) => self.insert::<AVX>(pi, t, ins)?,
            }
        }
        Ok(())
    }

    /// [`Kernel::run`] compiled with AVX2, with the insphere determinant of [`avx`].
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(unsafe_code)]
    unsafe fn run_avx2(&mut self, order: &[u32], first: [u32; 4], ins: &mut Inserter) -> Result<(), TetError> {
        self.run::<true>(order, first, ins)
    }
}

/// The insphere determinant on four-wide AVX registers: a measured hot spot (100k random
/// points: the kernel's instructions -24 % against the paired SSE2 [`insphere_det`]), hence
/// the one `unsafe` module of the crate (target-feature code behind a run-time check).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx {
    use super::Pt;
    use std::arch::x86_64::*;

    /// The stage-A insphere determinant of [`super::insphere_det_scalar`], the same value
    /// (bit for bit but for the sign of a zero, which the filter's `|det| > bound` test does
    /// not see): the four points are the lanes (a, b, c, d) of one register per axis, and
    /// every lane computes one of the four terms of each step, with the same IEEE operation on
    /// the same operands as the scalar expression (`x + (-y)` is `x - y`, `v - u` is
    /// `-(u - v)` up to the sign of a zero, and products commute exactly).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) unsafe fn insphere_det(a: &Pt, b: &Pt, c: &Pt, d: &Pt, e: &[f64; 3]) -> f64 {
        // SAFETY: `Pt` is 32 bytes, 32-byte aligned, its first three f64 the coordinates (repr(C));
        // the fourth lane reads `stamp` and `loc`, which only end up in a discarded lane
        let ld = |p: &Pt| unsafe { _mm256_load_pd(p as *const Pt as *const f64) };
        let (ra, rb, rc, rd) = (ld(a), ld(b), ld(c), ld(d));
        // transpose: (x, y, z) of a, b, c, d
        let t0 = _mm256_unpacklo_pd(ra, rb); // ax bx az bz
        let t1 = _mm256_unpackhi_pd(ra, rb); // ay by aw bw
        let t2 = _mm256_unpacklo_pd(rc, rd); // cx dx cz dz
        let t3 = _mm256_unpackhi_pd(rc, rd); // cy dy cw dw
        let x = _mm256_sub_pd(_mm256_permute2f128_pd::<0x20>(t0, t2), _mm256_set1_pd(e[0]));
        let y = _mm256_sub_pd(_mm256_permute2f128_pd::<0x20>(t1, t3), _mm256_set1_pd(e[1]));
        let z = _mm256_sub_pd(_mm256_permute2f128_pd::<0x31>(t0, t2), _mm256_set1_pd(e[2]));
        // rotations of the lanes: r1 (b, c, d, a), r2 (c, d, a, b), r3 (d, a, b, c)
        let r1 = |v: __m256d| _mm256_permute4x64_pd::<0b00_11_10_01>(v);
        let r2 = |v: __m256d| _mm256_permute2f128_pd::<0x01>(v, v);
        let r3 = |v: __m256d| _mm256_permute4x64_pd::<0b10_01_00_11>(v);
        // (ab, bc, cd, da) and (ac, bd, -ac, -bd)
        let m1 = _mm256_sub_pd(_mm256_mul_pd(x, r1(y)), _mm256_mul_pd(r1(x), y));
        let m2 = _mm256_sub_pd(_mm256_mul_pd(x, r2(y)), _mm256_mul_pd(r2(x), y));
        // (abc, bcd, cda, dab): e.g. abc = (aez bc - bez ac) + cez ab
        let t = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(z, r1(m1)), _mm256_mul_pd(r1(z), r2(m2))),
            _mm256_mul_pd(r2(z), m1),
        );
        // (alift, blift, clift, dlift)
        let l = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y)), _mm256_mul_pd(z, z));
        // (dlift abc, alift bcd, blift cda, clift dab)
        let p = _mm256_mul_pd(r3(l), t);
        let lo = _mm256_castpd256_pd128(p);
        let hi = _mm256_extractf128_pd::<1>(p);
        // (dlift abc - clift dab, blift cda - alift bcd)
        let w = _mm_sub_pd(_mm_unpacklo_pd(lo, hi), _mm_shuffle_pd::<0b11>(hi, lo));
        _mm_cvtsd_f64(_mm_add_sd(w, _mm_unpackhi_pd(w, w)))
    }
}

/// Index of the directed edge between local vertices `a` and `b` (both `< MAX_LOCAL`) in the
/// edge table; the mask lets the compiler drop the bounds check.
#[inline(always)]
fn etab_index(a: u32, b: u32) -> usize {
    (((a as usize) << LOCAL_BITS) | b as usize) & (ETAB_LEN - 1)
}

/// The read-only data of the conflict tests.
#[derive(Clone, Copy)]
struct Geo<'a> {
    pts: &'a [Pt],
    bounds: StaticBounds,
    sos: &'a [u32],
}

impl Geo<'_> {
    #[inline(always)]
    fn orient_replace(&self, v: &[u32; 4], i: usize, p: &[f64; 3]) -> Sign {
        let q = |k: usize| if k == i { p } else { &self.pts[v[k] as usize].c };
        orient_s(&self.bounds, q(0), q(1), q(2), q(3))
    }

    #[inline(always)]
    fn finite_conflict<const AVX: bool>(&self, v: &[u32; 4], p: &[f64; 3], pi: u32) -> bool {
        let r = |i: usize| &self.pts[v[i] as usize];
        let q = |i: usize| &r(i).c;
        let s = match insphere_s::<AVX>(&self.bounds, r(0), r(1), r(2), r(3), p) {
            Some(s) => s,
            None => {
                let id = |x: u32| if self.sos.is_empty() { x } else { self.sos[x as usize] };
                insphere_sos(q(0), q(1), q(2), q(3), p, id(v[0]), id(v[1]), id(v[2]), id(v[3]), id(pi))
            }
        };
        s == Sign::Positive
    }

    /// True when tet `t` conflicts with `p`: inside its perturbed circumsphere (finite tet),
    /// or beyond / on the circle of its finite face (ghost tet), as in [`crate::delaunay`].
    #[inline(always)]
    fn in_conflict<const AVX: bool>(
        &self,
        tv: &[[u32; 4]],
        tadj: &[[u32; 4]],
        t: usize,
        p: &[f64; 3],
        pi: u32,
    ) -> bool {
        let v = &tv[t];
        // the kernel keeps the ghost vertex in slot 3 (the initial ghosts have it there and a
        // new tet keeps the slots of its old one), the others are tested for totality
        let g = if v[3] == GHOST {
            3
        } else if v[0].max(v[1]).max(v[2]) != GHOST {
            return self.finite_conflict::<AVX>(v, p, pi);
        } else if v[0] == GHOST {
            0
        } else if v[1] == GHOST {
            1
        } else {
            2
        };
        match self.orient_replace(v, g, p) {
            Sign::Positive => true,
            Sign::Negative => false,
            Sign::Zero => {
                let u = ptet(tadj[t][g]);
                self.finite_conflict::<AVX>(&tv[u as usize], p, pi)
            }
        }
    }
}

/// [`crate::delaunay::build_into`] with `ins.track_vertices == false` (the caller rebuilds
/// `vertex_tet`), on flat arrays; `tds` must be empty (no tets). The result is the same
/// triangulation as `build_into`'s (not slot for slot).
///
/// `rename` (empty: identity) maps the vertex ids of `tds.points` to the ids of the output:
/// the output `tet_v` and `vertex_tet` (one incident live tet per vertex, the highest slot,
/// as [`Tetrahedralization::rebuild_vertex_tet`] picks it) use the renamed ids.
pub(crate) fn build_bulk(
    tds: &mut Tetrahedralization,
    order: &[u32],
    ins: &mut Inserter,
    rename: &[u32],
) -> Result<(), TetError> {
    build_bulk_with(tds, order, ins, rename, true)
}

/// [`build_bulk`], with the AVX2 code only when `allow_avx` (and the CPU has it); without, the
/// portable code (the same output: tested).
fn build_bulk_with(
    tds: &mut Tetrahedralization,
    order: &[u32],
    ins: &mut Inserter,
    rename: &[u32],
    allow_avx: bool,
) -> Result<(), TetError> {
    let first = crate::delaunay::initial_simplex(&tds.points, order)?;
    // tds.points stays as it is (a copy back at the end cost more than the memory it saves)
    let bounds = StaticBounds::new(&tds.points);
    // one more row for the ghost vertex's stamp and local number (its coordinates unused)
    let pts: Vec<Pt> =
        tds.points.iter().chain(std::iter::once(&[0.0; 3])).map(|&c| Pt { c, stamp: 0, loc: 0 }).collect();
    // 6.5 tets per point are expected (Delaunay of random points); the arrays are allocated
    // zeroed, i.e. as untouched pages, which become resident as the slots are used
    let cap = 7 * order.len() + 16;
    let tv = vec![[0u32; 4]; cap];
    let tadj = vec![[0u32; 4]; cap];
    let marks = vec![0u8; cap];
    let mut k = Kernel {
        pts,
        sos: &tds.sos_ids,
        bounds,
        tv,
        tadj,
        marks,
        used: 0,
        free: Vec::new(),
        cur: 0,
        cav: vec![0; 256],
        bnd: vec![BND0; 256],
        etab: Box::new([NONE; ETAB_LEN]),
    };
    let result = k.init_first(first).and_then(|t0| {
        ins.hint = t0;
        #[cfg(not(target_arch = "x86_64"))]
        let _ = allow_avx;
        #[cfg(target_arch = "x86_64")]
        if allow_avx && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2
            #[allow(unsafe_code)]
            return unsafe { k.run_avx2(order, first, ins) };
        }
        k.run::<false>(order, first, ins)
    });
    let Kernel { mut tv, mut tadj, mut marks, free, pts, used, .. } = k;
    tv.truncate(used);
    tadj.truncate(used);
    marks.truncate(used);
    // The slot arrays become the output arrays in place; one backward pass renames the
    // vertices, flags the free slots and picks each vertex's highest live slot.
    let n = tv.len();
    let mut flags = vec![0u8; n];
    // by kernel ids first (they follow the insertion order, as the slots roughly do, so these
    // accesses are local), renamed per vertex after
    let mut vertex_tet = vec![NONE; tds.points.len()];
    for t in (0..n).rev() {
        let v = &mut tv[t];
        if marks[t] == DEAD {
            flags[t] = FLAG_DELETED;
        } else {
            for &x in v.iter() {
                if x != GHOST {
                    let e = &mut vertex_tet[x as usize];
                    if *e == NONE {
                        *e = t as u32;
                    }
                }
            }
        }
        if !rename.is_empty() {
            for x in v.iter_mut() {
                if *x != GHOST {
                    *x = rename[*x as usize];
                }
            }
        }
    }
    drop(marks);
    if !rename.is_empty() {
        let mut renamed = vec![NONE; tds.points.len()];
        for (x, &t) in vertex_tet.iter().enumerate() {
            // the highest slot (NONE lowest), should `rename` not be one to one
            let e = &mut renamed[rename[x] as usize];
            if t != NONE && (*e == NONE || *e < t) {
                *e = t;
            }
        }
        vertex_tet = renamed;
    }
    tds.tet_v = tv;
    tds.tet_adj = tadj;
    tds.tet_flags = flags;
    drop(pts);
    tds.vertex_tet = vertex_tet;
    tds.mark = vec![0; n];
    tds.cur_mark = 0;
    tds.free = free;
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::build_into;
    use crate::hilbert::brio_order;

    fn sorted_tets(t: &Tetrahedralization) -> Vec<[u32; 4]> {
        let mut v: Vec<[u32; 4]> = (0..t.tet_v.len() as u32)
            .filter(|&x| t.is_live(x))
            .map(|x| {
                let mut a = t.tet_v[x as usize];
                a.sort_unstable();
                a
            })
            .collect();
        v.sort_unstable();
        v
    }

    fn both(pts: Vec<[f64; 3]>) {
        let order = brio_order(&pts, 11);
        let mut a = Tetrahedralization::with_points(pts.clone());
        let mut ia = Inserter::default();
        ia.track_vertices = false;
        let ra = build_into(&mut a, &order, &mut ia);
        let mut b = Tetrahedralization::with_points(pts);
        let mut ib = Inserter::default();
        ib.track_vertices = false;
        let rb = build_bulk(&mut b, &order, &mut ib, &[]);
        assert_eq!(ra.is_ok(), rb.is_ok());
        if ra.is_err() {
            return;
        }
        // the perturbed Delaunay triangulation (with its ghost tets) is unique
        assert_eq!(sorted_tets(&a), sorted_tets(&b));
        assert!(b.is_live(ib.hint));
        let vt = b.vertex_tet.clone();
        b.rebuild_vertex_tet();
        assert_eq!(vt, b.vertex_tet);
        b.check(true).unwrap();
        // the portable code (no AVX2) builds the same arrays, slot for slot
        let mut c = Tetrahedralization::with_points(b.points.clone());
        let mut ic = Inserter::default();
        ic.track_vertices = false;
        build_bulk_with(&mut c, &order, &mut ic, &[], false).unwrap();
        assert_eq!((&b.tet_v, &b.tet_adj, &b.tet_flags), (&c.tet_v, &c.tet_adj, &c.tet_flags));
    }

    #[test]
    fn sides_table() {
        for f in 0..4 {
            let js: Vec<usize> = (0..4).filter(|&j| j != f).collect();
            for (k, &(j, a, b)) in SIDES[f].iter().enumerate() {
                assert_eq!(j, js[k]);
                let (x, y) = other_two(f, j);
                assert!((a, b) == (x, y) || (a, b) == (y, x));
                // (f, a, b) is a rotation of FACE_VERTS[j]
                let fv = FACE_VERTS[j];
                let r = fv.iter().position(|&s| s == f).unwrap();
                assert_eq!((fv[(r + 1) % 3], fv[(r + 2) % 3]), (a, b));
            }
        }
    }

    #[test]
    fn static_bounds_are_off_for_tiny_or_flat_sets() {
        let b = StaticBounds::new(&[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]);
        assert!(b.isp.is_infinite() && b.o3d.is_infinite());
        let b = StaticBounds::new(&[[0.0, 0.0, 0.0], [1e-40, 1.0, 1.0]]);
        assert!(b.isp.is_infinite());
        let b = StaticBounds::new(&[[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]);
        assert!(b.isp > 0.0 && b.isp.is_finite() && b.o3d > 0.0 && b.o3d.is_finite());
    }

    #[test]
    fn bulk_matches_build_into() {
        let mut r = SplitMix(5);
        both((0..3000).map(|_| [r.unit(), r.unit(), r.unit()]).collect());
        // cospherical / coplanar degeneracies: a grid
        let mut g = Vec::new();
        for x in 0..9 {
            for y in 0..9 {
                for z in 0..9 {
                    g.push([x as f64, y as f64, z as f64]);
                }
            }
        }
        both(g);
        // near-degenerate: a jittered grid (every static test uncertain somewhere)
        let mut g = Vec::new();
        for x in 0..8 {
            for y in 0..8 {
                for z in 0..8 {
                    g.push([x as f64 + 1e-13 * r.unit(), y as f64, z as f64 + 1e-14 * r.unit()]);
                }
            }
        }
        both(g);
        // points on a sphere (cospherical everywhere)
        let sph: Vec<[f64; 3]> = (0..2000)
            .map(|_| {
                let (u, v) = (r.unit() * 2.0 - 1.0, r.unit() * std::f64::consts::TAU);
                let s = (1.0 - u * u).sqrt();
                [s * v.cos(), s * v.sin(), u]
            })
            .collect();
        both(sph);
    }
    #[test]
    #[allow(unsafe_code)]
    fn paired_and_avx_insphere_are_bitwise_the_scalar_one() {
        let mut r = SplitMix(9);
        for k in 0..200_000 {
            let scale = [1.0, 1e-7, 1e9, 3.0e-3][k % 4];
            let mut q = [[0.0; 3]; 5];
            for x in q.iter_mut() {
                for c in x.iter_mut() {
                    *c = if k % 5 == 0 { r.below(4) as f64 } else { (r.unit() - 0.5) * scale + 0.25 };
                }
            }
            let a = insphere_det(&q[0], &q[1], &q[2], &q[3], &q[4]);
            let b = insphere_det_scalar(&q[0], &q[1], &q[2], &q[3], &q[4]);
            assert_eq!(a.to_bits(), b.to_bits(), "{q:?}");
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // junk in the scratch lane must not matter
                let pt = |c: [f64; 3]| Pt { c, stamp: u32::MAX - k as u32, loc: 0x7ff8_0000 };
                let (pa, pb, pc, pd) = (pt(q[0]), pt(q[1]), pt(q[2]), pt(q[3]));
                // SAFETY: the CPU has AVX2
                let v = unsafe { avx::insphere_det(&pa, &pb, &pc, &pd, &q[4]) };
                // the same value; a zero may have the other sign
                assert!(v.to_bits() == b.to_bits() || (v == 0.0 && b == 0.0), "{q:?}: {v} {b}");
            }
        }
    }
}
