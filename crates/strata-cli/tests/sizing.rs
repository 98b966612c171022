//! Refinement regions and the wake through `strata mesh` and `strata tet`: the report names
//! them, the tets behind the body get the wake's size, bad specs are refused with no output.

use crate::support::run;
use strata::mesh::VolumeMesh;

fn sphere_file(dir: &std::path::Path) -> std::path::PathBuf {
    let input = dir.join("sphere.stl");
    let s = strata::mesh::shapes::icosphere(3);
    strata_io::write_surface(&input, &s, &strata_io::WriteOptions::default()).unwrap();
    input
}

fn mesh_with(dir: &std::path::Path, more: &[&str]) -> anyhow::Result<(VolumeMesh, serde_json::Value)> {
    let input = sphere_file(dir);
    let (out, rep) = (dir.join("m.vtu"), dir.join("m.json"));
    let _ = std::fs::remove_file(&out);
    let args = ["mesh", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--report", rep.to_str().unwrap()];
    let layers = ["--first-height", "0.01", "--layers", "3", "--farfield", "box:6", "--quiet"];
    run(&[&args[..], &layers[..], more].concat())?;
    let m = strata_io::read_volume(&out).unwrap();
    Ok((m, serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap()))
}

/// Mean edge length of the tets whose corners all lie in the axis-aligned box `[lo, hi]`.
fn mean_tet_edge_in(m: &VolumeMesh, lo: [f64; 3], hi: [f64; 3]) -> (f64, usize) {
    let inside = |p: &[f64; 3]| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
    let (mut sum, mut n) = (0.0, 0usize);
    for t in &m.tets {
        let p: Vec<[f64; 3]> = t.iter().map(|v| m.points[v.idx()]).collect();
        if p.iter().all(inside) {
            for i in 0..4 {
                for j in i + 1..4 {
                    sum += (0..3).map(|k| (p[i][k] - p[j][k]).powi(2)).sum::<f64>().sqrt();
                    n += 1;
                }
            }
        }
    }
    (sum / n.max(1) as f64, n / 6)
}

#[test]
fn wake_refines_behind_the_body_to_its_size() {
    let d = tempfile::tempdir().unwrap();
    let (plain, _) = mesh_with(d.path(), &[]).unwrap();
    let (m, r) = mesh_with(d.path(), &["--wake", "+x,3,5", "--wake-size", "0.2"]).unwrap();
    assert_eq!(r["params"]["wake"]["axis"], 0);
    assert_eq!(r["params"]["wake"]["size"], 0.2);
    // a box well inside the wake cone, behind the unit sphere
    let (lo, hi) = ([2.0, -0.5, -0.5], [3.5, 0.5, 0.5]);
    let (h, n) = mean_tet_edge_in(&m, lo, hi);
    let (h0, _) = mean_tet_edge_in(&plain, lo, hi);
    assert!(n > 100, "{n} tets in the wake box");
    assert!((h - 0.2).abs() < 0.3 * 0.2, "mean edge {h} in the wake (without: {h0})");
    assert!(h0 > 1.5 * 0.2, "{h0}");
    // ahead of the body nothing changes much
    let (ahead, ahead0) = (
        mean_tet_edge_in(&m, [-3.5, -0.5, -0.5], [-2.0, 0.5, 0.5]).0,
        mean_tet_edge_in(&plain, [-3.5, -0.5, -0.5], [-2.0, 0.5, 0.5]).0,
    );
    assert!(ahead > 0.8 * ahead0, "{ahead} vs {ahead0}");
}

#[test]
fn refine_regions_from_flags_and_case_file() {
    let d = tempfile::tempdir().unwrap();
    let (m, r) = mesh_with(d.path(), &["--refine", "box,-3.5,-0.5,-0.5,-2,0.5,0.5,0.15"]).unwrap();
    assert_eq!(r["params"]["refinement_regions"], 1);
    let (h, _) = mean_tet_edge_in(&m, [-3.5, -0.5, -0.5], [-2.0, 0.5, 0.5]);
    assert!((h - 0.15).abs() < 0.3 * 0.15, "{h}");
    let case = d.path().join("case.toml");
    std::fs::write(
        &case,
        "refine = [\"sphere,-2.5,0,0,0.8,0.15\"]\n[wake]\naxis = \"+x\"\nlength = 3\nhalf_angle = 5\nsize = 0.2\n",
    )
    .unwrap();
    let (_, r) = mesh_with(d.path(), &["--config", case.to_str().unwrap()]).unwrap();
    assert_eq!(r["params"]["refinement_regions"], 1);
    assert_eq!(r["params"]["wake"]["length"], 3.0);
}

#[test]
fn bad_regions_are_refused_before_reading() {
    let d = tempfile::tempdir().unwrap();
    for more in [
        &["--refine", "ball,0,0,0,1,0.1"][..],
        &["--refine", "sphere,0,0,0,-1,0.1"][..],
        &["--wake", "+q,1,1"][..],
        &["--wake", "+x,1,95"][..],
        &["--wake", "+x,1,5", "--wake-size", "-1"][..],
    ] {
        let e = mesh_with(d.path(), more).map(|_| ()).unwrap_err();
        let msg = format!("{e:#}");
        assert!(
            (msg.contains("--refine") || msg.contains("--wake")) && !msg.contains("invalid parameter: invalid"),
            "{more:?}: {msg}"
        );
        assert!(!d.path().join("m.vtu").exists(), "{more:?}: output written");
    }
}

#[test]
fn tet_takes_refine_regions() {
    let d = tempfile::tempdir().unwrap();
    let input = sphere_file(d.path());
    let (out, rep) = (d.path().join("t.vtu"), d.path().join("t.json"));
    let args = ["tet", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--report", rep.to_str().unwrap()];
    run(&[&args[..], &["--farfield", "box:6", "--refine", "sphere,2.5,0,0,0.8,0.15", "--quiet"]].concat()).unwrap();
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
    assert_eq!(r["params"]["refinement_regions"], 1);
    let m = strata_io::read_volume(&out).unwrap();
    let (h, n) = mean_tet_edge_in(&m, [2.0, -0.4, -0.4], [3.0, 0.4, 0.4]);
    assert!(n > 20 && (h - 0.15).abs() < 0.3 * 0.15, "{h} over {n}");
}

/// `[patch."NAME"]` sections: a glob picks the patch, `layers = 0` leaves it without layers
/// (the report lists the settings); a pattern matching no patch is refused, naming the patches.
#[test]
fn case_file_patch_sections() {
    use strata::mesh::{BoundaryKind, FaceId, Patch, PatchId};
    let d = tempfile::tempdir().unwrap();
    let mut s = strata::mesh::shapes::box_surface([0.0; 3], [1.0; 3], 4);
    s.patches = vec![Patch::new("body", BoundaryKind::Wall), Patch::new("wing_tip", BoundaryKind::Wall)];
    for f in 0..s.tris.len() {
        if s.tri_points(FaceId::from_idx(f)).iter().all(|p| p[2] == 1.0) {
            s.tri_patch[f] = PatchId::from_idx(1);
        }
    }
    let input = d.path().join("two.stl");
    strata_io::write_surface(&input, &s, &Default::default()).unwrap();
    let (out, rep, case) = (d.path().join("m.vtu"), d.path().join("r.json"), d.path().join("case.toml"));
    std::fs::write(&case, "first_height = 2e-3\nlayers = 6\n[patch.\"wing_*\"]\nlayers = 0\n").unwrap();
    let args = |c: &std::path::Path| {
        vec![
            "mesh".to_string(),
            input.display().to_string(),
            "-o".into(),
            out.display().to_string(),
            "--config".into(),
            c.display().to_string(),
            "--report".into(),
            rep.display().to_string(),
            "--quiet".into(),
        ]
    };
    let a = args(&case);
    run(&a.iter().map(String::as_str).collect::<Vec<_>>()).unwrap();
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
    assert_eq!(r["params"]["patch_settings"][0]["pattern"], "wing_*", "{}", r["params"]);
    assert_eq!(r["params"]["patch_settings"][0]["stack"]["layers"], 0);
    assert_eq!(r["layers"]["min_layers"], 0);
    std::fs::write(&case, "[patch.\"nacelle\"]\nlayers = 3\n").unwrap();
    let a = args(&case);
    let e = run(&a.iter().map(String::as_str).collect::<Vec<_>>()).unwrap_err();
    let msg = format!("{e:#}");
    assert!(msg.contains("nacelle") && msg.contains("body, wing_tip"), "{msg}");
}
