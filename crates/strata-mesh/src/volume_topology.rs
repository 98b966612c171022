//! Face adjacency of a mixed [`VolumeMesh`]: which cells use each face.
//!
//! Faces are identified by their **vertex set** (sorted vertex ids), so a triangle never
//! matches a quad. [`VolumeTopology::build`] buckets the cell faces by their smallest vertex
//! (a counting sort over the points) and sorts each bucket by the full key: `O(n log d)` time
//! for `n` faces and bucket size `d`, 8 bytes per face of scratch memory, deterministic.
//! Used by [`crate::check::check_volume`] and by face-based writers (owner/neighbour lists).

use crate::cell::{descriptor, CellKind};
use crate::csr::Csr;
use crate::id::VertexId;
use crate::volume::{CellRef, VolumeMesh};

/// One face of one cell: the cell and the local face index in its [`crate::cell`] descriptor.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct CellFace {
    /// The cell.
    pub cell: CellRef,
    /// Local face index (`descriptor(kind).faces[local_face]`).
    pub local_face: u8,
}

impl std::fmt::Display for CellFace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} face {}", self.cell, self.local_face)
    }
}

/// Sorted vertex-set key of a face; triangles are padded with `u32::MAX`.
pub type FaceKey = [u32; 4];

/// The vertices of a cell face in its outward order (`n` = 3 or 4 valid entries), or `None`
/// for an out-of-range cell or face.
pub fn cell_face_vertices(mesh: &VolumeMesh, cf: CellFace) -> Option<([VertexId; 4], usize)> {
    let vs = mesh.try_cell_vertices(cf.cell)?;
    let f = descriptor(cf.cell.kind).faces.get(cf.local_face as usize)?;
    let mut out = [VertexId::NONE; 4];
    for (k, &lv) in f.iter().enumerate() {
        out[k] = *vs.get(lv)?;
    }
    Some((out, f.len()))
}

/// The sorted key of a face given by its vertices.
pub fn face_key(vs: &[VertexId]) -> FaceKey {
    let mut k = [u32::MAX; 4];
    for (slot, v) in k.iter_mut().zip(vs) {
        *slot = v.0;
    }
    k[..vs.len().min(4)].sort_unstable();
    k
}

/// True when the cyclic sequence `b` is `a` traversed backwards (same cycle, opposite
/// direction), as for the two sides of a properly shared face.
pub fn is_reversed_cycle(a: &[VertexId], b: &[VertexId]) -> bool {
    let n = a.len();
    if n != b.len() || n == 0 {
        return false;
    }
    let Some(p) = a.iter().position(|&v| v == b[0]) else { return false };
    (0..n).all(|k| b[k] == a[(p + n - k) % n])
}

/// Face → cells map of a volume mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct VolumeTopology {
    /// Faces used by exactly two cells, each as `[first use, second use]` in global cell
    /// order; sorted by face key.
    pub interior: Vec<[CellFace; 2]>,
    /// Faces used by exactly one cell (the boundary of the cell complex); sorted by face key.
    pub boundary: Vec<CellFace>,
    /// Faces used by more than two cells, one row of uses per face; sorted by face key.
    pub overused: Csr<CellFace>,
    /// Cells left out because a vertex id is out of range.
    pub skipped_cells: Vec<CellRef>,
}

impl VolumeTopology {
    /// Builds the face map. Never panics; cells with out-of-range vertex ids are skipped and
    /// listed in [`VolumeTopology::skipped_cells`]. Memory: 24 bytes per interior face; use
    /// [`visit_faces`] to stream the faces instead.
    pub fn build(mesh: &VolumeMesh) -> VolumeTopology {
        let mut interior = Vec::new();
        let mut boundary = Vec::new();
        let mut overused = Csr::new();
        let skipped_cells = visit_faces(mesh, |uses| match uses.len() {
            1 => boundary.push(uses[0]),
            2 => interior.push([uses[0], uses[1]]),
            _ => overused.push_row(uses),
        });
        VolumeTopology { interior, boundary, overused, skipped_cells }
    }
}

/// Calls `visit(uses)` once per distinct face (vertex set) of the cells of `mesh`, with every
/// use of that face, in global cell order within a face; faces come grouped by their smallest
/// vertex id, then sorted by key. Returns the cells skipped because a vertex id is out of range.
/// Scratch memory: 8 bytes per cell face plus one offset per point.
pub fn visit_faces(mesh: &VolumeMesh, mut visit: impl FnMut(&[CellFace])) -> Vec<CellRef> {
    let b = bucket_faces(mesh);
    visit_buckets(mesh, &b, 0..mesh.points.len(), &mut visit);
    b.skipped_cells
}

/// Faces per task of [`par_fold_faces`] (about; a task always takes whole buckets).
const FACE_TASK: u64 = 1 << 16;

/// The parallel form of [`visit_faces`]: the buckets (smallest vertex ids) are cut into
/// consecutive ranges of about [`FACE_TASK`] faces, fixed by the mesh alone; each range folds
/// its faces, in the order of [`visit_faces`], into its own accumulator from `init`. Returns
/// the accumulators in range order (so concatenating their results gives exactly the serial
/// order, for any thread count) and the skipped cells.
pub fn par_fold_faces<A: Send>(
    mesh: &VolumeMesh,
    init: impl Fn() -> A + Sync,
    fold: impl Fn(&mut A, &[CellFace]) + Sync,
) -> (Vec<A>, Vec<CellRef>) {
    use rayon::prelude::*;
    let b = bucket_faces(mesh);
    let np = mesh.points.len();
    let mut cuts = vec![0usize];
    let mut next = FACE_TASK;
    for v in 0..np {
        if b.offsets[v + 1] >= next {
            cuts.push(v + 1);
            next = b.offsets[v + 1] + FACE_TASK;
        }
    }
    if *cuts.last().unwrap_or(&0) != np {
        cuts.push(np);
    }
    let ranges: Vec<(usize, usize)> = cuts.windows(2).map(|w| (w[0], w[1])).collect();
    let accs = ranges
        .par_iter()
        .map(|&(lo, hi)| {
            let mut acc = init();
            visit_buckets(mesh, &b, lo..hi, &mut |uses: &[CellFace]| fold(&mut acc, uses));
            acc
        })
        .collect();
    (accs, b.skipped_cells)
}

/// Cell faces bucketed by their smallest vertex id (a counting sort).
struct FaceBuckets {
    /// `offsets[v]..offsets[v + 1]` = the entries of bucket `v`.
    offsets: Vec<u64>,
    /// `(global cell index << 3) | local face`.
    entries: Vec<u64>,
    skipped_cells: Vec<CellRef>,
}

fn bucket_faces(mesh: &VolumeMesh) -> FaceBuckets {
    let np = mesh.points.len();
    let kinds = [CellKind::Tet, CellKind::Pyramid, CellKind::Prism, CellKind::Hex];
    let mut skipped_cells = Vec::new();
    let in_range = |vs: &[VertexId]| vs.iter().all(|v| v.idx() < np);
    // Pass 1: count faces per bucket (smallest vertex of the face).
    let mut offsets = vec![0u64; np + 1];
    let for_faces = |visit: &mut dyn FnMut(u64, u32)| {
        let mut g: u64 = 0;
        for kind in kinds {
            let d = descriptor(kind);
            for i in 0..mesh.num_cells_of(kind) {
                let c = CellRef { kind, index: i as u32 };
                let vs = mesh.try_cell_vertices(c).unwrap_or(&[]);
                if in_range(vs) {
                    for (lf, f) in d.faces.iter().enumerate() {
                        let m = f.iter().map(|&lv| vs[lv].0).min().unwrap_or(0);
                        visit((g << 3) | lf as u64, m);
                    }
                }
                g += 1;
            }
        }
    };
    for_faces(&mut |_, m| offsets[m as usize + 1] += 1);
    for kind in kinds {
        for i in 0..mesh.num_cells_of(kind) {
            let c = CellRef { kind, index: i as u32 };
            if !in_range(mesh.try_cell_vertices(c).unwrap_or(&[])) {
                skipped_cells.push(c);
            }
        }
    }
    for i in 0..np {
        offsets[i + 1] += offsets[i];
    }
    let mut fill: Vec<u64> = offsets[..np].to_vec();
    let mut entries = vec![0u64; offsets[np] as usize];
    for_faces(&mut |e, m| {
        entries[fill[m as usize] as usize] = e;
        fill[m as usize] += 1;
    });
    FaceBuckets { offsets, entries, skipped_cells }
}

/// Visits the faces of buckets `vs` in order (see [`visit_faces`]).
fn visit_buckets(mesh: &VolumeMesh, b: &FaceBuckets, vs: std::ops::Range<usize>, visit: &mut dyn FnMut(&[CellFace])) {
    let decode = |e: u64| -> CellFace {
        let cell = mesh.cell_at((e >> 3) as usize).unwrap_or(CellRef { kind: CellKind::Tet, index: u32::MAX });
        CellFace { cell, local_face: (e & 7) as u8 }
    };
    let key_of = |e: u64| -> FaceKey {
        match cell_face_vertices(mesh, decode(e)) {
            Some((vs, n)) => face_key(&vs[..n]),
            None => [u32::MAX; 4],
        }
    };
    let mut bucket: Vec<(FaceKey, u64)> = Vec::new();
    let mut row: Vec<CellFace> = Vec::new();
    for v in vs {
        let (lo, hi) = (b.offsets[v] as usize, b.offsets[v + 1] as usize);
        if lo == hi {
            continue;
        }
        bucket.clear();
        bucket.extend(b.entries[lo..hi].iter().map(|&e| (key_of(e), e)));
        bucket.sort_unstable();
        let mut i = 0;
        while i < bucket.len() {
            let mut j = i + 1;
            while j < bucket.len() && bucket[j].0 == bucket[i].0 {
                j += 1;
            }
            row.clear();
            row.extend(bucket[i..j].iter().map(|&(_, e)| decode(e)));
            visit(&row);
            i = j;
        }
    }
}

impl VolumeTopology {
    /// The faces of [`VolumeTopology::boundary`] turned into boundary faces as a
    /// [`VolumeMesh`] stores them (normal into the mesh, i.e. the reversed outward cell face):
    /// `(triangles, quads)`, in the order of `boundary`.
    pub fn boundary_faces_inward(&self, mesh: &VolumeMesh) -> (Vec<[VertexId; 3]>, Vec<[VertexId; 4]>) {
        let (mut tris, mut quads) = (Vec::new(), Vec::new());
        for &cf in &self.boundary {
            match cell_face_vertices(mesh, cf) {
                Some((v, 3)) => tris.push([v[0], v[2], v[1]]),
                Some((v, 4)) => quads.push([v[0], v[3], v[2], v[1]]),
                _ => {}
            }
        }
        (tris, quads)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversed_cycles() {
        let v = |i: u32| VertexId(i);
        let a = [v(1), v(2), v(3), v(4)];
        assert!(is_reversed_cycle(&a, &[v(3), v(2), v(1), v(4)]));
        assert!(is_reversed_cycle(&a, &[v(1), v(4), v(3), v(2)]));
        assert!(!is_reversed_cycle(&a, &[v(2), v(3), v(4), v(1)]));
        assert!(!is_reversed_cycle(&a, &[v(1), v(3), v(2), v(4)]));
        assert_eq!(face_key(&[v(5), v(1), v(3)]), [1, 3, 5, u32::MAX]);
    }

    #[test]
    fn two_tets() {
        let mut m = VolumeMesh {
            points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]],
            ..Default::default()
        };
        let v = |i: u32| VertexId(i);
        m.tets.push([v(0), v(1), v(2), v(3)]);
        m.tets.push([v(0), v(2), v(1), v(4)]);
        m.tets.push([v(0), v(2), v(1), v(9)]);
        let t = VolumeTopology::build(&m);
        assert_eq!(t.interior.len(), 1);
        assert_eq!(t.boundary.len(), 6);
        assert_eq!(t.skipped_cells, vec![CellRef { kind: CellKind::Tet, index: 2 }]);
        let [a, b] = t.interior[0];
        let (fa, _) = cell_face_vertices(&m, a).unwrap();
        let (fb, _) = cell_face_vertices(&m, b).unwrap();
        assert!(is_reversed_cycle(&fa[..3], &fb[..3]));
    }
}
