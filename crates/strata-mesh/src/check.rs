//! Validity checkers with typed reports (style rule 7).
//!
//! - [`check_surface`] → [`SurfaceReport`]: ids and patches in range, finite points, degenerate
//!   (exactly collinear) and duplicate triangles, closed, manifold, consistently oriented per
//!   component, signed volume per component. Self-intersection is *not* tested here (it lives
//!   in `strata-spatial`); the facade fills [`SurfaceReport::self_intersections`].
//! - [`check_volume`] → [`VolumeReport`]: every corner Jacobian and sub-tetrahedron positive
//!   (exact, [`crate::quality::is_valid_cell`]), conformity (every interior face shared by
//!   exactly two cells with the same vertex set and opposite orientation; quad faces against
//!   split triangles reported as non-conforming), boundary faces covered by `bnd_tris` /
//!   `bnd_quads` with valid patches and correct orientation, boundary closed, unused and
//!   non-finite points, duplicate cells.
//!
//! Every list of offenders is an [`Offenders`]: the first [`MAX_LISTED`] items plus the total
//! count. Reports implement `Display` (no serde) and `is_valid()`.

use crate::id::{FaceId, FaceSide, PatchId, VertexId};
pub use crate::quality::MAX_LISTED;
use crate::quality::{add_cell, gather_cell_points, is_valid_cell, QualitySummary, SUMMARY_CHUNK};
use crate::surface::SurfaceMesh;
use crate::topology::SurfaceTopology;
use crate::volume::{CellRef, VolumeMesh};
use crate::volume_topology::{cell_face_vertices, face_key, is_reversed_cycle, par_fold_faces, CellFace, FaceKey};
use rayon::prelude::*;
use std::fmt;
use strata_predicates::{orient2d, Sign};

/// A capped list of offending items with their total count.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Offenders<T> {
    /// Total number of offenders.
    pub total: usize,
    /// The first [`MAX_LISTED`] offenders, in a deterministic order.
    pub items: Vec<T>,
}

impl<T> Default for Offenders<T> {
    fn default() -> Self {
        Self { total: 0, items: Vec::new() }
    }
}

impl<T> Offenders<T> {
    /// Records one offender.
    pub fn push(&mut self, t: T) {
        self.total += 1;
        if self.items.len() < MAX_LISTED {
            self.items.push(t);
        }
    }
    /// No offender.
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }
    /// Total count.
    pub fn len(&self) -> usize {
        self.total
    }
}

impl<T: fmt::Debug> Offenders<T> {
    fn write(&self, f: &mut fmt::Formatter<'_>, what: &str) -> fmt::Result {
        if self.total == 0 {
            return Ok(());
        }
        write!(f, "  {what}: {}", self.total)?;
        let shown: Vec<String> = self.items.iter().take(10).map(|x| format!("{x:?}")).collect();
        write!(f, " [{}{}]", shown.join(", "), if self.total > shown.len() { ", …" } else { "" })?;
        writeln!(f)
    }
}

/// One connected component of a surface.
#[derive(Clone, Debug, PartialEq)]
pub struct ComponentInfo {
    /// Number of triangles.
    pub num_tris: usize,
    /// No open or non-manifold edge.
    pub closed: bool,
    /// No inconsistently oriented edge.
    pub consistently_oriented: bool,
    /// Enclosed signed volume (positive for outward normals; meaningful when closed and
    /// consistently oriented). A negative value on a body means it is inside-out, but the
    /// outer boundary of a domain (a farfield box) legitimately has normals pointing inward.
    pub signed_volume: f64,
}

/// Result of [`check_surface`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceReport {
    /// Number of points.
    pub num_points: usize,
    /// Number of triangles.
    pub num_tris: usize,
    /// `tri_patch.len() != tris.len()`.
    pub tri_patch_len_mismatch: bool,
    /// Triangles referring to a vertex past the end of `points`.
    pub out_of_range: Offenders<(FaceId, VertexId)>,
    /// Points with a NaN or infinite coordinate.
    pub non_finite_points: Offenders<VertexId>,
    /// Triangles whose patch id is not in `patches`.
    pub bad_patch_ids: Offenders<(FaceId, PatchId)>,
    /// Triangles with a repeated vertex or three exactly collinear points (zero area).
    pub degenerate_tris: Offenders<FaceId>,
    /// Pairs `(first, duplicate)` of triangles with the same vertex set.
    pub duplicate_tris: Offenders<(FaceId, FaceId)>,
    /// Open edges (used by one triangle).
    pub open_edges: Offenders<FaceSide>,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: Offenders<[VertexId; 2]>,
    /// Vertices whose ring is several fans although their edges are manifold.
    pub non_manifold_vertices: Offenders<VertexId>,
    /// Manifold edges traversed twice in the same direction.
    pub inconsistent_edges: Offenders<[FaceSide; 2]>,
    /// Connected components (through manifold edges); empty when the topology could not be
    /// built (out-of-range ids).
    pub components: Vec<ComponentInfo>,
    /// Points used by no triangle (informational; not an error).
    pub unused_points: usize,
    /// Number of self-intersecting triangle pairs, when a caller with a spatial index has
    /// computed it (`strata-spatial`); `None` = not checked.
    pub self_intersections: Option<usize>,
}

impl SurfaceReport {
    /// Every check passed: a closed, manifold, consistently oriented surface with valid ids,
    /// finite points, no degenerate or duplicate triangle, and no known self-intersection.
    pub fn is_valid(&self) -> bool {
        !self.tri_patch_len_mismatch
            && self.out_of_range.is_empty()
            && self.non_finite_points.is_empty()
            && self.bad_patch_ids.is_empty()
            && self.degenerate_tris.is_empty()
            && self.duplicate_tris.is_empty()
            && self.is_closed_manifold()
            && self.inconsistent_edges.is_empty()
            && self.self_intersections.unwrap_or(0) == 0
    }
    /// No open edge, non-manifold edge or non-manifold vertex (and the topology was built).
    pub fn is_closed_manifold(&self) -> bool {
        self.out_of_range.is_empty()
            && self.open_edges.is_empty()
            && self.non_manifold_edges.is_empty()
            && self.non_manifold_vertices.is_empty()
    }
    /// Components that are closed and consistently oriented but have negative volume
    /// (inside-out if they are bodies).
    pub fn inside_out_components(&self) -> Vec<usize> {
        (0..self.components.len())
            .filter(|&c| {
                let i = &self.components[c];
                i.closed && i.consistently_oriented && i.signed_volume < 0.0
            })
            .collect()
    }
}

impl fmt::Display for SurfaceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "surface: {} points, {} triangles, {} components: {}",
            self.num_points,
            self.num_tris,
            self.components.len(),
            if self.is_valid() { "valid" } else { "INVALID" }
        )?;
        if self.tri_patch_len_mismatch {
            writeln!(f, "  tri_patch length differs from the triangle count")?;
        }
        self.out_of_range.write(f, "vertex ids out of range (triangle, vertex)")?;
        self.non_finite_points.write(f, "non-finite points")?;
        self.bad_patch_ids.write(f, "patch ids out of range (triangle, patch)")?;
        self.degenerate_tris.write(f, "degenerate triangles")?;
        self.duplicate_tris.write(f, "duplicate triangles")?;
        self.open_edges.write(f, "open edges")?;
        self.non_manifold_edges.write(f, "non-manifold edges")?;
        self.non_manifold_vertices.write(f, "non-manifold vertices")?;
        self.inconsistent_edges.write(f, "inconsistently oriented edges")?;
        let inv = self.inside_out_components();
        if !inv.is_empty() {
            writeln!(f, "  components with negative volume (inside-out bodies?): {inv:?}")?;
        }
        if self.unused_points > 0 {
            writeln!(f, "  unused points: {}", self.unused_points)?;
        }
        match self.self_intersections {
            Some(n) => writeln!(f, "  self-intersecting pairs: {n}"),
            None => writeln!(f, "  self-intersections: not checked"),
        }
    }
}

/// Exactly collinear: every coordinate-plane projection has zero orientation.
fn collinear(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let proj = |p: [f64; 3], i: usize, j: usize| [p[i], p[j]];
    [(0, 1), (1, 2), (2, 0)].iter().all(|&(i, j)| orient2d(proj(a, i, j), proj(b, i, j), proj(c, i, j)) == Sign::Zero)
}

/// Checks a surface; never panics.
pub fn check_surface(mesh: &SurfaceMesh) -> SurfaceReport {
    let np = mesh.points.len();
    let mut r = SurfaceReport {
        num_points: np,
        num_tris: mesh.tris.len(),
        tri_patch_len_mismatch: mesh.tri_patch.len() != mesh.tris.len(),
        ..Default::default()
    };
    for (i, p) in mesh.points.iter().enumerate() {
        if !p.iter().all(|x| x.is_finite()) {
            r.non_finite_points.push(VertexId::from_idx(i));
        }
    }
    let mut used = vec![false; np];
    for (f, t) in mesh.tris.iter().enumerate() {
        let fid = FaceId::from_idx(f);
        let mut ok = true;
        for &v in t {
            if v.idx() >= np {
                r.out_of_range.push((fid, v));
                ok = false;
            } else {
                used[v.idx()] = true;
            }
        }
        if let Some(&p) = mesh.tri_patch.get(f) {
            if p.idx() >= mesh.patches.len() {
                r.bad_patch_ids.push((fid, p));
            }
        }
        if !ok {
            continue;
        }
        let repeated = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
        if repeated || collinear(mesh.points[t[0].idx()], mesh.points[t[1].idx()], mesh.points[t[2].idx()]) {
            r.degenerate_tris.push(fid);
        }
    }
    r.unused_points = used.iter().filter(|u| !**u).count();

    // duplicates by sorted vertex set
    let mut keys: Vec<([u32; 3], u32)> = mesh
        .tris
        .iter()
        .enumerate()
        .map(|(f, t)| {
            let mut k = [t[0].0, t[1].0, t[2].0];
            k.sort_unstable();
            (k, f as u32)
        })
        .collect();
    keys.sort_unstable();
    for w in keys.windows(2) {
        if w[0].0 == w[1].0 {
            // report against the first of the run
            let first = keys.partition_point(|k| k.0 < w[1].0);
            r.duplicate_tris.push((FaceId(keys[first].1), FaceId(w[1].1)));
        }
    }

    if let Ok(topo) = SurfaceTopology::build(mesh) {
        for &s in &topo.boundary_edges {
            r.open_edges.push(s);
        }
        for &e in &topo.non_manifold_edges {
            r.non_manifold_edges.push(e);
        }
        for &v in &topo.non_manifold_vertices {
            r.non_manifold_vertices.push(v);
        }
        for &e in &topo.inconsistent_edges {
            r.inconsistent_edges.push(e);
        }
        let closed = topo.component_is_closed();
        let vols = topo.component_signed_volumes(mesh);
        let mut comps: Vec<ComponentInfo> = (0..topo.num_components)
            .map(|c| ComponentInfo {
                num_tris: 0,
                closed: closed[c],
                consistently_oriented: true,
                signed_volume: vols[c],
            })
            .collect();
        for &c in &topo.tri_component {
            comps[c as usize].num_tris += 1;
        }
        for [s, _] in &topo.inconsistent_edges {
            comps[topo.tri_component[s.face().idx()] as usize].consistently_oriented = false;
        }
        r.components = comps;
    }
    r
}

/// Result of [`check_volume`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VolumeReport {
    /// Number of points.
    pub num_points: usize,
    /// Cells per kind: tets, pyramids, prisms, hexes.
    pub num_cells: [usize; 4],
    /// Number of boundary triangles and quads listed in the mesh.
    pub num_boundary_faces: usize,
    /// `bnd_tri_patch` / `bnd_quad_patch` lengths differ from their face arrays.
    pub patch_len_mismatch: bool,
    /// Cells with a vertex id past the end of `points` (excluded from all other checks).
    pub out_of_range_cells: Offenders<CellRef>,
    /// Boundary faces (index into `bnd_tris`, then `bnd_quads` offset by `bnd_tris.len()`) with
    /// an out-of-range vertex id.
    pub out_of_range_boundary_faces: Offenders<usize>,
    /// Points with a NaN or infinite coordinate.
    pub non_finite_points: Offenders<VertexId>,
    /// Cells with a repeated vertex id.
    pub degenerate_cells: Offenders<CellRef>,
    /// Cells with a non-positive corner Jacobian or sub-tetrahedron (exact test).
    pub inverted_cells: Offenders<CellRef>,
    /// Pairs of cells with the same vertex set.
    pub duplicate_cells: Offenders<(CellRef, CellRef)>,
    /// Faces used by more than two cells (first two uses listed).
    pub overused_faces: Offenders<[CellFace; 2]>,
    /// Interior faces whose two cells traverse them in the same direction (or with a
    /// different cyclic order), i.e. overlapping or folded cells.
    pub misoriented_interior_faces: Offenders<[CellFace; 2]>,
    /// Non-conforming interfaces: a quad face of a cell meeting triangles of other cells
    /// (`[quad, triangle]`), or two triangles meeting the other diagonal split of the same four
    /// points (`[triangle, triangle on the other side]`).
    pub nonconforming_faces: Offenders<[CellFace; 2]>,
    /// Cell faces used once (boundary faces) that no `bnd_tris`/`bnd_quads` entry covers.
    pub uncovered_boundary_faces: Offenders<CellFace>,
    /// Boundary faces listed in `bnd_*` (index as in `out_of_range_boundary_faces`) that are
    /// not a boundary face of the cells (not a cell face at all, an interior face, or listed
    /// twice).
    pub stray_boundary_faces: Offenders<usize>,
    /// Boundary faces (index as above) whose vertex order does not point into the mesh.
    pub misoriented_boundary_faces: Offenders<usize>,
    /// Boundary faces (index as above) with a patch id not in `patches`.
    pub bad_boundary_patches: Offenders<usize>,
    /// Edges of the cell boundary not shared by exactly two boundary faces.
    pub open_boundary_edges: Offenders<[VertexId; 2]>,
    /// Points used by no cell (informational, not part of [`VolumeReport::is_valid`]).
    pub unused_points: Offenders<VertexId>,
}

impl VolumeReport {
    /// Every check passed. Unused points are reported but do not make a mesh invalid (solvers
    /// accept them; OpenFOAM's checkMesh warns): see [`VolumeReport::unused_points`].
    pub fn is_valid(&self) -> bool {
        !self.patch_len_mismatch
            && self.out_of_range_cells.is_empty()
            && self.out_of_range_boundary_faces.is_empty()
            && self.non_finite_points.is_empty()
            && self.degenerate_cells.is_empty()
            && self.inverted_cells.is_empty()
            && self.is_conforming()
            && self.is_boundary_valid()
    }
    /// Conformity: no duplicate cell, no face used more than twice, interior faces properly
    /// shared, no quad–triangle interface.
    pub fn is_conforming(&self) -> bool {
        self.duplicate_cells.is_empty()
            && self.overused_faces.is_empty()
            && self.misoriented_interior_faces.is_empty()
            && self.nonconforming_faces.is_empty()
    }
    /// The boundary faces match the cells exactly, with valid patches and orientation, and
    /// the boundary is closed.
    pub fn is_boundary_valid(&self) -> bool {
        self.uncovered_boundary_faces.is_empty()
            && self.stray_boundary_faces.is_empty()
            && self.misoriented_boundary_faces.is_empty()
            && self.bad_boundary_patches.is_empty()
            && self.open_boundary_edges.is_empty()
    }
}

impl fmt::Display for VolumeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [t, y, p, h] = self.num_cells;
        writeln!(
            f,
            "volume: {} points, {t} tets, {y} pyramids, {p} prisms, {h} hexes, {} boundary faces: {}",
            self.num_points,
            self.num_boundary_faces,
            if self.is_valid() { "valid" } else { "INVALID" }
        )?;
        if self.patch_len_mismatch {
            writeln!(f, "  boundary patch arrays differ in length from the face arrays")?;
        }
        let show = |x: &Offenders<CellRef>| Offenders {
            total: x.total,
            items: x.items.iter().map(|c| DisplayAsDebug(c.to_string())).collect::<Vec<_>>(),
        };
        show(&self.out_of_range_cells).write(f, "cells with out-of-range vertex ids")?;
        self.out_of_range_boundary_faces.write(f, "boundary faces with out-of-range vertex ids")?;
        self.non_finite_points.write(f, "non-finite points")?;
        show(&self.degenerate_cells).write(f, "cells with a repeated vertex")?;
        show(&self.inverted_cells).write(f, "inverted cells")?;
        self.duplicate_cells.write(f, "duplicate cells")?;
        self.overused_faces.write(f, "faces used by more than two cells")?;
        self.misoriented_interior_faces.write(f, "interior faces with matching orientation")?;
        self.nonconforming_faces.write(f, "non-conforming faces (quad vs triangles, or mismatched diagonals)")?;
        self.uncovered_boundary_faces.write(f, "boundary faces without a boundary patch")?;
        self.stray_boundary_faces.write(f, "listed boundary faces that are not on the boundary")?;
        self.misoriented_boundary_faces.write(f, "boundary faces not pointing into the mesh")?;
        self.bad_boundary_patches.write(f, "boundary faces with out-of-range patch ids")?;
        self.open_boundary_edges.write(f, "open boundary edges")?;
        self.unused_points.write(f, "unused points")
    }
}

/// Formats a `String` without quotes under `{:?}`.
struct DisplayAsDebug(String);
impl fmt::Debug for DisplayAsDebug {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Checks a volume mesh; never panics. `O(n log n)` in the number of faces; the per-cell tests
/// and the face matching run in parallel over fixed chunks, merged in order, so the report is
/// the same for any thread count (8 bytes of scratch per cell face).
///
/// ```
/// use strata_mesh::{check::check_volume, shapes::prism_block, CellKind, CellRef};
/// let mut m = prism_block([2, 2, 2], [0.0; 3], [1.0; 3]);
/// assert!(check_volume(&m).is_valid());
/// let top = m.prisms[0][3];
/// m.points[top.idx()][2] = -0.5; // push a top node through the wall
/// let r = check_volume(&m);
/// assert!(r.inverted_cells.items.contains(&CellRef { kind: CellKind::Prism, index: 0 }));
/// ```
pub fn check_volume(mesh: &VolumeMesh) -> VolumeReport {
    check_impl(mesh, false).0
}

/// [`check_volume`] and [`crate::quality::summarize`] in one pass over the cells: each cell's
/// points are gathered and its validity is decided (exactly) once for both. The results equal
/// those of the two separate calls.
pub fn check_volume_with_quality(mesh: &VolumeMesh) -> (VolumeReport, QualitySummary) {
    let (r, q) = check_impl(mesh, true);
    (r, q.unwrap_or_else(|| crate::quality::merge_summaries(&[])))
}

/// Per-chunk results of the cell pass: out of range, degenerate, inverted, quality.
type CellPart = ([Vec<CellRef>; 3], Option<QualitySummary>);

/// Per-range results of the face pass.
#[derive(Default)]
struct FacePart {
    boundary: Vec<CellFace>,
    misoriented: Vec<[CellFace; 2]>,
    overused: Vec<[CellFace; 2]>,
    dups: Vec<(CellRef, CellRef)>,
}

fn check_impl(mesh: &VolumeMesh, with_quality: bool) -> (VolumeReport, Option<QualitySummary>) {
    let np = mesh.points.len();
    let mut r = VolumeReport {
        num_points: np,
        num_cells: [mesh.tets.len(), mesh.pyramids.len(), mesh.prisms.len(), mesh.hexes.len()],
        num_boundary_faces: mesh.num_boundary_faces(),
        patch_len_mismatch: mesh.bnd_tri_patch.len() != mesh.bnd_tris.len()
            || mesh.bnd_quad_patch.len() != mesh.bnd_quads.len(),
        ..Default::default()
    };
    for (i, p) in mesh.points.iter().enumerate() {
        if !p.iter().all(|x| x.is_finite()) {
            r.non_finite_points.push(VertexId::from_idx(i));
        }
    }

    // Per-cell checks: fixed chunks of the global cell order checked in parallel, their lists
    // appended in chunk order (the same report for any thread count). The chunks are those of
    // `summarize`, so the fused quality sums are bit-identical to it.
    let mut used = vec![false; np];
    let cells: Vec<CellRef> = mesh.cells().collect();
    for &c in &cells {
        for v in mesh.try_cell_vertices(c).unwrap_or(&[]) {
            if v.idx() < np {
                used[v.idx()] = true;
            }
        }
    }
    let parts: Vec<CellPart> = cells
        .par_chunks(SUMMARY_CHUNK)
        .map(|chunk| {
            let [mut out_of_range, mut degenerate, mut inverted] = [Vec::new(), Vec::new(), Vec::new()];
            let mut q = with_quality.then(crate::quality::empty_summary);
            for &c in chunk {
                let vs = mesh.try_cell_vertices(c).unwrap_or(&[]);
                if vs.iter().any(|v| v.idx() >= np) {
                    out_of_range.push(c);
                    if let Some(q) = q.as_mut() {
                        add_cell(q, c, None);
                    }
                    continue;
                }
                let repeated = (0..vs.len()).any(|i| vs[..i].contains(&vs[i]));
                if repeated {
                    degenerate.push(c);
                }
                match gather_cell_points(mesh, c) {
                    Some((buf, n)) => {
                        let p = &buf[..n];
                        let valid = is_valid_cell(c.kind, p);
                        if repeated || !valid {
                            inverted.push(c);
                        }
                        if let Some(q) = q.as_mut() {
                            add_cell(q, c, Some((p, valid)));
                        }
                    }
                    None => {
                        inverted.push(c); // non-finite point: cannot be valid
                        if let Some(q) = q.as_mut() {
                            add_cell(q, c, None);
                        }
                    }
                }
            }
            ([out_of_range, degenerate, inverted], q)
        })
        .collect();
    let mut qparts = Vec::with_capacity(parts.len());
    for ([o, d, i], q) in parts {
        o.into_iter().for_each(|c| r.out_of_range_cells.push(c));
        d.into_iter().for_each(|c| r.degenerate_cells.push(c));
        i.into_iter().for_each(|c| r.inverted_cells.push(c));
        qparts.extend(q);
    }
    let quality = with_quality.then(|| crate::quality::merge_summaries(&qparts));
    for (i, u) in used.iter().enumerate() {
        if !u {
            r.unused_points.push(VertexId::from_idx(i));
        }
    }

    // Faces, matched in parallel over fixed bucket ranges, merged in range order.
    let fv = |cf: CellFace| cell_face_vertices(mesh, cf);
    let sorted_cell = |c: CellRef| {
        let mut k = [u32::MAX; 8];
        for (s, v) in k.iter_mut().zip(mesh.try_cell_vertices(c).unwrap_or(&[])) {
            *s = v.0;
        }
        k.sort_unstable();
        k
    };
    let check_dup = |dups: &mut Vec<(CellRef, CellRef)>, a: CellRef, b: CellRef| {
        if a.kind == b.kind && a != b && sorted_cell(a) == sorted_cell(b) {
            dups.push(if mesh.global_index(a) < mesh.global_index(b) { (a, b) } else { (b, a) });
        }
    };
    let (face_parts, _) = par_fold_faces(mesh, FacePart::default, |fp: &mut FacePart, uses| match uses.len() {
        1 => fp.boundary.push(uses[0]),
        2 => {
            let [a, b] = [uses[0], uses[1]];
            check_dup(&mut fp.dups, a.cell, b.cell);
            if let (Some((va, n)), Some((vb, m))) = (fv(a), fv(b)) {
                if !is_reversed_cycle(&va[..n], &vb[..m]) {
                    fp.misoriented.push([a, b]);
                }
            }
        }
        _ => {
            fp.overused.push([uses[0], uses[1]]);
            for x in 0..uses.len() {
                for y in x + 1..uses.len() {
                    check_dup(&mut fp.dups, uses[x].cell, uses[y].cell);
                }
            }
        }
    });
    let mut boundary: Vec<CellFace> = Vec::new();
    let mut dups: Vec<(CellRef, CellRef)> = Vec::new();
    for fp in face_parts {
        boundary.extend(fp.boundary);
        fp.misoriented.into_iter().for_each(|x| r.misoriented_interior_faces.push(x));
        fp.overused.into_iter().for_each(|x| r.overused_faces.push(x));
        dups.extend(fp.dups);
    }
    dups.sort_unstable_by_key(|&(a, b)| (mesh.global_index(a), mesh.global_index(b)));
    dups.dedup();
    for d in dups {
        r.duplicate_cells.push(d);
    }

    // Boundary faces of the cell complex, keyed.
    let mut bkeys: Vec<(FaceKey, CellFace)> =
        boundary.iter().filter_map(|&cf| fv(cf).map(|(v, n)| (face_key(&v[..n]), cf))).collect();
    bkeys.sort_unstable();
    // Listed boundary faces.
    let nbt = mesh.bnd_tris.len();
    let mut listed: Vec<(FaceKey, usize)> = Vec::with_capacity(mesh.num_boundary_faces());
    let listed_vertices = |i: usize| -> &[VertexId] {
        if i < nbt {
            &mesh.bnd_tris[i]
        } else {
            &mesh.bnd_quads[i - nbt]
        }
    };
    for i in 0..mesh.num_boundary_faces() {
        let vs = listed_vertices(i);
        if vs.iter().any(|v| v.idx() >= np) {
            r.out_of_range_boundary_faces.push(i);
            continue;
        }
        let patch = if i < nbt { mesh.bnd_tri_patch.get(i) } else { mesh.bnd_quad_patch.get(i - nbt) };
        if !matches!(patch, Some(p) if p.idx() < mesh.patches.len()) {
            r.bad_boundary_patches.push(i);
        }
        listed.push((face_key(vs), i));
    }
    listed.sort_unstable();
    // Merge-join the listed faces against the cell boundary.
    let (mut a, mut b) = (0usize, 0usize);
    let mut covered = vec![false; bkeys.len()];
    while b < listed.len() {
        let (lk, li) = listed[b];
        while a < bkeys.len() && bkeys[a].0 < lk {
            a += 1;
        }
        if a < bkeys.len() && bkeys[a].0 == lk && !covered[a] {
            covered[a] = true;
            if let Some((cv, n)) = fv(bkeys[a].1) {
                if !is_reversed_cycle(&cv[..n], listed_vertices(li)) {
                    r.misoriented_boundary_faces.push(li);
                }
            }
        } else {
            r.stray_boundary_faces.push(li);
        }
        b += 1;
    }
    // Non-conforming interfaces among the cell-boundary faces:
    // (1) a quad meeting triangles on three of its four vertices (whether listed as boundary
    //     or not: a quad and triangles on the same points never bound a real hole);
    // (2) two triangles meeting the other diagonal split of the same four points, when none
    //     of the four is listed as a boundary face (listed, they bound a tet-shaped void).
    let mut nonconforming = vec![false; bkeys.len()];
    let find = |k: &FaceKey| bkeys.binary_search_by(|(x, _)| x.cmp(k)).ok();
    let tri_key = |a: u32, b: u32, c: u32| {
        let mut k = [a, b, c, u32::MAX];
        k[..3].sort_unstable();
        k
    };
    for qi in 0..bkeys.len() {
        let (qk, qcf) = bkeys[qi];
        if qk[3] == u32::MAX {
            continue;
        }
        for skip in 0..4 {
            let t: Vec<u32> = (0..4).filter(|&k| k != skip).map(|k| qk[k]).collect();
            if let Some(ti) = find(&tri_key(t[0], t[1], t[2])) {
                r.nonconforming_faces.push([qcf, bkeys[ti].1]);
                nonconforming[ti] = true;
                nonconforming[qi] = true;
            }
        }
    }
    {
        // triangle edges of uncovered triangles: (edge, apex, index)
        let mut tedges: Vec<([u32; 2], u32, usize)> = Vec::new();
        for (i, &(k, _)) in bkeys.iter().enumerate() {
            if k[3] != u32::MAX || covered[i] {
                continue;
            }
            for skip in 0..3 {
                let e: Vec<u32> = (0..3).filter(|&x| x != skip).map(|x| k[x]).collect();
                tedges.push(([e[0], e[1]], k[skip], i));
            }
        }
        tedges.sort_unstable();
        // candidate 4-point sets: two triangles on an edge whose other split is also present
        let mut sets: Vec<[u32; 4]> = Vec::new();
        let mut s = 0;
        while s < tedges.len() {
            let mut e = s + 1;
            while e < tedges.len() && tedges[e].0 == tedges[s].0 {
                e += 1;
            }
            for x in s..e {
                for y in x + 1..e {
                    let ([a, c], b, _) = tedges[x];
                    let (_, d, _) = tedges[y];
                    if b == d {
                        continue;
                    }
                    let other = [tri_key(a, b, d), tri_key(c, b, d)];
                    if other.iter().any(|k| find(k).is_some_and(|k| !covered[k])) {
                        let mut q = [a, b, c, d];
                        q.sort_unstable();
                        sets.push(q);
                    }
                }
            }
            s = e;
        }
        sets.sort_unstable();
        sets.dedup();
        let normal = |cf: CellFace| -> Option<[f64; 3]> {
            let (v, _) = fv(cf)?;
            let p = |k: usize| mesh.points.get(v[k].idx()).copied();
            let (a, b, c) = (p(0)?, p(1)?, p(2)?);
            Some(crate::geom::cross(crate::geom::sub(b, a), crate::geom::sub(c, a)))
        };
        for q in sets {
            let present: Vec<usize> = (0..4)
                .filter_map(|skip| {
                    let t: Vec<u32> = (0..4).filter(|&k| k != skip).map(|k| q[k]).collect();
                    find(&tri_key(t[0], t[1], t[2])).filter(|&k| !covered[k])
                })
                .collect();
            if present.len() < 3 {
                continue;
            }
            let f0 =
                present.iter().copied().min_by_key(|&k| (mesh.global_index(bkeys[k].1.cell), k)).unwrap_or(present[0]);
            let n0 = normal(bkeys[f0].1);
            for &g in &present {
                nonconforming[g] = true;
                let opposite = match (n0, normal(bkeys[g].1)) {
                    (Some(a), Some(b)) => crate::geom::dot(a, b) < 0.0,
                    _ => false,
                };
                if g != f0 && opposite {
                    r.nonconforming_faces.push([bkeys[f0].1, bkeys[g].1]);
                }
            }
        }
    }

    let mut bedges: Vec<[u32; 2]> = Vec::new();
    for (i, &(_, cf)) in bkeys.iter().enumerate() {
        if nonconforming[i] {
            continue;
        }
        if !covered[i] {
            r.uncovered_boundary_faces.push(cf);
        }
        if let Some((v, n)) = fv(cf) {
            for k in 0..n {
                let (x, y) = (v[k].0, v[(k + 1) % n].0);
                bedges.push([x.min(y), x.max(y)]);
            }
        }
    }
    bedges.sort_unstable();
    let mut i = 0;
    while i < bedges.len() {
        let mut j = i + 1;
        while j < bedges.len() && bedges[j] == bedges[i] {
            j += 1;
        }
        if j - i != 2 {
            r.open_boundary_edges.push([VertexId(bedges[i][0]), VertexId(bedges[i][1])]);
        }
        i = j;
    }
    (r, quality)
}

#[cfg(test)]
mod tests;
