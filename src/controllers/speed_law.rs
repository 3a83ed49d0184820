//! The speed law's power, `base^exponent`, bit for bit as `f64::powf`
//! but without the call to the C library's `pow` in the two cases the
//! classic controllers use most: exponent ½ (go-to-goal) and 2
//! (avoid-obstacles).
//!
//! `sqrt(x)` and `x·x` are correctly rounded; `pow` is not quite (glibc
//! and musl share one implementation, documented to err by at most
//! 0.54 ULP). So the two agree except when the exact value lies near the
//! midpoint between two doubles, where `pow` may round the other way. The
//! residual (`s·s - x` for a square root, `x·x - p` for a square, worked
//! out with Dekker's exact products) tells how far the exact value lies
//! from the rounded one: within 0.45 ULP, the neighbouring double is more
//! than 0.54 ULP away, so `pow` must return the same value. Anything closer to a midpoint, and anything
//! unusual (zero, subnormal, huge, infinite, NaN, a power of two whose
//! lower neighbour is closer), goes to `powf`.
//!
//! The shortcut is used only where that error bound is known (Linux's C
//! libraries); elsewhere this is `powf`.

/// `base.powf(exponent)`, the same bits.
#[inline]
pub(crate) fn powf(base: f64, exponent: f64) -> f64 {
    if SHORTCUT {
        let fast = if exponent == 0.5 {
            sqrt_if_pow_agrees(base)
        } else if exponent == 2.0 {
            square_if_pow_agrees(base)
        } else {
            None
        };
        if let Some(v) = fast {
            return v;
        }
    }
    // Out of the optimiser's sight: given a constant ½ or 2, LLVM would
    // replace the call by `sqrt` or a product, which differ from `pow`.
    base.powf(core::hint::black_box(exponent))
}

/// Whether the C library's `pow` is known to err by less than 0.55 ULP.
const SHORTCUT: bool = cfg!(target_os = "linux");

/// How far (in ULPs of the result) the exact value may lie from the
/// rounded one for the shortcut to be taken: `0.5 - (0.54 - 0.5)`, less a
/// margin.
const SAFE_ULPS: f64 = 0.45;

/// The unit in the last place of a normal, positive `v` that is not a
/// power of two (for a power of two the spacing below is half that above,
/// and the callers fall back to `pow`).
#[inline]
fn ulp_if_plain(v: f64) -> Option<f64> {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    const MANTISSA: u64 = 0x000f_ffff_ffff_ffff;
    let bits = v.to_bits();
    // Keep well away from subnormals and overflow, where the residual
    // could itself round.
    let biased = (bits & EXPONENT) >> 52;
    if v <= 0.0 || !(200..=1800).contains(&biased) || bits & MANTISSA == 0 {
        return None;
    }
    // 2^(e - 52): the exponent field less 52, an exact power of two.
    Some(f64::from_bits((biased - 52) << 52))
}

#[inline]
fn sqrt_if_pow_agrees(x: f64) -> Option<f64> {
    let s = x.sqrt();
    let ulp = ulp_if_plain(s)?;
    // √x = s + δ with δ = -(s² - x)/(s + √x) ≈ -(s² - x)/(2s).
    let residual = square_minus(s, x);
    (residual.abs() <= SAFE_ULPS * 2.0 * s * ulp).then_some(s)
}

#[inline]
fn square_if_pow_agrees(x: f64) -> Option<f64> {
    let p = x * x;
    let ulp = ulp_if_plain(p)?;
    // x² = p + (x² - p), the product's rounding error.
    let residual = square_minus(x, p);
    (residual.abs() <= SAFE_ULPS * ulp).then_some(p)
}

/// `v² - w` for `w` within a few ULPs of `v²`, to far better than the
/// 0.05 ULP the callers' margin needs (it is what a fused multiply-add
/// would give, without the library call a baseline x86-64 build makes
/// for one). Dekker's split: `v = hi + lo` with 26 and 27 significant
/// bits, so `hi·hi`, `hi·lo` and `lo·lo` are exact, and `hi·hi - w` is
/// exact too (the two lie within a factor of two of each other).
#[inline]
fn square_minus(v: f64, w: f64) -> f64 {
    const SPLIT: f64 = 134_217_729.0; // 2^27 + 1
    let t = SPLIT * v;
    let hi = t - (t - v);
    let lo = v - hi;
    ((hi * hi - w) + 2.0 * hi * lo) + lo * lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator, so the test is the same every run.
    fn xorshift(state: &mut u64) -> u64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        *state
    }

    /// The C library's `pow`, out of the optimiser's sight: with a
    /// constant exponent of ½ or 2 LLVM replaces the call by `sqrt` or a
    /// product, which is the very thing under test.
    fn libm_pow(x: f64, e: f64) -> f64 {
        std::hint::black_box(x).powf(std::hint::black_box(e))
    }

    fn check_range(lo: f64, hi: f64, n: usize, seed: u64) -> (usize, usize) {
        let mut state = seed;
        let mut shortcut = [0usize; 2];
        for _ in 0..n {
            let u = (xorshift(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
            let x = lo + (hi - lo) * u;
            for (k, e) in [0.5, 2.0].into_iter().enumerate() {
                let (ours, theirs) = (powf(x, e), libm_pow(x, e));
                assert_eq!(
                    ours.to_bits(),
                    theirs.to_bits(),
                    "{x:e}^{e}: {ours} vs {theirs}"
                );
                let fast = if e == 0.5 {
                    sqrt_if_pow_agrees(x)
                } else {
                    square_if_pow_agrees(x)
                };
                shortcut[k] += fast.is_some() as usize;
            }
        }
        (shortcut[0], shortcut[1])
    }

    #[test]
    fn same_bits_as_powf_over_the_speed_laws_range() {
        // |ω| + 1 for |ω| up to kP·π, with kP up to 10.
        let n = 400_000;
        let (half, two) = check_range(1.0, 1.0 + 10.0 * core::f64::consts::PI, n, 0x9e37);
        if SHORTCUT {
            // The shortcut is taken about nine times in ten.
            assert!(half > n * 8 / 10 && two > n * 8 / 10, "{half} {two}");
        }
    }

    #[test]
    fn the_split_residual_is_the_fused_multiply_adds() {
        let mut state = 5;
        for _ in 0..100_000 {
            let u = (xorshift(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
            let x = 1.0 + 40.0 * u;
            let s = x.sqrt();
            assert_eq!(square_minus(s, x), s.mul_add(s, -x), "sqrt {x:e}");
            let p = x * x;
            assert_eq!(square_minus(x, p), x.mul_add(x, -p), "square {x:e}");
        }
    }

    #[test]
    fn same_bits_as_powf_elsewhere_and_at_the_edges() {
        check_range(1e-300, 1e-290, 20_000, 7);
        check_range(0.0, 1.0, 20_000, 11);
        check_range(1e150, 1e160, 20_000, 13);
        for x in [
            0.0,
            -0.0,
            1.0,
            4.0,
            2.0,
            0.25,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -1.0,
            -2.5,
        ] {
            for e in [0.5, 2.0, 0.7] {
                let (a, b) = (powf(x, e), libm_pow(x, e));
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "{x}^{e}"
                );
            }
        }
    }
}
