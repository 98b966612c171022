//! Element validity (exact orient3d on every sub-tetrahedron) and the node-wise scaled aspect
//! ratio ρ(p) (algorithms.md §5.2, a reconstruction of Dyedov et al., *IJNME* 79(8), 2009, as
//! used by Ye et al. 2020 §4.4).
//!
//! ρ at a corner is `q(T) · (ê · n_T)`: the shape of the triangle at that end of the lateral
//! edge times the cosine between the unit lateral edge and the triangle's unit normal. We apply
//! it uniformly to every element built on a front face (prism, pyramid, tet): for each moving
//! node, at the bottom face F and at the top face F'.

use strata_mesh::geom::{dot, normalize, sub};
use strata_predicates::{
    orient3d_all_positive, orient3d_filtered as orient3d, orient3d_positive_with_bound, orient3d_semi_static_bound,
    Sign,
};

/// The 12 positively oriented sub-tetrahedra of the reference prism (every 4-subset of its six
/// vertices except the three lateral quads). All positive ⇔ every one of the six 3-tet
/// decompositions is valid, and all corner Jacobians are positive.
pub const PRISM_SUBTETS: [[usize; 4]; 12] = [
    [0, 1, 2, 3],
    [0, 1, 2, 4],
    [0, 1, 2, 5],
    [0, 3, 1, 5],
    [0, 4, 1, 5],
    [0, 2, 3, 4],
    [0, 4, 2, 5],
    [0, 3, 4, 5],
    [1, 2, 3, 4],
    [1, 2, 3, 5],
    [1, 3, 4, 5],
    [2, 3, 4, 5],
];

/// The 4 sub-tetrahedra of the reference pyramid (both diagonal splits of the base).
pub const PYRAMID_SUBTETS: [[usize; 4]; 4] = [[0, 1, 2, 4], [0, 2, 3, 4], [0, 1, 3, 4], [1, 2, 3, 4]];

#[inline]
fn all_positive(p: &[[f64; 3]], tets: &[[usize; 4]]) -> bool {
    // exact; one semi-static bound for all the cell's sub-tetrahedra in front of orient3d
    orient3d_all_positive(p, tets)
}

/// Exact validity of a prism in the `strata_mesh::cell::PRISM` numbering.
///
/// [`orient3d_all_positive`] over [`PRISM_SUBTETS`], written out: the sub-tetrahedra's fourth
/// corners are 3, 4 or 5 only, so the coordinate differences are computed once per pair of
/// corners (the same differences, determinants and bound, so the same decisions).
pub fn prism_valid(p: &[[f64; 3]; 6]) -> bool {
    let eps = orient3d_semi_static_bound(p);
    #[inline(always)]
    fn dv(p: &[[f64; 3]; 6], a: usize, d: usize) -> [f64; 3] {
        [p[a][0] - p[d][0], p[a][1] - p[d][1], p[a][2] - p[d][2]]
    }
    let r5 = [dv(p, 0, 5), dv(p, 1, 5), dv(p, 2, 5), dv(p, 3, 5), dv(p, 4, 5)];
    let r4 = [dv(p, 0, 4), dv(p, 1, 4), dv(p, 2, 4), dv(p, 3, 4)];
    let r3 = [dv(p, 0, 3), dv(p, 1, 3), dv(p, 2, 3)];
    macro_rules! pos {
        ($r:ident, $a:literal, $b:literal, $c:literal, $d:literal) => {
            orient3d_positive_with_bound($r[$a], $r[$b], $r[$c], eps, &p[$a], &p[$b], &p[$c], &p[$d])
        };
    }
    // PRISM_SUBTETS, in its order
    pos!(r3, 0, 1, 2, 3)
        && pos!(r4, 0, 1, 2, 4)
        && pos!(r5, 0, 1, 2, 5)
        && pos!(r5, 0, 3, 1, 5)
        && pos!(r5, 0, 4, 1, 5)
        && pos!(r4, 0, 2, 3, 4)
        && pos!(r5, 0, 4, 2, 5)
        && pos!(r5, 0, 3, 4, 5)
        && pos!(r4, 1, 2, 3, 4)
        && pos!(r5, 1, 2, 3, 5)
        && pos!(r5, 1, 3, 4, 5)
        && pos!(r5, 2, 3, 4, 5)
}

/// Exact validity of a pyramid in the `strata_mesh::cell::PYRAMID` numbering.
pub fn pyramid_valid(p: &[[f64; 3]; 5]) -> bool {
    all_positive(p, &PYRAMID_SUBTETS)
}
/// Exact validity of a tetrahedron.
pub fn tet_valid(p: &[[f64; 3]; 4]) -> bool {
    orient3d(&p[0], &p[1], &p[2], &p[3]) == Sign::Positive
}

/// Node-wise ρ of the corner where lateral edge `from → to` meets a triangle of shape `q` and
/// unit normal `n`.
#[inline]
pub fn corner_rho(q: f64, n: [f64; 3], from: [f64; 3], to: [f64; 3]) -> f64 {
    match normalize(sub(to, from)) {
        Some(e) => q * dot(e, n),
        None => -1.0,
    }
}

/// Element ρ of a prism (minimum over the six corners).
pub fn prism_rho(p: &[[f64; 3]; 6]) -> f64 {
    let (qb, nb) = crate::classify::tri_shape_normal(p[0], p[1], p[2]);
    let (qt, nt) = crate::classify::tri_shape_normal(p[3], p[4], p[5]);
    let mut r = f64::INFINITY;
    for k in 0..3 {
        r = r.min(corner_rho(qb, nb, p[k], p[k + 3]));
        r = r.min(corner_rho(qt, nt, p[k], p[k + 3]));
    }
    r
}

/// Equiangle skewness of a prism (Fluent/Pointwise definition; reporting only): max over the
/// faces of `max((θmax − θe)/(180 − θe), (θe − θmin)/θe)`.
pub fn prism_skewness(p: &[[f64; 3]; 6]) -> f64 {
    let faces: [&[usize]; 5] = [&[0, 1, 2], &[3, 4, 5], &[0, 1, 4, 3], &[1, 2, 5, 4], &[2, 0, 3, 5]];
    let mut s: f64 = 0.0;
    for f in faces {
        let k = f.len();
        let te = if k == 3 { 60.0 } else { 90.0 };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..k {
            let c = p[f[i]];
            let a = p[f[(i + k - 1) % k]];
            let b = p[f[(i + 1) % k]];
            let ang = match (normalize(sub(a, c)), normalize(sub(b, c))) {
                (Some(u), Some(v)) => dot(u, v).clamp(-1.0, 1.0).acos().to_degrees(),
                _ => 0.0,
            };
            lo = lo.min(ang);
            hi = hi.max(ang);
        }
        s = s.max(((hi - te) / (180.0 - te)).max((te - lo) / te));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn right_prism(h: f64) -> [[f64; 3]; 6] {
        let s = 3f64.sqrt() / 2.0;
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, s, 0.0], [0.0, 0.0, h], [1.0, 0.0, h], [0.5, s, h]]
    }

    #[test]
    fn ideal_prism() {
        let p = right_prism(0.1);
        assert!(prism_valid(&p));
        assert!((prism_rho(&p) - 1.0).abs() < 1e-12);
        assert!(prism_skewness(&p) < 1e-9);
    }

    #[test]
    fn inverted_prism() {
        let mut p = right_prism(0.1);
        p[3][2] = -0.05; // one lateral edge through the base
        assert!(!prism_valid(&p));
        assert!(prism_rho(&p) < 0.0);
    }

    #[test]
    fn subtets_of_reference_positive() {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
        assert!(prism_valid(&p));
        let y = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, 1.0]];
        assert!(pyramid_valid(&y));
    }

    /// The written-out prism test decides as the table-driven one, on valid, inverted,
    /// degenerate (exactly coplanar, coincident) and nearly flat prisms.
    #[test]
    fn written_out_prism_test_is_the_table_test() {
        let mut u = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15);
        let mut rnd = || u() - 0.5;
        let (mut valid, mut invalid) = (0, 0);
        for k in 0..20_000 {
            let h = [0.3, 1e-3, 1e-12, 0.0, -0.01][k % 5];
            let mut p = right_prism(1.0);
            for (i, q) in p.iter_mut().enumerate() {
                if i >= 3 {
                    q[2] = h;
                }
                if k % 3 != 0 {
                    for c in q.iter_mut() {
                        *c += 0.2 * rnd();
                    }
                }
            }
            if k % 7 == 0 {
                p[5] = p[2]; // a collapsed lateral edge
            }
            let want = all_positive(&p, &PRISM_SUBTETS);
            assert_eq!(prism_valid(&p), want, "{p:?}");
            if want {
                valid += 1;
            } else {
                invalid += 1;
            }
        }
        assert!(valid > 1000 && invalid > 1000, "{valid} {invalid}");
    }
}
