//! OpenFOAM polyMesh writer: structure checks on the written files, atomicity, dispatch, and
//! OpenFOAM's own `checkMesh` when it is installed.

use std::path::{Path, PathBuf};

use crate::openfoam::{check_mesh, write_case_files};
use strata_io::foam::write_polymesh;
use strata_io::{read_volume, write_volume, IoError, WriteOptions};
use strata_mesh::cell::{descriptor, CellKind};
use strata_mesh::geom::{cross, dot, sub};
use strata_mesh::volume_topology::VolumeTopology;
use strata_mesh::{BoundaryKind, Patch, PatchId, VertexId, VolumeMesh};

use crate::{assert_positive, hybrid, scratch};

/// The hybrid Gmsh fixture at the repo root (prisms + tets).
fn gmsh_hybrid() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/gmsh-hybrid/hybrid_prism_tet.msh")
}

/// A connected conforming mesh with all four kinds on a 3 x 1 x 2 block of cubes, affinely
/// distorted: cube (0,0,0) split into 2 prisms, cube (0,0,1) into 6 tets (Kuhn, whose bottom
/// diagonal matches the prisms'), cube (1,0,0) a hex, cube (2,0,0) six pyramids around its
/// centre. Boundary faces from the cells: z = 0 wall, y = 0 and y = 1 symmetry, the top of the
/// block farfield, the rest outflow.
pub fn connected_hybrid() -> VolumeMesh {
    let mut m = VolumeMesh::default();
    let map = |p: [f64; 3]| -> [f64; 3] {
        [0.9 * p[0] + 0.1 * p[1] + 0.05 * p[2] + 0.3, 1.1 * p[1] + 0.02 * p[2] - 0.7, 0.8 * p[2] + 0.1 * p[0] + 1e-3]
    };
    let id = |i: usize, j: usize, k: usize| (i + 4 * (j + 2 * k)) as u32;
    for k in 0..3 {
        for j in 0..2 {
            for i in 0..4 {
                m.points.push(map([i as f64, j as f64, k as f64]));
            }
        }
    }
    let centre = m.points.len() as u32;
    m.points.push(map([2.5, 0.5, 0.5]));
    let cube = |i: usize, k: usize| -> [u32; 8] {
        [
            id(i, 0, k),
            id(i + 1, 0, k),
            id(i + 1, 1, k),
            id(i, 1, k),
            id(i, 0, k + 1),
            id(i + 1, 0, k + 1),
            id(i + 1, 1, k + 1),
            id(i, 1, k + 1),
        ]
    };
    let v = |a: &[u32]| a.iter().map(|&x| VertexId(x)).collect::<Vec<_>>();
    // prisms, bottom CCW from above, diagonal 0-2
    let c = cube(0, 0);
    m.prisms.push(v(&[c[0], c[1], c[2], c[4], c[5], c[6]]).try_into().unwrap());
    m.prisms.push(v(&[c[0], c[2], c[3], c[4], c[6], c[7]]).try_into().unwrap());
    // Kuhn tets of cube (0,0,1): paths from corner 0 to corner 6 along the axes
    let c = cube(0, 1);
    let corner = |b: [usize; 3]| c[[0, 1, 3, 2, 4, 5, 7, 6][b[0] + 2 * b[1] + 4 * b[2]]];
    for perm in [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]] {
        let mut b = [0usize; 3];
        let mut t = vec![corner(b)];
        for ax in perm {
            b[ax] = 1;
            t.push(corner(b));
        }
        let p = |x: u32| m.points[x as usize];
        let o = dot(cross(sub(p(t[1]), p(t[0])), sub(p(t[2]), p(t[0]))), sub(p(t[3]), p(t[0])));
        if o < 0.0 {
            t.swap(1, 2);
        }
        m.tets.push(v(&t).try_into().unwrap());
    }
    m.hexes.push(v(&cube(1, 0)).try_into().unwrap());
    let c = cube(2, 0);
    for f in descriptor(CellKind::Hex).faces {
        // base = the outward hex face reversed (counter-clockwise seen from the centre)
        let base: Vec<u32> = f.iter().rev().map(|&l| c[l]).collect();
        m.pyramids.push(v(&[base[0], base[1], base[2], base[3], centre]).try_into().unwrap());
    }
    assert_positive(&m);
    m.patches = vec![
        Patch::new("wall", BoundaryKind::Wall),
        Patch::new("symmetry", BoundaryKind::Symmetry),
        Patch::new("far field", BoundaryKind::Farfield),
        Patch::new("outlet", BoundaryKind::Outflow),
        Patch::new("slip", BoundaryKind::InviscidWall),
    ];
    // classify in the undistorted frame: invert by recomputing from grid ids is awkward, so use
    // the face's vertex ids: all on k = 0 -> wall, all on j = 0 or j = 1 -> symmetry, top -> far
    let topo = VolumeTopology::build(&m);
    assert!(topo.overused.data.is_empty() && topo.skipped_cells.is_empty());
    let (tris, quads) = topo.boundary_faces_inward(&m);
    let classify = |vs: &[VertexId]| -> PatchId {
        let ijk = |x: u32| -> Option<(usize, usize, usize)> {
            (x != centre).then_some(((x % 4) as usize, ((x / 4) % 2) as usize, (x / 8) as usize))
        };
        let all = |f: &dyn Fn((usize, usize, usize)) -> bool| vs.iter().all(|x| ijk(x.0).is_some_and(f));
        if all(&|(_, _, k)| k == 0) {
            PatchId(0)
        } else if all(&|(_, j, _)| j == 0) || all(&|(_, j, _)| j == 1) {
            PatchId(1)
        } else if all(&|(i, _, k)| k == 2 || (k == 1 && i >= 1)) {
            PatchId(2)
        } else {
            PatchId(3)
        }
    };
    for t in tris {
        m.bnd_tri_patch.push(classify(&t));
        m.bnd_tris.push(t);
    }
    for q in quads {
        m.bnd_quad_patch.push(classify(&q));
        m.bnd_quads.push(q);
    }
    m
}

/// The parsed polyMesh files.
#[derive(Debug)]
struct Poly {
    points: Vec<[f64; 3]>,
    faces: Vec<Vec<usize>>,
    owner: Vec<usize>,
    neighbour: Vec<usize>,
    /// (name, type, inGroups line if any, startFace, nFaces)
    patches: Vec<(String, String, Option<String>, usize, usize)>,
    note: String,
}

/// The body of an OpenFOAM file after its FoamFile header, and the header text.
fn body(dir: &Path, file: &str) -> (String, String) {
    let s = std::fs::read_to_string(dir.join(file)).unwrap();
    let h = s.find("FoamFile").unwrap_or_else(|| panic!("{file}: no FoamFile header"));
    let end = h + s[h..].find('}').unwrap();
    let header = s[h..end].to_string();
    assert!(header.contains(&format!("object      {file};")), "{file}: {header}");
    assert!(header.contains("format      ascii;"), "{file}");
    let rest = &s[end + 1..];
    let rest: String = rest.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n");
    (header, rest)
}

/// `N ( items )` with one item per line.
fn list(body: &str) -> Vec<String> {
    let mut it = body.lines().map(str::trim).filter(|l| !l.is_empty());
    let n: usize = it.next().unwrap().parse().unwrap();
    assert_eq!(it.next(), Some("("));
    let items: Vec<String> = it.by_ref().take(n).map(String::from).collect();
    assert_eq!(items.len(), n);
    assert_eq!(it.next(), Some(")"));
    assert_eq!(it.next(), None);
    items
}

fn read_poly(dir: &Path) -> Poly {
    let (_, b) = body(dir, "points");
    let points = list(&b)
        .iter()
        .map(|l| {
            let v: Vec<f64> = l.trim_matches(|c| c == '(' || c == ')').split(' ').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let (_, b) = body(dir, "faces");
    let faces = list(&b)
        .iter()
        .map(|l| {
            let (n, rest) = l.split_once('(').unwrap();
            let f: Vec<usize> = rest.trim_end_matches(')').split(' ').map(|x| x.parse().unwrap()).collect();
            assert_eq!(f.len(), n.parse::<usize>().unwrap(), "{l}");
            f
        })
        .collect();
    let (h, b) = body(dir, "owner");
    let note = h.lines().find(|l| l.contains("note")).unwrap().to_string();
    let owner = list(&b).iter().map(|x| x.parse().unwrap()).collect();
    let (h2, b) = body(dir, "neighbour");
    assert!(h2.contains(&note), "neighbour note");
    let neighbour = list(&b).iter().map(|x| x.parse().unwrap()).collect();
    let (_, b) = body(dir, "boundary");
    let mut patches = Vec::new();
    let lines: Vec<&str> = b.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let n: usize = lines[0].parse().unwrap();
    let mut i = 2;
    for _ in 0..n {
        let name = lines[i].to_string();
        assert_eq!(lines[i + 1], "{");
        i += 2;
        let (mut ty, mut groups, mut start, mut nf) = (String::new(), None, usize::MAX, usize::MAX);
        while lines[i] != "}" {
            let (k, v) = lines[i].split_once(char::is_whitespace).unwrap();
            let v = v.trim().trim_end_matches(';').to_string();
            match k {
                "type" => ty = v,
                "inGroups" => groups = Some(v),
                "startFace" => start = v.parse().unwrap(),
                "nFaces" => nf = v.parse().unwrap(),
                _ => panic!("unexpected key {k}"),
            }
            i += 1;
        }
        i += 1;
        patches.push((name, ty, groups, start, nf));
    }
    assert_eq!(lines[i], ")");
    Poly { points, faces, owner, neighbour, patches, note }
}

fn area_vector(p: &[[f64; 3]], f: &[usize]) -> [f64; 3] {
    let mut a = [0.0; 3];
    for k in 1..f.len() - 1 {
        let c = cross(sub(p[f[k]], p[f[0]]), sub(p[f[k + 1]], p[f[0]]));
        a = [a[0] + 0.5 * c[0], a[1] + 0.5 * c[1], a[2] + 0.5 * c[2]];
    }
    a
}

fn centroid(p: &[[f64; 3]], vs: impl Iterator<Item = usize>) -> [f64; 3] {
    let (mut c, mut n) = ([0.0; 3], 0.0);
    for v in vs {
        c = [c[0] + p[v][0], c[1] + p[v][1], c[2] + p[v][2]];
        n += 1.0;
    }
    c.map(|x| x / n)
}

/// Checks every OpenFOAM rule on the files of `dir` written from `m`; returns the parse.
fn check_structure(dir: &Path, m: &VolumeMesh) -> Poly {
    let pm = read_poly(dir);
    let (nc, nf, ni) = (m.num_cells(), pm.faces.len(), pm.neighbour.len());
    assert_eq!(
        pm.note.trim(),
        format!("note        \"nPoints:{}  nCells:{nc}  nFaces:{nf}  nInternalFaces:{ni}\";", pm.points.len())
    );
    assert_eq!(pm.owner.len(), nf);
    // face count: every cell face once per side
    let cell_faces: usize = m.cells().map(|c| descriptor(c.kind).faces.len()).sum();
    assert_eq!(2 * ni + (nf - ni), cell_faces, "face count");
    // owner < neighbour, upper-triangular order
    for f in 0..ni {
        assert!(pm.owner[f] < pm.neighbour[f], "face {f}: owner {} neighbour {}", pm.owner[f], pm.neighbour[f]);
        if f > 0 {
            assert!((pm.owner[f - 1], pm.neighbour[f - 1]) < (pm.owner[f], pm.neighbour[f]), "face {f} order");
        }
    }
    assert!(pm.owner.iter().all(|&o| o < nc));
    // every point used, every face valid
    let mut used = vec![false; pm.points.len()];
    for f in &pm.faces {
        assert!(f.len() == 3 || f.len() == 4);
        for &v in f {
            used[v] = true;
        }
    }
    assert!(used.iter().all(|&u| u), "unused point");
    // patches contiguous, covering the boundary faces in order
    let mut start = ni;
    for (name, _, _, s, n) in &pm.patches {
        assert_eq!(*s, start, "patch {name} start");
        start += n;
    }
    assert_eq!(start, nf, "patches cover the boundary faces");
    // closed cells; normals owner -> neighbour and out of the domain
    let p = &pm.points;
    let mut sum = vec![[0.0f64; 3]; nc];
    let mut mag = vec![0.0f64; nc];
    let mut cell_pts: Vec<Vec<usize>> = vec![Vec::new(); nc];
    for (f, vs) in pm.faces.iter().enumerate() {
        let a = area_vector(p, vs);
        let la = dot(a, a).sqrt();
        assert!(la > 0.0, "face {f} zero area");
        let o = pm.owner[f];
        sum[o] = [sum[o][0] + a[0], sum[o][1] + a[1], sum[o][2] + a[2]];
        mag[o] += la;
        cell_pts[o].extend(vs);
        if f < ni {
            let nb = pm.neighbour[f];
            sum[nb] = [sum[nb][0] - a[0], sum[nb][1] - a[1], sum[nb][2] - a[2]];
            mag[nb] += la;
            cell_pts[nb].extend(vs);
        }
    }
    let cc: Vec<[f64; 3]> = cell_pts
        .iter()
        .map(|ps| {
            let mut u = ps.clone();
            u.sort_unstable();
            u.dedup();
            centroid(p, u.into_iter())
        })
        .collect();
    for c in 0..nc {
        assert!(mag[c] > 0.0, "cell {c} has no faces");
        let s = dot(sum[c], sum[c]).sqrt();
        assert!(s <= 1e-12 * mag[c], "cell {c} not closed: |sum| {s} vs {}", mag[c]);
        // the cell's vertices are those of our cell c (global numbering kept)
        let ours = m.cell_at(c).unwrap();
        let n_ours = descriptor(ours.kind).num_vertices;
        assert_eq!(cell_pts[c].iter().collect::<std::collections::BTreeSet<_>>().len(), n_ours);
        let ours_c = centroid(&m.points, m.cell_vertices(ours).iter().map(|v| v.idx()));
        for k in 0..3 {
            assert!((ours_c[k] - cc[c][k]).abs() <= 1e-12 * (1.0 + ours_c[k].abs()), "cell {c} numbering");
        }
    }
    for (f, vs) in pm.faces.iter().enumerate() {
        let a = area_vector(p, vs);
        let o = pm.owner[f];
        if f < ni {
            let d = sub(cc[pm.neighbour[f]], cc[o]);
            assert!(dot(a, d) > 0.0, "internal face {f} normal not owner -> neighbour");
        } else {
            let fc = centroid(p, vs.iter().copied());
            assert!(dot(a, sub(fc, cc[o])) > 0.0, "boundary face {f} normal not out of the domain");
        }
    }
    pm
}

/// checkMesh on `m` written into a fresh case: asserts "Mesh OK." and no `***` lines.
fn assert_check_mesh(name: &str, m: &VolumeMesh) {
    let case = scratch(name);
    write_case_files(&case);
    write_volume(case.join("constant/polyMesh"), m, &WriteOptions::default()).unwrap();
    let Some(out) = check_mesh(&case) else {
        println!("SKIPPED: checkMesh not available");
        return;
    };
    let bad: Vec<&str> = out.lines().filter(|l| l.contains("***")).collect();
    assert!(out.contains("Mesh OK."), "{name}: checkMesh failed:\n{out}");
    assert!(bad.is_empty(), "{name}: checkMesh errors {bad:?}:\n{out}");
    let summary: Vec<&str> = out
        .lines()
        .filter(|l| {
            ["cells:", "faces:", "points:", "non-orthogonality Max", "skewness", "aspect ratio", "Mesh OK", "Patch"]
                .iter()
                .any(|k| l.contains(k))
        })
        .collect();
    println!("{name}: checkMesh\n{}", summary.join("\n"));
}

#[test]
fn connected_hybrid_structure() {
    let m = connected_hybrid();
    assert_eq!((m.tets.len(), m.pyramids.len(), m.prisms.len(), m.hexes.len()), (6, 6, 2, 1));
    let dir = scratch("foam-connected").join("constant/polyMesh");
    write_polymesh(&dir, &m).unwrap();
    let pm = check_structure(&dir, &m);
    let names: Vec<&str> = pm.patches.iter().map(|p| p.0.as_str()).collect();
    assert_eq!(names, ["wall", "symmetry", "far_field", "outlet", "slip"]);
    let types: Vec<&str> = pm.patches.iter().map(|p| p.1.as_str()).collect();
    assert_eq!(types, ["wall", "symmetry", "patch", "patch", "patch"]);
    assert_eq!(pm.patches[0].2.as_deref(), Some("1(wall)"));
    assert_eq!(pm.patches[1].2.as_deref(), Some("1(symmetry)"));
    assert_eq!(pm.patches[2].2, None);
    assert_eq!(pm.patches[4].4, 0, "empty patch kept");
    // wall: 2 prism bottoms + hex bottom + pyramid bottom
    assert_eq!(pm.patches[0].4, 4);
    assert!(pm.neighbour.len() > 10);
}

#[test]
fn separate_cells_structure_and_default_faces() {
    // the shared fixture without its second tet (the same vertex set as the first): four
    // separate cells, only their bottoms (and a tet side) tagged
    let mut m = hybrid();
    m.tets.truncate(1);
    let dir = scratch("foam-separate").join("polyMesh");
    write_polymesh(&dir, &m).unwrap();
    let pm = check_structure(&dir, &m);
    assert_eq!(pm.neighbour.len(), 0, "no shared face");
    let last = pm.patches.last().unwrap();
    assert_eq!((last.0.as_str(), last.1.as_str()), ("defaultFaces", "patch"));
    let tagged: usize = pm.patches[..pm.patches.len() - 1].iter().map(|p| p.4).sum();
    assert_eq!(tagged, m.num_boundary_faces());
}

#[test]
fn gmsh_hybrid_structure() {
    let m = read_volume(gmsh_hybrid()).unwrap();
    assert!(!m.prisms.is_empty() && !m.tets.is_empty());
    let dir = scratch("foam-gmsh").join("case/constant/polyMesh");
    write_volume(&dir, &m, &WriteOptions::default()).unwrap();
    let pm = check_structure(&dir, &m);
    assert!(pm.patches.iter().all(|p| p.0 != "defaultFaces"), "every boundary face tagged");
    let n: usize = pm.patches.iter().map(|p| p.4).sum();
    assert_eq!(n, m.num_boundary_faces());
    // boundary orientation does not depend on the stored boundary faces: flip them all
    let mut flipped = m.clone();
    for t in &mut flipped.bnd_tris {
        t.swap(1, 2);
    }
    for q in &mut flipped.bnd_quads {
        q.swap(1, 3);
    }
    let dir2 = scratch("foam-gmsh-flipped").join("polyMesh");
    write_polymesh(&dir2, &flipped).unwrap();
    for f in ["points", "faces", "owner", "neighbour", "boundary"] {
        assert_eq!(std::fs::read(dir.join(f)).unwrap(), std::fs::read(dir2.join(f)).unwrap(), "{f}");
    }
}

#[test]
fn deterministic_and_replaces_previous() {
    let m = connected_hybrid();
    let root = scratch("foam-replace");
    let dir = root.join("polyMesh");
    write_polymesh(&dir, &m).unwrap();
    let first: Vec<Vec<u8>> = ["points", "faces", "owner", "neighbour", "boundary"]
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect();
    std::fs::write(dir.join("stale"), "x").unwrap();
    write_polymesh(&dir, &m).unwrap();
    assert!(!dir.join("stale").exists(), "previous directory replaced");
    for (f, b) in ["points", "faces", "owner", "neighbour", "boundary"].iter().zip(&first) {
        assert_eq!(&std::fs::read(dir.join(f)).unwrap(), b, "{f} deterministic");
    }
    let entries: Vec<_> = std::fs::read_dir(&root).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("polyMesh")], "no temporary left");
}

#[test]
fn failures_leave_no_output() {
    let root = scratch("foam-fail");
    let dir = root.join("polyMesh");
    write_polymesh(&dir, &connected_hybrid()).unwrap();
    let before = std::fs::read(dir.join("faces")).unwrap();
    // out-of-range vertex
    let mut m = connected_hybrid();
    m.tets.push([VertexId(0), VertexId(1), VertexId(2), VertexId(9999)]);
    assert!(matches!(write_polymesh(&dir, &m), Err(IoError::Mesh { .. })));
    // a tagged face that is no cell face
    let mut m = connected_hybrid();
    m.bnd_tris.push([VertexId(0), VertexId(5), VertexId(23)]);
    m.bnd_tri_patch.push(PatchId(0));
    let e = write_polymesh(&dir, &m).unwrap_err();
    assert!(e.to_string().contains("not a face of any cell"), "{e}");
    // a tagged interior face
    let mut m = connected_hybrid();
    let c = m.hexes[0];
    m.bnd_quads.push([c[1], c[2], c[6], c[5]]);
    m.bnd_quad_patch.push(PatchId(3));
    let e = write_polymesh(&dir, &m).unwrap_err();
    assert!(e.to_string().contains("internal face"), "{e}");
    // a face of three cells
    let mut m = connected_hybrid();
    let t = m.tets[0];
    m.tets.push(t);
    m.tets.push(t);
    let e = write_polymesh(&dir, &m).unwrap_err();
    assert!(e.to_string().contains("shared by"), "{e}");
    // no cells, into a missing parent: nothing created
    let e = write_polymesh(&root.join("a/b/polyMesh"), &VolumeMesh::default()).unwrap_err();
    assert!(matches!(e, IoError::Mesh { .. }), "{e}");
    assert!(!root.join("a").exists());
    assert_eq!(std::fs::read(dir.join("faces")).unwrap(), before, "previous output untouched");
    let entries: Vec<_> = std::fs::read_dir(&root).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("polyMesh")], "no temporary left");
}

#[test]
fn dispatch_by_name() {
    let root = scratch("foam-dispatch");
    let m = connected_hybrid();
    // trailing slash, a name ending in polyMesh, and an unknown extension still refused
    write_volume(root.join("case/constant/polyMesh/"), &m, &WriteOptions::default()).unwrap();
    assert!(root.join("case/constant/polyMesh/owner").is_file());
    write_volume(root.join("fine.polyMesh"), &m, &WriteOptions::default()).unwrap();
    assert!(root.join("fine.polyMesh/boundary").is_file());
    let e = write_volume(root.join("m.xyz"), &m, &WriteOptions::default()).unwrap_err();
    assert!(matches!(e, IoError::UnknownExtension { .. }), "{e}");
    assert!(e.to_string().contains("polyMesh"), "{e}");
    assert!(!root.join("m.xyz").exists());
}

#[test]
fn patch_names_become_words() {
    let mut m = connected_hybrid();
    m.patches[0].name = "wall".into();
    m.patches[1].name = "2nd sym{x}".into();
    m.patches[2].name = "wall".into();
    m.patches[3].name = String::new();
    let dir = scratch("foam-names").join("polyMesh");
    write_polymesh(&dir, &m).unwrap();
    let pm = read_poly(&dir);
    let names: Vec<&str> = pm.patches.iter().map(|p| p.0.as_str()).collect();
    assert_eq!(names, ["wall", "patch_2nd_sym_x_", "wall_1", "patch_3", "slip"]);
}

#[test]
fn check_mesh_connected_hybrid() {
    assert_check_mesh("foam-check-connected", &connected_hybrid());
}

#[test]
fn check_mesh_gmsh_hybrid() {
    assert_check_mesh("foam-check-gmsh", &read_volume(gmsh_hybrid()).unwrap());
}

/// A symmetry patch whose faces lie in one plane is written `symmetryPlane` (group
/// `symmetryPlane`), which OpenFOAM requires to be planar; one on two parallel planes stays
/// `symmetry` (see `connected_hybrid_structure`).
#[test]
fn planar_symmetry_patch_is_a_symmetry_plane() {
    let mut m = strata_mesh::shapes::prism_block([3, 2, 2], [0.0; 3], [3.0, 2.0, 1.0]);
    m.patches.push(Patch::new("sym", BoundaryKind::Symmetry));
    let on_x0 = |vs: &[VertexId], pts: &[[f64; 3]]| vs.iter().all(|v| pts[v.idx()][0] == 0.0);
    for (t, p) in m.bnd_tris.iter().zip(m.bnd_tri_patch.iter_mut()) {
        if on_x0(t, &m.points) {
            *p = PatchId(1);
        }
    }
    for (q, p) in m.bnd_quads.iter().zip(m.bnd_quad_patch.iter_mut()) {
        if on_x0(q, &m.points) {
            *p = PatchId(1);
        }
    }
    let dir = scratch("foam-symmetry-plane").join("constant/polyMesh");
    write_polymesh(&dir, &m).unwrap();
    let pm = check_structure(&dir, &m);
    let types: Vec<&str> = pm.patches.iter().map(|p| p.1.as_str()).collect();
    assert_eq!(types, ["wall", "symmetryPlane"]);
    assert_eq!(pm.patches[1].2.as_deref(), Some("1(symmetryPlane)"));
    assert!(pm.patches[1].4 > 0);
    assert_check_mesh("symmetry_plane_block", &m);
}
