//! Face adjacency of a mixed [`VolumeMesh`]: which cells use each face.
//!
//! Faces are identified by their **vertex set** (sorted vertex ids), so a triangle never
//! matches a quad. [`VolumeTopology::build`] buckets the cell faces by their smallest vertex
//! (a counting sort over the points) and sorts each bucket by the rest of the key (the other
//! vertices, sorted, read straight from the typed cell arrays): `O(n log d)` time for `n` faces
//! and bucket size `d`, 8 bytes per face of scratch memory, deterministic.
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

/// Typed access to the cells of a mesh by global index, for the face passes: the cell arrays
/// and the descriptor's face tables read directly (no per-face kind dispatch through
/// [`VolumeMesh::cell_at`] and [`cell_face_vertices`]).
struct FaceReader<'a> {
    mesh: &'a VolumeMesh,
    /// Global index where each kind's cells end (tets, pyramids, prisms, hexes).
    ends: [usize; 4],
}

/// The four kinds in global cell order.
const KINDS: [CellKind; 4] = [CellKind::Tet, CellKind::Pyramid, CellKind::Prism, CellKind::Hex];

impl<'a> FaceReader<'a> {
    fn new(mesh: &'a VolumeMesh) -> Self {
        let mut ends = [0usize; 4];
        let mut acc = 0;
        for (k, kind) in KINDS.into_iter().enumerate() {
            acc += mesh.num_cells_of(kind);
            ends[k] = acc;
        }
        FaceReader { mesh, ends }
    }

    /// The cell at global index `g`, its kind's slot in [`KINDS`] and its vertices.
    #[inline]
    fn cell(&self, g: usize) -> Option<(usize, u32, &'a [VertexId])> {
        let m = self.mesh;
        let (k, base) = if g < self.ends[0] {
            (0, 0)
        } else if g < self.ends[1] {
            (1, self.ends[0])
        } else if g < self.ends[2] {
            (2, self.ends[1])
        } else if g < self.ends[3] {
            (3, self.ends[2])
        } else {
            return None;
        };
        let i = g - base;
        let vs: &[VertexId] = match k {
            0 => &m.tets[i],
            1 => &m.pyramids[i],
            2 => &m.prisms[i],
            _ => &m.hexes[i],
        };
        Some((k, i as u32, vs))
    }

    /// The use of face `e` (`(global cell << 3) | local face`).
    #[inline]
    fn cell_face(&self, e: u64) -> CellFace {
        let cell = match self.cell((e >> 3) as usize) {
            Some((k, index, _)) => CellRef { kind: KINDS[k], index },
            None => CellRef { kind: CellKind::Tet, index: u32::MAX },
        };
        CellFace { cell, local_face: (e & 7) as u8 }
    }

    /// The sorted vertex key of face `e` without its smallest vertex, packed as
    /// `k1 << 64 | k2 << 32 | k3` (`k3 = u32::MAX` for a triangle); ordering these equals
    /// ordering the [`FaceKey`]s of faces with the same smallest vertex. `u128::MAX` for an
    /// out-of-range entry (never produced by [`bucket_faces`]).
    #[inline]
    fn rest_key(&self, e: u64) -> u128 {
        let Some((k, _, vs)) = self.cell((e >> 3) as usize) else { return u128::MAX };
        let Some(f) = descriptor(KINDS[k]).faces.get((e & 7) as usize) else { return u128::MAX };
        let mut key = [u32::MAX; 4];
        for (slot, &lv) in key.iter_mut().zip(f.iter()) {
            *slot = vs.get(lv).map_or(u32::MAX, |v| v.0);
        }
        sort4(&mut key);
        (u128::from(key[1]) << 64) | (u128::from(key[2]) << 32) | u128::from(key[3])
    }
}

/// Sorts four ids (a five-comparator network).
#[inline]
fn sort4(k: &mut [u32; 4]) {
    let mut cswap = |i: usize, j: usize| {
        let (a, b) = (k[i], k[j]);
        k[i] = a.min(b);
        k[j] = a.max(b);
    };
    cswap(0, 1);
    cswap(2, 3);
    cswap(0, 2);
    cswap(1, 3);
    cswap(1, 2);
}

/// Calls `visit(global cell << 3 | local face, smallest vertex)` for every face of every cell
/// whose vertex ids are all below `np`, in global cell order; returns the other cells.
fn for_each_face_in_range(mesh: &VolumeMesh, np: usize, mut visit: impl FnMut(u64, u32)) -> Vec<CellRef> {
    fn kind_faces<const N: usize>(
        cells: &[[VertexId; N]],
        kind: CellKind,
        g0: u64,
        np: usize,
        skipped: &mut Vec<CellRef>,
        visit: &mut impl FnMut(u64, u32),
    ) {
        let faces = descriptor(kind).faces;
        for (i, c) in cells.iter().enumerate() {
            if c.iter().any(|v| v.idx() >= np) {
                skipped.push(CellRef { kind, index: i as u32 });
                continue;
            }
            let g = (g0 + i as u64) << 3;
            for (lf, f) in faces.iter().enumerate() {
                let m = f.iter().map(|&lv| c[lv].0).min().unwrap_or(0);
                visit(g | lf as u64, m);
            }
        }
    }
    let mut skipped = Vec::new();
    let mut g0 = 0u64;
    kind_faces(&mesh.tets, CellKind::Tet, g0, np, &mut skipped, &mut visit);
    g0 += mesh.tets.len() as u64;
    kind_faces(&mesh.pyramids, CellKind::Pyramid, g0, np, &mut skipped, &mut visit);
    g0 += mesh.pyramids.len() as u64;
    kind_faces(&mesh.prisms, CellKind::Prism, g0, np, &mut skipped, &mut visit);
    g0 += mesh.prisms.len() as u64;
    kind_faces(&mesh.hexes, CellKind::Hex, g0, np, &mut skipped, &mut visit);
    skipped
}

fn bucket_faces(mesh: &VolumeMesh) -> FaceBuckets {
    let np = mesh.points.len();
    // Pass 1: count faces per bucket (smallest vertex of the face).
    let mut offsets = vec![0u64; np + 1];
    let skipped_cells = for_each_face_in_range(mesh, np, |_, m| offsets[m as usize + 1] += 1);
    for i in 0..np {
        offsets[i + 1] += offsets[i];
    }
    let mut fill: Vec<u64> = offsets[..np].to_vec();
    let mut entries = vec![0u64; offsets[np] as usize];
    for_each_face_in_range(mesh, np, |e, m| {
        entries[fill[m as usize] as usize] = e;
        fill[m as usize] += 1;
    });
    FaceBuckets { offsets, entries, skipped_cells }
}

/// Visits the faces of buckets `vs` in order (see [`visit_faces`]).
fn visit_buckets(mesh: &VolumeMesh, b: &FaceBuckets, vs: std::ops::Range<usize>, visit: &mut dyn FnMut(&[CellFace])) {
    let reader = FaceReader::new(mesh);
    // (key without the bucket's vertex, entry): entries are in global cell order within a
    // bucket, so sorting by (key, entry) keeps the uses of a face in global cell order
    let mut bucket: Vec<(u128, u64)> = Vec::new();
    let mut row: Vec<CellFace> = Vec::new();
    for v in vs {
        let (lo, hi) = (b.offsets[v] as usize, b.offsets[v + 1] as usize);
        if lo == hi {
            continue;
        }
        bucket.clear();
        bucket.extend(b.entries[lo..hi].iter().map(|&e| (reader.rest_key(e), e)));
        bucket.sort_unstable();
        let mut i = 0;
        while i < bucket.len() {
            let mut j = i + 1;
            while j < bucket.len() && bucket[j].0 == bucket[i].0 {
                j += 1;
            }
            row.clear();
            row.extend(bucket[i..j].iter().map(|&(_, e)| reader.cell_face(e)));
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

    /// The bucketed face pass groups the uses exactly as a map from [`face_key`] does, on a
    /// mixed mesh of every kind with shared triangles and quads, a degenerate cell and an
    /// out-of-range cell; groups in key order within a bucket, uses in global cell order.
    #[test]
    fn face_pass_matches_a_key_map() {
        use std::collections::BTreeMap;
        let v = |i: u32| VertexId(i);
        let mut m = VolumeMesh { points: vec![[0.0; 3]; 40], ..Default::default() };
        let mut s = 12345u64;
        let mut rnd = |n: u32| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 33) % n as u64) as u32
        };
        for _ in 0..60 {
            m.tets.push([v(rnd(12)), v(rnd(12)), v(rnd(12)), v(rnd(12))]);
        }
        for _ in 0..30 {
            m.pyramids.push([v(rnd(12)), v(rnd(12)), v(rnd(12)), v(rnd(12)), v(rnd(12))]);
            m.prisms.push([v(rnd(12)), v(rnd(12)), v(rnd(12)), v(rnd(12)), v(rnd(12)), v(rnd(12))]);
            m.hexes.push([
                v(rnd(12)),
                v(rnd(12)),
                v(rnd(12)),
                v(rnd(12)),
                v(rnd(12)),
                v(rnd(12)),
                v(rnd(12)),
                v(rnd(12)),
            ]);
        }
        m.tets.push([v(1), v(2), v(3), v(99)]);
        let mut want: BTreeMap<FaceKey, Vec<CellFace>> = BTreeMap::new();
        let mut want_skipped = Vec::new();
        for c in m.cells() {
            if m.cell_vertices(c).iter().any(|x| x.idx() >= m.points.len()) {
                want_skipped.push(c);
                continue;
            }
            for lf in 0..descriptor(c.kind).faces.len() {
                let cf = CellFace { cell: c, local_face: lf as u8 };
                let (vs, n) = cell_face_vertices(&m, cf).unwrap();
                want.entry(face_key(&vs[..n])).or_default().push(cf);
            }
        }
        let mut got = Vec::new();
        let skipped = visit_faces(&m, |uses| {
            let (vs, n) = cell_face_vertices(&m, uses[0]).unwrap();
            got.push((face_key(&vs[..n]), uses.to_vec()));
        });
        assert_eq!(skipped, want_skipped);
        let want: Vec<(FaceKey, Vec<CellFace>)> = want.into_iter().collect();
        assert_eq!(got, want);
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
