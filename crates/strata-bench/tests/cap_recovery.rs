//! First caps of the corpus whose missing disks bend around an edge or span a long needle
//! strip, regenerated from [`strata_bench::corpus`]: no pair of apexes at heights of the order
//! of the disk's radius cones their cavities. The apexes at heights of the order of a needle
//! strip's width (down to 1e-4 of its length) and the advancing-front fill of `strata_tet`'s
//! recovery take them: the strips of the long fan-tessellated cylinder and cone and of the
//! decimated wings, and the disks bent around the sharp wing's trailing edge. The needle strips
//! folded back and forth between other parts of the cap a first-layer height away, whose
//! cavities may have faces no vertex makes a free tet on; the recovery made again with flip
//! sequences (`strata_tet::TetOutput::recovery_restarted`) takes those. Each fill (boundary
//! recovery only, as the corpus runs it) must succeed with no boundary Steiner point, keep the
//! surface points, make every tet positive by exact `orient3d`, and have every domain triangle
//! as a face of exactly one tet, on the side its normal points to.
use std::collections::HashMap;
use strata_bench::corpus::{bodies, body_size, domain};
use strata_bench::corpus_run::{cap_domain, cap_fill_params, layer_params, prepare};
use strata_predicates::{orient3d, Sign};

/// (body, first height / body size, layers) of caps the apex cavities at radius heights do not
/// recover. Not recovered yet, and so not listed: `fan_cylinder_n256_r0.1_l12` at 1e-3 and
/// 1e-2 × size with 35 layers (a boundary triangle cannot be recovered, about 60 s with both
/// recoveries).
const CASES: [(&str, f64, u32); 7] = [
    ("fan_cylinder_n256_r0.1_l12", 1e-5, 20),
    ("decimated_wing_sharp_n28_m5_g8e-6_k4", 1e-3, 5),
    // needle strips, by the apexes at strip-width heights
    ("fan_cone_um", 1e-5, 20),
    ("decimated_wing_sharp_n28_m5_g8e-6_k4", 1e-2, 35),
    ("decimated_wing_blunt_n32_m7_g1e-5_k3", 1e-2, 35),
    // needle strips folded back and forth
    ("fan_cylinder_n256_r0.1_l12", 1e-3, 20),
    ("decimated_wing_blunt_n32_m7_g1e-5_k3", 1e-3, 20),
];

#[test]
fn bent_and_needle_disks_of_first_caps_are_recovered() {
    let all = bodies();
    let mut failed = Vec::new();
    for (name, factor, layers) in CASES {
        let body = all.iter().find(|b| b.name == name).unwrap_or_else(|| panic!("no body {name}"));
        let prepared = prepare(name, domain(&body.surface)).expect("prepared");
        let s = &prepared.surface;
        let h0 = factor * body_size(&body.surface);
        let lay = strata_layers::generate_layers(s, &strata::pipeline::wall_mask(s), &layer_params(h0, layers))
            .expect("layers");
        let dom = cap_domain(&lay.cap).surface;
        let out = match strata_tet::tetrahedralize_surface(&dom, &cap_fill_params()) {
            Ok(out) => out,
            Err(e) => {
                failed.push(format!("{name} h0={factor:e}·size n={layers}: {e}"));
                continue;
            }
        };
        assert_eq!(out.steiner_boundary, 0, "{name}");
        let m = &out.mesh;
        assert_eq!(m.points[..dom.points.len()], dom.points[..], "{name}: surface points moved");
        // every tet positive; each face's tets by the side its vertex order sees them on
        let mut sides: HashMap<[u32; 3], [u32; 2]> = HashMap::new();
        for t in &m.tets {
            let p = t.map(|v| m.points[v.idx()]);
            assert_eq!(orient3d(&p[0], &p[1], &p[2], &p[3]), Sign::Positive, "{name}: tet {t:?}");
            let v = t.map(|x| x.0);
            for f in [[v[1], v[3], v[2]], [v[0], v[2], v[3]], [v[0], v[3], v[1]], [v[0], v[1], v[2]]] {
                // the tet is on the positive side of f as written
                let mut key = f;
                key.sort_unstable();
                let even = is_even(f, key);
                sides.entry(key).or_default()[even as usize] += 1;
            }
        }
        for (i, t) in dom.tris.iter().enumerate() {
            let f = t.map(|v| v.0);
            let mut key = f;
            key.sort_unstable();
            let n = sides.get(&key).copied().unwrap_or_default();
            // the domain lies on the triangle's normal side: exactly one tet there, none behind
            let front = n[is_even(f, key) as usize];
            let back = n[!is_even(f, key) as usize];
            assert!(front == 1 && back == 0, "{name}: triangle {i} {f:?} is not a face of one tet ({n:?})");
        }
        println!(
            "{name} h0={factor:e}·size n={layers}: {} tets, {} interior Steiner, {} faces by front, \
             restarted {}, {} flip sequences",
            m.tets.len(),
            out.steiner_interior,
            out.faces_by_front,
            out.recovery_restarted,
            out.flip_sequences
        );
    }
    assert!(failed.is_empty(), "not recovered:\n{}", failed.join("\n"));
}

/// True when `f` is an even permutation of the sorted triple `key`.
fn is_even(f: [u32; 3], key: [u32; 3]) -> bool {
    let k = (0..3).find(|&i| f[i] == key[0]).unwrap_or(0);
    f[(k + 1) % 3] == key[1]
}
