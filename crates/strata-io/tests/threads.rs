//! The writers format their rows in parallel chunks: the bytes are the same on a 1-thread
//! and a 2-thread rayon pool, and the same as the row-by-row writers wrote them (FNV-1a hashes
//! of that output, recorded here).

use strata_io::{write_volume_to, Format, MshVersion, WriteOptions};
use strata_mesh::{BoundaryKind, Patch, PatchId, VolumeMesh};

/// FNV-1a, 64 bits.
fn fnv(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf2_9ce4_8422_2325, |h, &x| (h ^ x as u64).wrapping_mul(0x0100_0000_01b3))
}

/// More points, prisms and boundary faces than one chunk holds, on three patches in runs.
pub fn multi_chunk() -> VolumeMesh {
    let mut m = strata_mesh::shapes::prism_block([24, 24, 8], [0.0, -1.0, 0.5], [1.3, 2.0, 0.9]);
    m.patches.push(Patch::new("sym", BoundaryKind::Symmetry));
    m.patches.push(Patch::new("far", BoundaryKind::Farfield));
    for (i, p) in m.bnd_tri_patch.iter_mut().enumerate() {
        *p = PatchId(((i / 1000) % 3) as u32);
    }
    for (i, p) in m.bnd_quad_patch.iter_mut().enumerate() {
        *p = PatchId(((i / 300) % 3) as u32);
    }
    m
}

fn bytes(m: &VolumeMesh, format: Format, opts: &WriteOptions, threads: usize) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let mut out = Vec::new();
    pool.install(|| write_volume_to("mem", &mut out, format, m, opts)).unwrap();
    out
}

#[test]
fn text_writers_give_the_same_bytes_at_any_thread_count() {
    let o = WriteOptions::default();
    let cases = [
        ("su2", Format::Su2, o, [0xc55dbd8c72070df0, 0x99963a2a176ae6f0]),
        ("msh41", Format::Msh, o, [0x21a280adf6f82272, 0xaed6ad251a4a1ea1]),
        ("msh22", Format::Msh, o.with_msh_version(MshVersion::V22), [0x86f428ded1085c51, 0x2e197e0e417475fa]),
        ("vtu", Format::Vtu, o, [0xccb54c7573fe7b61, 0x571ba445befeb8ad]),
        ("vtu_ascii", Format::Vtu, o.with_binary(false), [0x34d99d4ae61d3774, 0xb7857bf8dc0de825]),
        ("ugrid", Format::Ugrid, o, [0xece7e199d3f754c6, 0x73ad47daad80f62e]),
    ];
    for (k, (mesh_name, m)) in [("hybrid", crate::hybrid()), ("multi_chunk", multi_chunk())].iter().enumerate() {
        for (name, format, opts, want) in &cases {
            let one = bytes(m, *format, opts, 1);
            let two = bytes(m, *format, opts, 2);
            assert!(one == two, "{mesh_name} {name}: 1 and 2 threads differ");
            assert_eq!(fnv(&one), want[k], "{mesh_name} {name}: not the bytes of the row-by-row writer");
        }
    }
}

/// A vertex out of range in any cell or face array is refused before anything is written,
/// and the message names the first one.
#[test]
fn out_of_range_vertices_are_refused_by_name() {
    let base = crate::hybrid();
    let np = base.points.len() as u32;
    type Spoil = fn(&mut VolumeMesh, u32);
    let cases: [(&str, Spoil); 4] = [
        ("tet", |m, v| m.tets[1][3].0 = v),
        ("prism", |m, v| m.prisms[0][4].0 = v),
        ("hex", |m, v| m.hexes[0][7].0 = v),
        ("quad", |m, v| m.bnd_quads[0][2].0 = v),
    ];
    for (what, spoil) in cases {
        let mut m = base.clone();
        spoil(&mut m, np + 7);
        let mut out = Vec::new();
        let e = write_volume_to("bad.su2", &mut out, Format::Su2, &m, &WriteOptions::default()).unwrap_err();
        let want = format!("vertex {} out of range ({np} points)", np + 7);
        assert!(e.to_string().contains(&want) && e.to_string().contains("bad.su2"), "{what}: {e}");
        assert!(out.is_empty(), "{what}: bytes written before the check");
    }
}
