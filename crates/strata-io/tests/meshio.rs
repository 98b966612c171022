//! Independent check with meshio: cell counts per type and positive volumes in meshio's own
//! node ordering. meshio's internal wedge is the Gmsh prism (it applies `[0,2,1,3,5,4]` when
//! reading VTK/VTU, see `meshio/_vtk_common.py`), so `.msh`, `.vtu` and `.vtk` are checked in
//! the Gmsh convention. meshio's SU2 reader passes SU2 wedges through unpermuted, while SU2 uses
//! the VTK wedge (its `CPrismConnectivity::Faces` are outward only in that ordering), so `.su2`
//! is checked in the VTK convention. UGRID is read by meshio with its own pyramid permutation
//! and unpermuted prisms, i.e. in the Gmsh convention.

use std::process::Command;

use strata_io::{write_volume, MshVersion, WriteOptions};

const SCRIPT: &str = r#"
import sys, numpy as np, meshio
path, convention = sys.argv[1], sys.argv[2]
m = meshio.read(path)
p = m.points
def vol(a, b, c, d):
    return np.einsum('ij,ij->i', np.cross(p[b] - p[a], p[c] - p[a]), p[d] - p[a])
counts = {}
bad = 0
for blk in m.cells:
    c = blk.data
    counts[blk.type] = counts.get(blk.type, 0) + len(c)
    t = blk.type
    if t == 'tetra':
        v = [vol(c[:,0], c[:,1], c[:,2], c[:,3])]
    elif t == 'pyramid':
        v = [vol(c[:,0], c[:,1], c[:,2], c[:,4]), vol(c[:,0], c[:,2], c[:,3], c[:,4])]
    elif t == 'wedge':
        # 'vtk': triangle 0-1-2 normal points away from 3-4-5; 'gmsh' (meshio's own): toward it
        s = -1.0 if convention == 'vtk' else 1.0
        v = [s * vol(c[:,0], c[:,1], c[:,2], c[:,3]), s * vol(c[:,3], c[:,5], c[:,4], c[:,0])]
    elif t == 'hexahedron':
        v = [vol(c[:,0], c[:,1], c[:,3], c[:,4]), vol(c[:,6], c[:,5], c[:,7], c[:,2])]
    else:
        continue
    bad += sum(int((x <= 0).sum()) for x in v)
print(' '.join(f'{k}={counts[k]}' for k in sorted(counts)), f'bad={bad}')
"#;

fn meshio_available() -> bool {
    Command::new("python3").args(["-c", "import meshio, numpy"]).output().map(|o| o.status.success()).unwrap_or(false)
}

fn run(path: &std::path::Path, convention: &str) -> String {
    let out = Command::new("python3").args(["-c", SCRIPT, path.to_str().unwrap(), convention]).output().unwrap();
    assert!(out.status.success(), "meshio failed on {}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn meshio_reads_our_files_with_positive_volumes() {
    if !meshio_available() {
        eprintln!("SKIPPED: meshio not available");
        return;
    }
    let dir = crate::scratch("meshio");
    let m = crate::hybrid();
    let o = WriteOptions::default();
    for (file, opts, conv) in [
        ("m41.msh", o, "gmsh"),
        ("m22.msh", o.with_msh_version(MshVersion::V22), "gmsh"),
        ("m.vtu", o, "gmsh"),
        ("ma.vtu", o.with_binary(false), "gmsh"),
        ("m.vtk", o, "gmsh"),
        ("m.su2", o, "vtk"),
        ("m.ugrid", o, "gmsh"),
    ] {
        let p = dir.join(file);
        let mut m = m.clone();
        if file.ends_with(".su2") {
            // meshio 5.3 cannot read a trailing marker with `MARKER_ELEMS= 0`: drop the empty patch
            m.patches.pop();
        }
        write_volume(&p, &m, &opts).unwrap();
        let got = run(&p, conv);
        assert!(
            got.contains("hexahedron=1")
                && got.contains("pyramid=1")
                && got.contains("tetra=2")
                && got.contains("wedge=1"),
            "{file}: {got}"
        );
        assert!(got.ends_with("bad=0"), "{file}: {got}");
        if file.ends_with(".msh") || file.ends_with(".vtu") {
            assert!(got.contains("triangle=3") && got.contains("quad=3"), "{file}: {got}");
        }
    }
}

/// Files whose sections span several parallel-formatted chunks (more points, prisms and boundary
/// faces than one chunk holds) read back with every cell and no negative volume.
#[test]
fn meshio_reads_multi_chunk_files() {
    if !meshio_available() {
        eprintln!("SKIPPED: meshio not available");
        return;
    }
    let dir = crate::scratch("meshio_chunks");
    let m = crate::threads::multi_chunk();
    let o = WriteOptions::default();
    let wedges = format!("wedge={}", m.prisms.len());
    for (file, opts, conv) in [
        ("m41.msh", o, "gmsh"),
        ("m22.msh", o.with_msh_version(MshVersion::V22), "gmsh"),
        ("m.vtu", o, "gmsh"),
        ("m.su2", o, "vtk"),
        ("m.ugrid", o, "gmsh"),
    ] {
        let p = dir.join(file);
        write_volume(&p, &m, &opts).unwrap();
        let got = run(&p, conv);
        assert!(got.contains(&wedges) && got.ends_with("bad=0"), "{file}: {got}");
    }
}

const GMSH_SCRIPT: &str = r#"
import sys, gmsh
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(sys.argv[1])
counts, bad = {}, 0
for dim, tag in gmsh.model.getEntities(3):
    types, tags, _ = gmsh.model.mesh.getElements(dim, tag)
    for t, tg in zip(types, tags):
        counts[int(t)] = counts.get(int(t), 0) + len(tg)
        bad += sum(1 for q in gmsh.model.mesh.getElementQualities(tg, "volume") if q <= 0)
        bad += sum(1 for q in gmsh.model.mesh.getElementQualities(tg, "minSJ") if q <= 0)
names = sorted(gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups(2))
print(' '.join(f'{k}={counts[k]}' for k in sorted(counts)), 'names=' + ','.join(names), f'bad={bad}')
gmsh.finalize()
"#;

/// Gmsh's own reader: element counts per type, signed volume and minimum scaled Jacobian > 0.
#[test]
fn gmsh_reads_our_msh_with_positive_volumes() {
    let ok = Command::new("python3").args(["-c", "import gmsh"]).output().map(|o| o.status.success()).unwrap_or(false);
    if !ok {
        eprintln!("SKIPPED: gmsh (python) not available");
        return;
    }
    let dir = crate::scratch("gmsh");
    let m = crate::hybrid();
    // MSH 2.2 has no entities: Gmsh drops a physical group without elements (ours keeps it)
    for (file, v, names) in [
        ("m41.msh", MshVersion::V41, "farfield,symmetry_z,unused,wall"),
        ("m22.msh", MshVersion::V22, "farfield,symmetry_z,wall"),
    ] {
        let p = dir.join(file);
        write_volume(&p, &m, &WriteOptions::default().with_msh_version(v)).unwrap();
        let out = Command::new("python3").args(["-c", GMSH_SCRIPT, p.to_str().unwrap()]).output().unwrap();
        assert!(out.status.success(), "gmsh failed: {}", String::from_utf8_lossy(&out.stderr));
        let got = String::from_utf8_lossy(&out.stdout).trim().to_string();
        assert_eq!(got, format!("4=2 5=1 6=1 7=1 names={names} bad=0"), "{file}");
    }
}

const FIELDS_SCRIPT: &str = r#"
import sys, meshio
m = meshio.read(sys.argv[1])
f = m.point_data
print(' '.join(f"{k}={int(f[k].sum())}:{len(f[k])}" for k in sorted(f)))
"#;

/// Point fields reach meshio from VTU (binary and ASCII) and VTK (binary and ASCII), with
/// every value; a field of the wrong length is refused before any file is made.
#[test]
fn point_fields_are_read_back_by_meshio() {
    let dir = crate::scratch("meshio-fields");
    let m = crate::hybrid();
    let n = m.points.len();
    let layers: Vec<i32> = (0..n as i32).map(|i| i % 7 - 1).collect();
    let reason: Vec<i32> = (0..n as i32).map(|i| i % 3).collect();
    let fields = [
        strata_io::PointField { name: "layers", values: &layers },
        strata_io::PointField { name: "stop_reason", values: &reason },
    ];
    let expect = format!("layers={}:{n} stop_reason={}:{n}", layers.iter().sum::<i32>(), reason.iter().sum::<i32>());
    let bad = dir.join("bad.vtu");
    let short = [strata_io::PointField { name: "layers", values: &layers[1..] }];
    assert!(strata_io::write_volume_with_fields(&bad, &m, &WriteOptions::default(), &short).is_err());
    assert!(!bad.exists());
    let spaced = [strata_io::PointField { name: "a b", values: &layers }];
    assert!(strata_io::write_volume_with_fields(&bad, &m, &WriteOptions::default(), &spaced).is_err());
    for (file, binary) in [("f.vtu", true), ("fa.vtu", false), ("f.vtk", true), ("fa.vtk", false)] {
        let p = dir.join(file);
        let o = WriteOptions::default().with_binary(binary);
        strata_io::write_volume_with_fields(&p, &m, &o, &fields).unwrap();
        // our own reader still reads the mesh
        let back = strata_io::read_volume(&p).unwrap();
        assert_eq!(back.points.len(), n, "{file}");
        if meshio_available() {
            let out = Command::new("python3").args(["-c", FIELDS_SCRIPT, p.to_str().unwrap()]).output().unwrap();
            assert!(out.status.success(), "{file}: {}", String::from_utf8_lossy(&out.stderr));
            assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), expect, "{file}");
        }
    }
    if !meshio_available() {
        eprintln!("SKIPPED: meshio not available (point fields checked by our reader only)");
    }
}
