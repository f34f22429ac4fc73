//! `exp` and `ln` over slices, written so that the compiler vectorises them.
//!
//! The soft maximum of each backward step takes one `exp` per outcome and
//! one `ln` per state; called one at a time, libm's functions were a fifth
//! of the gradient's time. Here both are branch-free arithmetic (range
//! reduction and a polynomial) on whole slices, compiled twice: for AVX2,
//! chosen at run time where the processor has it, and for the baseline.
//! Neither version uses fused multiply-adds, so both give bit-identical
//! results. Inputs outside the kernels' range (beyond +-700 or NaN for
//! `exp`; zero, negative, subnormal or non-finite for `ln`) are redone by
//! the standard library.
//!
//! Accuracy: within 1 ulp of `f64::exp` and `f64::ln` on 200,000 random
//! inputs each over the ranges the kernels cover (the tests below).

/// ln 2 in two parts: the first has 21 trailing zero bits, so k ln2_hi is
/// exact for every exponent k of an f64, and the second is the rest.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
/// 1.5 * 2^52: adding it rounds a number below 2^51 in magnitude to an
/// integer, which the low bits of the sum then hold.
const SHIFTER: f64 = 6_755_399_441_055_744.0;

/// 1 / k! for k = 0..=13: Taylor's series of e^r, whose terms past r^13
/// are below 2^-57 of the sum for |r| <= ln 2 / 2.
const EXP_TERMS: [f64; 14] = {
    let mut c = [1.0; 14];
    let mut k = 1;
    while k < 14 {
        c[k] = c[k - 1] / k as f64;
        k += 1;
    }
    c
};

/// 2 / (2k + 3) for k = 0..=9: with f = m - 1 and s = f / (2 + f),
/// ln m = 2 atanh s = f - f^2 / 2 + s (f^2 / 2 + R), R = sum_k 2 s^(2k+2) /
/// (2k + 3); f is exact and the sum a correction of order f^3, so the
/// result is within an ulp. Terms past s^20 are below 2^-60 of the result
/// for m in [sqrt(1/2), sqrt(2)).
const LN_TERMS: [f64; 10] = {
    let mut c = [1.0; 10];
    let mut k = 0;
    while k < 10 {
        c[k] = 2.0 / (2 * k + 3) as f64;
        k += 1;
    }
    c
};

/// 2^52 and its bits.
const TWO_52: f64 = 4_503_599_627_370_496.0;
const TWO_52_BITS: u64 = 0x4330_0000_0000_0000;

/// The bits of sqrt(1/2): subtracting them makes the exponent field of
/// x = 2^e m count from m = sqrt(1/2).
const SQRT_HALF_BITS: u64 = 0x3fe6_a09e_667f_3bcd;

/// e^x of every `x` of `xs` into `out` (of the same length).
pub(crate) fn exp_into(xs: &[f64], out: &mut [f64]) {
    let out = &mut out[..xs.len()];
    if !dispatch(xs, out, exp_kernel, exp_avx2) {
        for (y, &x) in out.iter_mut().zip(xs) {
            if !exp_covers(x) {
                *y = x.exp();
            }
        }
    }
}

/// ln x of every `x` of `xs` into `out` (of the same length).
pub(crate) fn ln_into(xs: &[f64], out: &mut [f64]) {
    let out = &mut out[..xs.len()];
    if !dispatch(xs, out, ln_kernel, ln_avx2) {
        for (y, &x) in out.iter_mut().zip(xs) {
            if !ln_covers(x) {
                *y = x.ln();
            }
        }
    }
}

/// The inputs [`exp_kernel`] is exact enough for.
#[inline(always)]
fn exp_covers(x: f64) -> bool {
    (-700.0..=700.0).contains(&x)
}

/// The inputs [`ln_kernel`] is exact enough for: positive normal numbers.
#[inline(always)]
fn ln_covers(x: f64) -> bool {
    x.is_normal() & (x > 0.0)
}

/// A kernel: writes its function of `xs` into `out` (as long) and returns
/// whether every input was in its range.
type Kernel = fn(&[f64], &mut [f64]) -> bool;

/// Runs the AVX2 build of a kernel where the processor has AVX2, else the
/// baseline build.
#[inline(always)]
fn dispatch(
    xs: &[f64],
    out: &mut [f64],
    baseline: Kernel,
    #[allow(unused_variables)] avx2: unsafe fn(&[f64], &mut [f64]) -> bool,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2, the only requirement of the
        // `target_feature` function.
        return unsafe { avx2(xs, out) };
    }
    baseline(xs, out)
}

/// [`exp_kernel`] compiled for AVX2.
///
/// # Safety
/// The processor must support AVX2.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))]
unsafe fn exp_avx2(xs: &[f64], out: &mut [f64]) -> bool {
    exp_kernel(xs, out)
}

/// [`ln_kernel`] compiled for AVX2.
///
/// # Safety
/// The processor must support AVX2.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))]
unsafe fn ln_avx2(xs: &[f64], out: &mut [f64]) -> bool {
    ln_kernel(xs, out)
}

/// Numbers a kernel takes through its polynomial side by side: one
/// element's Horner steps each wait on the last, so a loop over single
/// elements (four to an AVX2 register) ran at the polynomial's latency;
/// sixteen give four registers, four chains in flight. Each element's
/// operations, and so its result, are the same.
const LANES: usize = 16;

/// Runs `$lanes` over `$xs` into `$out` in groups of [`LANES`] and one
/// at a time for the rest; whether every call covered its inputs. A
/// macro, not a function taking the kernel, so that the kernel is inlined
/// into each `target_feature` build rather than called (and compiled)
/// without it.
macro_rules! in_lanes {
    ($lanes:ident, $xs:expr, $out:expr) => {{
        let (groups, rest) = $xs.as_chunks::<LANES>();
        let (out_groups, out_rest) = $out.as_chunks_mut::<LANES>();
        let mut covered = true;
        for (x, y) in groups.iter().zip(out_groups) {
            covered &= $lanes(x, y);
        }
        for (&x, y) in rest.iter().zip(out_rest) {
            let mut one = [0.0];
            covered &= $lanes(&[x], &mut one);
            *y = one[0];
        }
        covered
    }};
}

/// e^x = 2^k e^r with k = round(x / ln 2) and r = x - k ln 2, |r| <= ln 2 / 2.
/// Valid for |x| <= 700 (others give unspecified numbers).
#[inline(always)]
fn exp_kernel(xs: &[f64], out: &mut [f64]) -> bool {
    in_lanes!(exp_lanes, xs, out)
}

/// [`exp_kernel`] on `N` numbers, each step over all of them.
#[inline(always)]
fn exp_lanes<const N: usize>(xs: &[f64; N], out: &mut [f64; N]) -> bool {
    let mut covered = true;
    let (mut shifted, mut r) = ([0.0; N], [0.0; N]);
    for j in 0..N {
        let v = xs[j];
        covered &= exp_covers(v);
        shifted[j] = v * std::f64::consts::LOG2_E + SHIFTER;
        let k = shifted[j] - SHIFTER;
        r[j] = (v - k * LN2_HI) - k * LN2_LO;
    }
    let mut p = [EXP_TERMS[13]; N];
    for &c in EXP_TERMS[..13].iter().rev() {
        for j in 0..N {
            p[j] = p[j] * r[j] + c;
        }
    }
    for j in 0..N {
        // 2^k from k's bits in the low mantissa of `shifted`.
        let k_int = shifted[j].to_bits().wrapping_sub(SHIFTER.to_bits());
        let scale = f64::from_bits(k_int.wrapping_add(1023) << 52);
        out[j] = p[j] * scale;
    }
    covered
}

/// ln x = e ln 2 + ln m with x = 2^e m, m in [sqrt(1/2), sqrt(2)). Valid for
/// positive normal x (others give unspecified numbers).
#[inline(always)]
fn ln_kernel(xs: &[f64], out: &mut [f64]) -> bool {
    in_lanes!(ln_lanes, xs, out)
}

/// [`ln_kernel`] on `N` numbers, each step over all of them.
#[inline(always)]
fn ln_lanes<const N: usize>(xs: &[f64; N], out: &mut [f64; N]) -> bool {
    let mut covered = true;
    let (mut e, mut f, mut s, mut z) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    for j in 0..N {
        let x = xs[j];
        covered &= ln_covers(x);
        // e = floor(log2(x / sqrt(1/2))), biased by 1023 so that every
        // operation is unsigned and has a vector form without AVX-512.
        let bits = x.to_bits();
        let biased = bits.wrapping_sub(SQRT_HALF_BITS).wrapping_add(1023 << 52) >> 52;
        let m = f64::from_bits(bits.wrapping_sub(biased << 52).wrapping_add(1023 << 52));
        // e as a float through the mantissa of 2^52: no integer conversion.
        e[j] = f64::from_bits(biased | TWO_52_BITS) - (TWO_52 + 1023.0);
        f[j] = m - 1.0;
        s[j] = f[j] / (2.0 + f[j]);
        z[j] = s[j] * s[j];
    }
    let mut p = [LN_TERMS[9]; N];
    for &c in LN_TERMS[..9].iter().rev() {
        for j in 0..N {
            p[j] = p[j] * z[j] + c;
        }
    }
    for j in 0..N {
        let half_square = 0.5 * f[j] * f[j];
        out[j] = e[j] * LN2_HI
            - ((half_square - (s[j] * (half_square + z[j] * p[j]) + e[j] * LN2_LO)) - f[j]);
    }
    covered
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64).abs_diff(b.to_bits() as i64)
    }

    /// The largest distance from libm, in ulp, of the dispatched function
    /// and of the baseline kernel (which this test calls directly).
    fn worst(xs: &[f64], ours: fn(&[f64], &mut [f64]), kernel: Kernel, std: fn(f64) -> f64) -> u64 {
        let mut out = vec![0.0; xs.len()];
        ours(xs, &mut out);
        let dispatched = xs.iter().zip(&out).map(|(&x, &y)| ulps(y, std(x))).max();
        assert!(kernel(xs, &mut out), "inputs outside the kernel's range");
        let baseline = xs.iter().zip(&out).map(|(&x, &y)| ulps(y, std(x))).max();
        dispatched.unwrap().max(baseline.unwrap())
    }

    #[test]
    fn ln_2_splits_exactly() {
        assert_eq!(LN2_HI.to_bits().trailing_zeros(), 21);
        assert_eq!(LN2_HI + LN2_LO, std::f64::consts::LN_2);
        assert!(LN2_LO.abs() < 1e-9);
    }

    #[test]
    fn exp_is_within_one_ulp_of_libm() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut xs: Vec<f64> = (0..100_000)
            .map(|_| rng.random_range(-700.0..700.0))
            .collect();
        xs.extend((0..100_000).map(|_| rng.random_range(-1.0..1.0)));
        xs.extend([0.0, -0.0, 1e-300, -1e-300, 0.5 * std::f64::consts::LN_2]);
        assert!(worst(&xs, exp_into, exp_kernel, f64::exp) <= 1);
    }

    #[test]
    fn ln_is_within_one_ulp_of_libm() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut xs: Vec<f64> = (0..100_000)
            .map(|_| rng.random_range(-700.0..700.0f64).exp())
            .collect();
        xs.extend((0..100_000).map(|_| rng.random_range(0.5..2.0)));
        xs.extend([
            1.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            std::f64::consts::FRAC_1_SQRT_2,
        ]);
        assert!(worst(&xs, ln_into, ln_kernel, f64::ln) <= 1);
    }

    #[test]
    fn inputs_outside_the_kernels_go_to_the_standard_library() {
        let check = |xs: &[f64], ours: fn(&[f64], &mut [f64]), std: fn(f64) -> f64| {
            let mut out = vec![0.0; xs.len()];
            ours(xs, &mut out);
            // Exactly libm's where the kernel does not cover the input, one
            // ulp from it where it does (the last input).
            let want: Vec<f64> = xs.iter().map(|&x| std(x)).collect();
            let n = xs.len() - 1;
            assert_eq!(format!("{:?}", &out[..n]), format!("{:?}", &want[..n]));
            assert!(ulps(out[n], want[n]) <= 1);
        };
        let inf = f64::INFINITY;
        check(
            &[-inf, inf, f64::NAN, -745.0, 709.0, -800.0, 1.0],
            exp_into,
            f64::exp,
        );
        check(
            &[0.0, -1.0, inf, f64::NAN, 1e-310, -0.0, 2.0],
            ln_into,
            f64::ln,
        );
    }

    /// The baseline and the AVX2 builds, called directly (not through the
    /// dispatcher), give the same bits. On an x86_64 machine without AVX2
    /// there is nothing to compare, and the test fails rather than pass
    /// without checking anything, unless RLSP_NO_AVX2=1 says that is known.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn both_builds_agree_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            assert!(
                std::env::var_os("RLSP_NO_AVX2").is_some(),
                "this processor has no AVX2, so the AVX2 build cannot be compared with the baseline; set RLSP_NO_AVX2=1 to run the suite anyway"
            );
            return;
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let xs: Vec<f64> = (0..10_000)
            .map(|_| rng.random_range(-700.0..700.0))
            .collect();
        let (mut a, mut b) = (vec![0.0; xs.len()], vec![0.0; xs.len()]);
        assert!(exp_kernel(&xs, &mut a));
        // SAFETY: AVX2 is present (checked above).
        assert!(unsafe { exp_avx2(&xs, &mut b) });
        assert_eq!(a, b);
        let ys = a.clone();
        assert!(ln_kernel(&ys, &mut a));
        // SAFETY: as above.
        assert!(unsafe { ln_avx2(&ys, &mut b) });
        assert_eq!(a, b);
    }
}
