//! Integration tests of strata-io: round trips, shared geometry, bad input, meshio, fuzz,
//! OpenFOAM polyMesh (with checkMesh when installed), CGNS (feature `cgns`, with cgnscheck when
//! installed).

mod bad_input;
#[cfg(feature = "cgns")]
mod cgns;
mod foam;
mod fuzz;
mod geometry;
mod meshio;
mod openfoam;
mod readers;
mod roundtrip;
mod threads;

use std::path::PathBuf;

use strata_mesh::cell::{descriptor, CellKind};
use strata_mesh::geom::{cross, dot, sub};
use strata_mesh::{BoundaryKind, Patch, PatchId, VertexId, VolumeMesh};

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("strata-io-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A committed fixture.
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

/// The shared geometry folder.
pub fn geometry_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/geometry")
}

fn v<const N: usize>(a: [u32; N]) -> [VertexId; N] {
    a.map(VertexId)
}

/// A small hybrid mesh: one hex, one prism, one pyramid, two tets (separate, positively
/// oriented in our reference numbering), boundary triangles and quads on 3 patches plus an
/// empty patch. Coordinates are not round numbers (exact float round trip is tested).
pub fn hybrid() -> VolumeMesh {
    let mut m = VolumeMesh::default();
    let base = |m: &mut VolumeMesh, off: [f64; 3], pts: &[[f64; 3]]| -> u32 {
        let s = m.points.len() as u32;
        for p in pts {
            m.points.push([p[0] + off[0], p[1] * 1.1 + off[1], p[2] * 0.7 + off[2] + 1e-7]);
        }
        s
    };
    let hex = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
    ];
    let s = base(&mut m, [0.0; 3], &hex);
    m.hexes.push(v([s, s + 1, s + 2, s + 3, s + 4, s + 5, s + 6, s + 7]));
    let pri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.3], [1.0, 0.0, 0.3], [0.0, 1.0, 0.3]];
    let s = base(&mut m, [2.0, 0.0, 0.0], &pri);
    m.prisms.push(v([s, s + 1, s + 2, s + 3, s + 4, s + 5]));
    let pyr = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, 0.8]];
    let s = base(&mut m, [4.0, 0.0, 0.0], &pyr);
    m.pyramids.push(v([s, s + 1, s + 2, s + 3, s + 4]));
    let tet = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.1, 0.2, 1.0]];
    let s = base(&mut m, [6.0, 0.0, 0.0], &tet);
    m.tets.push(v([s, s + 1, s + 2, s + 3]));
    m.tets.push(v([s + 1, s + 2, s, s + 3]));
    // boundary faces: the cells' bottom faces seen from inside (normal into the cell)
    m.bnd_quads.push(v([0, 1, 2, 3]));
    m.bnd_quad_patch.push(PatchId(0));
    m.bnd_quads.push(v([4, 7, 6, 5]));
    m.bnd_quad_patch.push(PatchId(1));
    m.bnd_tris.push(v([8, 9, 10]));
    m.bnd_tri_patch.push(PatchId(0));
    m.bnd_quads.push(v([14, 15, 16, 17]));
    m.bnd_quad_patch.push(PatchId(2));
    m.bnd_tris.push(v([19, 20, 21]));
    m.bnd_tri_patch.push(PatchId(2));
    m.bnd_tris.push(v([11, 13, 12]));
    m.bnd_tri_patch.push(PatchId(1));
    m.patches = vec![
        Patch::new("wall", BoundaryKind::Wall),
        Patch::new("farfield", BoundaryKind::Farfield),
        Patch::new("symmetry_z", BoundaryKind::Symmetry),
        Patch::new("unused", BoundaryKind::Outflow),
    ];
    m
}

/// Every corner Jacobian of every cell is positive (apex of pyramids: its four base sub-tets).
pub fn assert_positive(m: &VolumeMesh) {
    fn check(kind: CellKind, pts: &[[f64; 3]], c: &[VertexId]) {
        let d = descriptor(kind);
        let p = |i: usize| pts[c[i].idx()];
        for (corner, fr) in d.corner_frames.iter().enumerate() {
            let j = dot(cross(sub(p(fr[0]), p(corner)), sub(p(fr[1]), p(corner))), sub(p(fr[2]), p(corner)));
            assert!(j > 0.0, "{kind:?} {c:?} corner {corner} Jacobian {j}");
        }
    }
    for c in &m.tets {
        check(CellKind::Tet, &m.points, c);
    }
    for c in &m.pyramids {
        check(CellKind::Pyramid, &m.points, c);
    }
    for c in &m.prisms {
        check(CellKind::Prism, &m.points, c);
    }
    for c in &m.hexes {
        check(CellKind::Hex, &m.points, c);
    }
}

/// Boundary faces as sorted (patch name, vertex list) for order-free comparison.
pub fn faces(m: &VolumeMesh) -> Vec<(String, Vec<u32>)> {
    let mut f: Vec<(String, Vec<u32>)> = m
        .bnd_tris
        .iter()
        .zip(&m.bnd_tri_patch)
        .map(|(t, p)| (m.patches[p.idx()].name.clone(), t.iter().map(|v| v.0).collect()))
        .chain(
            m.bnd_quads
                .iter()
                .zip(&m.bnd_quad_patch)
                .map(|(q, p)| (m.patches[p.idx()].name.clone(), q.iter().map(|v| v.0).collect())),
        )
        .collect();
    f.sort();
    f
}

/// Same points (bit-exact), same cells in the same order, same patch names and faces.
pub fn assert_same(a: &VolumeMesh, b: &VolumeMesh, what: &str) {
    assert_eq!(a.points.len(), b.points.len(), "{what}: points");
    for (p, q) in a.points.iter().zip(&b.points) {
        assert_eq!(p.map(f64::to_bits), q.map(f64::to_bits), "{what}: point {p:?} vs {q:?}");
    }
    assert_eq!(a.tets, b.tets, "{what}: tets");
    assert_eq!(a.pyramids, b.pyramids, "{what}: pyramids");
    assert_eq!(a.prisms, b.prisms, "{what}: prisms");
    assert_eq!(a.hexes, b.hexes, "{what}: hexes");
    let names = |m: &VolumeMesh| m.patches.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(a), names(b), "{what}: patch names");
    assert_eq!(faces(a), faces(b), "{what}: boundary faces");
}
