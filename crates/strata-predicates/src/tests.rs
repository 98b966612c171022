use super::*;
use proptest::prelude::*;

/// Numeric det of an n×n matrix by Gaussian elimination with partial pivoting (test oracle for
/// well-conditioned inputs only).
#[allow(clippy::needless_range_loop)] // row elimination reads clearer with both indices
fn det(mut m: Vec<Vec<f64>>) -> f64 {
    let n = m.len();
    let mut d = 1.0;
    for k in 0..n {
        let p = (k..n).max_by(|&a, &b| m[a][k].abs().partial_cmp(&m[b][k].abs()).unwrap()).unwrap();
        if m[p][k] == 0.0 {
            return 0.0;
        }
        if p != k {
            m.swap(p, k);
            d = -d;
        }
        d *= m[k][k];
        for i in k + 1..n {
            let f = m[i][k] / m[k][k];
            for j in k..n {
                m[i][j] -= f * m[k][j];
            }
        }
    }
    d
}

fn det5(p: [&[f64; 3]; 5]) -> f64 {
    det(p.iter().map(|q| vec![q[0], q[1], q[2], q[0] * q[0] + q[1] * q[1] + q[2] * q[2], 1.0]).collect())
}

const O: [f64; 3] = [0.0, 0.0, 0.0];
const X: [f64; 3] = [1.0, 0.0, 0.0];
const Y: [f64; 3] = [0.0, 1.0, 0.0];
const Z: [f64; 3] = [0.0, 0.0, 1.0];

#[test]
fn orient2d_ccw_is_positive() {
    assert_eq!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), Sign::Positive);
    assert_eq!(orient2d([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]), Sign::Negative);
    assert_eq!(orient2d([0.0, 0.0], [1.0, 1.0], [2.0, 2.0]), Sign::Zero);
}

#[test]
fn orient3d_right_handed_tet_is_positive() {
    assert_eq!(orient3d(&O, &X, &Y, &Z), Sign::Positive);
    assert_eq!(orient3d(&O, &Y, &X, &Z), Sign::Negative);
    assert_eq!(orient3d(&O, &X, &Y, &[0.3, 0.7, 0.0]), Sign::Zero);
}

#[test]
fn incircle_inside_is_positive() {
    let (a, b, c) = ([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
    assert_eq!(incircle(a, b, c, [0.25, 0.25]), Sign::Positive);
    assert_eq!(incircle(a, b, c, [5.0, 5.0]), Sign::Negative);
    assert_eq!(incircle(a, b, c, [1.0, 1.0]), Sign::Zero);
    assert_eq!(incircle(a, c, b, [0.25, 0.25]), Sign::Negative);
}

#[test]
fn insphere_inside_is_positive() {
    assert_eq!(insphere(&O, &X, &Y, &Z, &[0.25, 0.25, 0.25]), Sign::Positive);
    assert_eq!(insphere(&O, &X, &Y, &Z, &[3.0, 3.0, 3.0]), Sign::Negative);
    assert_eq!(insphere(&O, &X, &Y, &Z, &[1.0, 1.0, 1.0]), Sign::Zero);
    assert_eq!(insphere(&O, &Y, &X, &Z, &[0.25, 0.25, 0.25]), Sign::Negative);
}

#[test]
fn insphere_matches_det5_convention() {
    // our insphere = -sign(det [x y z |p|² 1]) for well-conditioned inputs
    let e = [0.25, 0.25, 0.25];
    assert!(det5([&O, &X, &Y, &Z, &e]) < 0.0);
}

#[test]
fn sos_orient3d_breaks_coplanar_ties_and_is_antisymmetric() {
    let d = [0.3, 0.7, 0.0];
    let s = orient3d_sos(&O, &X, &Y, &d, 0, 1, 2, 3);
    assert_ne!(s, Sign::Zero);
    assert_eq!(orient3d_sos(&X, &O, &Y, &d, 1, 0, 2, 3), s.flip());
    assert_eq!(orient3d_sos(&O, &X, &d, &Y, 0, 1, 3, 2), s.flip());
    // equal indices: exact result
    assert_eq!(orient3d_sos(&O, &X, &Y, &d, 0, 1, 2, 2), Sign::Zero);
}

#[test]
fn sos_orient3d_collinear_and_coincident_points() {
    // collinear triples and repeated coordinates, distinct indices: never zero
    let p = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0]];
    assert_ne!(orient3d_sos(&p[0], &p[1], &p[2], &p[3], 4, 9, 2, 7), Sign::Zero);
    let q = [1.0, 2.0, 3.0];
    assert_ne!(orient3d_sos(&q, &q, &q, &q, 0, 1, 2, 3), Sign::Zero);
}

#[test]
fn sos_insphere_cospherical_last_index_is_outside() {
    // a, b, c, d positive; e on their sphere; the largest index is lifted most → outside.
    let e = [1.0, 1.0, 1.0];
    assert_eq!(insphere_sos(&O, &X, &Y, &Z, &e, 0, 1, 2, 3, 4), Sign::Negative);
    // the same five points with e not the largest index: still non-zero, and swapping two of
    // the first four flips the sign
    let s = insphere_sos(&O, &X, &Y, &Z, &e, 1, 2, 3, 4, 0);
    assert_ne!(s, Sign::Zero);
    assert_eq!(insphere_sos(&X, &O, &Y, &Z, &e, 2, 1, 3, 4, 0), s.flip());
}

/// All 8 corners of a unit cube are cospherical: every insphere is exactly zero, every SoS
/// answer non-zero and consistent with antisymmetry.
#[test]
fn lattice_cube_cospherical() {
    let mut pts = Vec::new();
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                pts.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    let mut nonflat = 0;
    for a in 0..8 {
        for b in 0..8 {
            for c in 0..8 {
                for d in 0..8 {
                    let ids = [a, b, c, d];
                    if (0..4).any(|i| (i + 1..4).any(|j| ids[i] == ids[j])) {
                        continue;
                    }
                    let o = orient3d(&pts[a], &pts[b], &pts[c], &pts[d]);
                    let os = orient3d_sos(&pts[a], &pts[b], &pts[c], &pts[d], a as u32, b as u32, c as u32, d as u32);
                    assert_ne!(os, Sign::Zero);
                    if o != Sign::Zero {
                        assert_eq!(o, os);
                    }
                    if o != Sign::Positive {
                        continue;
                    }
                    nonflat += 1;
                    for e in 0..8 {
                        if ids.contains(&e) {
                            continue;
                        }
                        assert_eq!(insphere(&pts[a], &pts[b], &pts[c], &pts[d], &pts[e]), Sign::Zero);
                        let s = insphere_sos(
                            &pts[a], &pts[b], &pts[c], &pts[d], &pts[e], a as u32, b as u32, c as u32, d as u32,
                            e as u32,
                        );
                        assert_ne!(s, Sign::Zero);
                        let t = insphere_sos(
                            &pts[b], &pts[a], &pts[c], &pts[d], &pts[e], b as u32, a as u32, c as u32, d as u32,
                            e as u32,
                        );
                        assert_eq!(s, t.flip());
                    }
                }
            }
        }
    }
    assert!(nonflat > 0);
}

/// SoS orientation of coplanar lattice points is consistent: for 5 coplanar points the
/// perturbed orientations must be realisable, checked here through the classic identity that
/// the sign is invariant under even permutations and flips under odd ones.
#[test]
fn sos_orient3d_permutation_parity_on_plane_lattice() {
    let pts: Vec<[f64; 3]> = (0..9).map(|i| [(i % 3) as f64, (i / 3) as f64, 0.0]).collect();
    let perms: [([usize; 4], Sign); 4] = [
        ([0, 1, 2, 3], Sign::Positive),
        ([1, 0, 2, 3], Sign::Negative),
        ([1, 2, 0, 3], Sign::Positive),
        ([3, 2, 1, 0], Sign::Positive),
    ];
    for a in 0..9 {
        for b in 0..9 {
            for c in 0..9 {
                for d in 0..9 {
                    let ids = [a, b, c, d];
                    if (0..4).any(|i| (i + 1..4).any(|j| ids[i] == ids[j])) {
                        continue;
                    }
                    let base = orient3d_sos(&pts[a], &pts[b], &pts[c], &pts[d], a as u32, b as u32, c as u32, d as u32);
                    assert_ne!(base, Sign::Zero);
                    for (p, par) in perms {
                        let q = [ids[p[0]], ids[p[1]], ids[p[2]], ids[p[3]]];
                        let s = orient3d_sos(
                            &pts[q[0]],
                            &pts[q[1]],
                            &pts[q[2]],
                            &pts[q[3]],
                            q[0] as u32,
                            q[1] as u32,
                            q[2] as u32,
                            q[3] as u32,
                        );
                        assert_eq!(s, base.times(par));
                    }
                }
            }
        }
    }
}

fn pt() -> impl Strategy<Value = [f64; 3]> {
    [-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0]
}

proptest! {
    #[test]
    fn orient3d_antisymmetric(a in pt(), b in pt(), c in pt(), d in pt()) {
        let s = orient3d(&a, &b, &c, &d);
        prop_assert_eq!(orient3d(&b, &a, &c, &d), s.flip());
        prop_assert_eq!(orient3d(&a, &c, &b, &d), s.flip());
        prop_assert_eq!(orient3d(&a, &b, &d, &c), s.flip());
        prop_assert_eq!(orient3d(&b, &c, &a, &d), s);
        prop_assert_eq!(orient3d(&d, &b, &c, &a), s.flip());
    }

    #[test]
    fn orient3d_matches_volume_sign(a in pt(), b in pt(), c in pt(), d in pt()) {
        let u = [b[0]-a[0], b[1]-a[1], b[2]-a[2]];
        let v = [c[0]-a[0], c[1]-a[1], c[2]-a[2]];
        let w = [d[0]-a[0], d[1]-a[1], d[2]-a[2]];
        let vol = (u[1]*v[2]-u[2]*v[1])*w[0] + (u[2]*v[0]-u[0]*v[2])*w[1] + (u[0]*v[1]-u[1]*v[0])*w[2];
        prop_assume!(vol.abs() > 1e-6);
        prop_assert_eq!(orient3d(&a, &b, &c, &d), Sign::of(vol));
    }

    #[test]
    fn insphere_antisymmetric_and_matches_det5(a in pt(), b in pt(), c in pt(), d in pt(), e in pt()) {
        let s = insphere(&a, &b, &c, &d, &e);
        prop_assert_eq!(insphere(&b, &a, &c, &d, &e), s.flip());
        prop_assert_eq!(insphere(&a, &b, &d, &c, &e), s.flip());
        let v = det5([&a, &b, &c, &d, &e]);
        if v.abs() > 1e-3 {
            prop_assert_eq!(s, Sign::of(-v));
        }
    }

    #[test]
    fn incircle_antisymmetric(a in [-5.0f64..5.0, -5.0f64..5.0], b in [-5.0f64..5.0, -5.0f64..5.0], c in [-5.0f64..5.0, -5.0f64..5.0], d in [-5.0f64..5.0, -5.0f64..5.0]) {
        let s = incircle(a, b, c, d);
        prop_assert_eq!(incircle(b, a, c, d), s.flip());
        prop_assert_eq!(incircle(b, c, a, d), s);
    }

    #[test]
    fn sos_agrees_with_exact_when_nonzero(a in pt(), b in pt(), c in pt(), d in pt(), e in pt()) {
        let o = orient3d(&a, &b, &c, &d);
        prop_assert_eq!(orient3d_sos(&a, &b, &c, &d, 3, 1, 4, 0), o);
        let s = insphere(&a, &b, &c, &d, &e);
        if s != Sign::Zero {
            prop_assert_eq!(insphere_sos(&a, &b, &c, &d, &e, 0, 1, 2, 3, 4), s);
        }
    }

    /// Integer lattice points: many exact degeneracies; SoS is never zero for distinct indices
    /// and keeps permutation parity.
    #[test]
    fn sos_lattice_parity(p in proptest::collection::vec([0i32..3, 0i32..3, 0i32..3], 5)) {
        let q: Vec<[f64; 3]> = p.iter().map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]).collect();
        let s = orient3d_sos(&q[0], &q[1], &q[2], &q[3], 0, 1, 2, 3);
        prop_assert_ne!(s, Sign::Zero);
        prop_assert_eq!(orient3d_sos(&q[1], &q[0], &q[2], &q[3], 1, 0, 2, 3), s.flip());
        prop_assert_eq!(orient3d_sos(&q[2], &q[0], &q[1], &q[3], 2, 0, 1, 3), s);
        if orient3d(&q[0], &q[1], &q[2], &q[3]) != Sign::Zero {
            let t = insphere_sos(&q[0], &q[1], &q[2], &q[3], &q[4], 0, 1, 2, 3, 4);
            prop_assert_ne!(t, Sign::Zero);
            prop_assert_eq!(insphere_sos(&q[1], &q[0], &q[2], &q[3], &q[4], 1, 0, 2, 3, 4), t.flip());
        }
    }
}

/// The filtered orient3d gives the exact sign on near-degenerate inputs: points a few ulps off
/// a plane, on it, at tiny and huge scales, and with non-finite coordinates.
#[test]
fn orient3d_filtered_matches_exact_near_degenerate() {
    let mut n = 0;
    for scale in [1e-200, 1e-100, 1e-20, 1.0, 1e20, 1e100, 1e150] {
        for i in 0..40 {
            let t = i as f64 * 0.173;
            let a = [0.1 * scale, 0.2 * scale, 0.3 * scale];
            let b = [(1.0 + t) * scale, 0.7 * scale, 0.1 * scale];
            let c = [0.4 * scale, (1.3 - 0.5 * t) * scale, 0.9 * scale];
            for (u, v) in [(0.3, 0.4), (0.25, 0.125), (1.0 / 3.0, 0.5), (2.0, -1.0)] {
                // a point on the plane of a, b, c (up to rounding), then nudged by ulps
                let mut d = [0.0; 3];
                for k in 0..3 {
                    d[k] = a[k] + u * (b[k] - a[k]) + v * (c[k] - a[k]);
                }
                for k in 0..3 {
                    for step in [-2i64, -1, 0, 1, 2] {
                        let mut e = d;
                        e[k] = f64::from_bits((e[k].to_bits() as i64 + step) as u64);
                        assert_eq!(
                            orient3d_filtered(&a, &b, &c, &e),
                            orient3d(&a, &b, &c, &e),
                            "{a:?} {b:?} {c:?} {e:?}"
                        );
                        n += 1;
                    }
                }
            }
        }
    }
    assert!(n > 1000);
    let o = [0.0; 3];
    assert_eq!(orient3d_filtered(&o, &X, &Y, &Z), Sign::Positive);
    assert_eq!(orient3d_filtered(&o, &Y, &X, &Z), Sign::Negative);
    assert_eq!(orient3d_filtered(&o, &X, &Y, &[0.3, 0.7, 0.0]), Sign::Zero);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let d = [0.2, bad, 0.5];
        assert_eq!(orient3d_filtered(&o, &X, &Y, &d), orient3d(&o, &X, &Y, &d));
    }
}

proptest! {
    #[test]
    fn orient3d_filtered_is_orient3d(a in pt(), b in pt(), c in pt(), d in pt(), s in -8i32..8) {
        let f = 10f64.powi(s * 12);
        let (a, b, c, d) = (a.map(|x| x * f), b.map(|x| x * f), c.map(|x| x * f), d.map(|x| x * f));
        prop_assert_eq!(orient3d_filtered(&a, &b, &c, &d), orient3d(&a, &b, &c, &d));
        // coplanar by construction (exactly representable combination)
        let e = [a[0] + (b[0] - a[0]) * 0.5, a[1] + (b[1] - a[1]) * 0.5, a[2] + (b[2] - a[2]) * 0.5];
        prop_assert_eq!(orient3d_filtered(&a, &b, &c, &e), orient3d(&a, &b, &c, &e));
    }
}

/// The shared-bound test over several tetrahedra agrees with one exact orient3d per
/// tetrahedron, on prisms whose top corners are nudged by ulps through coplanar positions.
#[test]
fn orient3d_all_positive_matches_per_tet_exact() {
    let tets: [[usize; 4]; 6] = [[0, 1, 2, 3], [0, 1, 2, 4], [0, 3, 1, 5], [1, 2, 3, 4], [0, 2, 3, 4], [2, 3, 4, 5]];
    let mut n = 0;
    for scale in [1e-150, 1e-3, 1.0, 7.5e4, 1e120] {
        for i in 0..30 {
            let t = i as f64 * 0.21;
            let mut p = [
                [0.0, 0.0, 0.0],
                [1.0, 0.1 * t, 0.0],
                [0.2, 1.0, 0.05 * t],
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.3],
                [0.3, 1.0 - 0.1 * t, 0.4],
            ];
            // corner 3 on the plane of 0, 1, 2 (up to rounding), then nudged
            p[3] = [0.5 * (p[1][0] + p[2][0]), 0.5 * (p[1][1] + p[2][1]), 0.5 * (p[1][2] + p[2][2])];
            for q in &mut p {
                *q = q.map(|x| x * scale);
            }
            for k in 0..3 {
                for step in -3i64..=3 {
                    let mut r = p;
                    r[3][k] = f64::from_bits((r[3][k].to_bits() as i64 + step) as u64);
                    let want = tets.iter().all(|t| orient3d(&r[t[0]], &r[t[1]], &r[t[2]], &r[t[3]]) == Sign::Positive);
                    assert_eq!(orient3d_all_positive(&r, &tets), want, "{r:?}");
                    for t in &tets {
                        let one = orient3d(&r[t[0]], &r[t[1]], &r[t[2]], &r[t[3]]) == Sign::Positive;
                        assert_eq!(orient3d_all_positive(&r, &[*t]), one);
                        n += 1;
                    }
                }
            }
        }
    }
    assert!(n > 1000);
    let bad = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, f64::NAN]];
    assert!(!orient3d_all_positive(&bad, &[[0, 1, 2, 3]]));
    assert!(orient3d_all_positive(&[], &[]));
}

proptest! {
    #[test]
    fn orient3d_all_positive_is_per_tet(a in pt(), b in pt(), c in pt(), d in pt(), e in pt()) {
        let p = [a, b, c, d, e];
        for t in [[0usize, 1, 2, 3], [0, 1, 2, 4], [1, 2, 3, 4], [4, 3, 2, 0]] {
            prop_assert_eq!(orient3d_all_positive(&p, &[t]), orient3d(&p[t[0]], &p[t[1]], &p[t[2]], &p[t[3]]) == Sign::Positive);
        }
    }
}
