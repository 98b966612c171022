//! Inlined floating-point filters in front of the exact predicates of `strata-predicates`.
//!
//! These are the first ("A") stages of Shewchuk's adaptive predicates (J. R. Shewchuk, "Adaptive
//! Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", DCG 18, 1997), with
//! his error bounds: when the floating determinant clears the bound its sign is exact; otherwise
//! the exact (and symbolically perturbed) predicate decides. They exist only because the kernel
//! calls them tens of millions of times and the call into the general adaptive routine was a
//! measured hot spot (bench: `strata-tet-bench`).

use strata_predicates::{insphere_sos, Sign};

const EPS: f64 = f64::EPSILON * 0.5; // 2^-53, Shewchuk's epsilon
const ISP_BOUND_A: f64 = (16.0 + 224.0 * EPS) * EPS;

/// The floating-point stage of `insphere`: `Some(sign)` when it is certain, `None` otherwise.
#[inline(always)]
pub fn insphere_filter(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> Option<Sign> {
    let aex = a[0] - e[0];
    let bex = b[0] - e[0];
    let cex = c[0] - e[0];
    let dex = d[0] - e[0];
    let aey = a[1] - e[1];
    let bey = b[1] - e[1];
    let cey = c[1] - e[1];
    let dey = d[1] - e[1];
    let aez = a[2] - e[2];
    let bez = b[2] - e[2];
    let cez = c[2] - e[2];
    let dez = d[2] - e[2];
    let aexbey = aex * bey;
    let bexaey = bex * aey;
    let ab = aexbey - bexaey;
    let bexcey = bex * cey;
    let cexbey = cex * bey;
    let bc = bexcey - cexbey;
    let cexdey = cex * dey;
    let dexcey = dex * cey;
    let cd = cexdey - dexcey;
    let dexaey = dex * aey;
    let aexdey = aex * dey;
    let da = dexaey - aexdey;
    let aexcey = aex * cey;
    let cexaey = cex * aey;
    let ac = aexcey - cexaey;
    let bexdey = bex * dey;
    let dexbey = dex * bey;
    let bd = bexdey - dexbey;
    let abc = aez * bc - bez * ac + cez * ab;
    let bcd = bez * cd - cez * bd + dez * bc;
    let cda = cez * da + dez * ac + aez * cd;
    let dab = dez * ab + aez * bd + bez * da;
    let alift = aex * aex + aey * aey + aez * aez;
    let blift = bex * bex + bey * bey + bez * bez;
    let clift = cex * cex + cey * cey + cez * cez;
    let dlift = dex * dex + dey * dey + dez * dez;
    let det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
    let aezplus = aez.abs();
    let bezplus = bez.abs();
    let cezplus = cez.abs();
    let dezplus = dez.abs();
    let aexbeyplus = aexbey.abs();
    let bexaeyplus = bexaey.abs();
    let bexceyplus = bexcey.abs();
    let cexbeyplus = cexbey.abs();
    let cexdeyplus = cexdey.abs();
    let dexceyplus = dexcey.abs();
    let dexaeyplus = dexaey.abs();
    let aexdeyplus = aexdey.abs();
    let aexceyplus = aexcey.abs();
    let cexaeyplus = cexaey.abs();
    let bexdeyplus = bexdey.abs();
    let dexbeyplus = dexbey.abs();
    let perm = ((cexdeyplus + dexceyplus) * bezplus
        + (dexbeyplus + bexdeyplus) * cezplus
        + (bexceyplus + cexbeyplus) * dezplus)
        * alift
        + ((dexaeyplus + aexdeyplus) * cezplus
            + (aexceyplus + cexaeyplus) * dezplus
            + (cexdeyplus + dexceyplus) * aezplus)
            * blift
        + ((aexbeyplus + bexaeyplus) * dezplus
            + (bexdeyplus + dexbeyplus) * aezplus
            + (dexaeyplus + aexdeyplus) * bezplus)
            * clift
        + ((bexceyplus + cexbeyplus) * aezplus
            + (cexaeyplus + aexceyplus) * bezplus
            + (aexbeyplus + bexaeyplus) * cezplus)
            * dlift;
    let bound = ISP_BOUND_A * perm;
    // Shewchuk's insphere is positive inside for his positive orientation (our negative).
    if det > bound {
        Some(Sign::Negative)
    } else if -det > bound {
        Some(Sign::Positive)
    } else {
        None
    }
}

/// `insphere_sos` (positive = inside the sphere of a positive tet) with an inlined filter.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn insphere_sos_f(
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
    ia: u32,
    ib: u32,
    ic: u32,
    id: u32,
    ie: u32,
) -> Sign {
    match insphere_filter(a, b, c, d, e) {
        Some(s) => s,
        None => insphere_sos(a, b, c, d, e, ia, ib, ic, id, ie),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hilbert::SplitMix;
    use strata_predicates::insphere;

    #[test]
    fn filters_agree_with_exact() {
        let mut r = SplitMix(3);
        for k in 0..20000 {
            let mut p = [[0.0; 3]; 5];
            for q in p.iter_mut() {
                for c in q.iter_mut() {
                    *c = if k % 2 == 0 { r.unit() } else { (r.below(3)) as f64 };
                }
            }
            let ex = insphere(&p[0], &p[1], &p[2], &p[3], &p[4]);
            let f = insphere_sos_f(&p[0], &p[1], &p[2], &p[3], &p[4], 0, 1, 2, 3, 4);
            if ex != Sign::Zero {
                assert_eq!(f, ex);
            }
        }
    }
}
