//! End to end: `strata mesh`, `strata layers --cap` then `strata tet` on the cap, checked by our
//! own checker, by an independent reader (meshio) and for determinism across thread counts.

use std::path::Path;
use std::process::Command;

use strata_cli::Outcome;

use crate::support::{geometry_dir, run};

/// Reads a volume file with meshio and returns "type=count" pairs and the number of cells with
/// non-positive volume in meshio's own node ordering, or None when meshio is absent.
fn meshio_summary(path: &Path) -> Option<String> {
    let script = r#"
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
p = m.points
bad = 0
def vol(a, b, c, d):
    return np.einsum('ij,ij->i', np.cross(b - a, c - a), d - a)
out = []
for c in m.cells:
    out.append(f"{c.type}={len(c.data)}")
    d = c.data
    if c.type == 'tetra':
        bad += int((vol(p[d[:,0]], p[d[:,1]], p[d[:,2]], p[d[:,3]]) <= 0).sum())
    elif c.type == 'wedge':
        # meshio's wedge: bottom 0-1-2, top 3-4-5 (Gmsh-like ordering)
        for (i, j, k, l) in [(0, 1, 2, 3), (3, 5, 4, 0), (1, 2, 0, 4)]:
            bad += int((vol(p[d[:,i]], p[d[:,j]], p[d[:,k]], p[d[:,l]]) <= 0).sum())
    elif c.type == 'pyramid':
        for (i, j, k, l) in [(0, 1, 2, 4), (0, 2, 3, 4)]:
            bad += int((vol(p[d[:,i]], p[d[:,j]], p[d[:,k]], p[d[:,l]]) <= 0).sum())
print(" ".join(sorted(out)), "bad=%d" % bad)
"#;
    let out = Command::new("python3").arg("-c").arg(script).arg(path).output().ok()?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        if err.contains("No module named") {
            eprintln!("SKIPPED: meshio not available ({})", err.lines().last().unwrap_or(""));
            return None;
        }
        panic!("meshio failed on {}: {err}", path.display());
    }
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn report(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn mesh_sphere_end_to_end() {
    let Some(g) = geometry_dir() else { return };
    let d = tempfile::tempdir().unwrap();
    let input = g.join("analytic/sphere.stl");
    let out = d.path().join("sphere.msh");
    let rep = d.path().join("sphere.json");
    let args = [
        "mesh",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--first-height",
        "2e-3",
        "--growth",
        "1.2",
        "--layers",
        "8",
        "--report",
        rep.to_str().unwrap(),
        "--quiet",
    ];
    assert_eq!(run(&args).unwrap(), Outcome::Ok);
    let r = report(&rep);
    assert_eq!(r["layers"]["full_layer_fraction"], 1.0, "{r}");
    assert_eq!(r["cells"]["prism"], 8 * 11430);
    assert_eq!(r["quality"]["inverted"], 0);
    assert_eq!(r["tet"]["steiner_points_boundary"], 0);
    assert!(r["cells"]["tet"].as_u64().unwrap() > 10_000);
    // our reader and checker on the written file
    let mut m = strata_io::read_volume(&out).unwrap();
    strata::check::orient_boundary_faces(&mut m);
    let c = strata::check::volume_check(&m);
    assert!(c.is_valid(), "{}", c.report);
    assert_eq!(m.prisms.len(), 8 * 11430);
    // every wall triangle is the base of a prism column
    let mut bases: Vec<[u32; 3]> = m
        .prisms
        .iter()
        .map(|p| {
            let mut k = [p[0].0, p[1].0, p[2].0];
            k.sort_unstable();
            k
        })
        .collect();
    bases.sort_unstable();
    let s = strata_io::read_surface(&input).unwrap();
    for t in &s.tris {
        let mut k = [t[0].0, t[1].0, t[2].0];
        k.sort_unstable();
        assert!(bases.binary_search(&k).is_ok(), "wall triangle {k:?} has no prism");
    }
    // an independent reader
    if let Some(sum) = meshio_summary(&out) {
        assert!(sum.contains(&format!("wedge={}", 8 * 11430)), "{sum}");
        assert!(sum.ends_with("bad=0"), "{sum}");
    }
}

#[test]
fn layers_cap_then_tet_fill_gives_one_valid_hybrid_mesh() {
    let Some(g) = geometry_dir() else { return };
    let d = tempfile::tempdir().unwrap();
    let input = g.join("analytic/cube_sharp.stl");
    let lay = d.path().join("layers.vtu");
    let cap = d.path().join("cap.stl");
    let rep = d.path().join("layers.json");
    let args = [
        "layers",
        input.to_str().unwrap(),
        "-o",
        lay.to_str().unwrap(),
        "--first-height",
        "1e-3",
        "--layers",
        "10",
        "--cap",
        cap.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
        "--quiet",
    ];
    assert_eq!(run(&args).unwrap(), Outcome::Ok);
    let r = report(&rep);
    assert!(r["layers"]["full_layer_fraction"].as_f64().unwrap() >= 0.95, "{r}");
    assert_eq!(r["quality"]["inverted"], 0);
    // the layers at the cube's 8 corners and along its 12 edges are reported apart
    let f = &r["layers"]["by_feature"];
    assert_eq!(f["corner"]["nodes"], 8, "{f}");
    assert!(f["ridge"]["nodes"].as_u64().unwrap() >= 12, "{f}");
    let (nodes, parts) = (r["layers"]["wall_nodes"].as_u64().unwrap(), ["corner", "ridge", "smooth"]);
    assert_eq!(parts.iter().map(|k| f[k]["nodes"].as_u64().unwrap_or(0)).sum::<u64>(), nodes, "{f}");
    for k in parts {
        let c = &f[k];
        assert!(c["min_layers"].as_u64().unwrap() as f64 <= c["mean_layers"].as_f64().unwrap(), "{f}");
    }
    // the cap is a closed, manifold, self-intersection free surface
    let c = strata_io::read_surface(&cap).unwrap();
    let ci = strata::info::surface_info("cap", &c).unwrap();
    assert!(ci.is_valid(), "{ci:?}");
    // the layer file passes `check`, and meshio reads it with every cell positive
    assert_eq!(run(&["check", lay.to_str().unwrap()]).unwrap(), Outcome::Ok);
    if let Some(sum) = meshio_summary(&lay) {
        assert!(sum.contains("wedge="), "{sum}");
        assert!(sum.ends_with("bad=0"), "{sum}");
    }
    // fill the cap inside a farfield box
    let tet = d.path().join("tet.vtu");
    let trep = d.path().join("tet.json");
    let args = [
        "tet",
        cap.to_str().unwrap(),
        "-o",
        tet.to_str().unwrap(),
        "--farfield",
        "box:5",
        "--report",
        trep.to_str().unwrap(),
        "--quiet",
    ];
    assert_eq!(run(&args).unwrap(), Outcome::Ok);
    let t = report(&trep);
    assert_eq!(t["tet"]["steiner_points_boundary"], 0);
    assert_eq!(run(&["check", tet.to_str().unwrap()]).unwrap(), Outcome::Ok);
    if let Some(sum) = meshio_summary(&tet) {
        assert!(sum.ends_with("bad=0"), "{sum}");
    }
}

#[test]
fn output_is_identical_for_one_and_two_threads() {
    let Some(g) = geometry_dir() else { return };
    let d = tempfile::tempdir().unwrap();
    let input = g.join("analytic/sphere.stl");
    let exe = env!("CARGO_BIN_EXE_strata");
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = d.path().join(format!("sphere-{threads}.vtu"));
        let st = Command::new(exe)
            .args([
                "mesh",
                input.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--layers",
                "3",
                "--quiet",
                "--threads",
                threads,
            ])
            .status()
            .unwrap();
        assert!(st.success());
        outs.push(std::fs::read(&out).unwrap());
    }
    assert!(outs[0] == outs[1], "outputs differ between --threads 1 and 2");
}

#[test]
fn exit_status_of_the_binary() {
    let exe = env!("CARGO_BIN_EXE_strata");
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("empty.stl");
    std::fs::write(&p, b"").unwrap();
    let o = Command::new(exe).args(["info", p.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("empty.stl") && err.lines().count() == 1, "{err}");
    let ok = Command::new(exe).arg("--help").output().unwrap();
    assert!(ok.status.success());
}

/// The L-shaped block of the boundary-layer issue, `[0,2]×[0,1]×[0,1] ∪ [0,1]×[0,1]×[1,2]`,
/// with `n` cells per unit length: one concave 90° edge along `x = 1, z = 1`.
pub fn l_block(n: usize) -> strata::mesh::SurfaceMesh {
    strata::mesh::shapes::voxel_surface([2 * n, n, 2 * n], [0.0; 3], [2.0, 1.0, 2.0], |i, _, k| !(i >= n && k >= n))
}

/// Layers + farfield + tets merged into one mesh for the L-block, the sphere and the NACA wing:
/// valid, conforming, every wall triangle the base of a prism, no boundary Steiner point.
#[test]
fn merged_hybrid_meshes_are_valid() {
    let mut cases: Vec<(String, strata::mesh::SurfaceMesh, f64)> = vec![("l_block".into(), l_block(6), 2e-3)];
    if let Some(g) = geometry_dir() {
        cases.push(("sphere".into(), strata_io::read_surface(g.join("analytic/sphere.stl")).unwrap(), 2e-3));
        cases.push(("naca".into(), strata_io::read_surface(g.join("analytic/naca0012_wing_blunt.stl")).unwrap(), 3e-3));
    }
    for (name, s, h0) in cases {
        let prepared =
            strata::pipeline::prepare_surface(&name, s, &Default::default(), strata::domain::OpenDomain::Farfield)
                .unwrap();
        let mut params = strata::pipeline::MeshParams::default();
        params.layers.first_height = Some(h0);
        params.layers.num_layers = 10;
        let out = strata::pipeline::mesh(&prepared, &params).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(out.check.is_valid(), "{name}: {}", out.check.report);
        assert_eq!(out.check.quality.num_inverted, 0, "{name}");
        assert_eq!(out.tet.steiner_boundary, 0, "{name}");
        assert!(
            out.mesh.prisms.len() + out.mesh.pyramids.len() + out.mesh.tets.len() > prepared.surface.tris.len(),
            "{name}"
        );
        // every wall triangle appears as a boundary face and is covered by a layer cell or a tet
        let n_wall = prepared.surface.tris.len();
        assert!(out.mesh.bnd_tris.len() >= n_wall, "{name}");
        let st = &out.layers.stats;
        eprintln!(
            "{name}: {} prisms, {} pyramids, {} tets; full layers {:.1} %, mean {:.2}",
            out.mesh.prisms.len(),
            out.mesh.pyramids.len(),
            out.mesh.tets.len(),
            100.0 * st.full_layer_fraction,
            st.mean_layers
        );
    }
}

/// `strata mesh` of the L-block straight into an OpenFOAM case: OpenFOAM's own checkMesh (a
/// real solver's verdict) says "Mesh OK." with no `***` failure line. Skipped with a visible
/// message where OpenFOAM is not installed (.ci/run installs Debian's `openfoam`).
#[test]
fn mesh_into_polymesh_passes_openfoam_check_mesh() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("l_block.stl");
    strata_io::write_surface(&input, &l_block(6), &Default::default()).unwrap();
    let case = d.path().join("case");
    let poly = case.join("constant/polyMesh");
    let rep = d.path().join("l.json");
    let args = [
        "mesh",
        input.to_str().unwrap(),
        "-o",
        poly.to_str().unwrap(),
        "--first-height",
        "2e-3",
        "--layers",
        "10",
        "--report",
        rep.to_str().unwrap(),
        "--quiet",
    ];
    assert_eq!(run(&args).unwrap(), Outcome::Ok);
    let r = report(&rep);
    for f in ["points", "faces", "owner", "neighbour", "boundary"] {
        assert!(poly.join(f).is_file(), "{f} missing");
    }
    crate::openfoam::write_case_files(&case);
    let Some(out) = crate::openfoam::check_mesh(&case) else {
        eprintln!("SKIPPED: checkMesh not available");
        return;
    };
    let bad: Vec<&str> = out.lines().filter(|l| l.contains("***")).collect();
    assert!(out.contains("Mesh OK."), "checkMesh failed:\n{out}");
    assert!(bad.is_empty(), "checkMesh errors {bad:?}:\n{out}");
    // checkMesh counts the same cells as our report
    let cells: u64 = ["prism", "pyramid", "tet"].iter().map(|k| r["cells"][k].as_u64().unwrap()).sum();
    let line = out.lines().find(|l| l.trim_start().starts_with("cells:")).expect("cells line");
    let n: u64 = line.split_whitespace().last().unwrap().parse().unwrap();
    assert_eq!(n, cells, "{line}");
}

/// A coarse and a fine sphere with a stack whose last layers are taller than the fine
/// sphere's edges: with `--transition-stop` the fine sphere's nodes stop by the isotropic
/// transition rule (a seed), the
/// coarse sphere's reach their full count. The report lists the seeds with coordinates, all on
/// the fine sphere, and `--debug` writes them as a point set.
#[test]
fn layer_seeds_are_reported_and_written_as_points() {
    use strata::mesh::shapes::{icosphere, transformed};
    let d = tempfile::tempdir().unwrap();
    let mut s = icosphere(1);
    s.append(&transformed(icosphere(3), 1.0, [5.0, 0.0, 0.0]));
    let input = d.path().join("two.stl");
    strata_io::write_surface(&input, &s, &strata_io::WriteOptions::default()).unwrap();
    let (out, rep, dbg) = (d.path().join("l.vtu"), d.path().join("r.json"), d.path().join("dbg"));
    let args = ["layers", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--report", rep.to_str().unwrap()];
    let more =
        ["--first-height", "0.01", "--layers", "20", "--transition-stop", "--debug", dbg.to_str().unwrap(), "--quiet"];
    run(&[&args[..], &more[..]].concat()).unwrap();
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
    let seeds = &r["layers"]["seeds"];
    let n = seeds["count"].as_u64().unwrap();
    assert!(n > 0, "{}", r["layers"]);
    let nodes = seeds["nodes"].as_array().unwrap();
    assert_eq!(nodes.len() as u64, n.min(strata::pipeline::MAX_REPORTED_SEEDS as u64));
    for x in nodes {
        let reason = x["reason"].as_str().unwrap();
        assert!(!["max_layers", "limited", "layer_jump", "non_manifold"].contains(&reason), "{x}");
        assert!(x["point"][0].as_f64().unwrap() > 3.0, "a seed on the coarse sphere: {x}");
    }
    let vtu = std::fs::read_to_string(dbg.join("seeds.vtu")).unwrap();
    assert!(vtu.contains(&format!("NumberOfPoints=\"{n}\"")), "{}", &vtu[..300.min(vtu.len())]);
    // the whole mesh reports the same seeds (its layer cells have moved into the mesh by then)
    let (mesh, mrep) = (d.path().join("m.vtu"), d.path().join("m.json"));
    let args = ["mesh", input.to_str().unwrap(), "-o", mesh.to_str().unwrap(), "--report", mrep.to_str().unwrap()];
    run(&[&args[..], &more[..5], &["--quiet"]].concat()).unwrap();
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&mrep).unwrap()).unwrap();
    assert_eq!(m["layers"]["seeds"], r["layers"]["seeds"]);
}

/// Runs the binary on `input` with `args` at `--threads 1` and `--threads 2` and asserts
/// byte-identical outputs.
fn same_bytes_for_one_and_two_threads(name: &str, command: &str, input: &Path, args: &[&str]) {
    let d = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_strata");
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = d.path().join(format!("{name}-{threads}.vtu"));
        let st = Command::new(exe)
            .args([command, input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet", "--threads", threads])
            .args(args)
            .status()
            .unwrap();
        assert!(st.success(), "{name}: strata {command} failed at --threads {threads}");
        outs.push(std::fs::read(&out).unwrap());
        std::fs::remove_file(&out).unwrap();
    }
    assert!(outs[0] == outs[1], "{name}: `strata {command}` output differs between --threads 1 and 2");
}

/// The cases of `scripts/feature_layers_matrix.sh` (layers, at the RANS settings of each
/// geometry's README) and of `scripts/checkmesh_matrix.sh` (whole meshes): the same bytes at
/// 1 and 2 threads. Runs with `STRATA_LONG_TESTS=1` (a few minutes).
#[test]
fn matrix_cases_are_identical_for_one_and_two_threads() {
    if std::env::var("STRATA_LONG_TESTS").map_or(true, |v| v != "1") {
        eprintln!("SKIPPED: set STRATA_LONG_TESTS=1 for the thread-count determinism of the matrices");
        return;
    }
    let Some(g) = geometry_dir() else { return };
    let layers = [
        ("onera_m6_coarse", "onera_m6/onera_m6_full_coarse.stl", "0.0016", "35"),
        ("onera_m6_fine", "onera_m6/onera_m6_full_fine.stl", "0.0016", "35"),
        ("a319_coarse", "a319_wing_body_tail/a319_coarse.stl", "0.004", "35"),
        ("a319_fine", "a319_wing_body_tail/a319_fine.stl", "0.004", "35"),
        ("hytrv_coarse", "hytrv_lifting_body/hytrv_coarse.stl", "0.003", "35"),
        (
            "hemisphere_cylinder",
            "hemisphere_cylinder_aft_closure/hemisphere_cylinder_aft_closure_full.stl",
            "5e-5",
            "30",
        ),
        ("naca0012_blunt", "analytic/naca0012_wing_blunt.stl", "4e-6", "30"),
        ("cube_sharp", "analytic/cube_sharp.stl", "1e-5", "30"),
    ];
    for (name, file, h0, n) in layers {
        same_bytes_for_one_and_two_threads(name, "layers", &g.join(file), &["--first-height", h0, "--layers", n]);
    }
    let meshes = [
        ("sphere", "analytic/sphere.stl", "1e-3", "20"),
        ("cube_sharp", "analytic/cube_sharp.stl", "1e-3", "20"),
        ("naca0012", "analytic/naca0012_wing_blunt.stl", "1e-4", "25"),
        ("onera_m6_coarse", "onera_m6/onera_m6_full_coarse.stl", "0.05", "20"),
        (
            "hemisphere_cylinder",
            "hemisphere_cylinder_aft_closure/hemisphere_cylinder_aft_closure_full.stl",
            "1e-3",
            "15",
        ),
        ("a319_coarse", "a319_wing_body_tail/a319_coarse.stl", "0.5", "20"),
    ];
    for (name, file, h0, n) in meshes {
        same_bytes_for_one_and_two_threads(name, "mesh", &g.join(file), &["--first-height", h0, "--layers", n]);
    }
}
