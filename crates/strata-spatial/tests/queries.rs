//! BVH, refit, pair enumeration, ray casts and nearest points against brute force.

use crate::support::{random_soup, Rng};
use strata_spatial::{closest_point_on_triangle, segment_triangle, Aabb, BuildMethod, Bvh, SpatialError, TriBvh};

fn boxes_of(pts: &[[f64; 3]], tris: &[[u32; 3]]) -> Vec<Aabb> {
    tris.iter().map(|t| Aabb::from_points(&[pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]])).collect()
}

fn brute_pairs(boxes: &[Aabb]) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..boxes.len() {
        for j in i + 1..boxes.len() {
            if boxes[i].overlaps(&boxes[j]) {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

#[test]
fn box_pairs_match_brute_force_and_refit() {
    let mut rng = Rng(11);
    for &n in &[0usize, 1, 2, 3, 7, 64, 1500] {
        let (mut pts, tris) = random_soup(&mut rng, n, 0.04);
        let tb = TriBvh::new(&pts, &tris).unwrap();
        tb.bvh().check().unwrap();
        assert_eq!(tb.overlapping_pairs(), brute_pairs(&boxes_of(&pts, &tris)), "n = {n}");
        for m in [BuildMethod::Morton, BuildMethod::Hlbvh] {
            let tm = TriBvh::with_method(&pts, &tris, m).unwrap();
            tm.bvh().check().unwrap();
            assert_eq!(tm.len(), n);
            assert_eq!(tm.overlapping_pairs(), tb.overlapping_pairs(), "{m:?}, n = {n}");
        }
        // many identical boxes (equal Morton codes, equal centroids)
        let same = vec![Aabb { min: [0.0; 3], max: [1.0; 3] }; n];
        for m in [BuildMethod::Sah, BuildMethod::Morton, BuildMethod::Hlbvh] {
            let b = Bvh::build_with(&same, m).unwrap();
            b.check().unwrap();
            assert_eq!(b.overlapping_pairs().len(), n * n.saturating_sub(1) / 2);
        }
        // move the points, refit, compare again and with a fresh build
        let mut tb = tb;
        for p in &mut pts {
            for x in p.iter_mut() {
                *x += rng.range(-0.05, 0.05);
            }
        }
        tb.refit(&pts).unwrap();
        tb.bvh().check().unwrap();
        let fresh = TriBvh::new(&pts, &tris).unwrap();
        let want = brute_pairs(&boxes_of(&pts, &tris));
        assert_eq!(tb.overlapping_pairs(), want);
        assert_eq!(fresh.overlapping_pairs(), want);
        assert_eq!(tb.intersecting_pairs(), fresh.intersecting_pairs());
    }
}

#[test]
fn aabb_query_and_cross_tree_pairs() {
    let mut rng = Rng(5);
    let (pa, ta) = random_soup(&mut rng, 400, 0.05);
    let (pb, tb_) = random_soup(&mut rng, 300, 0.05);
    let ba = boxes_of(&pa, &ta);
    let bb = boxes_of(&pb, &tb_);
    let (ta_, tb2) = (Bvh::build(&ba).unwrap(), Bvh::build(&bb).unwrap());
    let mut want = Vec::new();
    for (i, x) in ba.iter().enumerate() {
        for (j, y) in bb.iter().enumerate() {
            if x.overlaps(y) {
                want.push((i as u32, j as u32));
            }
        }
    }
    assert_eq!(ta_.overlapping_pairs_with(&tb2), want);
    let q = Aabb { min: [0.2, 0.3, 0.1], max: [0.6, 0.5, 0.9] };
    let mut got = Vec::new();
    ta_.query_aabb(&q, |i| got.push(i));
    got.sort_unstable();
    let want: Vec<u32> = (0..ba.len() as u32).filter(|&i| ba[i as usize].overlaps(&q)).collect();
    assert_eq!(got, want);
}

#[test]
fn bad_input_is_an_error() {
    let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]];
    assert_eq!(TriBvh::new(&pts, &[[0, 1, 2]]).unwrap_err(), SpatialError::NonFinitePoint { index: 2 });
    assert!(matches!(TriBvh::new(&pts, &[[0, 1, 5]]), Err(SpatialError::VertexOutOfRange { tri: 0, vertex: 5, .. })));
    let big = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1e200, 0.0]];
    assert_eq!(TriBvh::new(&big, &[[0, 1, 2]]).unwrap_err(), SpatialError::PointOutOfRange { index: 2 });
    // unused NaN point is fine
    let tb = TriBvh::new(&pts, &[[0, 1, 0]]).unwrap();
    assert_eq!(tb.len(), 1);
    let mut tb = tb;
    assert!(tb.refit(&pts[..1]).is_err());
    assert_eq!(tb.points().len(), 3, "failed refit leaves the tree unchanged");
    let bad = Aabb { min: [1.0, 0.0, 0.0], max: [0.0, 1.0, 1.0] };
    assert_eq!(Bvh::build(&[bad]).unwrap_err(), SpatialError::InvalidBox { index: 0 });
    // queries with NaN return nothing
    assert!(tb.ray_first_hit(&[f64::NAN, 0.0, 0.0], &[1.0, 0.0, 0.0], 1.0, |_| false).is_none());
    assert!(tb.closest_point(&[f64::NAN, 0.0, 0.0], 1.0, |_| false).is_none());
}

/// Brute force first hit: smallest fraction, then smallest id, over exact hits.
fn brute_first(
    pts: &[[f64; 3]],
    tris: &[[u32; 3]],
    a: &[f64; 3],
    b: &[f64; 3],
    ignore: impl Fn(u32) -> bool,
) -> Option<(u32, f64)> {
    let mut best: Option<(u32, f64)> = None;
    for (i, t) in tris.iter().enumerate() {
        if ignore(i as u32) {
            continue;
        }
        let (p, q, r) = (&pts[t[0] as usize], &pts[t[1] as usize], &pts[t[2] as usize]);
        if segment_triangle(a, b, p, q, r).intersects() {
            // the fraction is recomputed through the tree API on a one-triangle soup
            let one = TriBvh::new(&[*p, *q, *r], &[[0, 1, 2]]).unwrap();
            let s = one.segment_first_hit(a, b, |_| false).unwrap().t;
            if best.map_or(true, |(bi, bs)| s < bs || (s == bs && (i as u32) < bi)) {
                best = Some((i as u32, s));
            }
        }
    }
    best
}

#[test]
fn ray_casts_match_brute_force() {
    let mut rng = Rng(3);
    let (pts, tris) = random_soup(&mut rng, 2000, 0.03);
    let sah = TriBvh::new(&pts, &tris).unwrap();
    let morton = TriBvh::with_method(&pts, &tris, BuildMethod::Morton).unwrap();
    let hl = TriBvh::with_method(&pts, &tris, BuildMethod::Hlbvh).unwrap();
    let mut n_hits = 0;
    for k in 0..400 {
        let tb = [&sah, &morton, &hl][k % 3];
        let a = [rng.f64(), rng.f64(), rng.f64()];
        let b = [rng.range(-0.2, 1.2), rng.range(-0.2, 1.2), rng.range(-0.2, 1.2)];
        let ignore = |i: u32| i % 7 == (k % 7) as u32;
        let got = tb.segment_first_hit(&a, &b, ignore).map(|h| (h.tri, h.t));
        let want = brute_first(&pts, &tris, &a, &b, ignore);
        assert_eq!(got, want, "segment {k}");
        n_hits += usize::from(got.is_some());
        // all hits
        let all: Vec<u32> = tb.segment_hits(&a, &b, ignore).iter().map(|h| h.tri).collect();
        let want_all: Vec<u32> = (0..tris.len() as u32)
            .filter(|&i| !ignore(i))
            .filter(|&i| {
                let t = tris[i as usize];
                segment_triangle(&a, &b, &pts[t[0] as usize], &pts[t[1] as usize], &pts[t[2] as usize]).intersects()
            })
            .collect();
        assert_eq!(all, want_all);
        assert_eq!(tb.segment_hits_any(&a, &b, ignore), !want_all.is_empty());
        // ray form: same triangle, t scaled by max_t
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        if let Some(h) = tb.ray_first_hit(&a, &d, 1.0, ignore) {
            assert_eq!(Some(h.tri), got.map(|g| g.0));
        }
    }
    assert!(n_hits > 50, "too few hits: {n_hits}");
}

#[test]
fn rays_through_shared_edges_and_vertices_are_not_lost() {
    // A fan of 8 triangles around the origin in z = 0: rays through the centre vertex and
    // along the spokes must hit (exact decisions; the tie goes to the smallest id).
    let mut pts = vec![[0.0, 0.0, 0.0]];
    for k in 0..8 {
        let a = std::f64::consts::TAU * f64::from(k) / 8.0;
        pts.push([a.cos(), a.sin(), 0.0]);
    }
    let tris: Vec<[u32; 3]> = (0..8).map(|k| [0, 1 + k, 1 + (k + 1) % 8]).collect();
    let tb = TriBvh::new(&pts, &tris).unwrap();
    let h = tb.ray_first_hit(&[0.0, 0.0, 1.0], &[0.0, 0.0, -1.0], 2.0, |_| false).unwrap();
    assert_eq!(h.tri, 0);
    assert!((h.t - 1.0).abs() < 1e-15);
    assert_eq!(tb.segment_hits(&[0.0, 0.0, 1.0], &[0.0, 0.0, -1.0], |_| false).len(), 8);
    for k in 1..9u32 {
        let p = pts[k as usize];
        let hits = tb.segment_hits(&[p[0] * 0.5, p[1] * 0.5, 1.0], &[p[0] * 0.5, p[1] * 0.5, -1.0], |_| false);
        assert_eq!(hits.len(), 2, "spoke {k}");
    }
    // ignore the ring of the centre: a ray from the centre upwards hits nothing
    assert!(tb.ray_first_hit(&[0.0; 3], &[0.0, 0.0, 1.0], 1.0, |t| tris[t as usize].contains(&0)).is_none());
    // in-plane ray from outside enters through the rim
    let h = tb.ray_first_hit(&[3.0, 0.0, 0.0], &[-1.0, 0.0, 0.0], 10.0, |_| false).unwrap();
    assert!((h.t - 2.0).abs() < 1e-12, "{h:?}");
}

#[test]
fn closest_point_matches_brute_force() {
    let mut rng = Rng(9);
    let (pts, tris) = random_soup(&mut rng, 1000, 0.03);
    let tb = TriBvh::new(&pts, &tris).unwrap();
    for _ in 0..300 {
        let p = [rng.range(-0.1, 1.1), rng.range(-0.1, 1.1), rng.range(-0.1, 1.1)];
        let got = tb.closest_point(&p, 10.0, |_| false).unwrap();
        let mut best = (f64::INFINITY, 0u32);
        for (i, t) in tris.iter().enumerate() {
            let tri = [pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]];
            let q = closest_point_on_triangle(&p, &tri);
            let d2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2);
            if d2 < best.0 {
                best = (d2, i as u32);
            }
        }
        assert_eq!(got.tri, best.1);
        assert!((got.dist - best.0.sqrt()).abs() < 1e-12);
    }
    assert!(tb.closest_point(&[5.0, 5.0, 5.0], 0.1, |_| false).is_none());
}

#[test]
fn intersecting_pairs_subset_and_external() {
    let mut rng = Rng(21);
    let (pts, tris) = random_soup(&mut rng, 1500, 0.05);
    let tb = TriBvh::new(&pts, &tris).unwrap();
    let all = tb.intersecting_pairs();
    assert!(!all.is_empty());
    let subset: Vec<u32> = (0..tris.len() as u32).filter(|i| i % 5 == 0).collect();
    let want: Vec<(u32, u32)> = all.iter().copied().filter(|&(i, j)| i % 5 == 0 || j % 5 == 0).collect();
    assert_eq!(tb.intersecting_pairs_involving(&subset), want);
    // external triangle = triangle 0 with no shared ids: meets itself plus its partners
    let t0 = tb.triangle(0).unwrap();
    let ext = tb.triangles_intersecting(&t0, [strata_spatial::NO_VERTEX; 3], |i| i == 0);
    let want0: Vec<u32> = all.iter().filter_map(|&(i, j)| if i == 0 { Some(j) } else { None }).collect();
    assert_eq!(ext, want0);
    // soup helper agrees with the tree-vs-tree pairs
    let soup: Vec<[[f64; 3]; 3]> = (0..tris.len() as u32).map(|i| tb.triangle(i).unwrap()).collect();
    let half = soup.len() / 2;
    let p1 = strata_spatial::soup_intersections(&soup[..half], &soup[half..]);
    let ta = TriBvh::new(&pts, &tris[..half]).unwrap();
    let tbb = TriBvh::new(&pts, &tris[half..]).unwrap();
    assert_eq!(p1, ta.intersecting_pairs_with(&tbb));
    let want_cross: Vec<(u32, u32)> = all
        .iter()
        .filter(|&&(i, j)| (i as usize) < half && (j as usize) >= half)
        .map(|&(i, j)| (i, j - half as u32))
        .collect();
    assert_eq!(p1, want_cross);
}

/// A fully degenerate configuration: two coplanar lattice grids, the second shifted by half a
/// cell and sharing the first's vertex ids where points coincide, plus a folded copy of a few
/// cells and a duplicate triangle. The exact pairs must equal an O(n²) brute force and must not
/// depend on the tree (SAH, Morton) or on the order of evaluation.
#[test]
fn degenerate_grid_pairs_are_exact_and_tree_independent() {
    let n = 12usize;
    let mut pts: Vec<[f64; 3]> = Vec::new();
    let mut id = std::collections::HashMap::new();
    let mut vid = |p: [f64; 3], pts: &mut Vec<[f64; 3]>| -> u32 {
        *id.entry([p[0].to_bits(), p[1].to_bits(), p[2].to_bits()]).or_insert_with(|| {
            pts.push(p);
            (pts.len() - 1) as u32
        })
    };
    let mut tris = Vec::new();
    for (shift, z) in [(0.0, 0.0), (0.5, 0.0), (0.25, 0.0)] {
        let cells = if shift == 0.25 { 3 } else { n };
        for i in 0..cells {
            for j in 0..cells {
                let p = |a: usize, b: usize| [a as f64 + shift, b as f64, z];
                let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
                let (a, b, c, d) = (vid(a, &mut pts), vid(b, &mut pts), vid(c, &mut pts), vid(d, &mut pts));
                if shift == 0.25 {
                    tris.push([a, c, b]); // folded (reversed) copies
                } else {
                    tris.push([a, b, c]);
                    tris.push([a, c, d]);
                }
            }
        }
    }
    tris.push(tris[5]); // a duplicate
    let sah = TriBvh::with_method(&pts, &tris, BuildMethod::Sah).unwrap();
    let morton = TriBvh::with_method(&pts, &tris, BuildMethod::Morton).unwrap();
    let got = sah.intersecting_pairs();
    assert_eq!(got, morton.intersecting_pairs());
    assert_eq!(got, TriBvh::with_method(&pts, &tris, BuildMethod::Hlbvh).unwrap().intersecting_pairs());
    let mut want = Vec::new();
    for i in 0..tris.len() as u32 {
        for j in i + 1..tris.len() as u32 {
            if sah.pair_intersects(i, j) {
                want.push((i, j));
            }
        }
    }
    assert_eq!(got, want);
    // within the unshifted grid (first 2n² triangles) nothing intersects: neighbours only
    let first = (2 * n * n) as u32;
    assert!(got.iter().all(|&(i, j)| !(i < first && j < first)));
    assert!(got.contains(&(5, tris.len() as u32 - 1)), "duplicate found");
    assert!(got.len() > 1000, "{} pairs", got.len());
}

#[test]
fn triangle_distance_and_pairs_within() {
    use strata_spatial::{triangle_distance, triangles_intersect};
    let t: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    // parallel copy 0.5 above; an edge–edge case; an intersecting pair
    assert!((triangle_distance(&t, &t.map(|p| [p[0], p[1], 0.5])) - 0.5).abs() < 1e-15);
    let e = [[2.0, -1.0, 1.0], [2.0, 1.0, 1.0], [3.0, 0.0, 1.0]];
    assert!((triangle_distance(&t, &e) - 2.0f64.sqrt()).abs() < 1e-12);
    assert_eq!(triangle_distance(&t, &[[0.2, 0.2, -1.0], [0.2, 0.2, 1.0], [0.3, 0.2, 1.0]]), 0.0);
    // random pairs: zero iff intersecting; never above a sampled distance; close to it
    let mut rng = Rng(17);
    for _ in 0..300 {
        let mut tr = [[[0.0; 3]; 3]; 2];
        for x in tr.iter_mut().flatten() {
            *x = [rng.f64(), rng.f64(), rng.f64()];
        }
        let d = triangle_distance(&tr[0], &tr[1]);
        assert_eq!(d == 0.0, triangles_intersect(&tr[0], &tr[1]));
        let samp = |t: &[[f64; 3]; 3], u: f64, v: f64| {
            let w = 1.0 - u - v;
            [0, 1, 2].map(|k| w * t[0][k] + u * t[1][k] + v * t[2][k])
        };
        let n = 24;
        let mut best = f64::INFINITY;
        for a in 0..=n {
            for b in 0..=n - a {
                let p = samp(&tr[0], a as f64 / n as f64, b as f64 / n as f64);
                for c in 0..=n {
                    for e in 0..=n - c {
                        let q = samp(&tr[1], c as f64 / n as f64, e as f64 / n as f64);
                        best = best.min((0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt());
                    }
                }
            }
        }
        assert!(d <= best + 1e-12, "{d} > sampled {best}");
        assert!(d >= best - 0.12, "{d} far below sampled {best}");
    }
    // pairs_within against brute force on a soup
    let (pts, tris) = random_soup(&mut rng, 600, 0.03);
    let tb = TriBvh::new(&pts, &tris).unwrap();
    let r = 0.02;
    let got = tb.pairs_within(r);
    let mut want = Vec::new();
    for i in 0..tris.len() as u32 {
        for j in i + 1..tris.len() as u32 {
            if triangle_distance(&tb.triangle(i).unwrap(), &tb.triangle(j).unwrap()) <= r {
                want.push((i, j));
            }
        }
    }
    assert_eq!(got, want);
    assert!(!got.is_empty());
    let subset: Vec<u32> = (0..tris.len() as u32).filter(|i| i % 3 == 1).collect();
    let want_sub: Vec<(u32, u32)> = want.iter().copied().filter(|&(i, j)| i % 3 == 1 || j % 3 == 1).collect();
    assert_eq!(tb.pairs_within_involving(&subset, r), want_sub);
    assert!(tb.pairs_within(-1.0).is_empty());
}

/// The self-overlap traversal reports exactly the brute-force pairs, each once, on every build
/// method, on random soups, identical boxes and after a refit.
#[test]
fn pair_traversal_matches_brute_force() {
    let sorted = |b: &Bvh| {
        let mut v = Vec::new();
        b.for_each_overlapping_pair(|i, j| v.push(if i < j { (i, j) } else { (j, i) }));
        let n = v.len();
        v.sort_unstable();
        v.dedup();
        assert_eq!(v.len(), n, "a pair reported twice");
        v
    };
    let mut rng = Rng(23);
    for &n in &[0usize, 1, 2, 3, 5, 9, 64, 700, 2000] {
        let (mut pts, tris) = random_soup(&mut rng, n, 0.05);
        for m in [BuildMethod::Sah, BuildMethod::Morton, BuildMethod::Hlbvh] {
            let mut b = Bvh::build_with(&boxes_of(&pts, &tris), m).unwrap();
            assert_eq!(sorted(&b), brute_pairs(&boxes_of(&pts, &tris)), "{m:?}, n = {n}");
            let same = vec![Aabb { min: [0.0; 3], max: [1.0; 3] }; n];
            let bs = Bvh::build_with(&same, m).unwrap();
            assert_eq!(sorted(&bs).len(), n * n.saturating_sub(1) / 2);
            let moved: Vec<[f64; 3]> = pts.iter().map(|p| p.map(|x| x + rng.range(-0.05, 0.05))).collect();
            b.refit(&boxes_of(&moved, &tris)).unwrap();
            assert_eq!(sorted(&b), brute_pairs(&boxes_of(&moved, &tris)), "refit {m:?}, n = {n}");
        }
        pts.truncate(pts.len());
    }
}

/// A refit of some primitives only gives the tree of a full refit: the same root box, pairs
/// and query answers, over rounds of random subsets of boxes moved (and bad input refused).
#[test]
fn partial_refit_matches_the_full_refit() {
    let mut rng = Rng(29);
    for &n in &[1usize, 2, 5, 64, 900] {
        let mut boxes: Vec<Aabb> = (0..n)
            .map(|_| {
                let c = [rng.range(0.0, 1.0), rng.range(0.0, 1.0), rng.range(0.0, 1.0)];
                Aabb::from_points(&[c, [c[0] + rng.range(0.0, 0.05), c[1] + 0.02, c[2] + rng.range(0.0, 0.05)]])
            })
            .collect();
        for m in [BuildMethod::Sah, BuildMethod::Morton, BuildMethod::Hlbvh] {
            let mut part = Bvh::build_with(&boxes, m).unwrap();
            let mut full = part.clone();
            let mut map = part.refit_map();
            for round in 0..6 {
                let ids: Vec<u32> =
                    (0..n as u32).filter(|_| rng.range(0.0, 1.0) < [0.02, 0.3, 1.0][round % 3]).collect();
                for &i in &ids {
                    let b = &mut boxes[i as usize];
                    let d = [rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.1)];
                    *b = Aabb { min: [0, 1, 2].map(|k| b.min[k] + d[k]), max: [0, 1, 2].map(|k| b.max[k] + d[k]) };
                }
                part.refit_some(&mut map, &ids, &boxes).unwrap();
                full.refit(&boxes).unwrap();
                part.check().unwrap();
                assert_eq!(part.root_aabb(), full.root_aabb(), "{m:?} n {n} round {round}");
                assert_eq!(part.overlapping_pairs(), full.overlapping_pairs(), "{m:?} n {n} round {round}");
                assert_eq!(part.overlapping_pairs(), brute_pairs(&boxes));
                let q = Aabb { min: [0.3; 3], max: [0.6; 3] };
                let (mut a, mut b) = (Vec::new(), Vec::new());
                part.query_aabb(&q, |i| a.push(i));
                full.query_aabb(&q, |i| b.push(i));
                assert_eq!(a, b);
            }
            let mut bad = boxes.clone();
            bad[0].min[0] = f64::NAN;
            assert!(part.refit_some(&mut map, &[0], &bad).is_err());
            assert!(part.refit_some(&mut map, &[0], &bad[1..]).is_err());
            assert_eq!(part.root_aabb(), full.root_aabb(), "a refused refit leaves the tree unchanged");
        }
    }
}

/// `node_values` folds bottom-up (the root's count is the number of primitives, each
/// interior node's the sum of its children's); `closest_point_pruned`, pruning the subtrees
/// whose every triangle is ignored (known through `node_values`), gives the answer of
/// `closest_point` bit for bit; `any_in_aabb` gives the answer of asking about every
/// primitive `query_aabb` visits.
#[test]
fn pruned_nearest_and_stopping_box_query_match_the_plain_ones() {
    let mut rng = Rng(31);
    for m in [BuildMethod::Sah, BuildMethod::Morton, BuildMethod::Hlbvh] {
        let (pts, tris) = random_soup(&mut rng, 1200, 0.03);
        let tb = TriBvh::with_method(&pts, &tris, m).unwrap();
        let counts = tb.bvh().node_values(|_| 1usize, |a, b| a + b);
        assert_eq!(counts.len(), tb.bvh().num_nodes());
        assert_eq!(counts[0], tris.len());
        // a triangle counts when its id is in a random class: pruned subtrees hold none
        let (mut stack, mut box_stack) = (Vec::new(), Vec::new());
        let (mut pruned, mut found, mut any) = (0, 0, 0);
        for k in 0..400u32 {
            let modulus = 2 + k % 40;
            let keep = |t: u32| t % modulus == k % modulus;
            let has = tb.bvh().node_values(keep, |a, b| a || b);
            let p = [rng.range(-0.1, 1.1), rng.range(-0.1, 1.1), rng.range(-0.1, 1.1)];
            let r = [0.05, 0.2, 10.0][k as usize % 3];
            let plain = tb.closest_point(&p, r, |t| !keep(t));
            let mut entered = 0;
            let fast = tb.closest_point_pruned(
                &p,
                r,
                &mut stack,
                |n| {
                    entered += 1;
                    has[n as usize]
                },
                |t| !keep(t),
            );
            assert_eq!(
                plain.map(|c| (c.tri, c.point, c.dist.to_bits())),
                fast.map(|c| (c.tri, c.point, c.dist.to_bits()))
            );
            found += plain.is_some() as usize;
            pruned += (entered > 0 && has.iter().any(|&h| !h)) as usize;
            let q = Aabb::from_points(&[p]).inflated(r * 0.3);
            let mut want = false;
            tb.query_aabb(&q, |t| want |= keep(t));
            assert_eq!(tb.bvh().any_in_aabb(&q, &mut box_stack, keep), want);
            any += want as usize;
        }
        assert!(found > 100 && pruned > 100 && any > 50, "{found} {pruned} {any}");
    }
}
