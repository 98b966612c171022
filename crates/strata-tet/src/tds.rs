//! The tetrahedralization data structure: flat vertex and adjacency arrays with a ghost vertex.
//!
//! Layout after HXT (Marot, Pellerin, Remacle, IJNME 2019) and geogram: tet `t` has vertices
//! `tet_v[t] = [v0, v1, v2, v3]` with `orient3d(v0, v1, v2, v3) > 0`, and `tet_adj[t][i]` is the
//! packed face `4 * t' + i'` of the neighbour across face `i` (the face opposite `v_i`), whose
//! own slot `i'` points back. Hull tets carry the ghost vertex [`GHOST`] ("vertex at
//! infinity"); a ghost tet is "positive" in the sense that replacing the ghost by any point
//! strictly outside the hull, beyond its finite face, gives a positive tet.
//!
//! The packing caps the structure at 2^30 tets (about 1.07e9); growth past it returns
//! [`TetError::CapacityExceeded`](crate::TetError::CapacityExceeded).

use strata_predicates::{insphere_sos, orient3d, Sign};

/// The ghost vertex id, marking hull tets.
pub const GHOST: u32 = u32::MAX;
/// "No tet" / "no neighbour" sentinel.
pub const NONE: u32 = u32::MAX;
/// Maximum number of tet slots (the `4*t+i` packing in a `u32`).
pub const MAX_TETS: usize = 1 << 30;

/// `FACE_VERTS[i]`: local vertices of face `i` (opposite vertex `i`), ordered so that the face
/// normal `(b-a)×(c-a)` points into the tet, toward vertex `i`.
pub const FACE_VERTS: [[usize; 3]; 4] = [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]];

/// The six local edges of a tet.
pub const EDGES: [[usize; 2]; 6] = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];

/// Flag bit: tet slot is free (deleted).
pub const FLAG_DELETED: u8 = 1 << 4;
/// Flag bit: tet lies outside the meshed domain (after [`crate::regions`]).
pub const FLAG_EXTERIOR: u8 = 1 << 5;
/// Mask of the four "face i is constrained" bits.
pub const FLAG_FACES: u8 = 0x0f;

/// A tetrahedralization with adjacency.
#[derive(Clone, Debug, Default)]
pub struct Tetrahedralization {
    /// Vertex coordinates; ids are stable (input points first, Steiner points appended).
    pub points: Vec<[f64; 3]>,
    /// Four vertex ids per tet slot ([`GHOST`] for the vertex at infinity).
    pub tet_v: Vec<[u32; 4]>,
    /// Packed neighbour faces `4*t'+i'` across each face.
    pub tet_adj: Vec<[u32; 4]>,
    /// Bits 0..3: face i constrained; [`FLAG_DELETED`]; [`FLAG_EXTERIOR`].
    pub tet_flags: Vec<u8>,
    /// One incident live tet per vertex ([`NONE`] if the vertex is not in the mesh).
    pub vertex_tet: Vec<u32>,
    pub(crate) free: Vec<u32>,
    /// Ids used by the symbolic perturbation during construction (empty: the vertex ids).
    pub(crate) sos_ids: Vec<u32>,
    pub(crate) mark: Vec<u32>,
    pub(crate) cur_mark: u32,
}

/// A failed invariant found by [`Tetrahedralization::check`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TdsCheckError {
    /// Adjacency is not symmetric or the shared face's vertices differ.
    #[error("adjacency of tet {tet} face {face} is not symmetric")]
    Adjacency {
        /// Tet.
        tet: u32,
        /// Local face.
        face: usize,
    },
    /// A finite tet is not positively oriented.
    #[error("tet {tet} is not positively oriented")]
    Orientation {
        /// Tet.
        tet: u32,
    },
    /// A tet has a repeated vertex or more than one ghost.
    #[error("tet {tet} is malformed")]
    Malformed {
        /// Tet.
        tet: u32,
    },
    /// A vertex lies strictly inside the circumsphere of a tet (symbolically perturbed).
    #[error("vertex {vertex} violates the empty sphere of tet {tet}")]
    EmptySphere {
        /// Tet.
        tet: u32,
        /// Offending vertex.
        vertex: u32,
    },
    /// A constrained-face flag is not mirrored on the neighbour.
    #[error("constraint flag of tet {tet} face {face} is not mirrored")]
    ConstraintFlag {
        /// Tet.
        tet: u32,
        /// Local face.
        face: usize,
    },
    /// `vertex_tet` points to a tet that does not contain the vertex.
    #[error("vertex_tet of vertex {vertex} is stale")]
    VertexTet {
        /// Vertex.
        vertex: u32,
    },
}

#[inline]
pub(crate) fn pack(t: u32, f: usize) -> u32 {
    (t << 2) | f as u32
}
#[inline]
pub(crate) fn ptet(p: u32) -> u32 {
    p >> 2
}
#[inline]
pub(crate) fn pface(p: u32) -> usize {
    (p & 3) as usize
}

impl Tetrahedralization {
    /// An empty structure over the given points (no tets).
    pub fn with_points(points: Vec<[f64; 3]>) -> Self {
        let n = points.len();
        Tetrahedralization { points, vertex_tet: vec![NONE; n], ..Default::default() }
    }

    /// Number of tet slots (live, ghost and deleted).
    pub fn num_slots(&self) -> usize {
        self.tet_v.len()
    }

    /// True when slot `t` holds a live tet.
    #[inline]
    pub fn is_live(&self, t: u32) -> bool {
        self.tet_flags[t as usize] & FLAG_DELETED == 0
    }

    /// True when tet `t` has the ghost vertex.
    #[inline]
    pub fn is_ghost(&self, t: u32) -> bool {
        self.tet_v[t as usize].contains(&GHOST)
    }

    /// Iterator over live finite tets.
    pub fn finite_tets(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.tet_v.len() as u32).filter(move |&t| self.is_live(t) && !self.is_ghost(t))
    }

    /// Number of live finite tets.
    pub fn num_finite_tets(&self) -> usize {
        self.finite_tets().count()
    }

    /// Number of live finite, non-exterior tets.
    pub fn num_interior_tets(&self) -> usize {
        self.finite_tets().filter(|&t| self.tet_flags[t as usize] & FLAG_EXTERIOR == 0).count()
    }

    /// Neighbour tet across face `f` of `t`.
    #[inline]
    pub fn neighbor(&self, t: u32, f: usize) -> u32 {
        ptet(self.tet_adj[t as usize][f])
    }

    /// True when face `f` of `t` is constrained.
    #[inline]
    pub fn is_constrained(&self, t: u32, f: usize) -> bool {
        self.tet_flags[t as usize] & (1 << f) != 0
    }

    /// Marks face `f` of `t` (and its mirror) as constrained or not.
    pub fn set_constrained(&mut self, t: u32, f: usize, on: bool) {
        let p = self.tet_adj[t as usize][f];
        let (u, g) = (ptet(p), pface(p));
        if on {
            self.tet_flags[t as usize] |= 1 << f;
            self.tet_flags[u as usize] |= 1 << g;
        } else {
            self.tet_flags[t as usize] &= !(1 << f);
            self.tet_flags[u as usize] &= !(1 << g);
        }
    }

    /// The vertices of face `f` of tet `t`, oriented with normal into `t`.
    #[inline]
    pub fn face_vertices(&self, t: u32, f: usize) -> [u32; 3] {
        let v = &self.tet_v[t as usize];
        let fv = FACE_VERTS[f];
        [v[fv[0]], v[fv[1]], v[fv[2]]]
    }

    /// Allocates a tet slot, reusing freed ones.
    pub(crate) fn alloc(&mut self, v: [u32; 4]) -> Result<u32, crate::TetError> {
        if let Some(t) = self.free.pop() {
            let ti = t as usize;
            self.tet_v[ti] = v;
            self.tet_adj[ti] = [NONE; 4];
            self.tet_flags[ti] = 0;
            return Ok(t);
        }
        let t = self.tet_v.len();
        if t >= MAX_TETS - 1 {
            return Err(crate::TetError::CapacityExceeded);
        }
        self.tet_v.push(v);
        self.tet_adj.push([NONE; 4]);
        self.tet_flags.push(0);
        self.mark.push(0);
        Ok(t as u32)
    }

    /// Frees a tet slot.
    pub(crate) fn release(&mut self, t: u32) {
        self.tet_flags[t as usize] = FLAG_DELETED;
        self.free.push(t);
    }

    /// Links face `f` of `t` with face `g` of `u`.
    #[inline]
    pub(crate) fn link(&mut self, t: u32, f: usize, u: u32, g: usize) {
        self.tet_adj[t as usize][f] = pack(u, g);
        self.tet_adj[u as usize][g] = pack(t, f);
    }

    /// A fresh marking stamp (all previous marks become stale).
    pub(crate) fn new_mark(&mut self) -> u32 {
        if self.cur_mark >= u32::MAX - 4 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.cur_mark = 0;
        }
        self.cur_mark += 1;
        self.cur_mark
    }

    /// Index of vertex `v` in tet `t`, if present.
    #[inline]
    pub fn local_index(&self, t: u32, v: u32) -> Option<usize> {
        self.tet_v[t as usize].iter().position(|&x| x == v)
    }

    /// All live tets incident to vertex `v` (its star), in BFS order from `vertex_tet[v]`.
    pub fn vertex_star(&mut self, v: u32, out: &mut Vec<u32>) {
        out.clear();
        let t0 = self.vertex_tet[v as usize];
        if t0 == NONE {
            return;
        }
        let m = self.new_mark();
        self.mark[t0 as usize] = m;
        out.push(t0);
        let mut k = 0;
        while k < out.len() {
            let t = out[k];
            k += 1;
            let lv = match self.local_index(t, v) {
                Some(l) => l,
                None => continue,
            };
            for f in 0..4 {
                if f == lv {
                    continue;
                }
                let u = self.neighbor(t, f);
                if self.mark[u as usize] != m {
                    self.mark[u as usize] = m;
                    out.push(u);
                }
            }
        }
    }

    /// Finds a live tet that has both `a` and `b` as vertices (the edge `ab` exists).
    pub fn find_edge(&mut self, a: u32, b: u32, scratch: &mut Vec<u32>) -> Option<u32> {
        self.vertex_star(a, scratch);
        scratch.iter().copied().find(|&t| self.tet_v[t as usize].contains(&b))
    }

    /// The ring of tets around edge `ab`, starting at `t0` (which must contain `a` and `b`),
    /// in rotation order. Returns `(tet, vertex not in ab that follows in rotation)` pairs.
    ///
    /// Rotation: in tet `t` with local `ia`, `ib`, the two other local vertices `c`, `d` are
    /// ordered so that `orient(a, b, c, d) > 0`; the next tet is across the face opposite `c`
    /// (which contains `a`, `b`, `d`).
    pub fn edge_ring(&self, a: u32, b: u32, t0: u32, out: &mut Vec<(u32, u32)>) -> bool {
        out.clear();
        let mut t = t0;
        for _ in 0..10_000 {
            let v = self.tet_v[t as usize];
            let (ia, ib) = match (self.local_index(t, a), self.local_index(t, b)) {
                (Some(x), Some(y)) => (x, y),
                _ => return false,
            };
            let (c, d) = other_two(ia, ib);
            // orient(a,b,c,d) positive iff the permutation (ia,ib,c,d) is even.
            let (c, d) = if perm_even([ia, ib, c, d]) { (c, d) } else { (d, c) };
            out.push((t, v[c]));
            t = self.neighbor(t, c);
            let _ = d;
            if t == t0 {
                return true;
            }
        }
        false
    }

    /// The structural part of [`Self::check`] in one linear pass: distinct vertices, at most one
    /// ghost, symmetric live neighbour links over matching faces, mirrored constraint flags.
    /// Orientation, the empty-sphere test and the vertex → tet map are not looked at.
    pub fn check_adjacency(&self) -> Result<(), TdsCheckError> {
        for t in 0..self.tet_v.len() as u32 {
            if self.is_live(t) {
                self.check_links(t)?;
            }
        }
        Ok(())
    }

    /// The structural checks of live tet `t`: distinct vertices with at most one ghost; every
    /// neighbour link live and pointing back; both sides of each face on the same three vertices
    /// (the neighbour holds our three, and its opposite vertex is not one of ours); constraint
    /// flags mirrored. Returns the number of ghost vertices.
    fn check_links(&self, t: u32) -> Result<usize, TdsCheckError> {
        let nt = self.tet_v.len() as u32;
        let v = self.tet_v[t as usize];
        let ghosts = v.iter().filter(|&&x| x == GHOST).count();
        let distinct = v[0] != v[1] && v[0] != v[2] && v[0] != v[3] && v[1] != v[2] && v[1] != v[3] && v[2] != v[3];
        if ghosts > 1 || !distinct {
            return Err(TdsCheckError::Malformed { tet: t });
        }
        for f in 0..4 {
            let q = self.tet_adj[t as usize][f];
            if q == NONE {
                return Err(TdsCheckError::Adjacency { tet: t, face: f });
            }
            let (u, g) = (ptet(q), pface(q));
            if u >= nt || !self.is_live(u) || self.tet_adj[u as usize][g] != pack(t, f) {
                return Err(TdsCheckError::Adjacency { tet: t, face: f });
            }
            let w = self.tet_v[u as usize];
            if v.contains(&w[g]) || (0..4).any(|k| k != f && !w.contains(&v[k])) {
                return Err(TdsCheckError::Adjacency { tet: t, face: f });
            }
            if self.is_constrained(t, f) != self.is_constrained(u, g) {
                return Err(TdsCheckError::ConstraintFlag { tet: t, face: f });
            }
        }
        Ok(ghosts)
    }

    /// Checks the invariants: adjacency symmetry (with matching vertex sets), mirrored
    /// constraint flags, ghost closure, positive orientation of every finite tet, valid
    /// `vertex_tet`, and optionally the (symbolically perturbed) empty-circumsphere property
    /// against every vertex adjacent through a face (local Delaunay, which is equivalent to the
    /// global property for a triangulation of the convex hull; Delaunay's lemma).
    pub fn check(&self, empty_sphere: bool) -> Result<(), TdsCheckError> {
        let nt = self.tet_v.len() as u32;
        for t in 0..nt {
            if !self.is_live(t) {
                continue;
            }
            let v = self.tet_v[t as usize];
            let ghosts = self.check_links(t)?;
            if ghosts == 0 {
                let p = |i: usize| &self.points[v[i] as usize];
                if orient3d(p(0), p(1), p(2), p(3)) != Sign::Positive {
                    return Err(TdsCheckError::Orientation { tet: t });
                }
            }
            for f in 0..4 {
                let (u, g) = (ptet(self.tet_adj[t as usize][f]), pface(self.tet_adj[t as usize][f]));
                if empty_sphere && ghosts == 0 && !self.is_ghost(u) {
                    let w = self.tet_v[u as usize][g];
                    let p = |i: usize| &self.points[v[i] as usize];
                    let s = insphere_sos(p(0), p(1), p(2), p(3), &self.points[w as usize], v[0], v[1], v[2], v[3], w);
                    if s == Sign::Positive {
                        return Err(TdsCheckError::EmptySphere { tet: t, vertex: w });
                    }
                }
                if empty_sphere && ghosts == 0 && self.is_ghost(u) {
                    // the hull must be convex: the ghost's neighbours across its other faces
                    // are hull faces; checked via the ghost tets' finite faces below.
                }
            }
            if empty_sphere && ghosts == 1 {
                // Convexity of the hull: for a ghost tet, the finite vertex opposite the
                // finite face in each adjacent ghost tet must not lie strictly outside.
                let g = v.iter().position(|&x| x == GHOST).unwrap_or(0);
                for f in 0..4 {
                    if f == g {
                        continue;
                    }
                    let u = self.neighbor(t, f);
                    let ug = self.tet_adj[t as usize][f];
                    let w = self.tet_v[u as usize][pface(ug)];
                    if w == GHOST {
                        continue;
                    }
                    let mut vv = v;
                    vv[g] = w;
                    let p = |i: usize| &self.points[vv[i] as usize];
                    if orient3d(p(0), p(1), p(2), p(3)) == Sign::Positive {
                        return Err(TdsCheckError::EmptySphere { tet: t, vertex: w });
                    }
                }
            }
        }
        for (vi, &t) in self.vertex_tet.iter().enumerate() {
            if t == NONE {
                continue;
            }
            if t >= nt || !self.is_live(t) || !self.tet_v[t as usize].contains(&(vi as u32)) {
                return Err(TdsCheckError::VertexTet { vertex: vi as u32 });
            }
        }
        Ok(())
    }

    /// Signed volume (floating point) of finite tet `t`.
    pub fn volume(&self, t: u32) -> f64 {
        let v = self.tet_v[t as usize];
        tet_volume(
            &self.points[v[0] as usize],
            &self.points[v[1] as usize],
            &self.points[v[2] as usize],
            &self.points[v[3] as usize],
        )
    }
}

/// The two local indices of `0..4` other than `i` and `j` (ascending).
#[inline]
pub(crate) fn other_two(i: usize, j: usize) -> (usize, usize) {
    let mut r = [0usize; 2];
    let mut k = 0;
    for x in 0..4 {
        if x != i && x != j {
            r[k] = x;
            k += 1;
        }
    }
    (r[0], r[1])
}

/// True when the permutation `p` of `0..4` is even.
#[inline]
pub(crate) fn perm_even(p: [usize; 4]) -> bool {
    let mut inv = 0;
    for i in 0..4 {
        for j in i + 1..4 {
            if p[i] > p[j] {
                inv += 1;
            }
        }
    }
    inv % 2 == 0
}

/// Signed volume of the tet `a, b, c, d` (floating point, for measures only).
#[inline]
pub fn tet_volume(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    let u = sub(b, a);
    let v = sub(c, a);
    let w = sub(d, a);
    dot(&cross(&u, &v), &w) / 6.0
}

/// `a - b`.
#[inline]
pub fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// Dot product.
#[inline]
pub fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// Cross product.
#[inline]
pub fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
/// Euclidean norm.
#[inline]
pub fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
