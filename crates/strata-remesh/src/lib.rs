//! strata-remesh: feature-preserving isotropic remeshing of a closed surface, for users who
//! want better cells from a poor CAD export (needles, fans). The layers and the fill work
//! without it. Entry points: [`remesh`] with [`RemeshParams`], [`default_target_edge`],
//! [`project::hausdorff`]; [`plane::mesh_plane_region`] triangulates a plane region bounded
//! by given edges (symmetry planes).
//!
//! The method is M. Botsch, L. Kobbelt, "A remeshing approach to multiresolution modeling",
//! SGP 2004 (doi:10.1145/1057432.1057457): for a target edge length `L`, repeat (1) split every
//! edge longer than 4/3·L at its midpoint, (2) collapse every edge shorter than 4/5·L when no
//! edge it creates is longer than 4/3·L, (3) flip edges, (4) move each vertex tangentially
//! toward the centroid of its neighbours; every new or moved vertex is projected back onto the
//! input surface (onto its feature lines for a feature vertex), so the result stays on the
//! input. Deviations, each for CAD needles: splits repeat until no edge is long (a needle
//! thousands of targets long is cut in one round); flips are Delaunay flips first, then the
//! paper's valence flips ([`flip`]: splitting a needle gives two needles, only flips make
//! them fat); a collapse neither end can absorb may go to the edge's midpoint; `L` shrinks
//! where the surface curves (a chord-error size field, [`RemeshParams::chord_error`]), no
//! further than [`RemeshParams::min_edge`]; rounds of flips and smoothing alone end the run.
//!
//! Features: an edge whose two triangles lie on different patches, or meet at a dihedral
//! angle over [`RemeshParams::feature_angle_deg`] ([`FEATURE_ANGLE_DEG`] by default), is a
//! feature edge. Feature edges are split but never flipped; a vertex on exactly two feature
//! edges slides along them only; a corner never moves and is never removed: a vertex on one
//! or more than two feature edges, a cone's tip, a kink of a feature line, and the point where
//! a finely sampled feature line turns by more than the feature angle within one target
//! length ([`corners`]). Triangles of frozen patches ([`RemeshParams::frozen`]) are kept as
//! they are, and so are their vertices and edges; each output triangle keeps its patch.
//!
//! The local operations keep the surface a closed oriented 2-manifold (the corner table's
//! invariant and the link condition, [`table`]). Whether a flip, collapse or move folds a
//! triangle over is decided by exact `orient3d` tests against the local normal
//! ([`flip::flip_is_valid`], [`stays_on_side`]); a normal turning by more than a named angle,
//! or a new edge further from the input than the chord error, refuses it as well. The result
//! is not checked for self-intersection here: the pipeline validates it like any input.
//! Nothing iterates a hash set into output order: the output is the same for the same input.

pub mod corners;
pub mod flip;
pub mod plane;
pub mod project;
pub mod table;

use std::collections::HashSet;

use strata_mesh::{SurfaceMesh, VertexId};

use crate::project::{hausdorff, Target};
use crate::table::{next, prev, Table, NONE};

/// Parameters of [`remesh`].
#[derive(Clone, Debug, PartialEq)]
pub struct RemeshParams {
    /// Target edge length (input units); `None`: the length of equilateral triangles of the
    /// same total area and count as the remeshed patches.
    pub target_edge: Option<f64>,
    /// Dihedral angle (degrees, between triangle normals) above which an edge is a feature.
    pub feature_angle_deg: f64,
    /// Rounds of split, collapse, flip and smoothing.
    pub iterations: usize,
    /// Largest distance between a straight edge and the curved input it replaces, as a
    /// fraction of the input's size: edges shrink where the surface curves, to
    /// `sqrt(8·ε/κ)` for curvature κ (the chord error of a circular arc is `h²κ/8`).
    pub chord_error: f64,
    /// Per patch: keep its triangles unchanged (empty: none frozen).
    pub frozen: Vec<bool>,
    /// Smallest target edge length where the surface curves (input units); `None`:
    /// [`MIN_TARGET_FRACTION`] of the target. Boundary layers want the wall spacing no finer
    /// than their last layer is thick (their transition to isotropic cells); the chord error
    /// is then not met where the surface curves more tightly.
    pub min_edge: Option<f64>,
}

impl Default for RemeshParams {
    fn default() -> Self {
        RemeshParams {
            target_edge: None,
            feature_angle_deg: FEATURE_ANGLE_DEG,
            iterations: 10,
            chord_error: 5e-4,
            frozen: Vec::new(),
            min_edge: None,
        }
    }
}

/// What [`remesh`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RemeshStats {
    /// The largest target edge length used (where the surface is flat).
    pub target_edge: f64,
    /// Triangles in and out.
    pub triangles_in: usize,
    /// Triangles out.
    pub triangles_out: usize,
    /// Feature edges of the input.
    pub feature_edges: usize,
    /// Operations done.
    pub splits: usize,
    /// Collapses done.
    pub collapses: usize,
    /// Flips done.
    pub flips: usize,
    /// The sampled two-sided Hausdorff distance to the input ([`project::hausdorff`]).
    pub hausdorff: f64,
    /// Where the Hausdorff distance is reached (a sample of either surface).
    pub hausdorff_at: [f64; 3],
    /// The largest extent of the bounding box of the remeshed (not frozen) input triangles.
    pub size: f64,
    /// Shape ([`strata_mesh::quality::tri_shape`]) of the remeshed triangles, before.
    pub quality_in: ShapeStats,
    /// Shape of the remeshed triangles, after.
    pub quality_out: ShapeStats,
}

/// Minimum and mean of the shape `4√3·A / Σl²` (1 equilateral, 0 degenerate) over the
/// triangles of the patches that are not frozen.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShapeStats {
    /// The worst triangle.
    pub min: f64,
    /// The mean over the triangles.
    pub mean: f64,
}

impl ShapeStats {
    /// The shapes of the triangles of `s` whose patch is not frozen (`frozen[patch]`).
    pub fn of(s: &SurfaceMesh, frozen: &[bool]) -> ShapeStats {
        let (mut min, mut sum, mut n) = (f64::INFINITY, 0.0, 0usize);
        for (f, t) in s.tris.iter().enumerate() {
            if frozen.get(s.tri_patch[f].idx()).copied().unwrap_or(false) {
                continue;
            }
            let [a, b, c] = t.map(|v| s.points[v.idx()]);
            let q = strata_mesh::quality::tri_shape(a, b, c);
            min = min.min(q);
            sum += q;
            n += 1;
        }
        if n == 0 {
            return ShapeStats::default();
        }
        ShapeStats { min, mean: sum / n as f64 }
    }
}

/// The remeshed surface.
#[derive(Clone, Debug)]
pub struct RemeshOutput {
    /// The surface: the input's patches; the kept input vertices first, in their order.
    pub surface: SurfaceMesh,
    /// What was done.
    pub stats: RemeshStats,
}

/// Why remeshing failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RemeshError {
    /// The input is not a closed, oriented 2-manifold.
    #[error("triangle {tri}: the surface is not a closed, oriented 2-manifold")]
    NotManifold {
        /// A triangle at the fault.
        tri: usize,
    },
    /// A parameter out of range.
    #[error("invalid remeshing parameter: {0}")]
    Params(String),
    /// The spatial index could not be built (non-finite or huge coordinates).
    #[error("{0}")]
    Spatial(String),
}

/// Default feature angle (degrees between the normals of an edge's two triangles): CAD
/// exports of smooth surfaces turn by well under this between neighbouring facets (a cosine-
/// spaced NACA leading edge by about 20° at 48 intervals a side), while trailing edges, blunt
/// bases and wing tips turn by more.
pub const FEATURE_ANGLE_DEG: f64 = 30.0;

/// Split when longer than this times the target (Botsch–Kobbelt 2004).
pub const SPLIT_RATIO: f64 = 4.0 / 3.0;
/// Collapse when shorter than this times the target.
pub const COLLAPSE_RATIO: f64 = 4.0 / 5.0;
/// A collapse, flip or move may turn a triangle's unit normal by at most this angle
/// (cosine), so the surface does not fold.
pub const MIN_NORMAL_COS: f64 = 0.5;
/// Edge targets change by at most this much per unit of distance (a graded size field).
pub const SIZE_GRADE: f64 = 0.5;
/// Edge targets are never below this fraction of the largest target.
pub const MIN_TARGET_FRACTION: f64 = 0.02;

/// The Hausdorff distance is sampled at this fraction of the target edge length
/// ([`project::hausdorff`]).
pub const HAUSDORFF_SPACING: f64 = 0.25;

/// A collapse may leave edges up to the split threshold, [`SPLIT_RATIO`] times the target,
/// whose sagitta on a curve is this many times the chord error the target was sized for
/// (the sagitta grows with the square of the length).
pub const CHORD_SLACK: f64 = SPLIT_RATIO * SPLIT_RATIO;

/// Rounds of flips and smoothing alone after the last split and collapse, which leave the
/// triangles around their changes to be evened out.
pub const FINAL_RELAX_ROUNDS: usize = 3;

/// Split passes per round, at most: a needle `2^k` target lengths long is cut to size in `k`
/// passes, each splitting every long edge once.
pub const MAX_SPLIT_PASSES: usize = 16;

/// Tangential smoothing moves a vertex this fraction of the way to its neighbours' centroid.
pub const SMOOTH_STEP: f64 = 0.5;

/// How a vertex may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Free,
    Feature,
    Fixed,
}

pub(crate) struct Remesher {
    t: Table,
    kind: Vec<Kind>,
    feature: HashSet<(u32, u32)>,
    frozen_tri: Vec<bool>,
    target: Target,
    /// Target edge length at each vertex.
    h: Vec<f64>,
    /// The target edge length at the input's vertices (interpolated for new positions).
    h_input: Vec<f64>,
    /// Absolute chord error allowed.
    eps: f64,
    stats: RemeshStats,
    corners: Vec<u32>,
    na: Vec<u32>,
    nb: Vec<u32>,
}

pub(crate) fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
pub(crate) fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        [0.0; 3]
    }
}
pub(crate) fn normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    unit(cross(sub(b, a), sub(c, a)))
}

/// Remeshes `s` (closed, manifold, consistently oriented) as the module doc says.
pub fn remesh(s: &SurfaceMesh, p: &RemeshParams) -> Result<RemeshOutput, RemeshError> {
    if !(p.feature_angle_deg.is_finite() && (0.0..=180.0).contains(&p.feature_angle_deg)) {
        return Err(RemeshError::Params(format!("feature angle {} is not in [0, 180] degrees", p.feature_angle_deg)));
    }
    if !(p.chord_error.is_finite() && p.chord_error > 0.0) {
        return Err(RemeshError::Params(format!("chord error {} must be a positive number", p.chord_error)));
    }
    for (what, h) in [("target edge length", p.target_edge), ("smallest edge length", p.min_edge)] {
        if let Some(h) = h {
            if !(h.is_finite() && h > 0.0) {
                return Err(RemeshError::Params(format!("{what} {h} must be a positive number")));
            }
        }
    }
    let mut r = Remesher::new(s, p)?;
    for _ in 0..p.iterations {
        for _ in 0..MAX_SPLIT_PASSES {
            if r.split_long() == 0 {
                break;
            }
        }
        r.collapse_short();
        r.flip_edges();
        r.smooth();
    }
    for _ in 0..FINAL_RELAX_ROUNDS {
        r.flip_edges();
        r.smooth();
    }
    let surface = r.surface(s);
    r.stats.triangles_out = surface.tris.len();
    r.stats.quality_in = ShapeStats::of(s, &p.frozen);
    r.stats.quality_out = ShapeStats::of(&surface, &p.frozen);
    (r.stats.hausdorff, r.stats.hausdorff_at) =
        hausdorff(&surface, s, HAUSDORFF_SPACING * r.stats.target_edge, &p.frozen)?;
    Ok(RemeshOutput { surface, stats: r.stats })
}

/// Target edge length per vertex: `l`, lowered where the surface curves to keep the chord
/// error under `eps` (`h = sqrt(8·eps/κ)`), then graded ([`SIZE_GRADE`]) along the edges.
/// The curvature across a non-feature edge is the angle between its triangles' normals over
/// the distance between their opposite vertices measured across the edge (the sum of the two
/// heights on it): on a strip of span-long needles this reads the chordwise curvature.
fn curvature_sizes(t: &Table, feature: &HashSet<(u32, u32)>, l: f64, eps: f64, floor: f64) -> Vec<f64> {
    let mut h = vec![l; t.pos.len()];
    let tri = |c: u32| {
        let b = c - c % 3;
        [t.pos[t.v(b) as usize], t.pos[t.v(b + 1) as usize], t.pos[t.v(b + 2) as usize]]
    };
    for c in 0..t.cv.len() as u32 {
        let o = t.opp[c as usize];
        if c > o || o == NONE {
            continue;
        }
        let (a, b) = t.edge(c);
        if feature.contains(&key(a, b)) {
            continue;
        }
        let ([p0, p1, p2], [q0, q1, q2]) = (tri(c), tri(o));
        let cosang = dot(normal(p0, p1, p2), normal(q0, q1, q2)).clamp(-1.0, 1.0);
        let (pa, pb) = (t.pos[a as usize], t.pos[b as usize]);
        let e = norm(sub(pb, pa)).max(f64::MIN_POSITIVE);
        let height = |x: [f64; 3]| norm(cross(sub(pb, pa), sub(x, pa))) / e;
        let width = height(t.pos[t.v(c) as usize]) + height(t.pos[t.v(o) as usize]);
        let kappa = cosang.acos() / width.max(f64::MIN_POSITIVE);
        if kappa > 0.0 {
            let hk = (8.0 * eps / kappa).sqrt().max(floor);
            for v in [a, b] {
                h[v as usize] = h[v as usize].min(hk);
            }
        }
    }
    // grading: h_v <= h_u + SIZE_GRADE·|uv| along every edge, to a fixed point
    for _ in 0..t.pos.len().min(64) {
        let mut changed = false;
        for c in 0..t.cv.len() as u32 {
            let (a, b) = t.edge(c);
            let d = norm(sub(t.pos[a as usize], t.pos[b as usize]));
            let lim = h[b as usize] + SIZE_GRADE * d;
            if h[a as usize] > lim {
                h[a as usize] = lim;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    h
}

/// Corners that no feature-edge count shows: a vertex on no feature edge whose triangles'
/// normals differ by more than the feature angle (a cone's tip), and a vertex on two feature
/// edges that turn by more than the feature angle there (a kink in a feature line). Both
/// become fixed; `cos_feature` is the cosine of the feature angle.
fn fix_sharp_vertices(t: &Table, feature: &HashSet<(u32, u32)>, cos_feature: f64, kind: &mut [Kind]) {
    let (mut corners, mut nbrs, mut normals) = (Vec::new(), Vec::new(), Vec::new());
    for v in 0..kind.len() as u32 {
        let pv = t.pos[v as usize];
        match kind[v as usize] {
            Kind::Fixed => {}
            Kind::Free => {
                t.corners_around(v, &mut corners);
                normals.clear();
                normals.extend(
                    corners.iter().map(|&c| normal(pv, t.pos[t.v(next(c)) as usize], t.pos[t.v(prev(c)) as usize])),
                );
                let spread =
                    normals.iter().enumerate().any(|(i, m)| normals[i + 1..].iter().any(|n| dot(*m, *n) < cos_feature));
                if spread {
                    kind[v as usize] = Kind::Fixed;
                }
            }
            Kind::Feature => {
                t.neighbours(v, &mut corners, &mut nbrs);
                let ends: Vec<u32> = nbrs.iter().copied().filter(|&x| feature.contains(&key(v, x))).collect();
                if let [x, y] = ends[..] {
                    let (dx, dy) = (unit(sub(pv, t.pos[x as usize])), unit(sub(t.pos[y as usize], pv)));
                    if dot(dx, dy) < cos_feature {
                        kind[v as usize] = Kind::Fixed;
                    }
                }
            }
        }
    }
}

/// The default target edge length: the edge of equilateral triangles with the area of the
/// triangles of the patches not `frozen`, as many as there are. On a CAD export of needles
/// this is the size its triangle count affords, where the mean edge length would be set by
/// the needles' long sides.
pub fn default_target_edge(s: &SurfaceMesh, frozen: &[bool]) -> f64 {
    let (mut area, mut n) = (0.0, 0usize);
    for (f, tri) in s.tris.iter().enumerate() {
        if !frozen.get(s.tri_patch[f].idx()).copied().unwrap_or(false) {
            let [a, b, c] = tri.map(|v| s.points[v.idx()]);
            area += 0.5 * norm(cross(sub(b, a), sub(c, a)));
            n += 1;
        }
    }
    (4.0 * area / (3f64.sqrt() * n.max(1) as f64)).sqrt()
}

/// Exact test that moving the apex of triangle `(from, x, y)` to `to` keeps it on the same
/// side of the edge `x`–`y`, seen along `n` (the triangle's normal): the signs of `orient3d`
/// against the plane through `x`, `y` and the constructed point `x + n` agree and are not
/// zero. A move that fails it folds the triangle over.
pub fn stays_on_side(x: [f64; 3], y: [f64; 3], from: [f64; 3], to: [f64; 3], n: [f64; 3]) -> bool {
    let xn = [x[0] + n[0], x[1] + n[1], x[2] + n[2]];
    let s = strata_predicates::orient3d(&x, &y, &xn, &from);
    s != strata_predicates::Sign::Zero && strata_predicates::orient3d(&x, &y, &xn, &to) == s
}

/// The largest extent of the bounding box of the triangles not in `frozen_tri`.
fn free_size(s: &SurfaceMesh, frozen_tri: &[bool]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (f, t) in s.tris.iter().enumerate() {
        if frozen_tri[f] {
            continue;
        }
        for v in t {
            let p = s.points[v.idx()];
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
    }
    (0..3).map(|d| hi[d] - lo[d]).fold(0.0f64, f64::max)
}

impl Remesher {
    fn new(s: &SurfaceMesh, p: &RemeshParams) -> Result<Remesher, RemeshError> {
        let rows: Vec<[u32; 3]> = s.tris.iter().map(|t| [t[0].0, t[1].0, t[2].0]).collect();
        let t = Table::new(s.points.clone(), &rows, s.tri_patch.clone())
            .map_err(|e| RemeshError::NotManifold { tri: e.tri })?;
        let frozen_tri: Vec<bool> =
            s.tri_patch.iter().map(|q| p.frozen.get(q.idx()).copied().unwrap_or(false)).collect();
        // features of the input
        let cos_feature = p.feature_angle_deg.to_radians().cos();
        let tri_normal = |f: usize| {
            let [a, b, c] = s.tris[f].map(|v| s.points[v.idx()]);
            normal(a, b, c)
        };
        let mut feature = HashSet::new();
        let mut segs = Vec::new();
        for c in 0..t.cv.len() as u32 {
            let o = t.opp[c as usize];
            if c > o {
                continue;
            }
            let (f, g) = (c as usize / 3, o as usize / 3);
            if s.tri_patch[f] != s.tri_patch[g] || dot(tri_normal(f), tri_normal(g)) < cos_feature {
                let (a, b) = t.edge(c);
                feature.insert(key(a, b));
                segs.push([s.points[a as usize], s.points[b as usize]]);
            }
        }
        let mut count = vec![0u32; s.points.len()];
        for &(a, b) in &feature {
            count[a as usize] += 1;
            count[b as usize] += 1;
        }
        let mut kind: Vec<Kind> = count
            .iter()
            .map(|&n| {
                if n == 0 {
                    Kind::Free
                } else if n == 2 {
                    Kind::Feature
                } else {
                    Kind::Fixed
                }
            })
            .collect();
        for (f, tri) in s.tris.iter().enumerate() {
            if frozen_tri[f] {
                for v in tri {
                    kind[v.idx()] = Kind::Fixed;
                }
            }
        }
        fix_sharp_vertices(&t, &feature, cos_feature, &mut kind);
        let l = p.target_edge.unwrap_or_else(|| default_target_edge(s, &p.frozen));
        let target = Target::new(s, segs)?;
        let size = free_size(s, &frozen_tri);
        let eps = p.chord_error * size;
        let floor = p.min_edge.map_or(MIN_TARGET_FRACTION * l, |m| m.min(l));
        let h = curvature_sizes(&t, &feature, l, eps, floor);
        corners::fix_resolution_corners(&t, &feature, &h, p.feature_angle_deg.to_radians(), &mut kind);
        let stats = RemeshStats {
            target_edge: l,
            triangles_in: s.tris.len(),
            feature_edges: feature.len(),
            size,
            ..Default::default()
        };
        Ok(Remesher {
            t,
            kind,
            feature,
            frozen_tri,
            target,
            h_input: h.clone(),
            h,
            eps,
            stats,
            corners: Vec::new(),
            na: Vec::new(),
            nb: Vec::new(),
        })
    }

    /// The target length of the edge opposite `c`: the mean of its ends'.
    fn goal(&self, c: u32) -> f64 {
        let (a, b) = self.t.edge(c);
        0.5 * (self.h[a as usize] + self.h[b as usize])
    }

    fn len(&self, c: u32) -> f64 {
        let (a, b) = self.t.edge(c);
        norm(sub(self.t.pos[a as usize], self.t.pos[b as usize]))
    }

    /// An edge the operations may touch: live, listed once, both triangles unfrozen.
    pub(crate) fn operable(&self, c: u32) -> bool {
        let o = self.t.opp[c as usize];
        self.t.alive[c as usize / 3]
            && o != NONE
            && c < o
            && !self.frozen_tri[c as usize / 3]
            && !self.frozen_tri[o as usize / 3]
    }

    /// One pass of Botsch–Kobbelt splitting: every edge longer than 4/3·L at the start of
    /// the pass is split once at its (projected) midpoint. Edges are taken by their end
    /// vertices, since a split moves the other edges of its two triangles to new corners; the
    /// edges the pass creates wait for the next round, where collapses and flips have shaped
    /// the triangles around them (splitting them at once chases slivers along feature lines).
    fn split_long(&mut self) -> usize {
        let before = self.stats.splits;
        let long: Vec<(u32, u32)> = (0..self.t.cv.len() as u32)
            .filter(|&c| self.operable(c) && self.len(c) > SPLIT_RATIO * self.goal(c))
            .map(|c| self.t.edge(c))
            .collect();
        let mut corners = Vec::new();
        for (a, b) in long {
            self.t.corners_around(a, &mut corners);
            let Some(&k) = corners.iter().find(|&&k| self.t.v(next(k)) == b) else { continue };
            // the corner opposite edge (a, b) is the one after a's corner k in its triangle
            let c = prev(k);
            if !self.operable(c) && !self.operable(self.t.opp[c as usize]) {
                continue;
            }
            let (pa, pb) = (self.t.pos[a as usize], self.t.pos[b as usize]);
            let mid = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0, (pa[2] + pb[2]) / 2.0];
            let is_feature = self.feature.contains(&key(a, b));
            let hm = 0.5 * (self.h[a as usize] + self.h[b as usize]);
            let at = if is_feature {
                self.target.onto_features(mid, hm)
            } else {
                self.target.onto_surface(mid, self.t.patch[c as usize / 3])
            };
            self.t.split(c, at);
            let m = self.t.pos.len() as u32 - 1;
            self.h.push(self.target.interpolate(at, &self.h_input).unwrap_or(hm));
            self.frozen_tri.extend_from_slice(&[false, false]);
            if is_feature {
                self.feature.remove(&key(a, b));
                self.feature.insert(key(a, m));
                self.feature.insert(key(m, b));
                self.kind.push(Kind::Feature);
            } else {
                self.kind.push(Kind::Free);
            }
            self.stats.splits += 1;
        }
        self.stats.splits - before
    }

    /// Whether removing the first vertex of the edge opposite `c` into its second is allowed.
    fn may_collapse(&mut self, c: u32, at: [f64; 3]) -> bool {
        let (a, b) = self.t.edge(c);
        let edge_is_feature = self.feature.contains(&key(a, b));
        match self.kind[a as usize] {
            Kind::Fixed => return false,
            Kind::Feature if !edge_is_feature => return false,
            Kind::Free if edge_is_feature => return false,
            _ => {}
        }
        let (mut corners, mut na, mut nb) =
            (std::mem::take(&mut self.corners), std::mem::take(&mut self.na), std::mem::take(&mut self.nb));
        let ok = self.t.collapse_keeps_manifold(c, &mut corners, &mut na, &mut nb);
        (self.corners, self.na, self.nb) = (corners, na, nb);
        let dead = [c / 3, self.t.opp[c as usize] / 3];
        ok && self.ring_accepts(a, b, at, dead) && (at == self.t.pos[b as usize] || self.ring_accepts(b, b, at, dead))
    }

    /// Whether the triangles at `v` (but the `dead` ones) accept `v` moving to `to` as vertex
    /// `keep` of the collapse: no new edge past the split threshold, no fold (the normal turns
    /// by at most [`MIN_NORMAL_COS`], the exact side test [`stays_on_side`]), every new edge
    /// within the chord tolerance.
    fn ring_accepts(&mut self, v: u32, keep: u32, to: [f64; 3], dead: [u32; 2]) -> bool {
        let mut corners = std::mem::take(&mut self.corners);
        self.t.corners_around(v, &mut corners);
        let pv = self.t.pos[v as usize];
        let ok = corners.iter().filter(|&&k| !dead.contains(&(k / 3))).all(|&k| {
            let (x, y) = (self.t.v(next(k)), self.t.v(prev(k)));
            let (px, py) = (self.t.pos[x as usize], self.t.pos[y as usize]);
            let hi = SPLIT_RATIO * 0.5 * (self.h[keep as usize] + self.h[x as usize]);
            let n_old = normal(pv, px, py);
            norm(sub(px, to)) <= hi
                && dot(n_old, normal(to, px, py)) >= MIN_NORMAL_COS
                && stays_on_side(px, py, pv, to, n_old)
                && self.chord_ok(to, px, self.feature.contains(&key(v, x)))
        });
        self.corners = corners;
        ok
    }

    /// Whether the straight segment `x`–`y` stays within the chord error of the input at its
    /// midpoint: of the input's feature lines for a feature edge (a chord of a curved feature
    /// line lies in the faces beside it, so the surface distance would not see it), of the
    /// surface otherwise.
    fn chord_ok(&self, x: [f64; 3], y: [f64; 3], feature: bool) -> bool {
        let m = [(x[0] + y[0]) / 2.0, (x[1] + y[1]) / 2.0, (x[2] + y[2]) / 2.0];
        let d =
            if feature { norm(sub(self.target.onto_features(m, norm(sub(x, y))), m)) } else { self.target.distance(m) };
        d <= CHORD_SLACK * self.eps
    }

    fn collapse_short(&mut self) {
        for c in 0..self.t.cv.len() as u32 {
            if !self.operable(c) || self.len(c) >= COLLAPSE_RATIO * self.goal(c) {
                continue;
            }
            // remove the end that is freer; the first end when both are alike
            let o = self.t.opp[c as usize];
            let (a, b) = self.t.edge(c);
            let order = if self.kind[b as usize] == Kind::Free && self.kind[a as usize] != Kind::Free {
                [o, c]
            } else {
                [c, o]
            };
            // onto either end, then, between two free vertices, onto the edge's midpoint
            let (pa, pb) = (self.t.pos[a as usize], self.t.pos[b as usize]);
            let both_free = self.kind[a as usize] == Kind::Free && self.kind[b as usize] == Kind::Free;
            let mid = both_free.then(|| {
                let m = [0, 1, 2].map(|d| 0.5 * (pa[d] + pb[d]));
                self.target.onto_surface(m, self.t.patch[c as usize / 3])
            });
            let tries = [(order[0], None), (order[1], None)].into_iter().chain(mid.map(|m| (c, Some(m))));
            for (k, at) in tries {
                let (_, keep) = self.t.edge(k);
                let to = at.unwrap_or(self.t.pos[keep as usize]);
                if self.may_collapse(k, to) {
                    let (gone, keep) = self.t.edge(k);
                    let edge = key(a, b);
                    if self.feature.remove(&edge) {
                        // the other feature edge at the removed vertex now ends at `keep`
                        let mut nbrs = Vec::new();
                        let mut corners = std::mem::take(&mut self.corners);
                        self.t.neighbours(gone, &mut corners, &mut nbrs);
                        self.corners = corners;
                        if let Some(&x) = nbrs.iter().find(|&&x| x != keep && self.feature.contains(&key(gone, x))) {
                            self.feature.remove(&key(gone, x));
                            self.feature.insert(key(keep, x));
                        }
                    }
                    self.t.collapse(k);
                    if at.is_some() {
                        self.t.pos[keep as usize] = to;
                        if let Some(h) = self.target.interpolate(to, &self.h_input) {
                            self.h[keep as usize] = h;
                        }
                    }
                    self.stats.collapses += 1;
                    break;
                }
            }
        }
    }

    pub(crate) fn valence(&mut self, v: u32) -> i64 {
        let mut corners = std::mem::take(&mut self.corners);
        self.t.corners_around(v, &mut corners);
        let n = corners.len() as i64;
        self.corners = corners;
        n
    }

    /// Tangential smoothing with projection: positions computed from the current ones for
    /// every movable vertex, then applied one by one where no triangle at the vertex turns by
    /// more than the allowed angle.
    fn smooth(&mut self) {
        let n = self.t.pos.len();
        let mut moved: Vec<Option<[f64; 3]>> = vec![None; n];
        let (mut corners, mut nbrs) = (Vec::new(), Vec::new());
        for v in 0..n as u32 {
            let k = self.kind[v as usize];
            if k == Kind::Fixed || self.t.vc[v as usize] == NONE {
                continue;
            }
            self.t.neighbours(v, &mut corners, &mut nbrs);
            let pv = self.t.pos[v as usize];
            let pick: Vec<u32> = if k == Kind::Feature {
                nbrs.iter().copied().filter(|&x| self.feature.contains(&key(v, x))).collect()
            } else {
                nbrs.clone()
            };
            if pick.is_empty() {
                continue;
            }
            let mut g = [0.0; 3];
            for &x in &pick {
                let px = self.t.pos[x as usize];
                for d in 0..3 {
                    g[d] += px[d] / pick.len() as f64;
                }
            }
            let step = sub(g, pv);
            let np = if k == Kind::Feature {
                let q = [pv[0] + SMOOTH_STEP * step[0], pv[1] + SMOOTH_STEP * step[1], pv[2] + SMOOTH_STEP * step[2]];
                self.target.onto_features(q, self.h[v as usize])
            } else {
                let mut nv = [0.0; 3];
                for &c in &corners {
                    let (x, y) = (self.t.v(next(c)), self.t.v(prev(c)));
                    let f = cross(sub(self.t.pos[x as usize], pv), sub(self.t.pos[y as usize], pv));
                    for d in 0..3 {
                        nv[d] += f[d];
                    }
                }
                let nv = unit(nv);
                let along = dot(step, nv);
                let t = [step[0] - along * nv[0], step[1] - along * nv[1], step[2] - along * nv[2]];
                let q = [pv[0] + SMOOTH_STEP * t[0], pv[1] + SMOOTH_STEP * t[1], pv[2] + SMOOTH_STEP * t[2]];
                self.target.onto_surface(q, self.t.patch[corners[0] as usize / 3])
            };
            moved[v as usize] = Some(np);
        }
        for v in 0..n as u32 {
            let Some(np) = moved[v as usize] else { continue };
            self.t.corners_around(v, &mut corners);
            let pv = self.t.pos[v as usize];
            let ok = corners.iter().all(|&c| {
                let (x, y) = (self.t.pos[self.t.v(next(c)) as usize], self.t.pos[self.t.v(prev(c)) as usize]);
                let n_old = normal(pv, x, y);
                dot(n_old, normal(np, x, y)) >= MIN_NORMAL_COS && stays_on_side(x, y, pv, np, n_old)
            });
            if ok {
                self.t.pos[v as usize] = np;
                if let Some(h) = self.target.interpolate(np, &self.h_input) {
                    self.h[v as usize] = h;
                }
            }
        }
        self.corners = corners;
    }

    /// The live triangles and the vertices they use, in order.
    fn surface(&self, s: &SurfaceMesh) -> SurfaceMesh {
        let mut id = vec![VertexId::NONE; self.t.pos.len()];
        let mut out = SurfaceMesh { patches: s.patches.clone(), ..Default::default() };
        for (v, &c) in self.t.vc.iter().enumerate() {
            if c != NONE {
                id[v] = VertexId::from_idx(out.points.len());
                out.points.push(self.t.pos[v]);
            }
        }
        for (f, &alive) in self.t.alive.iter().enumerate() {
            if alive {
                out.tris.push([0, 1, 2].map(|i| id[self.t.cv[3 * f + i] as usize]));
                out.tri_patch.push(self.t.patch[f]);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_mesh::check::check_surface;
    use strata_mesh::shapes::{fan_cylinder, icosphere, l_block, ruled_wing};
    use strata_mesh::{FaceId, PatchId};

    /// Largest ratio of longest edge to the smallest altitude over the triangles of `s`.
    fn worst_aspect(s: &SurfaceMesh) -> f64 {
        s.tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| s.points[v.idx()]);
                let l = [norm(sub(b, a)), norm(sub(c, b)), norm(sub(a, c))];
                let longest = l.iter().cloned().fold(0.0, f64::max);
                let area2 = norm(cross(sub(b, a), sub(c, a)));
                longest * longest / area2.max(f64::MIN_POSITIVE)
            })
            .fold(0.0, f64::max)
    }

    fn assert_sound(name: &str, out: &RemeshOutput) {
        let r = check_surface(&out.surface);
        assert!(r.open_edges.is_empty() && r.non_manifold_edges.is_empty(), "{name}: {r}");
        assert!(r.inconsistent_edges.is_empty() && r.degenerate_tris.is_empty(), "{name}: {r}");
        assert!(strata_spatial::self_intersections(&out.surface).is_empty(), "{name}: self-intersecting");
    }

    /// CAD needles become well-shaped triangles on the same surface: a strip wing and a fan
    /// cylinder, closed, manifold and intersection-free, within 0.5 % of their size of the
    /// input, with the worst aspect ratio down by an order of magnitude.
    #[test]
    fn needles_become_well_shaped_triangles_on_the_input() {
        for (name, s) in
            [("strip_wing", ruled_wing(24, 3.0, 0.6, 0.4, false)), ("fan_cylinder", fan_cylinder(32, 0.5, 3.0))]
        {
            let out = remesh(&s, &RemeshParams::default()).unwrap();
            assert_sound(name, &out);
            let st = &out.stats;
            assert!(st.hausdorff < 5e-3 * st.size, "{name}: Hausdorff {} of size {}", st.hausdorff, st.size);
            let (before, after) = (worst_aspect(&s), worst_aspect(&out.surface));
            assert!(after < before / 10.0, "{name}: worst aspect {before} -> {after}");
            assert!(st.splits > 0 && st.collapses > 0 && st.flips > 0, "{name}: {st:?}");
        }
    }

    /// Sharp corners and edges are kept: every corner of the L-block is still a vertex, at its
    /// place, and no point leaves the block's faces.
    #[test]
    fn corners_and_feature_edges_are_kept() {
        let s = l_block();
        let out = remesh(&s, &RemeshParams { target_edge: Some(0.2), ..Default::default() }).unwrap();
        assert_sound("l_block", &out);
        for p in &s.points {
            assert!(out.surface.points.contains(p), "corner {p:?} lost");
        }
        assert!(out.stats.hausdorff < 1e-9, "{:?}", out.stats);
        assert!(out.surface.tris.len() > 10 * s.tris.len());
    }

    /// A frozen patch keeps its triangles exactly.
    #[test]
    fn frozen_patches_are_unchanged() {
        let mut s = icosphere(3);
        s.patches.push(strata_mesh::Patch::new("cap", strata_mesh::BoundaryKind::Farfield));
        for f in 0..s.tris.len() {
            if s.tri_points(FaceId::from_idx(f)).iter().all(|p| p[2] > 0.5) {
                s.tri_patch[f] = PatchId::from_idx(1);
            }
        }
        let frozen: Vec<[[f64; 3]; 3]> = (0..s.tris.len())
            .filter(|&f| s.tri_patch[f].idx() == 1)
            .map(|f| s.tri_points(FaceId::from_idx(f)))
            .collect();
        let p =
            RemeshParams { target_edge: Some(0.3), chord_error: 0.05, frozen: vec![false, true], ..Default::default() };
        let out = remesh(&s, &p).unwrap();
        assert_sound("sphere", &out);
        let kept: Vec<[[f64; 3]; 3]> = (0..out.surface.tris.len())
            .filter(|&f| out.surface.tri_patch[f].idx() == 1)
            .map(|f| out.surface.tri_points(FaceId::from_idx(f)))
            .collect();
        assert_eq!(kept, frozen);
        assert!(out.surface.tris.len() < s.tris.len(), "the free part is coarsened to 0.3");
    }
}
