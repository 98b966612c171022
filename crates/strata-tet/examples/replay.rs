//! Replays fill domains written by strata-bench's `cap_fills --dump` (recovery only, verify on).
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VertexId};
use strata_tet::{tetrahedralize_surface, TetParams};

fn read(path: &str) -> SurfaceMesh {
    let text = std::fs::read_to_string(path).unwrap();
    let mut it = text.lines();
    let h: Vec<usize> = it.next().unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect();
    let points = (0..h[0])
        .map(|_| {
            let v: Vec<f64> = it.next().unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let mut tris = Vec::new();
    let mut tri_patch = Vec::new();
    for _ in 0..h[1] {
        let v: Vec<u32> = it.next().unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect();
        tris.push([VertexId(v[0]), VertexId(v[1]), VertexId(v[2])]);
        tri_patch.push(PatchId(v[3]));
    }
    let np = tri_patch.iter().map(|p| p.0 + 1).max().unwrap_or(1);
    let patches = (0..np).map(|i| Patch::new(format!("p{i}"), BoundaryKind::Wall)).collect();
    SurfaceMesh { points, tris, tri_patch, patches }
}

fn main() {
    for path in std::env::args().skip(1) {
        let s = read(&path);
        let t = std::time::Instant::now();
        let r = tetrahedralize_surface(&s, &TetParams::default().with_refine(false).with_quality(false));
        let dt = t.elapsed().as_secs_f64();
        match r {
            Ok(o) => println!(
                "ok   {path}: {dt:.2} s, steiner added {} kept {}, boundary {}, apex {}, front {}, flips {}",
                o.steiner_recovery_added,
                o.steiner_interior,
                o.steiner_boundary,
                o.faces_by_apex_cavity,
                o.faces_by_front,
                o.edges_by_flips
            ),
            Err(e) => println!("FAIL {path}: {dt:.2} s: {e}"),
        }
    }
}
