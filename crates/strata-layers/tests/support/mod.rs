//! Test support: a small binary-STL reader (strata-io is not a dependency of this crate) and
//! invariant checkers for the layer output.
#![allow(dead_code, clippy::needless_range_loop)]

use std::collections::HashMap;

use strata_layers::quality::{prism_valid, pyramid_valid, tet_valid};
use strata_layers::{LayerOutput, StopReason};
use strata_mesh::cell::{PRISM, PYRAMID, TET};
use strata_mesh::{BoundaryKind, Patch, PatchId, SurfaceMesh, VertexId};

/// Reads a binary STL, welding vertices with identical float32 coordinates; one wall patch.
pub fn read_stl(path: &str) -> SurfaceMesh {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert!(bytes.len() >= 84, "{path}: too short");
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 84 + 50 * n, "{path}: not a binary STL");
    let mut map: HashMap<[u32; 3], u32> = HashMap::new();
    let mut points = Vec::new();
    let mut tris = Vec::with_capacity(n);
    for t in 0..n {
        let rec = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        let mut tri = [VertexId(0); 3];
        for k in 0..3 {
            let off = 12 + 12 * k;
            let bits: [u32; 3] =
                std::array::from_fn(|c| u32::from_le_bytes(rec[off + 4 * c..off + 4 * c + 4].try_into().unwrap()));
            let id = *map.entry(bits).or_insert_with(|| {
                points.push(bits.map(|b| f32::from_bits(b) as f64));
                (points.len() - 1) as u32
            });
            tri[k] = VertexId(id);
        }
        tris.push(tri);
    }
    SurfaceMesh { points, tri_patch: vec![PatchId(0); n], tris, patches: vec![Patch::new("wall", BoundaryKind::Wall)] }
}

/// The shared geometry folder: `shared/geometry` beside the repository root.
pub const GEOMETRY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/geometry");

/// Path of a shared geometry file, or `None` (with a visible `SKIPPED:` line) when absent.
pub fn shared(rel: &str) -> Option<String> {
    let p = format!("{GEOMETRY}/{rel}");
    if std::path::Path::new(&p).exists() {
        Some(p)
    } else {
        eprintln!("SKIPPED: {p} not found");
        None
    }
}

/// Counts invalid cells with the crate's exact checks (12 sub-tets per prism, 4 per pyramid).
pub fn count_invalid(out: &LayerOutput) -> usize {
    let m = &out.mesh;
    let p = |v: VertexId| m.points[v.idx()];
    let mut bad = 0;
    for c in &m.prisms {
        bad += !prism_valid(&c.map(p)) as usize;
    }
    for c in &m.pyramids {
        bad += !pyramid_valid(&c.map(p)) as usize;
    }
    for c in &m.tets {
        bad += !tet_valid(&c.map(p)) as usize;
    }
    bad
}

fn canon(f: &[u32]) -> Vec<u32> {
    // rotate so the smallest id is first (keeps orientation)
    let k = f.iter().enumerate().min_by_key(|(_, v)| **v).map(|(i, _)| i).unwrap();
    (0..f.len()).map(|i| f[(k + i) % f.len()]).collect()
}
fn reversed(f: &[u32]) -> Vec<u32> {
    let mut r: Vec<u32> = f.to_vec();
    r.reverse();
    canon(&r)
}

/// Conformity and closure of the layer region: the outward faces of all cells cancel in
/// opposite pairs, except exactly the reversed wall triangles (under moved columns) and the
/// cap's front triangles; no quad is left exposed. Returns a description of the first problem.
pub fn check_conformity(out: &LayerOutput, surface: &SurfaceMesh) -> Result<(), String> {
    let m = &out.mesh;
    let mut faces: HashMap<Vec<u32>, i32> = HashMap::new();
    let mut add = |f: Vec<u32>| {
        let c = canon(&f);
        let r = reversed(&f);
        if let Some(x) = faces.get_mut(&r) {
            *x -= 1;
            if *x == 0 {
                faces.remove(&r);
            }
        } else {
            *faces.entry(c).or_insert(0) += 1;
        }
    };
    for c in &m.prisms {
        for f in PRISM.faces {
            add(f.iter().map(|&i| c[i].0).collect());
        }
    }
    for c in &m.pyramids {
        for f in PYRAMID.faces {
            add(f.iter().map(|&i| c[i].0).collect());
        }
    }
    for c in &m.tets {
        for f in TET.faces {
            add(f.iter().map(|&i| c[i].0).collect());
        }
    }
    if let Some((f, n)) = faces.iter().find(|(_, n)| **n != 1) {
        return Err(format!("face {f:?} used {n} times with one orientation"));
    }
    if let Some(f) = faces.keys().find(|f| f.len() == 4) {
        return Err(format!("exposed quad {f:?}"));
    }
    // expected exposed faces: reversed wall tris and cap front faces, minus the unmoved ones
    // front faces come first in the cap, in the order of the wall triangles
    let walls: Vec<[VertexId; 3]> = surface
        .tris
        .iter()
        .zip(&surface.tri_patch)
        .filter(|(_, p)| out.cap.patches[p.idx()].kind == BoundaryKind::Wall)
        .map(|(t, _)| *t)
        .collect();
    let mut expected: HashMap<Vec<u32>, i32> = HashMap::new();
    for (i, t) in out.cap.tris.iter().enumerate().take(walls.len()) {
        let w = walls[i];
        if *t == w {
            continue; // column faces that never moved: no cell
        }
        *expected.entry(canon(&t.map(|v| v.0))).or_insert(0) += 1;
        *expected.entry(reversed(&w.map(|v| v.0))).or_insert(0) += 1;
    }
    // then the fan faces
    for t in &out.cap.tris[walls.len()..walls.len() + out.num_fan_faces] {
        *expected.entry(canon(&t.map(|v| v.0))).or_insert(0) += 1;
    }
    if expected.len() != faces.len() {
        return Err(format!("{} exposed faces, expected {}", faces.len(), expected.len()));
    }
    for f in faces.keys() {
        if !expected.contains_key(f) {
            return Err(format!("unexpected exposed face {f:?}"));
        }
    }
    Ok(())
}

/// Cap closed and manifold: every edge used exactly twice, in opposite directions.
pub fn check_cap_closed(cap: &SurfaceMesh) -> Result<(), String> {
    let mut e: HashMap<(u32, u32), i32> = HashMap::new();
    for t in &cap.tris {
        for k in 0..3 {
            *e.entry((t[k].0, t[(k + 1) % 3].0)).or_insert(0) += 1;
        }
    }
    for (&(a, b), &n) in &e {
        if n != 1 || e.get(&(b, a)) != Some(&1) {
            return Err(format!("cap edge ({a},{b}) used {n} times / twin {:?}", e.get(&(b, a))));
        }
    }
    Ok(())
}

/// Neighbouring columns differ by at most one layer.
pub fn check_layer_jumps(out: &LayerOutput, surface: &SurfaceMesh) -> Result<(), String> {
    let mut node_of = vec![u32::MAX; surface.points.len()];
    for (n, v) in out.node_vertex.iter().enumerate() {
        node_of[v.idx()] = n as u32;
    }
    for t in &surface.tris {
        for k in 0..3 {
            let (a, b) = (node_of[t[k].idx()], node_of[t[(k + 1) % 3].idx()]);
            if a == u32::MAX || b == u32::MAX {
                continue;
            }
            let (la, lb) = (out.node_layers[a as usize], out.node_layers[b as usize]);
            if la.abs_diff(lb) > 1 {
                return Err(format!("nodes {a} and {b}: {la} vs {lb} layers"));
            }
        }
    }
    Ok(())
}

/// Criterion 4 is not over-eager: every node stopped by it ([`StopReason::LayerJump`]) with
/// `L` layers has a neighbour with `L − 1` layers (the one that forced the stop).
pub fn check_cascade_minimal(out: &LayerOutput, surface: &SurfaceMesh) -> Result<(), String> {
    let mut node_of = vec![u32::MAX; surface.points.len()];
    for (n, v) in out.node_vertex.iter().enumerate() {
        node_of[v.idx()] = n as u32;
    }
    let nn = out.node_layers.len();
    let mut behind = vec![false; nn];
    for t in &surface.tris {
        for k in 0..3 {
            let (a, b) = (node_of[t[k].idx()], node_of[t[(k + 1) % 3].idx()]);
            if a == u32::MAX || b == u32::MAX {
                continue;
            }
            let (a, b) = (a as usize, b as usize);
            let (la, lb) = (out.node_layers[a], out.node_layers[b]);
            if lb + 1 == la {
                behind[a] = true;
            }
            if la + 1 == lb {
                behind[b] = true;
            }
        }
    }
    for n in 0..nn {
        if out.node_stop[n] == StopReason::LayerJump && !behind[n] {
            return Err(format!(
                "node {n} stopped by criterion 4 after {} layers without a neighbour one layer behind",
                out.node_layers[n]
            ));
        }
    }
    Ok(())
}

/// A one-line summary of a run for the report.
pub fn summary(name: &str, out: &LayerOutput) -> String {
    let q = strata_mesh::quality::summarize(&out.mesh);
    let s = &out.stats;
    let reasons: Vec<String> =
        s.stop_reason_counts.iter().filter(|(_, n)| *n > 0).map(|(r, n)| format!("{}={n}", r.as_str())).collect();
    format!(
        "{name}: nodes {} full {:.4} mean {:.2} min {} | prisms {} pyr {} tets {} | inverted {} (mesh crate {}) | rho<0.2 {:.5} skew>0.9 {:.5} | h0 {:.3e} | {:.2}s | {}",
        s.wall_nodes,
        s.full_layer_fraction,
        s.mean_layers,
        s.min_layers,
        s.num_prisms,
        s.num_pyramids,
        s.num_tets,
        count_invalid(out),
        q.num_inverted,
        q.prism_rho_low_fraction,
        q.prism_skew_poor_fraction,
        out.params_used.first_height,
        s.timings.total,
        reasons.join(" ")
    )
}
