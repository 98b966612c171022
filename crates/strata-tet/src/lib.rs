//! strata-tet: a boundary-preserving Delaunay tetrahedralizer.
//!
//! It fills a closed, oriented triangle surface (one outer shell and any number of inner
//! shells, every normal `(b-a)×(c-a)` pointing into the region to mesh) with positively
//! oriented tetrahedra such that every input triangle is a face of exactly one tet and **no
//! point is added on the boundary**; surface point `i` is output point `i` (algorithms.md §7).
//!
//! # Entry points
//! ```text
//! pub fn tetrahedralize_surface(surface: &SurfaceMesh, params: &TetParams) -> Result<TetOutput, TetError>
//! pub fn validate_surface(surface: &SurfaceMesh) -> Result<(), TetError>
//! pub fn verify_output(mesh: &VolumeMesh, surface: &SurfaceMesh) -> Result<(), TetError>
//! pub fn delaunay(points: &[[f64; 3]]) -> Result<Tetrahedralization, TetError>
//! impl Tetrahedralization { pub fn check(&self, empty_sphere: bool) -> Result<(), TdsCheckError> }
//! ```
//! [`TetOutput::mesh`] is a [`VolumeMesh`] with tets only: `points` = the surface points in
//! the same order, then the interior points; `bnd_tris`, `bnd_tri_patch` and `patches` are the
//! input surface's. [`TetParams`] has `Default` (size growth 1.2) and `with_*` builders.
//!
//! # Pipeline ([`tetrahedralize_surface`])
//! 1. [`validate_surface`]: finite coordinates, no degenerate or duplicated triangle, every
//!    edge used exactly twice with opposite orientations (closed, oriented 2-manifold).
//! 2. Delaunay of the surface points plus the 8 corners of an enclosing box (so that every
//!    boundary triangle is interior to the hull; the corners are dropped at the end), by
//!    the kernel of [`delaunay()`](fn@delaunay): BRIO + Hilbert order, visibility walk, Bowyer–Watson with exact,
//!    symbolically perturbed predicates. Duplicated points are reported here.
//! 3. [`recover`]: constraint faces already present are flagged; the missing ones are
//!    recovered by flips first (2-3 and edge removal n→2n−4 chosen by a dynamic program that
//!    minimizes the tets still meeting the missing triangles), then by re-tetrahedralizing
//!    the cavity of the missing disk as cones from a vertex or from one new **interior**
//!    Steiner point per side (the ball re-triangulation of George–Borouchaki–Saltel 2003,
//!    applied directly, so no Steiner point ever lies on the boundary). When a triangle is
//!    left missing, the recovery is made once more on the same Delaunay tetrahedralization
//!    with the flip searches passing their stalls by short sequences of flips. Failure names
//!    the triangle ([`TetError::UnrecoverableFace`]).
//! 4. [`regions`]: flood fill across unconstrained faces; inside/outside read from the
//!    orientation of the constraint triangles; contradictions (intersecting or mis-oriented
//!    shells) are reported ([`TetError::InconsistentRegion`]).
//! 5. [`refine`]: nodal sizes from the surface edge lengths (ignoring the short lateral edges of
//!    stretched triangles), graded by [`TetParams::size_growth`] into the field
//!    `h(x) = min_v h_v + (g − 1)|x − v|` (exact at the surface, an upper bound from the sites
//!    owning nearby vertices at the points refinement adds); edge saturation with constrained
//!    Bowyer–Watson insertion (cavities never cross a constrained face; no point near a vertex
//!    or a boundary face of its cavity).
//! 6. [`improve`]: flips, collapse of interior vertices, point insertion in small cavities and
//!    smoothing of interior vertices around bad tets; min/max dihedral angles and the number of
//!    tets below 5° are reported in [`TetOutput`].
//! 7. [`verify_output`] (when [`TetParams::verify`]): every tet positive, every surface
//!    triangle a face of exactly one tet on its normal side, all other faces shared by two tets,
//!    surface points unmoved, every added point used.
//!
//! Every iterative step has a budget; running out gives [`TetError::BudgetExceeded`] naming the
//! stage. The library never prints and does not panic on bad input. Output is deterministic
//! (seeded orders, no hash-map iteration into output).
//!
//! # Modules (one stage each)
//! [`tds`] data structure and checker · [`hilbert`] BRIO + Hilbert order · [`filters`]
//! predicate filters · [`mod@delaunay`] location and Bowyer–Watson insertion · [`flips`] 2-3 flips
//! and edge removal · [`recover`] boundary recovery · [`regions`] exterior removal ·
//! [`refine`] size field and interior points · [`improve`] quality improvement and dihedral
//! statistics.
//!
//! # References
//! A. Bowyer, Comput. J. 24(2) 1981 and D. F. Watson, Comput. J. 24(2) 1981 (insertion);
//! N. Amenta, S. Choi, G. Rote, SoCG 2003 (BRIO); J. R. Shewchuk, DCG 18 1997 (predicates) and
//! "Two discrete optimization algorithms for the topological improvement of tetrahedral
//! meshes" 2002 (edge removal); O. Devillers, M. Teillaud, CGTA 44(3) 2011 (perturbation);
//! P.-L. George, F. Hecht, E. Saltel, CMAME 92 1991 and P.-L. George, H. Borouchaki, E. Saltel,
//! IJNME 58 2003 (boundary recovery, Steiner-point suppression); H. Si, ACM TOMS 41(2) 2015
//! (TetGen; ideas only, no code); J. Chen et al., Appl. Math. Model. 51 2017 (shell
//! transformation); C. Marot, J. Pellerin, J.-F. Remacle, IJNME 2019 (flat-array kernel).
//!
//! # Limits
//! At most 2^30 tet slots (`4*t+i` packing in `u32`), [`TetError::CapacityExceeded`] beyond.
//! Self-intersecting input is not detected by a separate exact test: it shows up as
//! [`TetError::UnrecoverableFace`] or [`TetError::InconsistentRegion`].
#![deny(unsafe_code)]
#![deny(rustdoc::broken_intra_doc_links)]
// Index loops over the 4 faces / 6 edges / 3 coordinates read better than iterator chains
// in this geometry code; the rest is checked.
#![allow(clippy::needless_range_loop, clippy::type_complexity, clippy::unnecessary_map_or)]

mod bulk;
pub mod delaunay;
pub mod filters;
pub mod flips;
pub mod hilbert;
pub mod improve;
pub mod recover;
pub mod refine;
pub mod regions;
pub mod size_regions;
pub mod tds;

pub use delaunay::delaunay;
pub use tds::{TdsCheckError, Tetrahedralization, GHOST};

use rustc_hash::FxHashMap;
use std::time::Instant;
use strata_mesh::volume_topology::visit_faces;
use strata_mesh::{SurfaceMesh, VertexId, VolumeMesh};
use strata_predicates::{orient2d, Sign};

/// Errors of strata-tet; each names the offending element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TetError {
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinitePoint {
        /// Vertex id.
        vertex: u32,
    },
    /// A coordinate's magnitude exceeds [`MAX_COORDINATE`] (the exact predicates would
    /// overflow).
    #[error("vertex {vertex} has a coordinate beyond ±1e50")]
    CoordinateOutOfRange {
        /// Vertex id.
        vertex: u32,
    },
    /// Two vertices have identical coordinates.
    #[error("vertices {a} and {b} coincide")]
    DuplicatePoint {
        /// Lower id.
        a: u32,
        /// Higher id.
        b: u32,
    },
    /// Fewer than four affinely independent points.
    #[error("the points are all coplanar (or fewer than four)")]
    DegenerateInput,
    /// A triangle has a repeated vertex, an out-of-range vertex, or collinear corners.
    #[error("triangle {tri} is degenerate")]
    DegenerateTriangle {
        /// Triangle index.
        tri: u32,
    },
    /// A triangle appears twice.
    #[error("triangle {tri} duplicates triangle {other}")]
    DuplicateTriangle {
        /// Triangle index.
        tri: u32,
        /// The earlier copy.
        other: u32,
    },
    /// An edge is used by one triangle only (open surface), or with inconsistent orientation.
    #[error("edge ({a}, {b}) of triangle {tri} is open or inconsistently oriented")]
    OpenSurface {
        /// Edge start.
        a: u32,
        /// Edge end.
        b: u32,
        /// A triangle using it.
        tri: u32,
    },
    /// An edge is used by more than two triangles.
    #[error("edge ({a}, {b}) is non-manifold")]
    NonManifoldEdge {
        /// Edge start.
        a: u32,
        /// Edge end.
        b: u32,
    },
    /// A boundary triangle could not be recovered as a tet face (intersecting shells,
    /// a vertex on the triangle, or a locked configuration).
    #[error("boundary triangle {tri} cannot be recovered")]
    UnrecoverableFace {
        /// Triangle index.
        tri: u32,
    },
    /// A region is bounded by triangles that disagree on which side is inside (intersecting
    /// or wrongly oriented shells).
    #[error("the region next to triangle {tri} is both inside and outside (intersecting or mis-oriented shells)")]
    InconsistentRegion {
        /// Triangle index.
        tri: u32,
    },
    /// A refinement region is unusable (empty, non-finite, non-positive size), or asks for more
    /// points than [`TetParams::max_interior_points`].
    #[error("refinement region {region}: {reason}")]
    InvalidRegion {
        /// Index of the region in [`TetParams::regions`].
        region: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A work budget ran out.
    #[error("budget exceeded in {stage}")]
    BudgetExceeded {
        /// Stage.
        stage: &'static str,
    },
    /// More than 2^30 tets.
    #[error("tet capacity (2^30) exceeded")]
    CapacityExceeded,
    /// Broken internal invariant (a bug).
    #[error("internal error: {0}")]
    Internal(&'static str),
}

/// Largest accepted coordinate magnitude: the in-sphere determinant is of degree 5, and
/// `(2e50)^5` stays far below `f64::MAX`.
pub const MAX_COORDINATE: f64 = 1e50;

/// Parameters of [`tetrahedralize_surface`].
#[derive(Clone, Debug, PartialEq)]
pub struct TetParams {
    /// Growth ratio of the size field away from the boundary (dimensionless, > 1; 1.2).
    pub size_growth: f64,
    /// Maximum number of interior Steiner points boundary recovery may add (10% of the
    /// triangles + 100 when `None`).
    pub max_steiner: Option<usize>,
    /// Insert graded interior points (true).
    pub refine: bool,
    /// Run quality improvement (true).
    pub quality: bool,
    /// Maximum number of interior points refinement may add (10 million).
    pub max_interior_points: usize,
    /// Lateral edges shorter than this fraction of the longest edge of their triangle are
    /// ignored by the size field (stretched transition triangles; 0.2).
    pub short_edge_ratio: f64,
    /// Run the full consistency checks at the end (true).
    pub verify: bool,
    /// Refinement regions: the size field is at most each region's size inside it, graded at
    /// `size_growth` outside ([`size_regions`]; none by default).
    pub regions: Vec<size_regions::Region>,
    /// Told each phase as it starts (`fill: Delaunay`, `fill: recovery`, `fill: refinement
    /// points` with the points inserted so far, `fill: improvement`; no total is known).
    pub progress: strata_mesh::progress::Progress,
}

impl Default for TetParams {
    fn default() -> Self {
        TetParams {
            size_growth: 1.2,
            max_steiner: None,
            refine: true,
            quality: true,
            max_interior_points: 10_000_000,
            short_edge_ratio: 0.2,
            verify: true,
            regions: Vec::new(),
            progress: strata_mesh::progress::Progress::default(),
        }
    }
}

impl TetParams {
    /// Sets [`TetParams::size_growth`].
    pub fn with_size_growth(mut self, g: f64) -> Self {
        self.size_growth = g;
        self
    }
    /// Sets [`TetParams::max_steiner`].
    pub fn with_max_steiner(mut self, n: usize) -> Self {
        self.max_steiner = Some(n);
        self
    }
    /// Sets [`TetParams::refine`].
    pub fn with_refine(mut self, on: bool) -> Self {
        self.refine = on;
        self
    }
    /// Sets [`TetParams::quality`].
    pub fn with_quality(mut self, on: bool) -> Self {
        self.quality = on;
        self
    }
    /// Sets [`TetParams::max_interior_points`].
    pub fn with_max_interior_points(mut self, n: usize) -> Self {
        self.max_interior_points = n;
        self
    }
    /// Sets [`TetParams::verify`].
    pub fn with_verify(mut self, on: bool) -> Self {
        self.verify = on;
        self
    }
}

/// Wall-clock seconds per stage.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TetTimings {
    /// Input validation.
    pub validate: f64,
    /// Delaunay of the surface points.
    pub delaunay: f64,
    /// Boundary recovery.
    pub recover: f64,
    /// Exterior removal.
    pub regions: f64,
    /// Interior point insertion.
    pub refine: f64,
    /// Quality improvement.
    pub improve: f64,
    /// Whole call.
    pub total: f64,
}

/// Result of [`tetrahedralize_surface`].
#[derive(Clone, Debug)]
pub struct TetOutput {
    /// Tets only; `points` = the surface points in the same order and ids, then interior
    /// points. `bnd_tris`/`bnd_tri_patch`/`patches` are the input surface's.
    pub mesh: VolumeMesh,
    /// Interior Steiner points added by boundary recovery and kept in the mesh (those that
    /// fell in a hole or outside are dropped from the output).
    pub steiner_interior: usize,
    /// Points added on the boundary: always 0 by construction (kept for the report).
    pub steiner_boundary: usize,
    /// Interior points added by refinement.
    pub refine_points: usize,
    /// Boundary triangles present right after the Delaunay step.
    pub faces_present_initially: usize,
    /// Boundary triangles recovered by flips.
    pub faces_by_flips: usize,
    /// Boundary triangles recovered by cavity re-tetrahedralization (a cone from a vertex or a
    /// kernel point).
    pub faces_by_cavity: usize,
    /// Boundary triangles recovered by a cavity grown to fit two chosen interior apexes (two
    /// interior Steiner points each time).
    pub faces_by_apex_cavity: usize,
    /// Boundary triangles recovered by an advancing-front fill of their cavity, the fallback
    /// for the disks no pair of apexes can cone (interior Steiner points where the front has
    /// no ear).
    pub faces_by_front: usize,
    /// Boundary edges recovered by the flips of the edge phase.
    pub edges_by_flips: usize,
    /// The boundary recovery was made a second time, on the same Delaunay tetrahedralization,
    /// with its flip searches passing their stalls by sequences of flips, after the first
    /// recovery left a triangle missing.
    pub recovery_restarted: bool,
    /// Flip sequences those searches made (each a few flips that together reduce the tets
    /// meeting a missing triangle or edge when no single flip does).
    pub flip_sequences: usize,
    /// Interior Steiner points boundary recovery added, including those that fell in a hole or
    /// outside and are not in the output ([`TetOutput::steiner_interior`] counts those kept).
    pub steiner_recovery_added: usize,
    /// Minimum dihedral angle over all tets, degrees.
    pub min_dihedral_deg: f64,
    /// Maximum dihedral angle over all tets, degrees.
    pub max_dihedral_deg: f64,
    /// Number of tets with a dihedral angle below 5°.
    pub num_below_5deg: usize,
    /// Stage timings.
    pub timings: TetTimings,
}

/// Validates the surface (finite points, sane triangles, closed and consistently oriented
/// 2-manifold edges). Duplicated points are found by the Delaunay step.
pub fn validate_surface(s: &SurfaceMesh) -> Result<(), TetError> {
    for (i, p) in s.points.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(TetError::NonFinitePoint { vertex: i as u32 });
        }
        if p.iter().any(|c| c.abs() > MAX_COORDINATE) {
            return Err(TetError::CoordinateOutOfRange { vertex: i as u32 });
        }
    }
    let n = s.points.len() as u32;
    let mut faces: FxHashMap<[u32; 3], u32> = FxHashMap::default();
    let mut dir: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    for (i, t) in s.tris.iter().enumerate() {
        let v = [t[0].0, t[1].0, t[2].0];
        if v.iter().any(|&x| x >= n) || v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
            return Err(TetError::DegenerateTriangle { tri: i as u32 });
        }
        let p = |k: usize| s.points[v[k] as usize];
        let collinear = (0..3).all(|k| {
            let pr = |q: [f64; 3]| [q[(k + 1) % 3], q[(k + 2) % 3]];
            orient2d(pr(p(0)), pr(p(1)), pr(p(2))) == Sign::Zero
        });
        if collinear {
            return Err(TetError::DegenerateTriangle { tri: i as u32 });
        }
        if let Some(&o) = faces.get(&flips::face_key(v)) {
            return Err(TetError::DuplicateTriangle { tri: i as u32, other: o });
        }
        faces.insert(flips::face_key(v), i as u32);
        for e in 0..3 {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            if dir.insert((a, b), i as u32).is_some() {
                return Err(TetError::NonManifoldEdge { a, b });
            }
        }
    }
    let mut keys: Vec<(&(u32, u32), &u32)> = dir.iter().collect();
    keys.sort_unstable();
    for (&(a, b), &t) in keys {
        if !dir.contains_key(&(b, a)) {
            return Err(TetError::OpenSurface { a, b, tri: t });
        }
    }
    if s.tris.len() < 4 {
        return Err(TetError::DegenerateInput);
    }
    Ok(())
}

/// Fills the closed surface `surface` (all shells, normals into the domain) with tets.
///
/// The output keeps surface point ids; every surface triangle is a face of exactly one tet;
/// no point is added on the boundary. Errors name the offending vertex, edge or triangle.
pub fn tetrahedralize_surface(surface: &SurfaceMesh, params: &TetParams) -> Result<TetOutput, TetError> {
    let t_all = Instant::now();
    let mut tm = TetTimings::default();
    let t = Instant::now();
    validate_surface(surface)?;
    size_regions::validate(&params.regions, params.max_interior_points)?;
    tm.validate = t.elapsed().as_secs_f64();

    // Points: surface points, then 8 corners of an enclosing box (removed at the end), so
    // that every boundary triangle is interior to the convex hull.
    let n_surf = surface.points.len();
    let mut pts = surface.points.clone();
    let (lo, hi) = strata_mesh::geom::bounding_box(&pts).unwrap_or(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]));
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max).max(1.0e-300);
    let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, (lo[2] + hi[2]) / 2.0];
    let r = 1.5 * ext;
    for k in 0..8 {
        pts.push([
            c[0] + if k & 1 != 0 { r } else { -r },
            c[1] + if k & 2 != 0 { r } else { -r },
            c[2] + if k & 4 != 0 { r } else { -r },
        ]);
    }
    let t = Instant::now();
    params.progress.report("fill: Delaunay", 0, 0);
    // the bulk kernel of `delaunay()`: the symbolic perturbation is keyed by these ids, so the
    // triangulation is the same unique (perturbed) Delaunay one the incremental kernel builds
    let (mut tds, mut ins) = delaunay::delaunay_with_stats(&pts)?;
    tds.rebuild_vertex_tet();
    tm.delaunay = t.elapsed().as_secs_f64();

    let tris: Vec<[u32; 3]> = surface.tris.iter().map(|t| [t[0].0, t[1].0, t[2].0]).collect();
    let cons = recover::Constraints::new(tris);
    let t = Instant::now();
    params.progress.report("fill: recovery", 0, 0);
    let max_steiner = params.max_steiner.unwrap_or(surface.tris.len() / 10 + 100);
    let stats = match recover::recover_boundary(&mut tds, &cons, max_steiner, false) {
        // the flips' lookahead from the first pass, on the same Delaunay tetrahedralization
        // made again: the greedy flips stall on needle strips folded back and forth between
        // other parts of the surface a layer height away, and the cavities they leave have
        // faces on which no vertex makes a free tet; sequences of flips recover most of those
        // strips before any cavity is made. Only a failed recovery pays for it.
        // Any failure of the second recovery reports the first one's missing face (a flip
        // sequence whose undo fails is an internal error of the second recovery alone, on its
        // own tetrahedralization): the callers' remedies (the pipeline's layer retry) start
        // from that face.
        Err(first @ TetError::UnrecoverableFace { .. }) => {
            (tds, ins) = delaunay::delaunay_with_stats(&pts)?;
            tds.rebuild_vertex_tet();
            let mut stats = recover::recover_boundary(&mut tds, &cons, max_steiner, true).map_err(|_| first)?;
            stats.lookahead_restart = true;
            stats
        }
        other => other?,
    };
    tm.recover = t.elapsed().as_secs_f64();

    let t = Instant::now();
    regions::carve(&mut tds, &cons)?;
    tm.regions = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let n_before_refine = tds.points.len();
    if params.refine {
        refine::refine(&mut tds, &cons, n_surf, params, &mut ins)?;
    }
    let refine_points = tds.points.len() - n_before_refine;
    tm.refine = t.elapsed().as_secs_f64();

    let t = Instant::now();
    if params.quality {
        params.progress.report("fill: improvement", 0, 0);
        improve::improve(&mut tds, &cons, n_surf + 8, &mut ins)?;
    }
    tm.improve = t.elapsed().as_secs_f64();

    // (no separate structural check of the whole tetrahedralization here: the final check below
    // verifies the part that becomes the output, its adjacency included, on the output itself)

    // Output: surface points keep their ids; the 8 box corners and any Steiner point left in
    // the exterior (unreferenced by interior tets) are dropped; interior points follow in
    // creation order.
    let mut used = vec![false; tds.points.len()];
    for t in tds.finite_tets() {
        if tds.tet_flags[t as usize] & tds::FLAG_EXTERIOR == 0 {
            for &x in &tds.tet_v[t as usize] {
                used[x as usize] = true;
            }
        }
    }
    let mut map = vec![u32::MAX; tds.points.len()];
    let mut out_pts = Vec::with_capacity(tds.points.len() - 8);
    let mut steiner_interior = 0;
    for i in 0..tds.points.len() {
        let keep = i < n_surf || (i >= n_surf + 8 && used[i]);
        if !keep {
            continue;
        }
        if i >= n_surf + 8 && i < n_before_refine {
            steiner_interior += 1;
        }
        map[i] = out_pts.len() as u32;
        out_pts.push(tds.points[i]);
    }
    // the output tets in slot order, their minimum and maximum dihedral angles in the same pass
    // (on the cosines: two `acos` in all), and, for the final check, each one's face adjacency
    // read from the tetrahedralization (a certificate that the check verifies face by face)
    let interior = |t: u32| tds.is_live(t) && !tds.is_ghost(t) && tds.tet_flags[t as usize] & tds::FLAG_EXTERIOR == 0;
    let mut out_index = vec![u32::MAX; if params.verify { tds.tet_v.len() } else { 0 }];
    let mut tets = Vec::new();
    let mut dstats = improve::DihedralStats::default();
    for t in 0..tds.tet_v.len() as u32 {
        if !interior(t) {
            continue;
        }
        let v = tds.tet_v[t as usize];
        let m = v.map(|x| map[x as usize]);
        if m.contains(&u32::MAX) {
            return Err(TetError::Internal("interior tet uses a bounding-box corner"));
        }
        if params.verify {
            out_index[t as usize] = tets.len() as u32;
        }
        dstats.add(&v.map(|x| tds.points[x as usize]));
        tets.push(m.map(VertexId));
    }
    let (dmin, dmax, nbad) = dstats.finish();
    let mesh = VolumeMesh {
        points: out_pts,
        tets,
        bnd_tris: surface.tris.clone(),
        bnd_tri_patch: surface.tri_patch.clone(),
        patches: surface.patches.clone(),
        ..Default::default()
    };
    if params.verify {
        let mut adj = Vec::with_capacity(mesh.tets.len());
        for t in 0..tds.tet_v.len() as u32 {
            if out_index[t as usize] == u32::MAX {
                continue;
            }
            adj.push(std::array::from_fn(|f| {
                let q = tds.tet_adj[t as usize][f];
                match out_index.get((q >> 2) as usize) {
                    Some(&k) if k != u32::MAX => k * 4 + (q & 3),
                    _ => NO_FACE,
                }
            }));
        }
        verify_with_adjacency(&mesh, surface, &cons.face_map, &adj)?;
    }
    tm.total = t_all.elapsed().as_secs_f64();
    Ok(TetOutput {
        mesh,
        steiner_interior,
        steiner_boundary: 0,
        refine_points,
        faces_present_initially: stats.num_present_initially,
        faces_by_flips: stats.num_by_flips,
        faces_by_cavity: stats.num_by_cavity,
        faces_by_apex_cavity: stats.num_by_apex_cavity,
        faces_by_front: stats.num_by_front,
        edges_by_flips: stats.num_edges_by_flips,
        recovery_restarted: stats.lookahead_restart,
        flip_sequences: stats.num_flip_sequences,
        steiner_recovery_added: stats.num_steiner_interior,
        min_dihedral_deg: dmin,
        max_dihedral_deg: dmax,
        num_below_5deg: nbad,
        timings: tm,
    })
}

/// Final consistency check of an output: every tet positive, every surface triangle a face of
/// exactly one tet (on its normal side), every other face shared by exactly two tets on opposite
/// sides, surface points unmoved, every added point used, and the tet volumes adding up to the
/// volume the surface encloses (relative 1e-8). The faces are matched by strata-mesh's face
/// map; the checks themselves are those of the fill's own final check, which takes the face
/// adjacency of its tetrahedralization as a certificate instead of matching the faces again.
pub fn verify_output(mesh: &VolumeMesh, surface: &SurfaceMesh) -> Result<(), TetError> {
    if !(mesh.pyramids.is_empty() && mesh.prisms.is_empty() && mesh.hexes.is_empty()) {
        return Err(TetError::Internal("output has cells other than tets"));
    }
    let nt = mesh.tets.len();
    if nt >= tds::MAX_TETS {
        return Err(TetError::CapacityExceeded);
    }
    let adj = match_faces(mesh)?;
    let cons = recover::Constraints::new(surface.tris.iter().map(|t| [t[0].0, t[1].0, t[2].0]).collect());
    verify_with_adjacency(mesh, surface, &cons.face_map, &adj)
}

/// The face adjacency of the tets of `mesh` (as [`verify_with_adjacency`] takes it) by
/// strata-mesh's face map (a counting sort by smallest vertex); its tet face `i` is the one
/// opposite vertex `i`, as in [`tds::FACE_VERTS`]. A face used by more than two tets is an error.
fn match_faces(mesh: &VolumeMesh) -> Result<Vec<[u32; 4]>, TetError> {
    let np = mesh.points.len();
    if mesh.tets.iter().any(|t| t.iter().any(|x| x.idx() >= np)) {
        return Err(TetError::Internal("output tet uses a point out of range"));
    }
    let mut adj = vec![[NO_FACE; 4]; mesh.tets.len()];
    let mut overused = false;
    visit_faces(mesh, |uses| match uses {
        [_] => {}
        [a, b] => {
            let (ta, fa) = (a.cell.index as usize, a.local_face as usize);
            let (tb, fb) = (b.cell.index as usize, b.local_face as usize);
            adj[ta][fa] = (tb * 4 + fb) as u32;
            adj[tb][fb] = (ta * 4 + fa) as u32;
        }
        _ => overused = true,
    });
    if overused {
        return Err(TetError::Internal("output faces are not conforming"));
    }
    Ok(adj)
}

/// "No neighbour" in the face adjacency [`verify_with_adjacency`] takes.
const NO_FACE: u32 = u32::MAX;

/// The checks of [`verify_output`] on a claimed face adjacency: `adj[k][f]` = `4 * k' + f'`
/// when face `f` of tet `k` (the face opposite vertex `f`) is face `f'` of tet `k'`, [`NO_FACE`]
/// when it is on the boundary; `face_map` maps the sorted vertex triple of every surface
/// triangle to its index. Nothing is taken on trust: every tet is positive (exact `orient3d`);
/// every claimed pair is symmetric and is the same triangle traversed in opposite directions
/// (so, the tets being positive, they lie on opposite sides of it); every unpaired face is a
/// surface triangle with the same orientation (normal into its tet), each triangle exactly once.
/// The tets then form a chain of positive tets whose boundary is exactly the surface, which
/// covers every point inside the surface exactly once and nothing outside: a tiling of the
/// domain, whatever the adjacency came from. The volume sum is checked as well.
fn verify_with_adjacency(
    mesh: &VolumeMesh,
    surface: &SurfaceMesh,
    face_map: &FxHashMap<[u32; 3], u32>,
    adj: &[[u32; 4]],
) -> Result<(), TetError> {
    for (i, p) in surface.points.iter().enumerate() {
        if mesh.points.get(i) != Some(p) {
            return Err(TetError::Internal("a surface point moved"));
        }
    }
    let np = mesh.points.len();
    let nt = mesh.tets.len();
    if adj.len() != nt {
        return Err(TetError::Internal("output faces are not conforming"));
    }
    let mut used = vec![false; np];
    for t in &mesh.tets {
        if t.iter().any(|x| x.idx() >= np) {
            return Err(TetError::Internal("output tet uses a point out of range"));
        }
        let p = |i: usize| &mesh.points[t[i].idx()];
        if strata_predicates::orient3d_filtered(p(0), p(1), p(2), p(3)) != Sign::Positive {
            return Err(TetError::Internal("output tet not positive"));
        }
        for x in t {
            used[x.idx()] = true;
        }
    }
    if used.iter().skip(surface.points.len()).any(|u| !u) {
        return Err(TetError::Internal("an interior point is not used by any tet"));
    }
    // the faces, inward cycles (normal toward the opposite vertex)
    let face = |k: usize, f: usize| -> [u32; 3] {
        let t = &mesh.tets[k];
        tds::FACE_VERTS[f].map(|i| t[i].0)
    };
    let not_conforming = TetError::Internal("output faces are not conforming");
    let mut tri_used = vec![false; surface.tris.len()];
    for k in 0..nt {
        for f in 0..4 {
            let fv = face(k, f);
            let a = adj[k][f];
            if a != NO_FACE {
                let (k2, g) = ((a >> 2) as usize, (a & 3) as usize);
                if k2 >= nt || adj[k2][g] != (k * 4 + f) as u32 {
                    return Err(not_conforming);
                }
                let gv = face(k2, g);
                if !regions::same_cyclic(fv, [gv[0], gv[2], gv[1]]) {
                    return Err(not_conforming);
                }
                continue;
            }
            let Some(&i) = face_map.get(&flips::face_key(fv)) else { return Err(not_conforming) };
            let tri = surface.tris.get(i as usize).ok_or(TetError::Internal("bad surface face map"))?;
            let tv = [tri[0].0, tri[1].0, tri[2].0];
            if flips::face_key(tv) != flips::face_key(fv) {
                return Err(TetError::Internal("bad surface face map"));
            }
            if !regions::same_cyclic(fv, tv) {
                return Err(TetError::UnrecoverableFace { tri: i });
            }
            if std::mem::replace(&mut tri_used[i as usize], true) {
                return Err(not_conforming);
            }
        }
    }
    if let Some(i) = tri_used.iter().position(|&u| !u) {
        return Err(TetError::UnrecoverableFace { tri: i as u32 });
    }
    // volume: the tets must fill exactly the region the surface encloses (divergence theorem;
    // the normals point into the domain, hence the sign); redundant after the checks above,
    // kept as a numerical cross-check
    let mut vt = 0.0;
    let mut scale = 0.0f64;
    for t in &mesh.tets {
        let p = |i: usize| &mesh.points[t[i].idx()];
        let v = tds::tet_volume(p(0), p(1), p(2), p(3));
        vt += v;
        scale += v.abs();
    }
    let mut vs = 0.0;
    for t in &surface.tris {
        let (a, b, c) = (surface.points[t[0].idx()], surface.points[t[1].idx()], surface.points[t[2].idx()]);
        vs -= tds::dot(&a, &tds::cross(&b, &c)) / 6.0;
    }
    if (vt - vs).abs() > 1e-8 * scale.max(f64::MIN_POSITIVE) {
        return Err(TetError::Internal("tet volumes do not add up to the enclosed volume"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::shapes;

    /// The certificate check rejects a wrong adjacency as well as a wrong mesh.
    #[test]
    fn verify_with_adjacency_checks_the_certificate() {
        let body = shapes::box_surface([0.0; 3], [1.0; 3], 2);
        let mut bx = shapes::box_surface([-4.0; 3], [5.0; 3], 1);
        for t in bx.tris.iter_mut() {
            t.swap(1, 2);
        }
        let mut s = body.clone();
        s.append(&bx);
        let out = tetrahedralize_surface(&s, &TetParams::default().with_refine(false)).expect("fill");
        let m = &out.mesh;
        let adj = match_faces(m).expect("faces");
        let cons = recover::Constraints::new(s.tris.iter().map(|t| [t[0].0, t[1].0, t[2].0]).collect());
        assert!(verify_with_adjacency(m, &s, &cons.face_map, &adj).is_ok());
        // an interior pair cut: both faces then claim to be surface triangles, which they are not
        let (k, f) =
            (0..adj.len()).flat_map(|k| (0..4).map(move |f| (k, f))).find(|&(k, f)| adj[k][f] != NO_FACE).unwrap();
        let mut bad = adj.clone();
        let o = bad[k][f];
        bad[k][f] = NO_FACE;
        bad[(o >> 2) as usize][(o & 3) as usize] = NO_FACE;
        assert!(verify_with_adjacency(m, &s, &cons.face_map, &bad).is_err());
        // a one-sided link
        let mut bad = adj.clone();
        bad[(o >> 2) as usize][(o & 3) as usize] = NO_FACE;
        assert!(verify_with_adjacency(m, &s, &cons.face_map, &bad).is_err());
        // a pair that is not the same triangle: face f of k linked to another face of its neighbour
        let mut bad = adj.clone();
        let g = ((o & 3) + 1) % 4;
        bad[k][f] = (o & !3) | g;
        assert!(verify_with_adjacency(m, &s, &cons.face_map, &bad).is_err());
        // a surface triangle claimed as an interior pair between two tets: find a boundary face and
        // link it to itself
        let (k2, f2) =
            (0..adj.len()).flat_map(|k| (0..4).map(move |f| (k, f))).find(|&(k, f)| adj[k][f] == NO_FACE).unwrap();
        let mut bad = adj.clone();
        bad[k2][f2] = (k2 * 4 + f2) as u32;
        assert!(verify_with_adjacency(m, &s, &cons.face_map, &bad).is_err());
        // the adjacency of another mesh: tets reordered but the certificate left as it was
        let mut m2 = m.clone();
        m2.tets.swap(0, 1);
        assert!(verify_with_adjacency(&m2, &s, &cons.face_map, &adj).is_err());
        // a surface triangle missing from the map
        let mut map2 = cons.face_map.clone();
        let key = flips::face_key([s.tris[3][0].0, s.tris[3][1].0, s.tris[3][2].0]);
        map2.remove(&key);
        assert!(verify_with_adjacency(m, &s, &map2, &adj).is_err());
    }
}
