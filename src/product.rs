//! Exact integer products for the span path and the fixed-point formats,
//! in the form each core multiplies fastest.
//!
//! A Cortex-M0 (ARMv6-M, Thumb-1) multiplies 32 × 32 → 32 bits and nothing
//! wider. Rust lowers every wider product to calls of `__aeabi_lmul`, one
//! per 32 × 32 → 64-bit partial product and about 40 instructions each
//! (compiler-builtins' routine forms the 64-bit product of the two low
//! words from 16-bit halves). On that core these functions form each
//! partial product from 16-bit halves instead, four `muls`: inline for a
//! 32-bit factor, and for 64-bit factors in one out-of-line routine that
//! forms all four partial products in one call. Every other core, which
//! has a long multiply, uses Rust's `*`.
//!
//! Stable Rust has no `cfg` for the Thumb-1 instruction set, so the core
//! is recognized by what ARMv6-M also lacks: 32-bit atomic
//! read-modify-write ([`ARMV6_M`]). Both forms are compiled on every
//! target and tested against each other on the host.

/// Whether this is an ARMv6-M core (Cortex-M0, M0+, M1), recognized by its
/// lack of 32-bit atomic read-modify-write, which every later M profile
/// has. Such a core has neither a 32 × 32 → 64-bit multiply nor a divide
/// instruction (nor have the older ARMv4T and ARMv5TE, which this also
/// matches); ARMv8-M Baseline has both, and atomics. The one place that
/// decides it: the products here and the divisions of [`crate::real`]
/// ask this constant.
pub(crate) const ARMV6_M: bool = cfg!(all(target_arch = "arm", not(target_has_atomic = "32")));

/// Whether this core multiplies from 16-bit halves.
const FROM_HALVES: bool = ARMV6_M;

/// `$item` kept out of line where products are formed from halves (the
/// condition of [`ARMV6_M`], spelled out because an attribute cannot read
/// a constant), whose code is long to inline at every call, and left to
/// the optimizer elsewhere.
macro_rules! outlined_where_products_are_long {
    ($item:item) => {
        #[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline(never))]
        $item
    };
}
pub(crate) use outlined_where_products_are_long;

/// `a·b`, exactly, from 16-bit halves: four 16 × 16 → 32-bit products.
#[inline]
const fn mul32_from_halves(a: u32, b: u32) -> u64 {
    let (a0, a1) = (a & 0xffff, a >> 16);
    let (b0, b1) = (b & 0xffff, b >> 16);
    // Each product of two halves is below 2^32.
    let (low, high) = (a0 * b0, a1 * b1);
    // The two middle products sum below 2^33.
    let middle = (a0 * b1) as u64 + (a1 * b0) as u64;
    (((high as u64) << 32) | low as u64) + (middle << 16)
}

outlined_where_products_are_long! {
    /// `a·b` of two 64-bit magnitudes, exactly, from four 32 × 32 → 64-bit
    /// partial products. One copy on ARMv6-M, called (about 70
    /// instructions and a call, where inlining it at every product cost
    /// 7 KB of flash).
    const fn mul64_from_halves(a: u64, b: u64) -> u128 {
        let (a0, a1) = (a as u32, (a >> 32) as u32);
        let (b0, b1) = (b as u32, (b >> 32) as u32);
        if a1 | b1 == 0 {
            // Both below 2^32, as most factors of a narrow format's span
            // path are (the bench's, on a Cortex-M0: 9 % of its frame's
            // instructions): the one partial product is the whole.
            return mul32_from_halves(a0, b0) as u128;
        }
        let (low, high) = (mul32_from_halves(a0, b0), mul32_from_halves(a1, b1));
        // Each middle product is below 2^64, their sum below 2^65.
        let middle = mul32_from_halves(a0, b1) as u128 + mul32_from_halves(a1, b0) as u128;
        (((high as u128) << 64) | low as u128) + (middle << 32)
    }
}

/// The product of two 32-bit magnitudes, exactly (below `2^64`).
#[inline]
pub(crate) fn mul_u32(a: u32, b: u32) -> u64 {
    if FROM_HALVES {
        mul32_from_halves(a, b)
    } else {
        u64::from(a) * u64::from(b)
    }
}

/// The product of two 64-bit magnitudes, exactly (below `2^128`).
#[inline]
pub(crate) fn mul_u64(a: u64, b: u64) -> u128 {
    if FROM_HALVES {
        mul64_from_halves(a, b)
    } else {
        u128::from(a) * u128::from(b)
    }
}

/// `a·b` modulo `2^128` (a two's-complement `i128` reinterpreted times
/// `b` wraps the same way).
#[inline]
pub(crate) fn wrapping_mul_u128_u64(a: u128, b: u64) -> u128 {
    if FROM_HALVES {
        wrapping_mul_u128_u64_from_halves(a, b)
    } else {
        a.wrapping_mul(u128::from(b))
    }
}

/// [`wrapping_mul_u128_u64`] from 16-bit halves: one 64 × 64 → 128-bit
/// product and one to 64 bits (the high word's counts only modulo `2^64`).
#[inline]
const fn wrapping_mul_u128_u64_from_halves(a: u128, b: u64) -> u128 {
    let (a0, a1) = (a as u64, (a >> 64) as u64);
    mul64_from_halves(a0, b).wrapping_add((mul64_low_from_halves(a1, b) as u128) << 64)
}

/// `a·b`, exactly: the product of two `i32`s always fits `i64`.
#[inline]
pub(crate) fn wide_mul_i32(a: i32, b: i32) -> i64 {
    if FROM_HALVES {
        wide_mul_i32_from_halves(a, b)
    } else {
        i64::from(a) * i64::from(b)
    }
}

/// [`wide_mul_i32`] from 16-bit halves, signed: `a = a₁·2^16 + a₀` with
/// `a₁ = a >> 16` (arithmetic, `|a₁| ≤ 2^15`) and `a₀ = a & 0xffff`, so
/// that no magnitude or sign fix-up is needed and every partial product
/// fits 32 bits (a fifth fewer instructions on a Cortex-M0 than the
/// magnitudes' product, negated).
#[inline]
const fn wide_mul_i32_from_halves(a: i32, b: i32) -> i64 {
    let (a0, a1) = (a & 0xffff, a >> 16);
    let (b0, b1) = (b & 0xffff, b >> 16);
    // a₀·b₀ < 2^32 unsigned; |a₁·b₁| ≤ 2^30; |a₀·b₁|, |a₁·b₀| < 2^31.
    let low = (a0 as u32) * (b0 as u32);
    let high = a1 * b1;
    let middle = (a0 * b1) as i64 + (a1 * b0) as i64;
    // |a·b| ≤ 2^62: the sum cannot overflow.
    ((high as i64) << 32) + (middle << 16) + low as i64
}

/// `a·b`, exactly: the product of two `i64`s always fits `i128`.
#[inline]
pub(crate) fn wide_mul(a: i64, b: i64) -> i128 {
    if FROM_HALVES {
        wide_mul_from_halves(a, b)
    } else {
        i128::from(a) * i128::from(b)
    }
}

/// [`wide_mul`] from 16-bit halves.
#[inline]
const fn wide_mul_from_halves(a: i64, b: i64) -> i128 {
    // |a|, |b| ≤ 2^63: the magnitude is at most 2^126.
    let magnitude = mul64_from_halves(a.unsigned_abs(), b.unsigned_abs()) as i128;
    if (a < 0) != (b < 0) {
        -magnitude
    } else {
        magnitude
    }
}

/// `a·b` for a product that the caller has bounded to `i64` (the span
/// path's bounds, checked in `Spans::decide`).
#[inline]
pub(crate) fn mul_i64(a: i64, b: i64) -> i64 {
    if FROM_HALVES {
        mul_i64_from_halves(a, b)
    } else {
        a * b
    }
}

/// `a·b` modulo `2^64`.
#[inline]
pub(crate) fn wrapping_mul_i64(a: i64, b: i64) -> i64 {
    if FROM_HALVES {
        mul_i64_from_halves(a, b)
    } else {
        a.wrapping_mul(b)
    }
}

/// [`mul_i64`] from 16-bit halves: only the low 64 bits of the
/// two's-complement product, from one 32 × 32 → 64-bit partial product and
/// two 32-bit ones. They are the product when it fits `i64`.
#[inline]
const fn mul_i64_from_halves(a: i64, b: i64) -> i64 {
    mul64_low_from_halves(a as u64, b as u64) as i64
}

/// `a·b` modulo `2^64`, from one 32 × 32 → 64-bit partial product and
/// two 32-bit ones (the high words' product only moves bits past 64).
#[inline]
const fn mul64_low_from_halves(a: u64, b: u64) -> u64 {
    let (a0, a1) = (a as u32, (a >> 32) as u32);
    let (b0, b1) = (b as u32, (b >> 32) as u32);
    let cross = a0.wrapping_mul(b1).wrapping_add(a1.wrapping_mul(b0));
    mul32_from_halves(a0, b0).wrapping_add((cross as u64) << 32)
}

/// `a·b` for a product that the caller has bounded to `i128`.
#[inline]
pub(crate) fn mul_i128_i64(a: i128, b: i64) -> i128 {
    if FROM_HALVES {
        mul_i128_i64_from_halves(a, b)
    } else {
        a * i128::from(b)
    }
}

/// [`mul_i128_i64`] from 16-bit halves: the magnitudes' product modulo
/// `2^128`, from one 64 × 64 → 128-bit product and one 64-bit one (the
/// high word's product counts only modulo `2^64` there). It is the
/// magnitude when the product fits `i128`.
#[inline]
const fn mul_i128_i64_from_halves(a: i128, b: i64) -> i128 {
    let (x, y) = (a.unsigned_abs(), b.unsigned_abs());
    let (x0, x1) = (x as u64, (x >> 64) as u64);
    let high = mul64_low_from_halves(x1, y);
    let magnitude = mul64_from_halves(x0, y).wrapping_add((high as u128) << 64) as i128;
    // A magnitude of 2^127 is i128::MIN, its own wrapping negation.
    if (a < 0) != (b < 0) {
        magnitude.wrapping_neg()
    } else {
        magnitude
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Magnitudes at every edge of a word and a half-word.
    fn edges() -> std::vec::Vec<u64> {
        let mut v = std::vec![0, 1, 2, 3, 0xffff, 0x1_0000, 0x1_0001];
        for bits in [31u32, 32, 33, 47, 48, 62, 63] {
            v.extend([(1u64 << bits) - 1, 1 << bits, (1 << bits) + 1]);
        }
        v.extend([
            u64::MAX - 1,
            u64::MAX,
            0x9e37_79b9_7f4a_7c15,
            0xdead_beef_cafe_f00d,
        ]);
        v
    }

    #[test]
    fn products_from_halves_are_the_products() {
        for a in edges() {
            for b in edges() {
                let exact = u128::from(a) * u128::from(b);
                assert_eq!(mul64_from_halves(a, b), exact, "{a}·{b}");
                let (a32, b32) = (a as u32, b as u32);
                assert_eq!(mul32_from_halves(a32, b32), u64::from(a32) * u64::from(b32));
                assert_eq!(mul64_low_from_halves(a, b), a.wrapping_mul(b));
            }
        }
    }

    #[test]
    fn signed_products_from_halves_are_the_products() {
        let mut signed: std::vec::Vec<i64> = std::vec::Vec::new();
        for m in edges() {
            signed.extend([m as i64, (m as i64).wrapping_neg()]);
        }
        signed.extend([i64::MIN, i64::MAX, i32::MIN.into(), i32::MAX.into()]);
        for &a in &signed {
            for &b in &signed {
                let exact = i128::from(a) * i128::from(b);
                assert_eq!(wide_mul_from_halves(a, b), exact, "{a}·{b}");
                let (a32, b32) = (a as i32, b as i32);
                let exact32 = i64::from(a32) * i64::from(b32);
                assert_eq!(wide_mul_i32_from_halves(a32, b32), exact32, "{a32}·{b32}");
                assert_eq!(wide_mul_i32(a32, b32), exact32);
                assert_eq!(wide_mul(a, b), exact);
                if let Ok(fits) = i64::try_from(exact) {
                    assert_eq!(mul_i64_from_halves(a, b), fits, "{a}·{b}");
                    assert_eq!(mul_i64(a, b), fits);
                }
                // A 128-bit factor: a·2^k for shifts that keep it in range.
                for k in [0u32, 1, 31, 32, 63, 64] {
                    let wide = i128::from(a) << k;
                    let Some(exact) = wide.checked_mul(i128::from(b)) else {
                        continue;
                    };
                    assert_eq!(mul_i128_i64_from_halves(wide, b), exact, "{wide}·{b}");
                    assert_eq!(mul_i128_i64(wide, b), exact);
                }
            }
        }
        // The largest magnitudes that fit: (2^127 − 1)·(−1) and −2^126·2.
        assert_eq!(mul_i128_i64_from_halves(i128::MAX, -1), -i128::MAX);
        assert_eq!(mul_i128_i64_from_halves(-(1 << 126), 2), i128::MIN);
        assert_eq!(mul_i128_i64_from_halves(i128::MIN, 1), i128::MIN);
        for (a, b) in [(u64::MAX, u64::MAX), (1 << 63, 1 << 63), (0, u64::MAX)] {
            assert_eq!(mul_u64(a, b), u128::from(a) * u128::from(b));
        }
        for a in edges() {
            for high in [0, 1, a, u64::MAX] {
                let wide = (u128::from(high) << 64) | u128::from(a);
                for b in edges() {
                    let expected = wide.wrapping_mul(u128::from(b));
                    assert_eq!(wrapping_mul_u128_u64_from_halves(wide, b), expected);
                    assert_eq!(wrapping_mul_u128_u64(wide, b), expected);
                }
            }
        }
    }
}
