//! Symmetry planes end to end (`strata mesh`): a half sphere closed by its symmetry disk
//! (`--symmetry`), the same open on y = 0 (`--symmetry-plane y=0`), a block standing on a
//! tunnel floor given as a symmetry patch and as a wall, and the ONERA M6 half model.

use std::path::{Path, PathBuf};

use strata::mesh::shapes::{half_sphere, mirrored};
use strata::mesh::{SurfaceMesh, VolumeMesh};

use crate::support::run;

fn write(dir: &Path, name: &str, s: &SurfaceMesh) -> PathBuf {
    let p = dir.join(name);
    strata_io::write_surface(&p, s, &strata_io::WriteOptions::default()).unwrap();
    p
}

fn report(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// `strata mesh INPUT` with `args`, into a VTU; returns the mesh (read back) and the report.
fn mesh(dir: &Path, input: &Path, tag: &str, args: &[&str]) -> (VolumeMesh, serde_json::Value) {
    let (out, rep) = (dir.join(format!("{tag}.vtu")), dir.join(format!("{tag}.json")));
    let mut v = vec!["mesh", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--report", rep.to_str().unwrap()];
    v.extend_from_slice(args);
    v.push("--quiet");
    run(&v).unwrap_or_else(|e| panic!("{tag}: {e:#}"));
    assert_eq!(run(&["check", out.to_str().unwrap()]).unwrap(), strata_cli::Outcome::Ok, "{tag}");
    (strata_io::read_volume(&out).unwrap(), report(&rep))
}

/// Every point of every boundary face of the symmetry patches (named in the report) has
/// coordinate `k` equal to `c`, bit for bit; returns the number of quads and triangles on them.
fn symmetry_faces_on_plane(m: &VolumeMesh, r: &serde_json::Value, k: usize, c: f64) -> (usize, usize) {
    let names: Vec<&str> = r["symmetry"]["patches"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    assert!(!names.is_empty());
    let sym: Vec<bool> = m.patches.iter().map(|p| names.contains(&p.name.as_str())).collect();
    let mut n = (0, 0);
    for (q, p) in m.bnd_quads.iter().zip(&m.bnd_quad_patch) {
        if sym[p.idx()] {
            n.0 += 1;
            assert!(q.iter().all(|v| m.points[v.idx()][k].to_bits() == c.to_bits()), "quad {q:?}");
        }
    }
    for (t, p) in m.bnd_tris.iter().zip(&m.bnd_tri_patch) {
        if sym[p.idx()] {
            n.1 += 1;
            assert!(t.iter().all(|v| m.points[v.idx()][k].to_bits() == c.to_bits()), "tri {t:?}");
        }
    }
    n
}

/// `strata mesh INPUT` with `args` into an OpenFOAM polyMesh, then OpenFOAM's checkMesh
/// (skipped, with a message, when absent): no failed check but the aspect ratio (a thin
/// layer is over 1,000 by design), and every symmetry patch typed `symmetryPlane` (with
/// `symmetry`, there is one).
fn check_mesh_passes(dir: &Path, input: &Path, tag: &str, args: &[&str], symmetry: bool) {
    let case = dir.join(tag);
    let poly = case.join("constant/polyMesh");
    let mut v = vec!["mesh", input.to_str().unwrap(), "-o", poly.to_str().unwrap(), "--quiet"];
    v.extend_from_slice(args);
    run(&v).unwrap_or_else(|e| panic!("{tag}: {e:#}"));
    let boundary = std::fs::read_to_string(poly.join("boundary")).unwrap();
    assert_eq!(boundary.contains("symmetryPlane"), symmetry, "{tag}: {boundary}");
    assert!(!boundary.contains("type            symmetry;") && !boundary.contains("type symmetry;"), "{boundary}");
    crate::openfoam::write_case_files(&case);
    let Some(out) = crate::openfoam::check_mesh(&case) else {
        eprintln!("SKIPPED: checkMesh not available ({tag})");
        return;
    };
    let failed: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with("***") && !l.to_lowercase().contains("aspect ratio"))
        .collect();
    assert!(failed.is_empty(), "{tag}: checkMesh failed {failed:?}:\n{out}");
    let line = |k: &str| out.lines().find(|l| l.contains(k)).unwrap_or("").trim().to_string();
    eprintln!(
        "{tag}: checkMesh: {} | {} | {}",
        line("Max aspect ratio"),
        line("non-orthogonality Max"),
        line("Max skewness")
    );
}

fn full(r: &serde_json::Value) -> f64 {
    r["layers"]["full_layer_fraction"].as_f64().unwrap()
}

fn cells(r: &serde_json::Value) -> u64 {
    ["tet", "pyramid", "prism"].iter().map(|k| r["cells"][k].as_u64().unwrap()).sum()
}

const LAYERS: [&str; 4] = ["--first-height", "0.002", "--layers", "12"];

/// The half sphere closed by its disk (`--symmetry symmetry`) and open on y = 0
/// (`--symmetry-plane y=0`): valid meshes whose symmetry patch lies on y = 0 exactly and
/// carries the layer quads (one per rim edge and layer), full layers everywhere; the mirrored
/// full sphere in a full farfield has within 1 % twice as many cells.
#[test]
fn half_sphere_closed_and_open() {
    let d = tempfile::tempdir().unwrap();
    let n = 10;
    let closed = write(d.path(), "half_closed.stl", &half_sphere(n, true));
    let open = write(d.path(), "half_open.stl", &half_sphere(n, false));
    let mut args = LAYERS.to_vec();
    args.extend(["--symmetry", "symmetry"]);
    let (m, r) = mesh(d.path(), &closed, "closed", &args);
    assert_eq!(full(&r), 1.0, "{}", r["layers"]);
    let (quads, tris) = symmetry_faces_on_plane(&m, &r, 1, 0.0);
    assert_eq!(quads, 6 * n * 12, "{}", r["symmetry"]);
    assert!(tris > 0);
    assert_eq!(r["symmetry"]["band_quads"].as_u64(), Some((6 * n * 12) as u64));
    assert_eq!(r["symmetry"]["half_model"]["plane"], "y = 0");
    check_mesh_passes(d.path(), &closed, "closed_foam", &args, true);

    let mut args = LAYERS.to_vec();
    args.extend(["--symmetry-plane", "y=0"]);
    let (m2, r2) = mesh(d.path(), &open, "open", &args);
    assert_eq!(full(&r2), 1.0);
    assert_eq!(symmetry_faces_on_plane(&m2, &r2, 1, 0.0).0, 6 * n * 12);
    assert_eq!(cells(&r), cells(&r2), "the same domain either way");

    // the mirrored full sphere, in the farfield box mirrored from the half one
    let full_sphere = write(d.path(), "full.stl", &mirrored(&half_sphere(n, false), 1, &[]));
    let (_, rf) = mesh(d.path(), &full_sphere, "full", &LAYERS);
    let (h, f) = (cells(&r) as f64, cells(&rf) as f64);
    eprintln!("half {h} cells, full {f} cells, ratio {}\n{}\n{}", f / (2.0 * h), r["symmetry"], r["cells"]);
    assert!((f / (2.0 * h) - 1.0).abs() < 0.01, "half {h}, full {f}");
}

/// A wind tunnel `[0,4]×[0,2]×[0,4]` with a block `[1.5,2.5]×[0,0.5]×[1.5,2.5]` standing on
/// its floor (`n` cells per unit... 6 per unit), one closed shell: patches `floor` (y = 0),
/// `block`, and the five other sides `x0`, `x1`, `top`, `z0`, `z1`, normals into the fluid.
fn tunnel_with_block() -> SurfaceMesh {
    use strata::mesh::shapes::voxel_surface;
    use strata::mesh::{BoundaryKind, Patch, PatchId};
    let n = 6;
    let mut s = voxel_surface([4 * n, 2 * n, 4 * n], [0.0; 3], [4.0, 2.0, 4.0], |i, j, k| {
        let inside = |a: usize| (3 * n / 2..5 * n / 2).contains(&a);
        !(inside(i) && j < n / 2 && inside(k))
    });
    for t in &mut s.tris {
        t.swap(1, 2);
    }
    let names = ["floor", "block", "x0", "x1", "top", "z0", "z1"];
    s.patches = names.iter().map(|&nm| Patch::new(nm, BoundaryKind::Wall)).collect();
    for (t, p) in s.tris.iter().zip(s.tri_patch.iter_mut()) {
        let c = t.map(|v| s.points[v.idx()]);
        let all = |k: usize, x: f64| c.iter().all(|q| q[k] == x);
        let side = [(1, 0.0), (9, 0.0), (0, 0.0), (0, 4.0), (1, 2.0), (2, 0.0), (2, 4.0)];
        *p = PatchId::from_idx(side.iter().position(|&(k, x)| k < 3 && all(k, x)).unwrap_or(1));
    }
    s
}

/// The block on the tunnel floor, with the floor a symmetry plane (the block's foot marches
/// in it) and with the floor a second wall (the floor's border slides along the four side
/// planes, its corners along the vertical edges): valid meshes, ≥ 99 % of the wall nodes at
/// full layers, every point of the floor's (and the sides') faces on their plane exactly.
#[test]
fn block_on_a_tunnel_floor() {
    let d = tempfile::tempdir().unwrap();
    let input = write(d.path(), "tunnel.stl", &tunnel_with_block());
    let far = ["--farfield-patch", "x0,x1,top,z0,z1"];
    let mut args = vec!["--first-height", "0.001", "--layers", "10", "--wall", "block", "--symmetry", "floor"];
    args.extend(far);
    let (m, r) = mesh(d.path(), &input, "sym_floor", &args);
    assert!(full(&r) >= 0.99, "{}", r["layers"]);
    let (quads, tris) = symmetry_faces_on_plane(&m, &r, 1, 0.0);
    assert!(quads > 0 && tris > 0, "{}", r["symmetry"]);
    check_mesh_passes(d.path(), &input, "sym_floor_foam", &args, true);

    let mut args = vec!["--first-height", "0.001", "--layers", "10", "--wall", "block,floor"];
    args.extend(far);
    let (m, r) = mesh(d.path(), &input, "wall_floor", &args);
    assert!(full(&r) >= 0.99, "{}", r["layers"]);
    check_mesh_passes(d.path(), &input, "wall_floor_foam", &args, false);
    let planes = r["symmetry"]["planes"].as_array().unwrap();
    assert_eq!(planes.len(), 4, "{}", r["symmetry"]);
    for (name, k, c) in [("floor", 1, 0.0), ("x0", 0, 0.0), ("x1", 0, 4.0), ("z0", 2, 0.0), ("z1", 2, 4.0)] {
        let p = m.patches.iter().position(|p| p.name == name).unwrap();
        let on = |vs: &[strata::mesh::VertexId]| vs.iter().all(|v| m.points[v.idx()][k] == c);
        assert!(m.bnd_tris.iter().zip(&m.bnd_tri_patch).filter(|(_, q)| q.idx() == p).all(|(t, _)| on(t)), "{name}");
        assert!(m.bnd_quads.iter().zip(&m.bnd_quad_patch).filter(|(_, q)| q.idx() == p).all(|(t, _)| on(t)), "{name}");
    }
}

/// The ONERA M6 half model at the README's quick-test settings, closed at its root
/// (`--symmetry root_symmetry_plane`) and with the root face removed (`--symmetry-plane
/// y=0`): valid meshes whose symmetry patch lies on y = 0 exactly and carries the layer quads.
#[test]
fn onera_m6_half_model() {
    let Some(g) = crate::support::geometry_dir() else { return };
    let path = g.join("onera_m6/onera_m6_half_closed_coarse.msh");
    let d = tempfile::tempdir().unwrap();
    let quick = ["--first-height", "0.05", "--layers", "20"];
    let mut args = quick.to_vec();
    args.extend(["--symmetry", "root_symmetry_plane"]);
    let (m, r) = mesh(d.path(), &path, "m6_closed", &args);
    eprintln!("closed: {} {}", r["layers"]["full_layer_fraction"], r["symmetry"]);
    let (quads, _) = symmetry_faces_on_plane(&m, &r, 1, 0.0);
    assert!(quads > 0);
    check_mesh_passes(d.path(), &path, "m6_closed_foam", &args, true);

    let mut s = strata_io::read_surface(&path).unwrap();
    let root = s.patch_by_name("root_symmetry_plane").unwrap();
    let keep: Vec<bool> = s.tri_patch.iter().map(|p| *p != root).collect();
    let mut k = 0;
    s.tris.retain(|_| {
        k += 1;
        keep[k - 1]
    });
    s.tri_patch.retain(|p| *p != root);
    let open = write(d.path(), "m6_open.msh", &s);
    let mut args = quick.to_vec();
    args.extend(["--symmetry-plane", "y=0"]);
    let (m2, r2) = mesh(d.path(), &open, "m6_open", &args);
    eprintln!("open: {} {}", r2["layers"]["full_layer_fraction"], r2["symmetry"]);
    assert!(symmetry_faces_on_plane(&m2, &r2, 1, 0.0).0 > 0);
    check_mesh_passes(d.path(), &open, "m6_open_foam", &args, true);
}

/// `strata layers` of the closed half sphere: its cap (front, farfield box, re-meshed plane)
/// is a closed surface; `symmetry_plane` in a case file is `--symmetry-plane`.
#[test]
fn layers_cap_is_closed_and_the_case_file_key_works() {
    let d = tempfile::tempdir().unwrap();
    let closed = write(d.path(), "half_closed.stl", &half_sphere(6, true));
    let (out, cap) = (d.path().join("l.vtu"), d.path().join("cap.stl"));
    let args = ["layers", closed.to_str().unwrap(), "-o", out.to_str().unwrap(), "--cap", cap.to_str().unwrap()];
    run(&[&args[..], &["--symmetry", "symmetry", "--first-height", "0.002", "--layers", "8", "--quiet"]].concat())
        .unwrap();
    let c = strata_io::read_surface(&cap).unwrap();
    let r = strata::mesh::check::check_surface(&c);
    assert!(r.is_closed_manifold(), "{r:?}");
    let open = write(d.path(), "half_open.stl", &half_sphere(6, false));
    let case = d.path().join("case.toml");
    std::fs::write(&case, "first_height = 0.002\nlayers = 8\nsymmetry_plane = \"y=0\"\n").unwrap();
    let (m, r) = mesh(d.path(), &open, "case", &["--config", case.to_str().unwrap()]);
    assert_eq!(r["symmetry"]["half_model"]["plane"], "y = 0");
    assert_eq!(symmetry_faces_on_plane(&m, &r, 1, 0.0).0, 6 * 6 * 8);
}

/// Refused with a message naming the file and the fault, no output: a symmetry patch that is
/// not planar, an open edge off the symmetry plane, and a model on both sides of it.
#[test]
fn bad_symmetry_input_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let refuse = |s: &SurfaceMesh, name: &str, extra: &[&str], says: &str| {
        let input = write(d.path(), name, s);
        let out = d.path().join(format!("{name}.vtu"));
        let mut v = vec!["mesh", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"];
        v.extend_from_slice(extra);
        let e = format!("{:#}", run(&v).expect_err(name));
        assert!(e.contains(name) && e.contains(says), "{e}");
        assert!(!out.exists());
    };
    // the disk bent: one interior point lifted off y = 0
    let mut bent = half_sphere(4, true);
    let k = bent.points.len() - 1;
    bent.points[k][1] = -0.1;
    refuse(&bent, "bent.stl", &["--symmetry", "symmetry"], "symmetry patch 'symmetry' does not lie in a plane");
    refuse(&half_sphere(4, false), "off.stl", &["--symmetry-plane", "y=0.5"], "does not lie on the symmetry plane");
    // the pole pushed through the plane
    let mut both = half_sphere(4, false);
    both.points[0][1] = -0.2;
    refuse(&both, "both.stl", &["--symmetry-plane", "y=0"], "lies on both sides of the symmetry plane");
}
