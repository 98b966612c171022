//! Runs [`tetrahedralize_surface`] (default parameters) on the facets of a TetGen `.smesh`
//! file (as `tet_vs_tetgen fill` writes them: triangle facets in the surface's orientation)
//! and prints the stage times, the quality figures and an FNV-1a hash of the output points
//! and tets (equal hashes: the same output, byte for byte). For profiling one stage under
//! callgrind without the benchmark harness:
//!
//! `cargo run --release -p strata-tet --example fill_smesh -- /tmp/stages-w/fill_sphere/sphere.smesh [REPEAT]`
use std::time::Instant;
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VertexId};
use strata_tet::{tetrahedralize_surface, TetParams};

fn read_smesh(path: &str) -> Result<SurfaceMesh, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#'));
    let mut next = || lines.next().ok_or_else(|| "truncated file".to_string());
    let num = |s: &str| s.parse::<f64>().map_err(|e| format!("{s}: {e}"));
    let head: Vec<&str> = next()?.split_whitespace().collect();
    let np: usize = head[0].parse().map_err(|_| "bad node count")?;
    let mut points = Vec::with_capacity(np);
    for _ in 0..np {
        let w: Vec<&str> = next()?.split_whitespace().collect();
        points.push([num(w[1])?, num(w[2])?, num(w[3])?]);
    }
    let head: Vec<&str> = next()?.split_whitespace().collect();
    let nt: usize = head[0].parse().map_err(|_| "bad facet count")?;
    let mut tris = Vec::with_capacity(nt);
    for _ in 0..nt {
        let w: Vec<u32> = next()?.split_whitespace().map(|x| x.parse().unwrap_or(u32::MAX)).collect();
        if w.len() < 4 || w[0] != 3 {
            return Err("only triangle facets are supported".into());
        }
        tris.push([VertexId(w[1]), VertexId(w[2]), VertexId(w[3])]);
    }
    Ok(SurfaceMesh {
        points,
        tri_patch: vec![PatchId(0); tris.len()],
        tris,
        patches: vec![Patch::new("wall", BoundaryKind::Wall)],
    })
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: fill_smesh FILE.smesh [REPEAT]");
        std::process::exit(2);
    };
    let repeat: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let s = match read_smesh(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    for _ in 0..repeat {
        let t = Instant::now();
        let out = match tetrahedralize_surface(&s, &TetParams::default()) {
            Ok(o) => o,
            Err(e) => {
                eprintln!("fill failed: {e}");
                std::process::exit(3);
            }
        };
        let dt = t.elapsed().as_secs_f64();
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |x: u64| h = (h ^ x).wrapping_mul(0x0100_0000_01b3);
        out.mesh.points.iter().flatten().for_each(|c| eat(c.to_bits()));
        out.mesh.tets.iter().flatten().for_each(|v| eat(v.0 as u64));
        let tm = &out.timings;
        println!(
            "{} points {} tets; validate {:.3} delaunay {:.3} recover {:.3} regions {:.3} refine {:.3} improve {:.3} total {:.3} (call {dt:.3}); min {:.4} max {:.4} below5 {}; hash {h:016x}",
            out.mesh.points.len(),
            out.mesh.tets.len(),
            tm.validate,
            tm.delaunay,
            tm.recover,
            tm.regions,
            tm.refine,
            tm.improve,
            tm.total,
            out.min_dihedral_deg,
            out.max_dihedral_deg,
            out.num_below_5deg
        );
    }
}
