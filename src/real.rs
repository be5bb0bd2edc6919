//! The one numeric abstraction: [`Real`], implemented for `f32`, `f64` and
//! every signed fixed-point type of 16, 32 and 64 bits.
//!
//! Every operation whose result can leave the format's range names its
//! behaviour (`saturating_`, `checked_`). The render path never relies on
//! saturation for correctness: the per-sphere scaling in [`crate::render`]
//! keeps every intermediate inside the *working magnitude* `W` (see
//! [`Real::WORK_EXP`]), and saturation only guarantees that no input,
//! however hostile, can wrap around or panic.
//!
//! Fixed point saturates at its `MIN` and `MAX`. Floating point saturates
//! the way IEEE 754 overflows, at ±∞, which the hardware does for free: a
//! clamp to the largest finite value after every operation was most of an
//! f32 pixel's instructions on a Cortex-M4F (an FPU-to-core move, a mask
//! and a compare per operation), and with `W = 1` the values a render
//! computes are a few units at most, some 2^120 below f32's overflow.

use core::fmt;

use fixed::types::extra::{LeEqU16, LeEqU32, LeEqU64};
use fixed::{FixedI16, FixedI32, FixedI64};

use crate::format::Format;

/// A number format the ray tracer can compute in.
///
/// The render path is written once against this trait; there are no
/// per-format copies of the algorithm. Implementations exist for `f32`,
/// `f64`, [`FixedI16<Frac>`], [`FixedI32<Frac>`] and [`FixedI64<Frac>`] for
/// every number of fraction bits.
///
/// # Working magnitude
///
/// All geometry is rescaled per sphere by a power of two so that lengths stay
/// at most `W = 2^WORK_EXP`. `W` is chosen so that a sum of three products of
/// such lengths, `3·W²`, still fits the format: that is what lets dot products
/// run in the format itself without overflow.
///
/// # Saturation
///
/// `saturating_` operations clamp fixed point to its `MIN` and `MAX`, and
/// saturate floating point at ±∞, as IEEE 754 arithmetic overflows (no
/// clamp per operation: the hardware's result as it is). Either way no
/// value wraps around and nothing panics.
pub trait Real: Copy + PartialOrd + fmt::Debug + Default + 'static {
    /// The format's name and layout.
    const FORMAT: Format;

    /// Zero.
    const ZERO: Self;

    /// `log2` of the working magnitude `W` (see the trait docs and
    /// [`Format::work_exp`]).
    const WORK_EXP: i32;

    /// The spacing of representable values near `W`, divided by `W`: the
    /// relative resolution that every scaled quantity has. The error analysis
    /// is written in units of this number.
    const RELATIVE_RESOLUTION: f64;

    /// Converts from `f64`, rounding to nearest; `None` if `x` is not finite
    /// or lies outside the format's range.
    fn checked_from_f64(x: f64) -> Option<Self>;

    /// Converts to `f64` (exact for every format with at most 53 significant
    /// bits, rounded to nearest otherwise).
    fn to_f64(self) -> f64;

    /// `self + rhs`, clamped to the format's range.
    fn saturating_add(self, rhs: Self) -> Self;

    /// `self − rhs`, clamped to the format's range.
    fn saturating_sub(self, rhs: Self) -> Self;

    /// `self · rhs`, rounded to nearest and clamped to the format's range.
    fn saturating_mul_nearest(self, rhs: Self) -> Self;

    /// `self · num / den` with a double-width intermediate, so that the
    /// product cannot overflow even when it exceeds the format. `None` if
    /// `den` is zero or the quotient does not fit.
    fn checked_mul_div(self, num: Self, den: Self) -> Option<Self>;

    /// `self · num / den` for integers, rounded to nearest, clamped to the
    /// format's range. With `num ≤ den` (the only use: a sample's fraction of
    /// the view plane) it never clamps.
    fn saturating_mul_ratio(self, num: u32, den: u32) -> Self;

    /// `(self − rhs) · 2^−shift`, computed without intermediate overflow,
    /// rounded to nearest and clamped to the format's range.
    ///
    /// This is how eye-relative geometry is formed: the difference of two
    /// representable points may not be representable, its rescaled value is.
    fn saturating_scaled_diff(self, rhs: Self, shift: i32) -> Self;

    /// `self · 2^−shift`, rounded to nearest and clamped to the format's
    /// range.
    fn saturating_scale_down(self, shift: i32) -> Self {
        self.saturating_scaled_diff(Self::ZERO, shift)
    }

    /// The square root of `max(self, 0)`, rounded down (fixed point) or
    /// correctly rounded (floating point), clamped to the format's range
    /// (only formats without two integer bits, like I0F16, can exceed it:
    /// √0.49 = 0.7).
    fn clamped_sqrt(self) -> Self;

    /// `2^exp`, clamped to the format's range.
    fn saturating_pow2(exp: i32) -> Self;

    /// `√(self² − |p|²)`, rounded down (fixed point) or to nearest
    /// (floating point); `None` when `|p| > |self|`.
    ///
    /// The squares and their difference are exact (double-width integers
    /// for fixed point; `f64` for `f32`), so hit or miss is decided exactly
    /// for the rounded inputs. `f32` first decides the clear cases in `f32`
    /// with a proven margin, and takes a clear hit's root from its own
    /// `Δ`, within `5·2^−24·r²` of the exact one: the same hit or miss.
    /// Rounding `r²` and `p·p` to the format instead would move a
    /// silhouette by `U/r`: a sphere that is small against its distance,
    /// scaled to the working magnitude, would lose all precision.
    fn checked_root_of_squares_diff(self, p: [Self; 3]) -> Option<Self>;

    /// Whether a ray at `b` along it from the centre's foot hits ahead:
    /// `root = self.checked_root_of_squares_diff(p)` exists and
    /// `b.saturating_sub(root)` or `b.saturating_add(root)` is positive,
    /// exactly as those steps decide. A tracer needs the root itself only
    /// once a second sphere is hit; fixed point answers without it.
    #[inline]
    fn hits_ahead(self, p: [Self; 3], b: Self) -> bool {
        self.checked_root_of_squares_diff(p).is_some_and(|root| {
            b.saturating_sub(root) > Self::ZERO || b.saturating_add(root) > Self::ZERO
        })
    }

    /// Whether `self · 2^self_exp < rhs · 2^rhs_exp`, exactly, for
    /// non-negative `self` and `rhs`.
    ///
    /// Ray parameters of different spheres live in different scales; this
    /// compares them without converting, so a depth tie is a tie.
    fn scaled_lt(self, self_exp: i32, rhs: Self, rhs_exp: i32) -> bool;

    /// Whether the value is finite (always true for fixed point).
    fn is_finite(self) -> bool;

    /// Whether `self · rhs < a · b`, with the products exact (double-width
    /// integers for fixed point, `f64` for `f32`; rounded for `f64`), so
    /// that a comparison of two small products keeps every bit.
    fn product_lt(self, rhs: Self, a: Self, b: Self) -> bool;

    /// `self / W` as a fraction of `2^16`, rounded down and clamped to
    /// `0..=2^16`: how a shading term in `[0, W]` (a cosine, stored as
    /// `W·cos`) leaves the format for the integer colour sum.
    fn unit_fraction_q16(self) -> u32;

    /// [`Real::unit_fraction_q16`] of `self·W/√radicand`, with the root and
    /// the quotient as [`Real::clamped_sqrt`] and [`Real::checked_mul_div`]
    /// round them; `None` where that quotient is `None`. One step for a
    /// shading term's cosine, so that a format can take the quotient from
    /// its root's own reciprocal (a 32-bit format on a Cortex-M0) with the
    /// same result.
    #[inline]
    fn unit_fraction_over_root(self, radicand: Self) -> Option<u32> {
        self.checked_mul_div(
            Self::saturating_pow2(Self::WORK_EXP),
            radicand.clamped_sqrt(),
        )
        .map(Self::unit_fraction_q16)
    }

    /// The raw integer of a fixed-point value (`value·2^F`), exact even
    /// where [`Real::to_f64`] rounds (64-bit values beyond 2^53 units);
    /// `None` for floating point.
    fn raw_bits(self) -> Option<i64>;

    /// The fixed-point value whose raw integer is `raw` (`raw·2^−F`), the
    /// inverse of [`Real::raw_bits`]; `None` if `raw` does not fit the
    /// format's integer, and always for floating point.
    fn checked_from_raw_bits(raw: i64) -> Option<Self>;
}

/// `2^exp` as an `f64`, for exponents of normal numbers.
pub(crate) const fn pow2_f64(exp: i32) -> f64 {
    let biased = exp + 1023;
    let biased = if biased < 1 {
        1
    } else if biased > 2046 {
        2046
    } else {
        biased
    };
    f64::from_bits((biased as u64) << 52)
}

/// `2^exp` as an `f32`, for exponents of normal numbers: built from its
/// bits, as [`pow2_f64`] is, where `pow2_f64(exp) as f32` (the same value)
/// would convert from soft f64 on a Cortex-M4F, whose FPU is single
/// precision only.
pub(crate) const fn pow2_f32(exp: i32) -> f32 {
    let biased = exp + 127;
    let biased = if biased < 1 {
        1
    } else if biased > 254 {
        254
    } else {
        biased
    };
    f32::from_bits((biased as u32) << 23)
}

/// `x · 2^exp` for floats, in steps small enough that each factor is a
/// normal number (`$pow2` of the float type), so that the result is exact
/// unless it over- or underflows.
macro_rules! ldexp {
    ($x:expr, $exp:expr, $float:ty, $step:expr) => {{
        let mut x: $float = $x;
        let mut exp: i32 = $exp;
        // Bounded: the loop only needs |exp| / step iterations, and anything
        // beyond ±4·step has already overflowed or underflowed.
        let mut steps = 0;
        while exp != 0 && steps < 8 {
            let e = exp.clamp(-$step, $step);
            x *= <$float as FloatOps>::pow2(e);
            exp -= e;
            steps += 1;
        }
        x
    }};
}

macro_rules! impl_float {
    ($float:ty, $name:expr, $step:expr, $sqrt:path, $filtered_root:path) => {
        impl Real for $float {
            const FORMAT: Format = $name;
            const ZERO: Self = 0.0;
            const WORK_EXP: i32 = Self::FORMAT.work_exp();
            const RELATIVE_RESOLUTION: f64 = Self::FORMAT.relative_resolution();

            #[inline]
            fn checked_from_f64(x: f64) -> Option<Self> {
                let y = x as $float;
                // `as` saturates to ±inf on overflow: refuse instead.
                if x.is_finite() && y.is_finite() {
                    Some(y)
                } else {
                    None
                }
            }

            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }

            // IEEE 754 arithmetic saturates by itself, at ±∞ (see the
            // trait's docs): no clamp per operation.
            #[inline]
            fn saturating_add(self, rhs: Self) -> Self {
                self + rhs
            }

            #[inline]
            fn saturating_sub(self, rhs: Self) -> Self {
                self - rhs
            }

            #[inline]
            fn saturating_mul_nearest(self, rhs: Self) -> Self {
                self * rhs
            }

            #[inline]
            fn checked_mul_div(self, num: Self, den: Self) -> Option<Self> {
                if den == 0.0 {
                    return None;
                }
                let q = self * num / den;
                if q.is_finite() { Some(q) } else { None }
            }

            #[inline]
            fn saturating_mul_ratio(self, num: u32, den: u32) -> Self {
                if den == 0 {
                    return 0.0;
                }
                self * (num as $float) / (den as $float)
            }

            #[inline]
            fn saturating_scaled_diff(self, rhs: Self, shift: i32) -> Self {
                // Scale first: the difference of two finite values may
                // overflow where the scaled one does not.
                ldexp!(self, -shift, $float, $step) - ldexp!(rhs, -shift, $float, $step)
            }

            #[inline]
            fn clamped_sqrt(self) -> Self {
                if self > 0.0 { $sqrt(self) } else { 0.0 }
            }

            #[inline]
            fn saturating_pow2(exp: i32) -> Self {
                ldexp!(1.0, exp, $float, $step)
            }

            #[inline]
            fn checked_root_of_squares_diff(self, p: [Self; 3]) -> Option<Self> {
                // A clear miss or hit is decided in the format's own
                // arithmetic (f32: hard float on an FPU) with its error
                // bound, so hit or miss is the exact test's; only the rest
                // forms Δ as below.
                match $filtered_root(self, p) {
                    Filtered::Miss => return None,
                    // A root of a finite Δ is finite.
                    Filtered::Hit(root) => return Some(root),
                    Filtered::Unsure => {}
                }
                // f32 products are exact in f64, whose sum rounds at 2^−53;
                // f64 rounds each step at 2^−53 relative.
                let sq = |x: $float| f64::from(x) * f64::from(x);
                let diff = sq(self) - (sq(p[0]) + sq(p[1]) + sq(p[2]));
                // NaN comes from ∞ − ∞ of hostile inputs: a miss too.
                if diff.is_nan() || diff < 0.0 {
                    return None;
                }
                // 0 ≤ Δ ≤ r²: the root is at most |r|, finite for f32;
                // an f64 square beyond 2^1024 is ∞, and so is its root
                // (IEEE saturation, as everywhere in floating point).
                Some(libm::sqrt(diff) as $float)
            }

            #[inline]
            fn scaled_lt(self, self_exp: i32, rhs: Self, rhs_exp: i32) -> bool {
                // Exact: a power-of-two scaling of a float is exact unless it
                // over- or underflows, and both then compare correctly.
                let shift = rhs_exp.saturating_sub(self_exp);
                self < ldexp!(rhs, shift, $float, $step)
            }

            #[inline]
            fn is_finite(self) -> bool {
                <$float>::is_finite(self)
            }

            #[inline]
            fn product_lt(self, rhs: Self, a: Self, b: Self) -> bool {
                <$float as FloatOps>::product_lt(self, rhs, a, b)
            }

            #[inline]
            fn unit_fraction_q16(self) -> u32 {
                // Exact: a power-of-two scaling; NaN fails both tests.
                let q = ldexp!(self, 16 - Self::WORK_EXP, $float, $step);
                if q >= 65536.0 {
                    65536
                } else if q > 0.0 {
                    q as u32
                } else {
                    0
                }
            }

            #[inline]
            fn raw_bits(self) -> Option<i64> {
                None
            }

            #[inline]
            fn checked_from_raw_bits(_: i64) -> Option<Self> {
                None
            }
        }
    };
}

/// What `impl_float!` needs of each float type that differs between them.
trait FloatOps: Copy {
    /// `2^exp` for the exponent of a normal number, in this type.
    fn pow2(exp: i32) -> Self;
    /// [`Real::product_lt`]: `a·b < c·d`.
    fn product_lt(a: Self, b: Self, c: Self, d: Self) -> bool;
}

impl FloatOps for f32 {
    #[inline]
    fn pow2(exp: i32) -> Self {
        pow2_f32(exp)
    }
    #[inline]
    fn product_lt(a: Self, b: Self, c: Self, d: Self) -> bool {
        f32_product_lt(a, b, c, d)
    }
}

impl FloatOps for f64 {
    #[inline]
    fn pow2(exp: i32) -> Self {
        pow2_f64(exp)
    }
    #[inline]
    fn product_lt(a: Self, b: Self, c: Self, d: Self) -> bool {
        // Rounded products: f64 has no wider type here.
        a * b < c * d
    }
}

/// The relative margin of the f32 product filter: it decides `a·b < c·d`
/// only where the f32 products differ by more than `2^−20` of the larger
/// (`max`). With `u = 2^−24`, each product is within `u·max` of the exact
/// one and their computed difference within `u·2max` of theirs: in all
/// within `4u·max = 2^−22·max` of the exact difference, so a difference
/// past the margin has the exact one's sign.
const F32_PRODUCT_MARGIN: f32 = pow2_f32(-20);

/// Products below this magnitude are left to the exact test: a subnormal
/// product's absolute error (`2^−150`) is no longer negligible against the
/// margin. Large ones need no bound: a product that overflows is ∞, which
/// makes the margin ∞ (or the difference NaN), so that neither margin test
/// passes; a difference that overflows is ±∞ only where the exact one is
/// past `f32::MAX`, far beyond the margin, with its sign.
const F32_PRODUCT_FLOOR: f32 = pow2_f32(-100);

/// `a·b < c·d` exactly for f32: decided by the f32 products where they are
/// clear of each other (a filter, as [`f32_filtered_root`]'s), on an FPU
/// in hard float; else by f64 products, which are exact (24-bit
/// significands), as before. The same answer either way: a shadow test
/// on a Cortex-M4F was two soft f64 products and a soft compare.
#[inline]
fn f32_product_lt(a: f32, b: f32, c: f32, d: f32) -> bool {
    f32_product_filter(a, b, c, d).unwrap_or_else(|| f32_product_lt_exact(a, b, c, d))
}

/// [`f32_product_lt`] in exact f64 products, out of line and cold: inlined,
/// the compiler hoisted a loop-invariant operand's soft f64 conversion out
/// of the shadow tests' loop, paid on every pixel for a path that almost
/// none takes.
#[cold]
#[inline(never)]
fn f32_product_lt_exact(a: f32, b: f32, c: f32, d: f32) -> bool {
    f64::from(a) * f64::from(b) < f64::from(c) * f64::from(d)
}

/// [`f32_product_lt`]'s answer where the f32 products decide it; `None`
/// where they are too close, too small (below [`F32_PRODUCT_FLOOR`]),
/// infinite or NaN.
#[inline]
fn f32_product_filter(a: f32, b: f32, c: f32, d: f32) -> Option<bool> {
    let (x, y) = (a * b, c * d);
    let larger = if libm::fabsf(x) > libm::fabsf(y) {
        libm::fabsf(x)
    } else {
        libm::fabsf(y)
    };
    // Too small to decide: the exact test. A NaN product makes `diff` NaN
    // below (and `larger` perhaps too, which this test lets through),
    // which passes neither margin test, so the f64 comparison answers it,
    // as it always did.
    if larger < F32_PRODUCT_FLOOR {
        return None;
    }
    // Exact: a power-of-two scaling of a normal number.
    let margin = larger * F32_PRODUCT_MARGIN;
    let diff = y - x;
    if diff > margin {
        Some(true)
    } else if diff < -margin {
        Some(false)
    } else {
        None
    }
}

/// What a filter in the format's own arithmetic knows of
/// `Δ = r² − p·p` before the exact test.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Filtered<F> {
    /// `Δ < 0` for sure.
    Miss,
    /// `Δ > 0` for sure; `√Δ` from the filter's own `Δ`, within
    /// [`F32_FILTERED_DELTA_ERROR`]`·r²` of the exact one.
    Hit(F),
    /// Too close to call (or non-finite): the exact test decides.
    Unsure,
}

/// The relative margin of the f32 filter: it decides `Δ` only where
/// `|Δ| > 2^−20·max(r², p·p)` as computed, well clear of its error.
const F32_FILTER_MARGIN: f32 = 1.0 / (1u32 << 20) as f32;

/// Below this `max(r², p·p)` the filter leaves `Δ` to the exact test: a
/// subnormal square's absolute error (`2^−150`) is then no longer a
/// negligible part of the margin.
const F32_FILTER_FLOOR: f32 = pow2_f64(-100) as f32;

/// How far the f32 filter's `Δ` can be from the exact `r² − p·p` on its
/// [`Filtered::Hit`] branch, as a multiple of `r²`: the analysis' depth and
/// colour error terms of the f32 root ([`crate::Analysis`]).
///
/// With `u = 2^−24`: `r²` rounds at `u`, `p·p` (three squares, two sums) at
/// `3u/(1 − 3u)`, and the difference at `u` of `|Δ| ≤ r²`; on the hit
/// branch `p·p < r²`, so `5u·r²`, and `2^−150` per subnormal square is far
/// below `u·r²` at `r² ≥ 2^−100`. Rounded up by 1 %.
pub(crate) const F32_FILTERED_DELTA_ERROR: f64 = 5.05 * pow2_f64(-24);

/// `Δ = r² − p·p` decided in f32 where it is clear (Shewchuk's filter, in
/// its simplest form, in front of the exact f64 test), and `√Δ` from it:
/// on an FPU that is hard float, against the soft f64 the exact test needs.
///
/// The computed `Δ` is within `5u·max(r², p·p)` of the exact one
/// ([`F32_FILTERED_DELTA_ERROR`]), and the margin of `2^−20 > 5u` (less its
/// own rounding, `u`) then proves the sign. The hit's root is off by
/// `δ√ ≤ δΔ/(√Δ + √(Δ − δΔ)) ≤ δΔ/√Δ`: along the normal (`·√Δ/r`, see
/// [`crate::Analysis`]) at most `5u·r`. Near the silhouette, NaN, and
/// squares that overflow are left to the exact test.
#[inline]
fn f32_filtered_root(r: f32, p: [f32; 3]) -> Filtered<f32> {
    let sum = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    let square = r * r;
    let larger = if sum > square { sum } else { square };
    // One comparison that NaN fails too: on an FPU a separate NaN test
    // costs a compare and a branch at every hit test.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(larger >= F32_FILTER_FLOOR) {
        return Filtered::Unsure;
    }
    // A NaN (from a NaN input or ∞ − ∞), and a difference next to an
    // infinite margin, pass neither test: unsure.
    let diff = square - sum;
    let margin = larger * F32_FILTER_MARGIN;
    if diff < -margin {
        Filtered::Miss
    } else if diff > margin {
        Filtered::Hit(libm::sqrtf(diff))
    } else {
        Filtered::Unsure
    }
}

/// f64 has no cheaper arithmetic to filter in: every test is the exact one.
#[inline]
fn f64_filtered_root(_: f64, _: [f64; 3]) -> Filtered<f64> {
    Filtered::Unsure
}

// The step keeps each power-of-two factor a normal number.
impl_float!(f32, Format::F32, 100, libm::sqrtf, f32_filtered_root);
impl_float!(f64, Format::F64, 1000, libm::sqrt, f64_filtered_root);

/// `r² − |p|²` of fixed-point values, exactly, in raw units of their double
/// width: the one place a ray's `Δ` is formed, for its root
/// ([`Real::checked_root_of_squares_diff`]) and for its hit test
/// ([`Real::hits_ahead`]), which must agree. A square of a raw value is
/// below 2^(2·bits − 2), so it fits the double width. The sum saturates,
/// which keeps the comparison with r² exact (a saturated sum exceeds every
/// square); both terms are ≥ 0, so the difference cannot overflow.
macro_rules! squares_diff {
    ($r:expr, $p:expr) => {{
        let sq = |x: Self| x.to_bits().wide_product(x.to_bits());
        let p = $p;
        let sum = sq(p[0]).saturating_add(sq(p[1])).saturating_add(sq(p[2]));
        sq($r) - sum
    }};
}

/// Implements [`Real`] for one fixed-point width, for every `Frac`.
///
/// `$Raw` is the raw integer and `$Wide` holds any product of two raw
/// values.
macro_rules! impl_fixed {
    ($Fixed:ident, $LeEq:ident, $bits:expr, $Raw:ty, $Wide:ty) => {
        impl<Frac: $LeEq> Real for $Fixed<Frac> {
            // FRAC_NBITS ≤ $bits ≤ 64: the cast keeps it.
            const FORMAT: Format = Format::fixed_layout($bits, Self::FRAC_NBITS as u8);
            const ZERO: Self = Self::ZERO;
            const WORK_EXP: i32 = Self::FORMAT.work_exp();
            const RELATIVE_RESOLUTION: f64 = Self::FORMAT.relative_resolution();

            fn checked_from_f64(x: f64) -> Option<Self> {
                if x.is_finite() {
                    Self::checked_from_num(x)
                } else {
                    None
                }
            }

            fn to_f64(self) -> f64 {
                self.to_num::<f64>()
            }

            fn saturating_add(self, rhs: Self) -> Self {
                $Fixed::saturating_add(self, rhs)
            }

            fn saturating_sub(self, rhs: Self) -> Self {
                $Fixed::saturating_sub(self, rhs)
            }

            fn saturating_mul_nearest(self, rhs: Self) -> Self {
                let product = self.to_bits().wide_product(rhs.to_bits());
                Self::from_bits(saturate_raw(round_shr(product, Self::FRAC_NBITS as i32)))
            }

            fn checked_mul_div(self, num: Self, den: Self) -> Option<Self> {
                let den = <$Wide>::from(den.to_bits());
                let product = self.to_bits().wide_product(num.to_bits());
                // Raw units: (a·2^F)(b·2^F)/(c·2^F) = (ab/c)·2^F.
                let quotient = product.checked_quotient(den)?;
                <$Raw>::try_from(quotient).ok().map(Self::from_bits)
            }

            fn saturating_mul_ratio(self, num: u32, den: u32) -> Self {
                let raw = RawRatio::new(self.to_bits().into(), den).nearest(num);
                Self::from_bits(saturate_raw(raw))
            }

            fn saturating_scaled_diff(self, rhs: Self, shift: i32) -> Self {
                let diff = <$Wide>::from(self.to_bits()) - <$Wide>::from(rhs.to_bits());
                Self::from_bits(saturate_raw(round_shr(diff, shift)))
            }

            /// [`Real::saturating_scaled_diff`] from zero, bit for bit, in
            /// the raw width: no wide shift, which a 32-bit format on a
            /// Cortex-M0 made a library call (and its saturation a
            /// leading-zero count, another).
            #[inline]
            fn saturating_scale_down(self, shift: i32) -> Self {
                let raw = self.to_bits();
                let bits = <$Raw>::BITS;
                let magnitude = shift.unsigned_abs();
                let scaled = if shift > 0 {
                    if magnitude >= bits {
                        // |raw| ≤ 2^(bits − 1) ≤ 2^(shift − 1): rounds to 0.
                        0
                    } else {
                        // ⌊(raw + 2^(s−1))/2^s⌋ = ⌊(⌊raw/2^(s−1)⌋ + 1)/2⌋,
                        // and ⌊(v + 1)/2⌋ = (v >> 1) + (v & 1) cannot
                        // overflow.
                        let halves = raw >> (magnitude - 1);
                        (halves >> 1) + (halves & 1)
                    }
                } else if magnitude < bits && (raw << magnitude) >> magnitude == raw {
                    // Every shifted-out bit a copy of the sign: exact.
                    raw << magnitude
                } else if raw > 0 {
                    <$Raw>::MAX
                } else if raw < 0 {
                    <$Raw>::MIN
                } else {
                    0
                };
                Self::from_bits(scaled)
            }

            fn clamped_sqrt(self) -> Self {
                if self <= Self::ZERO {
                    Self::ZERO
                } else {
                    // √(raw·2^−F)·2^F = √(raw·2^F), floored: the same value
                    // as `fixed`'s bitwise `sqrt` (exact to the last bit,
                    // rounded down), by the wide integer root, which is
                    // faster. raw < 2^(bits−1) and F ≤ bits keep raw·2^F
                    // inside $Wide; the root is below 2^bits and saturates
                    // only past MAX (as `checked_sqrt` would refuse).
                    let scaled = <$Wide>::from(self.to_bits()) << Self::FRAC_NBITS;
                    Self::from_bits(saturate_raw(scaled.floor_sqrt()))
                }
            }

            fn saturating_pow2(exp: i32) -> Self {
                Self::from_bits(saturate_raw(round_shr(
                    <$Wide>::from(1i8),
                    -(exp + Self::FRAC_NBITS as i32),
                )))
            }

            fn checked_root_of_squares_diff(self, p: [Self; 3]) -> Option<Self> {
                let diff = squares_diff!(self, p);
                if diff < 0 {
                    return None;
                }
                // `diff` has 2·FRAC fraction bits, so its integer root has
                // FRAC: rounded down and at most |self|, so it fits.
                Some(Self::from_bits(saturate_raw(diff.floor_sqrt())))
            }

            #[inline]
            fn hits_ahead(self, p: [Self; 3], b: Self) -> bool {
                let diff = squares_diff!(self, p);
                if diff < 0 {
                    return false;
                }
                // Saturating steps keep the exact sums' signs. With b > 0,
                // b + ⌊√Δ⌋ > 0. Otherwise b − ⌊√Δ⌋ ≤ 0, and b + ⌊√Δ⌋ > 0 iff
                // ⌊√Δ⌋ ≥ 1 − b iff Δ ≥ (1 − b)² (1 − b ≥ 1; below 2^(bits−1)
                // + 2, so its square fits the double width, as Δ's units).
                let b = b.to_bits();
                if b > 0 {
                    return true;
                }
                let gap = <$Wide>::from(1i8) - <$Wide>::from(b);
                diff >= gap * gap
            }

            fn scaled_lt(self, self_exp: i32, rhs: Self, rhs_exp: i32) -> bool {
                scaled_lt_raw(self.to_bits(), self_exp, rhs.to_bits(), rhs_exp)
            }

            fn is_finite(self) -> bool {
                true
            }

            fn product_lt(self, rhs: Self, a: Self, b: Self) -> bool {
                let product = |x: Self, y: Self| x.to_bits().wide_product(y.to_bits());
                product(self, rhs) < product(a, b)
            }

            fn unit_fraction_q16(self) -> u32 {
                // value·2^(16 − WORK_EXP) = raw·2^(16 − WORK_EXP − F), floored.
                let shift = Self::FRAC_NBITS as i32 + Self::WORK_EXP - 16;
                let raw = <$Wide>::from(self.to_bits());
                let q = if shift >= 0 {
                    // An arithmetic shift floors.
                    raw >> shift.min(<$Wide>::BITS as i32 - 1)
                } else {
                    raw.checked_shl_sat(shift.unsigned_abs())
                };
                q.clamp(0, 65536) as u32
            }

            #[inline]
            fn unit_fraction_over_root(self, radicand: Self) -> Option<u32> {
                // A 32-bit format on a core without a divide: the root's
                // reciprocal gives the quotient (the same one), where a
                // division cost a reciprocal of its own. The method's
                // steps where that does not settle, and everywhere else.
                if $bits == 32
                    && ROOTS_BY_NEWTON
                    && let Some(fraction) = fraction_over_root(
                        i64::from(self.to_bits()),
                        i64::from(radicand.to_bits()),
                        Self::FRAC_NBITS,
                        Self::FRAC_NBITS as i32 + Self::WORK_EXP - 16,
                    )
                {
                    return Some(fraction);
                }
                self.checked_mul_div(
                    Self::saturating_pow2(Self::WORK_EXP),
                    radicand.clamped_sqrt(),
                )
                .map(Self::unit_fraction_q16)
            }

            fn raw_bits(self) -> Option<i64> {
                Some(i64::from(self.to_bits()))
            }

            fn checked_from_raw_bits(raw: i64) -> Option<Self> {
                <$Raw>::try_from(raw).ok().map(Self::from_bits)
            }
        }
    };
}

impl_fixed!(FixedI16, LeEqU16, 16, i16, i64);
impl_fixed!(FixedI32, LeEqU32, 32, i32, i64);
impl_fixed!(FixedI64, LeEqU64, 64, i64, i128);

/// The exact product of two raw values in the double-width type the
/// fixed-point methods compute in (`i64` for 16- and 32-bit formats,
/// `i128` for 64-bit), by [`crate::product`]'s multiplies: one `muls` for
/// 16 bits, and on a Cortex-M0 no library call for 32 or 64.
trait WideProduct: Sized {
    type Wide;
    fn wide_product(self, rhs: Self) -> Self::Wide;
}

impl WideProduct for i16 {
    type Wide = i64;
    #[inline]
    fn wide_product(self, rhs: Self) -> i64 {
        // |a·b| ≤ 2^30: a 32-bit multiply.
        i64::from(i32::from(self) * i32::from(rhs))
    }
}

impl WideProduct for i32 {
    type Wide = i64;
    #[inline]
    fn wide_product(self, rhs: Self) -> i64 {
        crate::product::wide_mul_i32(self, rhs)
    }
}

impl WideProduct for i64 {
    type Wide = i128;
    #[inline]
    fn wide_product(self, rhs: Self) -> i128 {
        crate::product::wide_mul(self, rhs)
    }
}

/// Integer operations on the raw representation, shared by all widths.
trait RawInt: Copy + Ord + TryFrom<i128> + TryFrom<i64> + Into<i128> + Into<i64> {
    const MIN_RAW: Self;
    const MAX_RAW: Self;
}

macro_rules! impl_raw {
    ($($t:ty),*) => {$(
        impl RawInt for $t {
            const MIN_RAW: Self = <$t>::MIN;
            const MAX_RAW: Self = <$t>::MAX;
        }
    )*};
}
impl_raw!(i16, i32, i64);

/// A double-width accumulator: `i64` or `i128`.
trait WideInt:
    Copy
    + Ord
    + From<i8>
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<Output = Self>
    + core::ops::Neg<Output = Self>
{
    const BITS: u32;
    fn checked_shl_sat(self, shift: u32) -> Self;
    fn shr(self, shift: u32) -> Self;
    fn div_floor(self, den: Self) -> Self;
    /// `self / den` truncated toward zero; `None` for a zero `den` or an
    /// overflow (as `checked_div`).
    fn checked_quotient(self, den: Self) -> Option<Self>;
    fn narrow<R: RawInt>(self) -> R;
}

macro_rules! impl_wide {
    ($($t:ty),*) => {$(
        impl WideInt for $t {
            const BITS: u32 = <$t>::BITS;
            #[inline]
            fn checked_shl_sat(self, shift: u32) -> Self {
                if self == 0 {
                    return 0;
                }
                // Shifting by `shift` keeps the value iff it has that many
                // redundant sign bits (minus one for the sign itself).
                let spare = if self > 0 { self.leading_zeros() } else { self.leading_ones() };
                if shift < spare {
                    self << shift
                } else if self > 0 {
                    <$t>::MAX
                } else {
                    <$t>::MIN
                }
            }
            #[inline]
            fn shr(self, shift: u32) -> Self {
                if shift >= <$t>::BITS { if self < 0 { -1 } else { 0 } } else { self >> shift }
            }
            #[inline]
            fn div_floor(self, den: Self) -> Self {
                // `den > 0` at every call site; `checked_` keeps the
                // no-panic proof independent of that argument. For
                // `den > 0` the Euclidean quotient is the floor.
                match self.div_rem(den) {
                    Some((q, r)) if r < 0 => q - 1,
                    Some((q, _)) => q,
                    None => 0,
                }
            }
            #[inline]
            fn checked_quotient(self, den: Self) -> Option<Self> {
                self.div_rem(den).map(|(q, _)| q)
            }
            #[inline]
            fn narrow<R: RawInt>(self) -> R {
                // Clamped in this type: on a 32-bit core an i128 detour
                // was an eighth of a lit pixel's inline instructions.
                let lo: $t = R::MIN_RAW.into();
                let hi: $t = R::MAX_RAW.into();
                let clamped = self.clamp(lo, hi);
                // In range after the clamp, so the conversion succeeds.
                R::try_from(clamped).unwrap_or(R::MAX_RAW)
            }
        }
    )*};
}
impl_wide!(i64, i128);

/// `⌊√x⌋` of a non-negative wide value (0 for a negative one).
trait FloorSqrt {
    fn floor_sqrt(self) -> Self;
}

/// Whether `format` is a floating-point format this core computes in
/// hardware: `f32` with a single-precision FPU (SSE2, AArch64, an ARM
/// hard-float target such as the Cortex-M4F's), `f64` with a double one
/// (SSE2, AArch64). Work that spares such arithmetic a few instructions
/// (the shadow wedges) is not worth its own there.
pub(crate) const fn hardware_float(format: Format) -> bool {
    let double = cfg!(any(target_arch = "aarch64", target_feature = "sse2"));
    if format.is_fixed() {
        false
    } else if format.bits() == 32 {
        double || cfg!(target_abi = "eabihf")
    } else {
        double
    }
}

/// Whether libm's f64 `sqrt` is the FPU's instruction here (as its own
/// `select_implementation` decides: SSE2, or AArch64 with NEON). The
/// integer roots then start from the f64 root; elsewhere (the MCUs' soft
/// f64) from integer steps. Either way they are exact.
const HARD_F64_SQRT: bool = cfg!(any(
    all(target_arch = "aarch64", target_feature = "neon"),
    target_feature = "sse2"
));

impl FloorSqrt for i128 {
    #[inline]
    fn floor_sqrt(self) -> Self {
        let x = self.max(0).unsigned_abs();
        // `isqrt`'s 128-bit steps were two fifths of an i32f32 frame on a
        // Cortex-M4F and on an x86-64 host: the f64 root (with a Newton
        // step above 2^102), or Karatsuba's root from the top half's, is
        // the same root.
        let root = if HARD_F64_SQRT {
            floor_sqrt_128_by_float(x)
        } else {
            floor_sqrt_by_karatsuba(x)
        };
        // Below 2^64: it fits.
        i128::from(root)
    }
}

/// `⌊√x⌋` for `x < 2^127` from the f64 root `r₀`. For `x ≥ 2^63`, `x`
/// goes to f64 by its halves (the FPU's own conversions, where `x as f64`
/// is a library call): `x̂` within `2^−51.4` of `x`, so its root (one more
/// rounding) within `2^−51.6` of `√x`, and `r₀`, that root truncated, less
/// than one below that.
/// - Below `2^102` (`√x < 2^51`) that is within two of `√x`: a step or
///   two settle it. A 64-bit format with `I ≥ 26` integer bits takes its
///   ray lengths and hit roots there: their radicands, at most `3·W²` in
///   units of `2^−2F`, are below `2^(127 − I)` (`i32f32`: `2^95`).
/// - Above, `r₀` is within `2^11.9` of `√x < 2^63.5`, and one Newton step
///   `(r₀ + ⌊x/r₀⌋)/2` is within `e²/(2r₀) + 1 < 2` of `√x`.
#[inline]
fn floor_sqrt_128_by_float(x: u128) -> u64 {
    if let Ok(small) = i64::try_from(x) {
        return small.floor_sqrt() as u64;
    }
    settle_root(root_estimate_128(x), x)
}

/// [`floor_sqrt_128_by_float`]'s estimate for `2^63 ≤ x < 2^127`, within
/// two of `√x`.
#[inline]
fn root_estimate_128(x: u128) -> u64 {
    // x ≥ 2^63: r₀ ≥ 2^31, and ⌊x/r₀⌋ < 2^64 as r₀ is within 2^−50 of √x.
    let (high, low) = ((x >> 64) as u64, x as u64);
    // `as` saturates; this root is finite and below 2^64.
    let r0 = libm::sqrt(high as f64 * pow2_f64(64) + low as f64) as u64;
    if x < 1 << 102 {
        return r0;
    }
    match x.checked_div(u128::from(r0)) {
        Some(quotient) => ((u128::from(r0) + quotient) / 2).min(u128::from(u64::MAX)) as u64,
        // Unreachable (r₀ ≥ 2^31): the library's root.
        None => x.isqrt() as u64,
    }
}

/// `⌊√x⌋` from an estimate `root` within a few units of it, for
/// `x < 2^127` (so `⌊√x⌋ < 2^63.5` and `(root + 1)²` fits `u128` for such
/// an estimate): one exact square, then each unit step moves the square
/// by `2·root ± 1`. A square costs a 64 × 64-bit multiply, the steps are
/// additions.
fn settle_root(mut root: u64, x: u128) -> u64 {
    let mut square = crate::product::mul_u64(root, root);
    // square > x ≥ 0 implies root ≥ 1: (root − 1)² = square − (2·root − 1).
    while square > x {
        square -= 2 * u128::from(root) - 1;
        root -= 1;
    }
    // (root + 1)² = square + 2·root + 1, at most x.
    loop {
        let next = square + 2 * u128::from(root) + 1;
        if next > x {
            break;
        }
        square = next;
        root += 1;
    }
    root
}

/// `⌊√x⌋` for `x < 2^127` by Zimmermann's Karatsuba square root
/// ([`sqrt_rem_128`]), of `y = x·4^k` normalized into `[2^126, 2^128)`:
/// `⌊√x⌋ = ⌊⌊√y⌋/2^k⌋`. Below `2^64` the 64-bit root does. On a core
/// without a divide this is one 64/32-bit and one 32-bit division where a
/// Newton step needs a 128/64-bit one.
fn floor_sqrt_by_karatsuba(x: u128) -> u64 {
    if let Ok(small) = u64::try_from(x) {
        // Its root is below 2^32: the cast keeps it.
        return floor_sqrt_u64(small) as u64;
    }
    // x ≥ 2^64 here: at most 63 leading zeros, so the even shift keeps
    // every bit and puts the top bit at 127 or 126.
    let shift = x.leading_zeros() & !1;
    match sqrt_rem_128(x << shift) {
        Some(root) => root >> (shift / 2),
        // Unreachable (normalized input); the library root stays exact.
        None => x.isqrt() as u64,
    }
}

/// `⌊√x⌋` of a `u64` by [`sqrt_rem_64`], normalized as
/// [`floor_sqrt_by_karatsuba`] does, or on a core without a divide
/// ([`ROOTS_BY_NEWTON`]) by [`newton_root`]; the bitwise root below
/// `2^32`, which is the faster there (16-bit formats' roots).
fn floor_sqrt_u64(x: u64) -> u32 {
    if let Ok(small) = u32::try_from(x) {
        return sqrt_rem_u32(small).0;
    }
    if ROOTS_BY_NEWTON && let Some(root) = floor_sqrt_u64_by_newton(x) {
        return root;
    }
    let shift = x.leading_zeros() & !1;
    match sqrt_rem_64(x << shift) {
        // Below 2^32 for every u64: the cast keeps it.
        Some((root, _)) => (root >> (shift / 2)) as u32,
        None => x.isqrt() as u32,
    }
}

/// Whether [`floor_sqrt_u64`] goes by [`newton_root`]: on a core without
/// a divide ([`crate::product::ARMV6_M`]), where [`sqrt_rem_64`]'s bitwise
/// half and its 32-bit division took about 450 instructions and Newton's
/// method takes about 250: three single `muls` and seven 32 × 32 → 64-bit
/// products of four each.
const ROOTS_BY_NEWTON: bool = crate::product::ARMV6_M;

/// The start of [`newton_root`]: `g/2^16` for `g = 2^47/√a` at the middle
/// of each 1/256 of `a ∈ [2^30, 2^32)`, `⌊√(2^40/(4j + 2))⌋` for
/// `j = a >> 24 ∈ [64, 256)`, within about `2^−8` of every `g/2^32` in its
/// interval (the largest, `j = 64`, is below `2^16`).
const ROOT_SEEDS: [u16; 192] = {
    let mut seeds = [0u16; 192];
    let mut i = 0;
    while i < 192 {
        let j = (64 + i) as u64;
        // 2^20/√(4j + 2) ≤ 2^20/√258 < 2^16: the cast keeps it.
        seeds[i] = ((1u64 << 40) / (4 * j + 2)).isqrt() as u16;
        i += 1;
    }
    seeds
};

/// The radicand `raw·2^frac` that a 32-bit fixed-point format's
/// [`Real::clamped_sqrt`] takes the integer root of (`raw` its raw value,
/// below `2^31`, and at most 32 fraction bits: below `2^63`); `None` for a
/// negative or wider `raw`.
fn root_radicand(raw: i64, frac: u32) -> Option<u64> {
    let raw = u64::try_from(raw).ok()?;
    (frac <= 32 && raw >> 31 == 0).then(|| raw << frac)
}

/// `(⌊√x⌋, g, even)` for `x ≥ 2^32`: the root by [`newton_root_and_inverse`]
/// of `x·2^even` (normalized, `even` even), and that root's reciprocal
/// `g ≈ 2^63/√(x·2^even)`, for a quotient by the root without a
/// reciprocal of its own; `None` below `2^32` or where Newton's root does
/// not settle.
#[inline]
fn floor_sqrt_u64_and_inverse(x: u64) -> Option<(u32, u32, u32)> {
    if x >> 32 == 0 {
        return None;
    }
    let even = leading_zeros_u64(x) & !1;
    let (root, g) = newton_root_and_inverse(shl_u64(x, even))?;
    Some((root >> (even / 2), g, even))
}

/// [`floor_sqrt_u64`] by [`newton_root`] of `x` normalized; `None` for 0.
fn floor_sqrt_u64_by_newton(x: u64) -> Option<u32> {
    if x == 0 {
        return None;
    }
    // An even shift keeps every bit: ⌊√x⌋ = ⌊⌊√(x·4^k)⌋/2^k⌋.
    let shift = leading_zeros_u64(x) & !1;
    Some(newton_root(shl_u64(x, shift))? >> (shift / 2))
}

/// `⌊√y⌋` for a normalized `y ∈ [2^62, 2^64)`, without a division: with
/// `a = ⌊y/2^32⌋`, Newton's step `g′ = g·(3 − a·g²/2^94)/2` for
/// `g ≈ 2^47/√a` from [`ROOT_SEEDS`], once in 16-bit halves (`a`'s top
/// half and `g/2^16`: single 32-bit products) and once at full width
/// (each step lands at or below the root's reciprocal, and is truncated),
/// the root `r₀ = a·g/2^31` and one Newton step for the root,
/// `r₁ = r₀ + (y − r₀²)/(2r₀)` with `1/(2r₀) ≈ g/2^64`; then the exact
/// correction. Checked for every `a`, with five low halves (the ignored
/// test `newton_root_is_exact_for_every_top_half` takes three): the first
/// step stays below `2^16`, `r₀` is within 24 of the root,
/// `|y − r₀²| < 2^37.7`, and `r₁` within 1. `None` only if the correction
/// does not settle (a `y` not normalized).
fn newton_root(y: u64) -> Option<u32> {
    newton_root_and_inverse(y).map(|(root, _)| root)
}

/// [`newton_root`] and the reciprocal root it is found from,
/// `g ≈ 2^63/√y` (`2^47/√a`, to about `2^−26`), for a quotient by the root
/// ([`fraction_over_root`], [`RootDivisor`]).
fn newton_root_and_inverse(y: u64) -> Option<(u32, u32)> {
    use crate::product::mul_u32;
    let a = (y >> 32) as u32;
    let seed = ROOT_SEEDS.get(usize::try_from((a >> 24).checked_sub(64)?).ok()?)?;
    // In 16-bit units: h = g/2^16 ≈ 2^23/√(a/2^16), below 2^16, so
    // h² < 2^32, (a/2^16)·(h²/2^16) ≈ 2^30 and h·(3·2^30 − that)/2^16 <
    // 3·2^30: each a 32-bit product.
    let (top, h) = (a >> 16, u32::from(*seed));
    let rest = (3u32 << 30).saturating_sub(top * ((h * h) >> 16));
    let h = (h * (rest >> 16)) >> 15;
    // At full width: g² < 2^64, and a·⌊g²/2^32⌋ ≈ 2^62, below 3·2^62.
    let g = h << 16;
    let square = (mul_u32(g, g) >> 32) as u32;
    let rest = (3u64 << 62).saturating_sub(mul_u32(a, square));
    // g·(3·2^62 − a·g²/2^32)/2^63: below 2^32 up to the clamp, as a step
    // lands at or below 2^47/√a ≤ 2^32.
    let g = (mul_u32(g, (rest >> 32) as u32) >> 31).min(u64::from(u32::MAX)) as u32;
    // a·g < 2^64, and the root is below 2^32.
    let r0 = (mul_u32(a, g) >> 31) as u32;
    // y − r₀² modulo 2^64: its true magnitude is below 2^37.7, so it is
    // read as an i64, and |e|/2^8 fits 32 bits.
    let e = y.wrapping_sub(mul_u32(r0, r0)) as i64;
    // Rounded: |δ| ≤ 25, below 2^32.
    let delta = ((mul_u32((e.unsigned_abs() >> 8) as u32, g) + (1 << 55)) >> 56) as u32;
    // Saturated: the root is in [2^31, 2^32), and the correction below
    // walks to it from either end.
    let mut root = if e < 0 {
        r0.saturating_sub(delta)
    } else {
        r0.saturating_add(delta)
    };
    // The root is the r with r² ≤ y < (r + 1)²: a step or none.
    let mut square = mul_u32(root, root);
    for _ in 0..4 {
        if square > y {
            square -= 2 * u64::from(root) - 1;
            root -= 1;
        } else if let Some(next) = square.checked_add(2 * u64::from(root) + 1)
            && next <= y
        {
            square = next;
            root = root.checked_add(1)?;
        } else {
            return Some((root, g));
        }
    }
    None
}

/// The [`Real::unit_fraction_q16`] of `a·W/⌊√(r·2^frac)⌋` in raw units (`a`
/// the dividend's raw value, `r` the radicand's, `W = 2^(16 + shift)` raw)
/// as the method's steps compute it: `⌊a·2^16/root⌋`, the floor of the
/// raw quotient's floor over `2^shift`, where that is below `2^16` and the
/// raw quotient fits an `i32`; `None` where it is not, or where the steps
/// below do not settle (then the method's steps decide). The root is
/// [`newton_root`]'s, exact; the quotient starts from the root's
/// reciprocal `g` and is made exact by its remainder:
/// `q·root ≤ a·2^16 < (q + 1)·root`.
#[inline]
fn fraction_over_root(a: i64, r: i64, frac: u32, shift: i32) -> Option<u32> {
    use crate::product::mul_u32;
    // W within 2^32 of raw units, a positive dividend of at most 31 bits,
    // and a root of at least 2^16 (radicand ≥ 2^32, the Newton root's
    // range).
    let shift = u32::try_from(shift).ok().filter(|&s| s <= 16)?;
    let a = u32::try_from(a).ok().filter(|&a| a > 0 && a < 1 << 31)?;
    let (root, g, even) = floor_sqrt_u64_and_inverse(root_radicand(r, frac)?)?;
    // The method's root saturates past i32::MAX: not this path.
    if root > i32::MAX as u32 {
        return None;
    }
    // a·2^16/root ≈ a·2^16·g/2^(63 − even/2) = a·g/2^(47 − even/2), the
    // product's high word over 2^(15 − even/2) (even ≤ 30): within a few
    // units of the quotient (g to 2^−26, the root's floor to 2^−16, for a
    // quotient near 2^16, and the truncations).
    let high = (mul_u32(a, g) >> 32) as u32;
    let mut q = high >> (15 - even / 2);
    // A fraction of 2^16 or more is the method's (it clamps there); an
    // estimate this close to it leaves room for the steps.
    if q >= (1 << 16) + 8 {
        return None;
    }
    // a·2^16 < 2^47; q·root < 2^17·2^31.
    let (p, m) = (u64::from(a) << 16, u64::from(root));
    let mut qm = mul_u32(q, root);
    for _ in 0..4 {
        if qm > p {
            q = q.checked_sub(1)?;
            qm -= m;
        } else if p - qm >= m {
            q += 1;
            qm += m;
        } else {
            // The raw quotient ⌊a·W/root⌋ < (q + 1)·2^shift must fit i32,
            // and the fraction be below 2^16 (the method clamps at 2^16).
            let fits = u64::from(q + 1) << shift <= 1 << 31;
            return (fits && q < 1 << 16).then_some(q);
        }
    }
    None
}

/// `(⌊√x⌋, x − ⌊√x⌋²)` of a `u32`, a result bit per step (Hacker's
/// Delight, 2nd ed., figure 11–4): 16 steps of a compare, a subtract and
/// shifts.
fn sqrt_rem_u32(x: u32) -> (u32, u32) {
    let (mut rest, mut root) = (x, 0u32);
    let mut bit = 1u32 << 30;
    while bit > rest {
        bit >>= 2;
    }
    while bit != 0 {
        // root + bit < 2^31: no overflow.
        if rest >= root + bit {
            rest -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    (root, rest)
}

/// `(⌊√y⌋, y − ⌊√y⌋²)` for a normalized `y ∈ [2^62, 2^64)`, by one step
/// of Zimmermann's Karatsuba square root (*Karatsuba Square Root*, INRIA
/// RR-3805, 1999) in digits of `b = 2^16`: with `y = t·b² + a1·b + a0`
/// (`t ≥ b²/4`, normalized), `(s′, r′) = SqrtRem(t)` and
/// `(q, u) = DivRem(r′·b + a1, 2s′)`, the root is `s′·b + q`, less one
/// exactly where `u·b + a0 < q²`. `None` only for an unnormalized `y`.
fn sqrt_rem_64(y: u64) -> Option<(u64, u64)> {
    // t ≥ 2^30: s′ ∈ [2^15, 2^16), r′ ≤ 2s′.
    let (s1, r1) = sqrt_rem_u32((y >> 32) as u32);
    let (a1, a0) = (((y >> 16) & 0xffff) as u32, (y & 0xffff) as u32);
    // (r′·b + a1)/(2s′) as ⌊((r′·b + a1)/2)/s′⌋, whose numerator is below
    // 2^32 (r′ ≤ 2^17 − 2): one 32-bit division.
    let half = (r1 << 15) | (a1 >> 1);
    let s1 = core::num::NonZeroU32::new(s1)?;
    let (q, rest) = (half / s1, half % s1);
    // u = 2·rest + (a1 mod 2) < 2s′ < 2^17, q ≤ half/2^15 < 2^17.
    let u = (rest << 1) | (a1 & 1);
    let root = (u64::from(s1.get()) << 16) + u64::from(q);
    let high = (u64::from(u) << 16) | u64::from(a0);
    let square = crate::product::mul_u32(q, q);
    if high >= square {
        Some((root, high - square))
    } else {
        // One correction: r + 2·root − 1 ≥ 0 (the theorem); checked, so a
        // violation is `None`, not a wrap.
        let rest = (high + 2 * root).checked_sub(square + 1)?;
        Some((root - 1, rest))
    }
}

/// `⌊√y⌋` for a normalized `y ∈ [2^126, 2^128)`: [`sqrt_rem_64`] of its
/// top 64 bits, then one Karatsuba step in digits of `b = 2^32`. The step's
/// quotient `⌊(r′·b + a1)/(2s′)⌋ ≤ b` is `⌊((r′·b + a1)/2)/s′⌋`, a 64/32-bit
/// division, or `b` itself. `None` only for an unnormalized `y`.
fn sqrt_rem_128(y: u128) -> Option<u64> {
    const B: u64 = 1 << 32;
    // t ≥ 2^62: s′ ∈ [2^31, 2^32), r′ ≤ 2s′ < 2^33.
    let (s1, r1) = sqrt_rem_64((y >> 64) as u64)?;
    let (a1, a0) = ((y >> 32) as u32, y as u32);
    // (r′·b + a1)/2 < 2^64 (r′ ≤ 2^33 − 2).
    let half = (r1 << 31) | u64::from(a1 >> 1);
    let divisor = u32::try_from(s1).ok()?;
    let (q, rest) = if half < s1 << 32 {
        let (q, rest) = div_u64_by_u32(half, divisor);
        (u64::from(q), u64::from(rest))
    } else {
        // q = b: the rest is below s′ (q ≤ b), or the input was not
        // normalized.
        let rest = half - (s1 << 32);
        if rest >= s1 {
            return None;
        }
        (B, rest)
    };
    // u = 2·rest + (a1 mod 2) < 2s′ < 2^33; the root s′·b + q ≤ 2^64 before
    // its correction, hence u128.
    let u = (rest << 1) | u64::from(a1 & 1);
    let root = (u128::from(s1) << 32) + u128::from(q);
    let high = (u128::from(u) << 32) | u128::from(a0);
    let square = match u32::try_from(q) {
        Ok(q) => u128::from(crate::product::mul_u32(q, q)),
        Err(_) => u128::from(B) * u128::from(B),
    };
    let root = if high >= square { root } else { root - 1 };
    // ⌊√y⌋ < 2^64.
    u64::try_from(root).ok()
}

impl FloorSqrt for i64 {
    #[inline]
    fn floor_sqrt(self) -> Self {
        let x = self.max(0);
        // With the FPU's root, the float root corrected by one step is the
        // integer root at a fraction of the cost of the bitwise one, which
        // dominated a lit frame on the host. Elsewhere (the MCUs' soft
        // f64) Karatsuba's root, with one 32-bit division, is the cheaper.
        if HARD_F64_SQRT {
            floor_sqrt_by_float(x)
        } else {
            // Non-negative, and its root below 2^32.
            i64::from(floor_sqrt_u64(x.unsigned_abs()))
        }
    }
}

/// `⌊√x⌋` for `0 ≤ x < 2^63` from the f64 root: `x as f64` and the root
/// each round at `2^−53` relative, so the root is within `2^−20` of `√x <
/// 2^31.5` and its truncation `r` within one of `⌊√x⌋`; one step settles
/// it. `r ≤ 2^31.5 + 1`, so `(r + 1)²` fits `u64`.
#[inline]
fn floor_sqrt_by_float(x: i64) -> i64 {
    let x = x.max(0).unsigned_abs();
    // `as` saturates and maps NaN to 0; the root of a u64 is finite.
    let r = libm::sqrt(x as f64) as u64;
    let r = if r * r > x {
        r - 1
    } else if (r + 1) * (r + 1) <= x {
        r + 1
    } else {
        r
    };
    // r ≤ 2^31.5: it fits.
    r as i64
}

/// A truncated quotient and remainder (`checked_div`, `checked_rem`).
trait DivRem: Sized {
    fn div_rem(self, den: Self) -> Option<(Self, Self)>;
}

impl DivRem for i128 {
    #[inline]
    fn div_rem(self, den: Self) -> Option<(Self, Self)> {
        // A 32-bit core has no 128-bit divide: LLVM expands `checked_div`
        // into a bit-by-bit loop, two thirds of an i32f32 frame on a
        // Cortex-M4F. Every division of the render has a divisor and a
        // quotient that fit 64 bits, which two 64/32 divisions settle
        // ([`div_u128_by_u64`]); a 64-bit core's library divides with its
        // 128/64 instruction.
        if cfg!(not(target_pointer_width = "64"))
            && let Some(qr) = div_rem_narrow_128(self, den)
        {
            return Some(qr);
        }
        Some((self.checked_div(den)?, self.checked_rem(den)?))
    }
}

impl DivRem for i64 {
    #[inline]
    fn div_rem(self, den: Self) -> Option<(Self, Self)> {
        // A 32-bit core has no 64-bit divide: the library routine's loop
        // costs about 100 instructions on a Cortex-M4F. Every division of
        // the render has a divisor and a quotient that fit 32 bits, which
        // two 32-bit divisions settle ([`div_u64_by_u32`]; without a
        // divide, the divisor's reciprocal); a 64-bit core divides
        // directly.
        if cfg!(not(target_pointer_width = "64"))
            && let Some(qr) = div_rem_narrow_64(self, den)
        {
            return Some(qr);
        }
        Some((self.checked_div(den)?, self.checked_rem(den)?))
    }
}

/// Defines `$name(num, den)`: `num / den` and `num % den` truncated (as
/// `checked_div`, `checked_rem`) by the unsigned `$divide`, when `|den|`
/// fits `$Half` and the quotient's magnitude is below `2^$Half::BITS`;
/// `None` otherwise (the caller divides at full width).
macro_rules! narrow_div_rem {
    ($name:ident, $Int:ty, $Unsigned:ty, $Half:ty, $divide:path) => {
        fn $name(num: $Int, den: $Int) -> Option<($Int, $Int)> {
            let d = <$Half>::try_from(den.unsigned_abs()).ok()?;
            let n = num.unsigned_abs();
            // |q| < 2^h iff |num| < |den|·2^h, iff the high half is below
            // |den|.
            if d == 0 || (n >> <$Half>::BITS) >= <$Unsigned>::from(d) {
                return None;
            }
            let (q, r) = $divide(n, d);
            let (q, r) = (<$Int>::from(q), <$Int>::from(r));
            // Truncation: the quotient takes the sign of num·den, the
            // remainder the sign of num.
            let q = if (num < 0) != (den < 0) { -q } else { q };
            let r = if num < 0 { -r } else { r };
            Some((q, r))
        }
    };
}
narrow_div_rem!(div_rem_narrow_64, i64, u64, u32, div_u64_by_u32);
narrow_div_rem!(div_rem_narrow_128, i128, u128, u64, div_u128_by_u64);

/// `(n / d, n % d)` for `d > 0` and `n < d·2^64` (so the quotient fits
/// `u64`), by long division in 32-bit digits ([`div_u64_by_u32`]'s
/// algorithm a width up): a divisor of one digit takes two narrow
/// divisions, one of two digits is normalized (its top bit set) and each
/// quotient digit is estimated from the top digit by [`div_u64_by_u32`] and
/// corrected by the second, an exact test for a two-digit divisor.
fn div_u128_by_u64(n: u128, d: u64) -> (u64, u64) {
    const B: u64 = 1 << 32;
    if let Ok(d) = u32::try_from(d) {
        // n < d·2^64 < 2^96, so each partial numerator is below d·2^32.
        let (high, mid, low) = ((n >> 64) as u64, (n >> 32) as u32, n as u32);
        let (q1, r1) = div_u64_by_u32((high << 32) | u64::from(mid), d);
        let (q0, r0) = div_u64_by_u32((u64::from(r1) << 32) | u64::from(low), d);
        return ((u64::from(q1) << 32) | u64::from(q0), u64::from(r0));
    }
    let shift = d.leading_zeros();
    let v = d << shift;
    // n < d·2^64 < 2^(128 − shift): the shift keeps every bit.
    let un = n << shift;
    let (un64, un10) = ((un >> 64) as u64, un as u64);
    // d ≥ 2^32 here, so v's top digit is at least 2^31.
    let (vn1, vn0) = (v >> 32, v & (B - 1));
    let (un1, un0) = (un10 >> 32, un10 & (B - 1));
    // One 32-bit digit of the quotient of `top:next` (top < v) by v.
    let digit = |top: u64, next: u64| {
        // top < v, so top's high digit is at most vn1; below it the
        // estimate top / vn1 fits 32 bits, at it the digit is at most
        // B − 1 and rhat = top − (B − 1)·vn1 < 2^33.
        let (mut q, mut rhat) = match u32::try_from(vn1) {
            Ok(vn1_32) if top >> 32 < vn1 => {
                let (q, r) = div_u64_by_u32(top, vn1_32);
                (u64::from(q), u64::from(r))
            }
            _ => (B - 1, top - (B - 1) * vn1),
        };
        // q·v ≤ top:next iff q·vn0 ≤ rhat·B + next: exact for a two-digit
        // divisor, so the digit is right when the loop stops. q < B keeps
        // q·vn0 < 2^64, and the test needs rhat < B (otherwise it holds).
        while rhat < B && q * vn0 > (rhat << 32) + next {
            q -= 1;
            rhat += vn1;
        }
        // top:next − q·v, modulo 2^64: the true value is below v.
        let rest = (top << 32)
            .wrapping_add(next)
            .wrapping_sub(q.wrapping_mul(v));
        (q, rest)
    };
    let (q1, r1) = digit(un64, un1);
    let (q0, rest) = digit(r1, un0);
    ((q1 << 32) | q0, rest >> shift)
}

/// `(n / d, n % d)` for `d > 0` and `n < d·2^32` (so the quotient fits
/// `u32`), by long division in 16-bit digits with two 32-bit divisions
/// (Hacker's Delight, 2nd ed., figure 9–3, `divlu`). The divisor is
/// normalized (its top bit set) so that each digit's estimate from the
/// top 16 bits is at most two too large, which the loops correct. On a
/// core without a divide instruction ([`DIVISION_BY_NEWTON`]) by the
/// divisor's [`Reciprocal`] instead, which takes no division at all.
fn div_u64_by_u32(n: u64, d: u32) -> (u32, u32) {
    // One 32-bit division when the numerator fits too (16-bit formats).
    if let (Ok(n), Some(d)) = (u32::try_from(n), core::num::NonZeroU32::new(d)) {
        return (n / d, n % d);
    }
    if DIVISION_BY_NEWTON && let Some(qr) = div_u64_by_reciprocal(n, d) {
        return qr;
    }
    div_u64_by_u32_long(n, d)
}

/// [`div_u64_by_u32`] by `d`'s [`Reciprocal`]; `None` for `d = 0` or a
/// quotient of `2^32` or more.
fn div_u64_by_reciprocal(n: u64, d: u32) -> Option<(u32, u32)> {
    let q = Reciprocal::new(core::num::NonZeroU32::new(d)?).quotient(n)?;
    // q·d ≤ n, and n − q·d < d: both exact.
    let rest = n - crate::product::mul_u32(q, d);
    Some((q, rest as u32))
}

/// [`div_u64_by_u32`] by long division in 16-bit digits.
fn div_u64_by_u32_long(n: u64, d: u32) -> (u32, u32) {
    const B: u32 = 1 << 16;
    let shift = d.leading_zeros();
    let v = d << shift;
    // n < d·2^32 < 2^(64 − shift): the shift keeps every bit.
    let un = n << shift;
    let (un32, un10) = ((un >> 32) as u32, un as u32);
    let (vn1, vn0) = (v >> 16, v & 0xffff);
    let (un1, un0) = (un10 >> 16, un10 & 0xffff);
    // d > 0, so v ≥ 2^31 and vn1 ≥ 2^15: never zero.
    let Some(vn1) = core::num::NonZeroU32::new(vn1) else {
        return (0, 0);
    };
    // One 16-bit digit of the quotient of `top:next` (top < v) by v.
    let digit = |top: u32, next: u32| {
        let mut q = top / vn1;
        let mut rhat = top - q * vn1.get();
        // rhat < vn1 < 2^16 in every test, so `rhat·B + next` fits; q < B
        // when the product is taken, so `q·vn0` fits.
        while q >= B || q * vn0 > rhat * B + next {
            q -= 1;
            rhat += vn1.get();
            if rhat >= B {
                break;
            }
        }
        // top:next − q·v, modulo 2^32: the true value is below v.
        let rest = top
            .wrapping_mul(B)
            .wrapping_add(next)
            .wrapping_sub(q.wrapping_mul(v));
        (q, rest)
    };
    let (q1, un21) = digit(un32, un1);
    let (q0, rest) = digit(un21, un0);
    ((q1 << 16) | q0, rest >> shift)
}

/// `x · 2^−shift` rounded to nearest (ties up); a negative shift scales up,
/// saturating at the wide type's range.
fn round_shr<W: WideInt>(x: W, shift: i32) -> W {
    if shift <= 0 {
        x.checked_shl_sat(shift.unsigned_abs())
    } else if shift as u32 >= W::BITS {
        W::from(0)
    } else {
        let half = W::from(1).checked_shl_sat(shift as u32 - 1);
        // x + half cannot overflow: x comes from a product or a difference
        // of raw values, both at least one bit short of the wide type.
        (x + half).shr(shift as u32)
    }
}

/// `num / den` rounded to nearest (ties up), for `den > 0`.
fn div_round<W: WideInt>(num: W, den: W) -> W {
    (num + num + den).div_floor(den + den)
}

/// `raw·num/den` for one raw fixed-point value and one `den` and many
/// `num`, rounded to nearest (ties up): the one definition of
/// [`Real::saturating_mul_ratio`] for fixed point. The wide division by
/// `den` is done once, here: `raw = quotient·den + rest` with
/// `0 ≤ rest < den`, so that
/// `⌊(2·raw·num + den)/(2·den)⌋ = quotient·num + ⌊(2·rest·num + den)/(2·den)⌋`,
/// whose second term is one 32-bit division (for the sample ratios, where
/// `den = 2·cells ≤ 2^15`). A row of samples shares one of these
/// ([`MulRatio`]): on a core without a 64-bit divide that is a wide
/// division saved per sample and component.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RawRatio {
    quotient: i64,
    rest: u32,
    den: u32,
}

impl RawRatio {
    /// Splits `raw` by `den` (a zero `den` gives 0 for every `num`).
    pub(crate) fn new(raw: i64, den: u32) -> Self {
        match raw.div_rem(i64::from(den)) {
            // Truncated: a negative remainder moves to the floor. Then
            // 0 ≤ rest < den < 2^32: the cast keeps it.
            Some((q, r)) if r < 0 => Self {
                quotient: q - 1,
                rest: (r + i64::from(den)) as u32,
                den,
            },
            Some((q, r)) => Self {
                quotient: q,
                rest: r as u32,
                den,
            },
            None => Self {
                quotient: 0,
                rest: 0,
                den: 0,
            },
        }
    }

    /// The raw value split (`quotient·den + rest`; 0 for a zero `den`).
    fn raw(self) -> i64 {
        // It was an i64: the sum modulo 2^64 is exact.
        crate::product::wrapping_mul_i64(self.quotient, i64::from(self.den))
            .wrapping_add(i64::from(self.rest))
    }

    /// [`RawRatio::nearest`] of `num`, `num + 2`, `num + 4`, … by one
    /// addition each ([`RatioWalk`]); `None` for a zero `den` or one of
    /// `2^29` or more, or a `num` beyond `den`.
    pub(crate) fn walk_from(self, num: u32) -> Option<RatioWalk> {
        if self.den == 0 || self.den >= 1 << 29 || num > self.den {
            return None;
        }
        // rest < den < 2^29 and num ≤ den: 2·rest·num + den < 2^59, and
        // 4·rest < 2^31. nearest(num) = quotient·num + ⌊that/(2·den)⌋.
        let den2 = 2 * u64::from(self.den);
        let start = 2 * u64::from(self.rest) * u64::from(num) + u64::from(self.den);
        let whole = crate::product::wrapping_mul_i64(self.quotient, i64::from(num));
        // From one num to the next, 2·raw·num + den grows by
        // 4·raw = 2·den·(2·quotient) + 4·rest, with 4·rest < 4·den: the
        // quotient grows by 2·quotient and 0 or 1 more.
        let step_rest = 4 * u64::from(self.rest);
        let carry = u64::from(step_rest >= den2);
        Some(RatioWalk {
            // start/den2 < num + 1 (as rest < den): the cast keeps it.
            value: whole.wrapping_add((start / den2) as i64),
            // Below den2 ≤ 2^30.
            rest: (start % den2) as u32,
            step: self.quotient.wrapping_mul(2).wrapping_add(carry as i64),
            step_rest: (step_rest - carry * den2) as u32,
            den2: den2 as u32,
        })
    }

    /// `raw·num/den` rounded to nearest (ties up), exactly.
    pub(crate) fn nearest(self, num: u32) -> i128 {
        if self.den == 0 {
            return 0;
        }
        // The 32-bit form: 2·rest·num + den and 2·den fit u32. With
        // num ≤ den the result lies between 0 and raw, so it fits i64
        // and the products modulo 2^64 are exact.
        let small = self
            .rest
            .checked_mul(num)
            .and_then(|x| x.checked_mul(2))
            .and_then(|x| x.checked_add(self.den))
            .zip(self.den.checked_mul(2));
        if let Some((x, den2)) = small
            && num <= self.den
            && let Some(den2) = core::num::NonZeroU32::new(den2)
        {
            let whole = crate::product::wrapping_mul_i64(self.quotient, i64::from(num));
            return i128::from(whole.wrapping_add(i64::from(x / den2)));
        }
        // Any other `num`: raw·num/den at full width (raw·num < 2^95).
        let den = i128::from(self.den);
        let raw = i128::from(self.quotient) * den + i128::from(self.rest);
        div_round(raw * i128::from(num), den)
    }
}

/// [`RawRatio::nearest`] along `num`, `num + 2`, …: the value
/// `⌊(2·raw·num + den)/(2·den)⌋` and the rest of that division, moved on
/// by the exact step of `4·raw` each time (a draw's column terms along a
/// run of pixels, where each `nearest` was a 64-bit product and a
/// division). Equal to `nearest` at every step, bit for bit; the tests
/// check it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RatioWalk {
    value: i64,
    /// Below `den2`.
    rest: u32,
    step: i64,
    /// Below `den2`.
    step_rest: u32,
    /// `2·den`, below `2^30`: `rest + step_rest` fits.
    den2: u32,
}

impl RatioWalk {
    /// `raw·num/den` rounded, at the current `num`: the raw bits of the
    /// term (as [`RawRatio::nearest`], which is at most `|raw|` for
    /// `num ≤ den`).
    pub(crate) fn value(&self) -> i64 {
        self.value
    }

    /// On to `num + 2`. The value stays within `|raw|` while `num ≤ den`
    /// (a walk past its last pixel only wraps, and is not read).
    #[inline]
    pub(crate) fn advance(&mut self) {
        let rest = self.rest + self.step_rest;
        let carry = rest >= self.den2;
        self.rest = if carry { rest - self.den2 } else { rest };
        self.value = self
            .value
            .wrapping_add(self.step)
            .wrapping_add(i64::from(carry));
    }
}

/// `value·num/den` for one `value` and `den` and many `num`, equal to
/// [`Real::saturating_mul_ratio`] bit for bit: for fixed point the wide
/// division by `den` is done once ([`RawRatio`]); floating point divides at
/// each use, as that method does. Sixteen bytes for fixed point, whatever
/// the width; a per-pixel draw holds three (its column components), and so
/// does a lit row's shading state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum MulRatio<S> {
    /// A fixed-point value, split by `den`.
    Fixed(RawRatio),
    /// A floating-point value and `den`.
    Float(S, u32),
}

impl<S: Real> MulRatio<S> {
    /// Prepares `value·num/den`.
    pub(crate) fn new(value: S, den: u32) -> Self {
        match value.raw_bits() {
            Some(raw) => Self::Fixed(RawRatio::new(raw, den)),
            None => Self::Float(value, den),
        }
    }

    /// A fixed-point ratio's [`RatioWalk`] from `num` ([`RawRatio::walk_from`]):
    /// where its value fits the format, it is [`MulRatio::saturating_at`]
    /// at each step. Floating point has none.
    pub(crate) fn walk_from(&self, num: u32) -> Option<RatioWalk> {
        match *self {
            Self::Fixed(split) => split.walk_from(num),
            Self::Float(..) => None,
        }
    }

    /// `value·num/den`, as [`Real::saturating_mul_ratio`].
    #[inline]
    pub(crate) fn saturating_at(&self, num: u32) -> S {
        match *self {
            Self::Fixed(split) => i64::try_from(split.nearest(num))
                .ok()
                .and_then(S::checked_from_raw_bits)
                // A result beyond the format (`num > den`): the method,
                // which saturates, on the value the split came from.
                .unwrap_or_else(|| {
                    S::checked_from_raw_bits(split.raw())
                        .map_or(S::ZERO, |value| value.saturating_mul_ratio(num, split.den))
                }),
            Self::Float(value, den) => value.saturating_mul_ratio(num, den),
        }
    }
}

/// Whether quotients by a divisor used more than once go by its
/// [`Reciprocal`]: on a core without a 64-bit divide, as [`DivRem`]'s
/// narrow path. A 64-bit core's divide instruction is the faster there
/// (the host's `i12f20` frame of `scenes/tradeoff/fine.toml`, when it was
/// per pixel, took 47 ms by reciprocals against 39 ms by `idiv`).
const RECIPROCAL_DIVISION: bool = cfg!(not(target_pointer_width = "64"));

/// `⌊u/d⌋` by multiplication, for one divisor `d` and many `u` with a
/// quotient below `2^32`: Möller and Granlund's division by an invariant
/// integer (*Improved division by invariant integers*, IEEE Trans.
/// Computers 60(2), 2011, algorithm 4), with `d` normalized (top bit set)
/// and its reciprocal `v = ⌊(2^64 − 1)/d⌋ − 2^32` found once, by a 64/32
/// division or, on a core without a divide instruction, by Newton's
/// method ([`newton_inverse`]). A quotient then takes one 32 × 32 → 64-bit
/// product and two corrections: exact, and there a fraction of long
/// division's two software divisions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Reciprocal {
    /// `d·2^shift`, in `[2^31, 2^32)`.
    normalized: u32,
    shift: u32,
    /// `⌊(2^64 − 1)/normalized⌋ − 2^32`.
    inverse: u32,
}

impl Reciprocal {
    /// The reciprocal of `d`.
    pub(crate) fn new(d: core::num::NonZeroU32) -> Self {
        let shift = leading_zeros_u32(d.get());
        let normalized = d.get() << shift;
        let inverse = if DIVISION_BY_NEWTON {
            newton_inverse(normalized)
        } else {
            divided_inverse(normalized)
        };
        Self {
            normalized,
            shift,
            inverse,
        }
    }

    /// `⌊u/d⌋`, or `None` where it is `2^32` or more.
    #[inline]
    pub(crate) fn quotient(self, u: u64) -> Option<u32> {
        // u < d·2^32 iff the quotient fits; then u·2^shift < 2^64.
        if (u >> 32) >= u64::from(self.normalized >> self.shift) {
            return None;
        }
        // u·2^shift in 32-bit words (shift < 32): a 64-bit shift by a
        // variable amount is a library call on a Cortex-M0.
        let (high, low) = ((u >> 32) as u32, u as u32);
        let u1 = (high << self.shift) | low.checked_shr(32 - self.shift).unwrap_or(0);
        let u0 = low << self.shift;
        let u = (u64::from(u1) << 32) | u64::from(u0);
        // ⟨q1, q0⟩ = v·u1 + ⟨u1, u0⟩ (modulo 2^64, as the algorithm's
        // two-word sum; it does not wrap for u1 < d).
        let estimate = crate::product::mul_u32(self.inverse, u1).wrapping_add(u);
        let (mut q1, q0) = (((estimate >> 32) as u32).wrapping_add(1), estimate as u32);
        // Both corrections modulo 2^32, as in the algorithm.
        let mut r = u0.wrapping_sub(q1.wrapping_mul(self.normalized));
        if r > q0 {
            q1 = q1.wrapping_sub(1);
            r = r.wrapping_add(self.normalized);
        }
        if r >= self.normalized {
            q1 = q1.wrapping_add(1);
        }
        Some(q1)
    }
}

/// Whether 64/32-bit divisions go by a [`Reciprocal`] found by Newton's
/// method ([`newton_inverse`]): on a core without a divide instruction
/// ([`crate::product::ARMV6_M`]), where each of [`div_u64_by_u32_long`]'s
/// two 32-bit divisions is a library routine of about 190 instructions
/// (its leading-zero counts are calls too) and Newton's method takes a
/// table lookup and five 32 × 32 → 64-bit products, each four `muls`.
const DIVISION_BY_NEWTON: bool = crate::product::ARMV6_M;

/// `x.leading_zeros()`, inline on a core without a count-leading-zeros
/// instruction ([`crate::product::ARMV6_M`]), where the library's
/// `__clzsi2` is a call of about 38 instructions: three halving steps and
/// a table of the top four bits, about 14.
#[inline]
fn leading_zeros_u32(x: u32) -> u32 {
    if crate::product::ARMV6_M {
        leading_zeros_by_halving(x)
    } else {
        x.leading_zeros()
    }
}

/// [`leading_zeros_u32`]'s steps, on every core (the tests').
#[inline]
fn leading_zeros_by_halving(x: u32) -> u32 {
    /// Leading zeros of each 4-bit value (4 for zero).
    const NIBBLE: [u8; 16] = [4, 3, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0];
    let (mut x, mut zeros) = (x, 0);
    for width in [16, 8, 4] {
        if x >> (32 - width) == 0 {
            zeros += width;
            x <<= width;
        }
    }
    // x >> 28 < 16: in the table. Zero counts 28 + 4 = 32.
    zeros + u32::from(NIBBLE[(x >> 28) as usize])
}

/// [`leading_zeros_u32`] of a `u64`.
#[inline]
fn leading_zeros_u64(x: u64) -> u32 {
    match (x >> 32) as u32 {
        0 => 32 + leading_zeros_u32(x as u32),
        high => leading_zeros_u32(high),
    }
}

/// `x << n` for `n < 64`, in 32-bit words: a 64-bit shift by a variable
/// amount is a library call on a Cortex-M0 (about 20 instructions).
#[inline]
fn shl_u64(x: u64, n: u32) -> u64 {
    let (high, low) = ((x >> 32) as u32, x as u32);
    let (high, low) = match n {
        0 => (high, low),
        1..32 => ((high << n) | (low >> (32 - n)), low << n),
        _ => (low.checked_shl(n - 32).unwrap_or(0), 0),
    };
    (u64::from(high) << 32) | u64::from(low)
}

/// `(2^64 − 1) − 2^32·d = (2^32 − 1 − d)·2^32 + (2^32 − 1)` for a
/// normalized `d`: the inverse `⌊(2^64 − 1)/d⌋ − 2^32` is this over `d`,
/// below `2^32` as the numerator is below `d·2^32` (`d ≥ 2^31`).
fn inverse_numerator(d: u32) -> u64 {
    (u64::from(!d) << 32) | u64::from(u32::MAX)
}

/// `⌊(2^64 − 1)/d⌋ − 2^32` for a normalized `d ∈ [2^31, 2^32)` (below
/// `2^32`), by one 64/32-bit long division.
fn divided_inverse(d: u32) -> u32 {
    div_u64_by_u32_long(inverse_numerator(d), d).0
}

/// The start of [`newton_inverse`]: `v/2^16` at the middle of each 1/256
/// of `[2^31, 2^32)`, `round(2^16·(512/(256 + i + ½) − 1))`, within about
/// `2^−9` of every `v/2^32` in its interval (`v` is below `2^32`, so the
/// largest entry, `i = 0`, is below `2^16`).
const INVERSE_SEEDS: [u16; 256] = {
    let mut seeds = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        // 2^16·(1024/m2 − 1) with m2 = 2·(256 + i) + 1, rounded.
        let m2 = 2 * (256 + i as u64) + 1;
        let numerator = (1u64 << 26) - (1u64 << 16) * m2;
        // At most 2^16·511/513 < 2^16: the cast keeps it.
        seeds[i] = ((2 * numerator + m2) / (2 * m2)) as u16;
        i += 1;
    }
    seeds
};

/// [`divided_inverse`] without a division: Newton's iteration for
/// `y = 2^64/d` (`v = y − 2^32`), `y′ = y + y·e/2^64` with the residual
/// `e = 2^64 − d·y`, twice from [`INVERSE_SEEDS`], each step truncated;
/// then the exact correction. Checked for every normalized `d` (the
/// ignored test `newton_inverse_is_exact_for_every_divisor`): the two
/// steps end 0 to 3 below `v`, `|e|` stays below `2^56`, and the first
/// step falls below zero only for `d` within `2^12` of `2^32` (clamped
/// to 0, the second then starts from `y = 2^32`).
fn newton_inverse(d: u32) -> u32 {
    use crate::product::mul_u32;
    // 2^32 − d, in [1, 2^31].
    let complement = u64::from(d.wrapping_neg());
    let step = |v: u32| -> u32 {
        // e = (2^32 − d)·2^32 − d·v, modulo 2^64: the true |e| < 2^56.
        let e = (complement << 32).wrapping_sub(mul_u32(d, v)) as i64;
        // y·e/2^64 = e/2^32 + v·e/2^64, from e's top 32 bits (|high| <
        // 2^24): v·|high| < 2^56 fits.
        let high = e >> 32;
        let scaled = mul_u32(v, high.unsigned_abs() as u32) as i64;
        let scaled = if high < 0 { -scaled } else { scaled };
        let next = i64::from(v) + high + (scaled >> 32);
        // Newton's step for a reciprocal lands at or below it, truncated
        // too, so below 2^32; below zero only in the first step near
        // d = 2^32, then clamped. A sign test, where a two-sided clamp was
        // a tenth of this function on a Cortex-M0.
        if next < 0 { 0 } else { next as u32 }
    };
    let seed = INVERSE_SEEDS[((d >> 23) & 0xff) as usize];
    let mut v = step(step(u32::from(seed) << 16));
    // The exact inverse is the v with 0 ≤ (2^64 − 1) − (2^32 + v)·d < d.
    // The estimate is at most the inverse, so the rest is not negative
    // (modulo 2^64: a larger estimate, which the check rules out, would
    // wrap and fall to the long division below).
    let mut rest = inverse_numerator(d).wrapping_sub(mul_u32(v, d));
    for _ in 0..4 {
        if rest < u64::from(d) {
            return v;
        }
        let Some(next) = v.checked_add(1) else {
            break;
        };
        v = next;
        rest -= u64::from(d);
    }
    divided_inverse(d)
}

/// A divisor prepared for several [`Real::checked_mul_div`]s by it, equal
/// to that method bit for bit: in a 32-bit fixed-point format it divides
/// by its [`Reciprocal`] where the product and the quotient fit (every
/// division of a render), and anything else by the method itself. Only on
/// cores without a 64-bit divide ([`RECIPROCAL_DIVISION`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Divisor<S> {
    den: S,
    /// The reciprocal of `|den|`'s raw value (its sign is `den`'s).
    reciprocal: Option<Reciprocal>,
}

impl<S: Real> Divisor<S> {
    /// Prepares `den` (one division, for a fixed-point divisor).
    #[inline]
    pub(crate) fn new(den: S) -> Self {
        Self::with_reciprocal(den, RECIPROCAL_DIVISION)
    }

    /// Whether the format divides by reciprocals at all: 32-bit fixed
    /// point. A 16-bit format's products and quotients fit 32 bits, whose
    /// one division is cheaper than a reciprocal's 64/32 one; a 64-bit
    /// format's raw values do not fit 32 bits. A constant, so that other
    /// formats compile none of it, even where the optimizer outlines a
    /// caller.
    const FORMAT_USES_RECIPROCALS: bool = S::FORMAT.is_fixed() && S::FORMAT.bits() == 32;

    /// Prepares `den`, by its reciprocal if `reciprocal` (the tests take
    /// that path on every core) and the format uses them.
    #[inline]
    fn with_reciprocal(den: S, reciprocal: bool) -> Self {
        let wanted = reciprocal && Self::FORMAT_USES_RECIPROCALS;
        let reciprocal = den.raw_bits().filter(|_| wanted).and_then(|raw| {
            let magnitude = u32::try_from(raw.unsigned_abs()).ok()?;
            core::num::NonZeroU32::new(magnitude).map(Reciprocal::new)
        });
        Self { den, reciprocal }
    }

    /// `value · num / den`, as [`Real::checked_mul_div`] computes it.
    #[inline]
    pub(crate) fn checked_mul_div(&self, value: S, num: S) -> Option<S> {
        if Self::FORMAT_USES_RECIPROCALS
            && let Some(reciprocal) = self.reciprocal
            && let (Some(a), Some(b)) = (value.raw_bits(), num.raw_bits())
            && let (Ok(a), Ok(b)) = (i32::try_from(a), i32::try_from(b))
        {
            // Raw units, as the method: (a·b)/den, truncated toward zero.
            let product = crate::product::wide_mul_i32(a, b);
            if let Some(q) = reciprocal.quotient(product.unsigned_abs()) {
                let q = i64::from(q);
                let q = if (product < 0) != (self.den < S::ZERO) {
                    -q
                } else {
                    q
                };
                return S::checked_from_raw_bits(q);
            }
        }
        value.checked_mul_div(num, self.den)
    }
}

/// A ray's length `⌊√radicand⌋` ([`Real::clamped_sqrt`]) prepared for the
/// quotients `value·W/length` of its components, equal to
/// [`Real::checked_mul_div`]`(value, W, length)` bit for bit. On a core
/// that takes roots by Newton's method ([`ROOTS_BY_NEWTON`]), in a 32-bit
/// format, a quotient starts from the root's own reciprocal and is made
/// exact by its remainder ([`RootInverse::quotient`]): no reciprocal of
/// its own, which cost a lit pixel on a Cortex-M0 about 130 instructions,
/// and three quotients of about 60 where each was 110. Elsewhere, and
/// where that does not settle, the method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RootDivisor<S> {
    length: S,
    inverse: Option<RootInverse>,
}

/// A root `⌊√x⌋` and the reciprocal it was found from
/// ([`floor_sqrt_u64_and_inverse`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct RootInverse {
    root: u32,
    /// `≈ 2^63/√(x·2^even)`.
    g: u32,
    even: u32,
}

impl<S: Real> RootDivisor<S> {
    /// Whether a 32-bit format takes its quotients from the root's own
    /// reciprocal here: a constant, so that no other format or core
    /// compiles it.
    const BY_INVERSE: bool = ROOTS_BY_NEWTON && S::FORMAT.is_fixed() && S::FORMAT.bits() == 32;

    /// The root of `radicand`, prepared.
    #[inline]
    pub(crate) fn new(radicand: S) -> Self {
        if Self::BY_INVERSE
            && let Some(divisor) = Self::by_inverse(radicand)
        {
            return divisor;
        }
        Self {
            length: radicand.clamped_sqrt(),
            inverse: None,
        }
    }

    /// [`RootDivisor::new`] by Newton's root and its reciprocal, on every
    /// core (the tests'): `None` where the root is not Newton's (a
    /// radicand below `2^32` in raw units, a 64-bit format) or one the
    /// method saturates.
    fn by_inverse(radicand: S) -> Option<Self> {
        let frac = u32::from(S::FORMAT.frac_bits()?);
        let raw = radicand.raw_bits().filter(|_| S::FORMAT.bits() == 32)?;
        let (root, g, even) = floor_sqrt_u64_and_inverse(root_radicand(raw, frac)?)?;
        let length = S::checked_from_raw_bits(i64::from(root))?;
        Some(Self {
            length,
            inverse: Some(RootInverse { root, g, even }),
        })
    }

    /// Whether the length is zero (every quotient `None`).
    #[inline]
    pub(crate) fn is_zero(&self) -> bool {
        self.length == S::ZERO
    }

    /// `value·W/length`, as `value.checked_mul_div(W, length)`.
    #[inline]
    pub(crate) fn checked_quotient(&self, value: S) -> Option<S> {
        let w = S::saturating_pow2(S::WORK_EXP);
        if Self::BY_INVERSE
            && let Some(inverse) = self.inverse
            && let Some(raw) = value.raw_bits()
            && let Some(frac) = S::FORMAT.frac_bits()
            && let Ok(scale) = u32::try_from(i32::from(frac) + S::WORK_EXP)
            && let Some(quotient) = inverse.quotient(raw, scale)
        {
            return S::checked_from_raw_bits(quotient);
        }
        value.checked_mul_div(w, self.length)
    }
}

impl RootInverse {
    /// `a·2^scale/root` truncated toward zero (the method's raw quotient,
    /// `W = 2^scale` raw), for `|a| < 2^32` and `scale ≤ 30`: an estimate
    /// from `g`, `a·g/2^(63 − even/2 − scale)`, within a few units (the
    /// reciprocal to `2^−26`, the root's floor to `2^−16`, a quotient
    /// below `2^32`), settled by the remainder. `None` where it does not
    /// settle in four steps.
    #[inline]
    fn quotient(self, a: i64, scale: u32) -> Option<i64> {
        use crate::product::mul_u32;
        let magnitude = u32::try_from(a.unsigned_abs()).ok()?;
        let k = 63u32
            .checked_sub(self.even / 2 + scale)
            .filter(|_| scale <= 30)?;
        // The product's top bits, in 32-bit words: a 64-bit shift by a
        // variable amount is a library call on a Cortex-M0.
        let product = mul_u32(magnitude, self.g);
        let (high, low) = ((product >> 32) as u32, product as u32);
        let mut q = match k {
            32..64 => high >> (k - 32),
            1..32 if high >> k == 0 => (high << (32 - k)) | (low >> k),
            _ => return None,
        };
        // |a|·2^scale < 2^62; q·root < 2^63.
        let (p, m) = (u64::from(magnitude) << scale, u64::from(self.root));
        let mut qm = mul_u32(q, self.root);
        for _ in 0..4 {
            if qm > p {
                q = q.checked_sub(1)?;
                qm -= m;
            } else if p - qm >= m {
                q = q.checked_add(1)?;
                qm += m;
            } else {
                let q = i64::from(q);
                return Some(if a < 0 { -q } else { q });
            }
        }
        None
    }
}

/// Clamps a wide value into the raw type.
fn saturate_raw<W: WideInt, R: RawInt>(x: W) -> R {
    x.narrow()
}

/// `a · 2^ea < b · 2^eb` for non-negative raw values, exactly.
fn scaled_lt_raw<R: RawInt>(a: R, ea: i32, b: R, eb: i32) -> bool {
    let (a, b): (i128, i128) = (a.into(), b.into());
    if a <= 0 || b <= 0 {
        return a < b;
    }
    // Compare the positions of the leading bits first; only equal
    // positions need the mantissas, and aligning them then cannot overflow.
    let top_a = i64::from(128 - a.leading_zeros()) + i64::from(ea);
    let top_b = i64::from(128 - b.leading_zeros()) + i64::from(eb);
    if top_a != top_b {
        return top_a < top_b;
    }
    if ea >= eb {
        (a << (ea - eb) as u32) < b
    } else {
        a < (b << (eb - ea) as u32)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use fixed::types::{I0F16, I8F8, I16F0, I16F16, I32F32};

    /// Marsaglia's xorshift64 from `seed`: the tests' reproducible inputs
    /// (the shading's tests' too).
    pub(crate) fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        }
    }

    #[test]
    fn float_root_is_the_integer_root() {
        let mut values = std::vec::Vec::new();
        for k in [
            0i64,
            1,
            2,
            3,
            1 << 15,
            1 << 26,
            1 << 31,
            3_037_000_498,
            3_037_000_499,
        ] {
            for d in -2..=2 {
                values.push((k * k).saturating_add(d).max(0));
            }
        }
        values.extend([
            i64::MAX,
            i64::MAX - 1,
            (1 << 62) - 1,
            1 << 62,
            1 << 53,
            (1 << 53) + 1,
        ]);
        let mut next = xorshift(0x2545_f491_4f6c_dd1du64);
        for _ in 0..200_000 {
            let seed = next();
            let x = (seed >> 1 >> (seed % 63)) as i64;
            values.push(x);
            // Squares and their neighbours at every magnitude.
            let k = x.isqrt();
            values.extend([k * k, k * k - 1, k * k + 2 * k]);
        }
        for x in values {
            let x = x.max(0);
            assert_eq!(floor_sqrt_by_float(x), x.isqrt(), "{x}");
            assert_eq!(i64::from(floor_sqrt_u64(x as u64)), x.isqrt(), "{x}");
            assert_eq!(x.floor_sqrt(), x.isqrt(), "{x}");
        }
        assert_eq!((-5i64).floor_sqrt(), 0);
        assert_eq!((-5i128).floor_sqrt(), 0);
    }

    #[test]
    fn karatsubas_roots_and_remainders_are_exact_over_the_whole_width() {
        let mut next = xorshift(0x6a09_e667_f3bc_c908u64);
        let mut values: std::vec::Vec<u64> = std::vec![0, 1, 2, 3, u64::MAX, u64::MAX - 1];
        for bits in 0..32u32 {
            for r in [(1u64 << bits) - 1, 1 << bits, (1 << bits) + 1] {
                values.extend([r * r - u64::from(r > 0), r * r, r * r + 2 * r]);
            }
        }
        let top = u64::MAX.isqrt();
        values.extend([top * top, top * top - 1, top * top + 2 * top]);
        for _ in 0..200_000 {
            let x = next() >> (next() % 64);
            let k = x.isqrt();
            values.extend([x, k * k, k * k + 2 * k]);
        }
        for x in values {
            let root = x.isqrt();
            assert_eq!(u64::from(floor_sqrt_u64(x)), root, "{x}");
            if let Ok(small) = u32::try_from(x) {
                let (r, rest) = sqrt_rem_u32(small);
                assert_eq!(
                    (u64::from(r), u64::from(rest)),
                    (root, x - root * root),
                    "{x}"
                );
            }
            if x >= 1 << 62 {
                assert_eq!(sqrt_rem_64(x), Some((root, x - root * root)), "{x}");
            }
        }
        // Unnormalized inputs are refused, not answered wrong.
        assert_eq!(sqrt_rem_128(1 << 64), None);
        // The full u128 width too (the renderer's values are below 2^127).
        for x in [u128::MAX, u128::MAX - 1, 1 << 127, (1 << 126) - 1, 1 << 126] {
            assert_eq!(u128::from(floor_sqrt_by_karatsuba(x)), x.isqrt(), "{x}");
        }
        let r = u128::from(u64::MAX);
        for x in [r * r, r * r - 1, (r - 1) * (r - 1), (r - 1) * (r - 1) - 1] {
            assert_eq!(u128::from(floor_sqrt_by_karatsuba(x)), x.isqrt(), "{x}");
        }
    }

    #[test]
    fn wide_products_are_the_widened_products() {
        // Every width's extremes: the largest magnitudes each can form.
        for (a, b) in [
            (i16::MIN, i16::MIN),
            (i16::MIN, i16::MAX),
            (i16::MAX, -1),
            (0, 7),
        ] {
            assert_eq!(a.wide_product(b), i64::from(a) * i64::from(b), "{a}·{b}");
        }
        for (a, b) in [
            (i32::MIN, i32::MIN),
            (i32::MIN, i32::MAX),
            (i32::MAX, -1),
            (-3, 5),
        ] {
            assert_eq!(a.wide_product(b), i64::from(a) * i64::from(b), "{a}·{b}");
        }
        for (a, b) in [
            (i64::MIN, i64::MIN),
            (i64::MIN, i64::MAX),
            (i64::MAX, -1),
            (-3, 5),
        ] {
            assert_eq!(a.wide_product(b), i128::from(a) * i128::from(b), "{a}·{b}");
        }
    }

    #[test]
    fn narrow_division_is_the_64_bit_division() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15u64);
        let edges = [
            0i64,
            1,
            -1,
            2,
            0xffff,
            0x1_0000,
            0x7fff_ffff,
            0x8000_0000,
            0xffff_ffff,
            0x1_0000_0000,
            i64::MAX,
            i64::MIN,
            i64::MIN + 1,
        ];
        let mut pairs: std::vec::Vec<(i64, i64)> = std::vec::Vec::new();
        for &n in &edges {
            for &d in &edges {
                pairs.push((n, d));
                pairs.push((n.wrapping_neg(), d));
                pairs.push((n, d.wrapping_neg()));
            }
        }
        for _ in 0..200_000 {
            let (a, b) = (next(), next());
            // Every divisor width and quotient width, both signs.
            let d = (b >> (b % 64)) as i64;
            let n = (a >> (a % 64)) as i64;
            pairs.push((n, d));
            // A quotient just below and just above 2^32 for this divisor.
            let d32 = i64::from(b as u32 | 1);
            pairs.push((d32.wrapping_mul(0xffff_ffff) + (a % 7) as i64, d32));
            pairs.push((d32.wrapping_mul(0x1_0000_0000), -d32));
        }
        let mut narrow = 0;
        for (n, d) in pairs {
            let exact = n.checked_div(d).zip(n.checked_rem(d));
            match div_rem_narrow_64(n, d) {
                Some(qr) => {
                    narrow += 1;
                    assert_eq!(Some(qr), exact, "{n} / {d}");
                }
                // Left to the 64-bit division only when it does not fit.
                None => assert!(
                    d.unsigned_abs() > u64::from(u32::MAX)
                        || n.checked_div(d).is_none_or(|q| q.unsigned_abs() >= 1 << 32),
                    "{n} / {d}"
                ),
            }
            assert_eq!(n.div_rem(d), exact, "{n} / {d}");
        }
        assert!(narrow > 100_000);
    }

    #[test]
    fn both_128_bit_roots_are_the_integer_root() {
        let mut next = xorshift(0x1319_8a2e_0370_7344u64);
        let mut values: std::vec::Vec<u128> = std::vec::Vec::new();
        // Squares and their neighbours at every width, and the ends.
        for bits in 0..64u32 {
            for r in [(1u128 << bits) - 1, 1 << bits, (1 << bits) + 1] {
                let sq = r * r;
                values.extend([sq.saturating_sub(1), sq, sq + 1]);
            }
        }
        values.extend([0, 1, u128::from(u64::MAX), i128::MAX as u128]);
        let r = (i128::MAX as u128).isqrt();
        values.extend([r * r, r * r - 1, (r - 1) * (r - 1) + 1]);
        for _ in 0..200_000 {
            let (a, b) = (next(), next());
            let x = ((u128::from(a) << 64) | u128::from(b)) >> (1 + a % 127);
            let root = x.isqrt();
            values.extend([x, root * root, (root * root).saturating_sub(1)]);
        }
        for x in values.into_iter().filter(|&x| x <= i128::MAX as u128) {
            assert_eq!(u128::from(floor_sqrt_by_karatsuba(x)), x.isqrt(), "{x}");
            assert_eq!(u128::from(floor_sqrt_128_by_float(x)), x.isqrt(), "{x}");
            // The error analysis: settling takes a step or two, not a walk.
            if x >= 1 << 63 {
                let estimate = u128::from(root_estimate_128(x));
                assert!(estimate.abs_diff(x.isqrt()) <= 2, "{x}: {estimate}");
            }
        }
    }

    #[test]
    fn narrow_128_bit_division_is_the_128_bit_division() {
        let mut next = xorshift(0x243f_6a88_85a3_08d3u64);
        let edges = [
            0i128,
            1,
            2,
            0xffff_ffff,
            0x1_0000_0000,
            0x8000_0000_0000_0000,
            0xffff_ffff_ffff_ffff,
            i128::from(u64::MAX) + 1,
            i128::MAX,
            i128::MIN,
            i128::MIN + 1,
        ];
        let mut pairs = std::vec::Vec::new();
        let mut unsigned = std::vec::Vec::new();
        for &n in &edges {
            for &d in &edges {
                for (n, d) in [(n, d), (n.wrapping_neg(), d), (n, d.wrapping_neg())] {
                    pairs.push((n, d));
                    pairs.push((n.wrapping_sub(1), d.wrapping_add(1)));
                }
            }
        }
        for _ in 0..200_000 {
            let (a, b, c) = (next(), next(), next());
            // Every divisor width (one 32-bit digit or two), both signs.
            let d = i128::from((b >> (b % 64)) as i64);
            let n = ((i128::from(a) << 64) | i128::from(c)) >> (a % 128);
            pairs.push((n, d));
            // A quotient just below and at 2^64 for this divisor.
            let d63 = i128::from((b >> 1) | 1);
            pairs.push((d63 * i128::from(u64::MAX) + i128::from(c) % d63, d63));
            pairs.push((d63 << 64, -d63));
            // Unsigned: a divisor of 64 bits just above the numerator's top
            // digits (the estimate's clamp and its correction loop).
            let top = u128::from(b | (1 << 63));
            let d = (top + 1).min(u128::from(u64::MAX));
            unsigned.push(((top << 64) | u128::from(c), d as u64));
            unsigned.push(((d << 64) - 1 - u128::from(c % 7), d as u64));
        }
        // The unsigned division, wherever its precondition holds.
        let check_unsigned = |un: u128, ud: u128| {
            if let Ok(ud64) = u64::try_from(ud)
                && ud64 > 0
                && (un >> 64) < ud
            {
                let quotient = ((un / ud) as u64, (un % ud) as u64);
                assert_eq!(div_u128_by_u64(un, ud64), quotient, "{un} / {ud}");
            }
        };
        for (un, ud) in unsigned {
            check_unsigned(un, u128::from(ud));
        }
        let mut narrow = 0;
        for (n, d) in pairs {
            let exact = n.checked_div(d).zip(n.checked_rem(d));
            check_unsigned(n.unsigned_abs(), d.unsigned_abs());
            match div_rem_narrow_128(n, d) {
                Some(qr) => {
                    narrow += 1;
                    assert_eq!(Some(qr), exact, "{n} / {d}");
                }
                None => assert!(
                    d.unsigned_abs() > u128::from(u64::MAX)
                        || n.checked_div(d).is_none_or(|q| q.unsigned_abs() >= 1 << 64),
                    "{n} / {d}"
                ),
            }
            assert_eq!(n.div_rem(d), exact, "{n} / {d}");
        }
        assert!(narrow > 200_000);
    }

    #[test]
    fn f32_powers_of_two_are_the_f64_ones() {
        for exp in -126..=127 {
            assert_eq!(pow2_f32(exp), pow2_f64(exp) as f32, "2^{exp}");
        }
        // Clamped to the normal exponents, as pow2_f64 is to its own.
        assert_eq!(pow2_f32(-500), pow2_f32(-126));
        assert_eq!(pow2_f32(500), pow2_f32(127));
    }

    #[test]
    fn the_f32_product_filter_decides_only_as_the_exact_comparison() {
        let exact = |a: f32, b: f32, c: f32, d: f32| {
            f64::from(a) * f64::from(b) < f64::from(c) * f64::from(d)
        };
        let mut bits = xorshift(0x9e37_79b9_7f4a_7c15u64);
        let mut next = || (bits() >> 40) as f32 / (1u32 << 24) as f32 - 0.5;
        let (mut decided, mut left) = (0, 0);
        for scale_exp in [-140, -101, -100, -60, -1, 0, 40, 50, 51, 63] {
            // Products below the filter's floor at −140 and −101; near
            // f32::MAX's square root and past 2^100 at 51 and 63.
            let scale = pow2_f64(scale_exp) as f32;
            for _ in 0..20_000 {
                let (a, b) = (next() * scale, next() * scale);
                // c·d within a few units of 2^−24 of a·b, or anywhere.
                let (c, d) = if next() < 0.0 {
                    let k = (next() * 64.0) as i32;
                    (a * (1.0 + k as f32 * pow2_f32(-23)), b)
                } else {
                    (next() * scale, next() * scale)
                };
                let want = exact(a, b, c, d);
                assert_eq!(
                    f32_product_lt(a, b, c, d),
                    want,
                    "{a:e}·{b:e} < {c:e}·{d:e}"
                );
                match f32_product_filter(a, b, c, d) {
                    Some(got) => {
                        decided += 1;
                        assert_eq!(got, want, "{a:e}·{b:e} < {c:e}·{d:e}");
                    }
                    None => left += 1,
                }
            }
        }
        // Clear cases are decided (or the filter saves nothing), ties not.
        assert!(
            decided > 60_000 && left > 10_000,
            "{decided} decided, {left} left"
        );
        assert_eq!(f32_product_filter(0.1, 0.3, 0.3, 0.1), None);
        assert_eq!(f32_product_filter(1.0, 2.0, 3.0, 1.0), Some(true));
        // Large products are decided; an overflowing one, NaN and
        // infinity go to the exact comparison.
        let big = pow2_f32(60);
        assert_eq!(f32_product_filter(big, big, 2.0 * big, big), Some(true));
        assert_eq!(f32_product_filter(f32::MAX, 2.0, 1.0, 1.0), None);
        assert_eq!(f32_product_filter(f32::MAX, 2.0, f32::MAX, 1.0), None);
        assert!(!f32_product_lt(f32::MAX, 2.0, f32::MAX, 1.0));
        assert_eq!(f32_product_filter(f32::NAN, 1.0, 1.0, 1.0), None);
        assert_eq!(f32_product_filter(1.0, 1.0, f32::NAN, 1.0), None);
        assert!(!f32_product_lt(f32::NAN, 1.0, 1.0, 1.0));
        assert!(f32_product_lt(1.0, 1.0, f32::INFINITY, 1.0));
        let tiny = pow2_f32(-60);
        assert_eq!(f32_product_filter(tiny, tiny, 0.0, 0.0), None);
    }

    #[test]
    fn the_f32_filter_decides_only_what_the_exact_test_decides_alike() {
        // The exact Δ of the f64 fallback: f32 squares are exact in f64,
        // and so is their sum but for 2^−53 relative.
        let exact = |r: f32, p: [f32; 3]| {
            let sq = |x: f32| f64::from(x) * f64::from(x);
            sq(r) - (sq(p[0]) + sq(p[1]) + sq(p[2]))
        };
        let mut bits = xorshift(0x2545_f491_4f6c_dd1du64);
        let mut next = || (bits() >> 40) as f32 / (1u32 << 24) as f32;
        let (mut misses, mut hits) = (0, 0);
        for scale_exp in [-140, -126, -100, -60, -20, -1, 0, 40, 63] {
            let scale = pow2_f64(scale_exp) as f32;
            for _ in 0..20_000 {
                let r = (0.25 + next()) * scale;
                let dir = [next() - 0.5, next() - 0.5, next() - 0.5];
                let len = libm::sqrtf(dir.iter().map(|d| d * d).sum::<f32>()).max(1e-3);
                // |p| at r·(1 + k·2^−24), k in −64..64: across the
                // boundary; or anywhere inside, for the roots.
                let at = if next() < 0.5 {
                    let k = (next() * 128.0) as i32 - 64;
                    r * (1.0 + k as f32 * pow2_f64(-24) as f32)
                } else {
                    r * next()
                };
                let p = dir.map(|d| d / len * at);
                let delta = exact(r, p);
                match f32_filtered_root(r, p) {
                    Filtered::Miss => {
                        misses += 1;
                        assert!(delta < 0.0, "r {r:e} p {p:?}");
                    }
                    Filtered::Hit(root) => {
                        hits += 1;
                        assert!(delta > 0.0, "r {r:e} p {p:?}");
                        // The root's error, as the analysis counts it
                        // along the normal (·√Δ/r), plus its own rounding.
                        let r2 = f64::from(r) * f64::from(r);
                        let along = libm::fabs(f64::from(root) - libm::sqrt(delta))
                            * libm::sqrt(delta)
                            / f64::from(r);
                        let bound = F32_FILTERED_DELTA_ERROR * r2 / f64::from(r)
                            + pow2_f64(-24) * f64::from(r);
                        assert!(along <= bound, "r {r:e} p {p:?}: {along:e} > {bound:e}");
                    }
                    Filtered::Unsure => {}
                }
            }
        }
        // Clear cases are decided, or the filter would save nothing.
        assert!(
            misses > 10_000 && hits > 10_000,
            "{misses} misses, {hits} hits"
        );
        assert_eq!(f32_filtered_root(0.5, [1.0, 0.0, 0.0]), Filtered::Miss);
        assert_eq!(f32_filtered_root(0.5, [0.3, 0.4, 0.0]), Filtered::Unsure);
        assert_eq!(f32_filtered_root(0.5, [0.0, 0.3, 0.0]), Filtered::Hit(0.4));
        // Saturated and non-finite values are left to the exact test.
        assert_eq!(
            f32_filtered_root(f32::MAX, [f32::MAX, 0.0, 0.0]),
            Filtered::Unsure
        );
        assert_eq!(
            f32_filtered_root(1.0, [f32::NAN, 0.0, 0.0]),
            Filtered::Unsure
        );
        assert_eq!(
            f32_filtered_root(f32::INFINITY, [f32::MAX, 0.0, 0.0]),
            Filtered::Unsure
        );
        assert_eq!(f32_filtered_root(f32::INFINITY, [0.0; 3]), Filtered::Unsure);
        // Below the floor: subnormal squares, left to the exact test.
        let tiny = pow2_f64(-60) as f32;
        assert_eq!(f32_filtered_root(tiny, [0.0; 3]), Filtered::Unsure);
    }

    #[test]
    fn working_magnitude_leaves_room_for_a_dot_product() {
        fn check<S: Real>() {
            let w = S::saturating_pow2(S::WORK_EXP);
            let w2 = w.saturating_mul_nearest(w);
            let three = w2.saturating_add(w2).saturating_add(w2);
            // Exact (not clamped): 3·W² is representable.
            assert_eq!(
                three.to_f64(),
                3.0 * w.to_f64() * w.to_f64(),
                "{}",
                S::FORMAT
            );
        }
        check::<I8F8>();
        check::<I0F16>();
        check::<I16F0>();
        check::<I16F16>();
        check::<I32F32>();
        check::<f32>();
        check::<f64>();
    }

    #[test]
    fn work_exp_per_format() {
        assert_eq!(I8F8::WORK_EXP, 2);
        assert_eq!(I16F16::WORK_EXP, 6);
        assert_eq!(I32F32::WORK_EXP, 14);
        assert_eq!(I0F16::WORK_EXP, -2);
        assert_eq!(I16F16::RELATIVE_RESOLUTION, pow2_f64(-22));
    }

    #[test]
    fn mul_rounds_to_nearest_and_saturates() {
        let half_ulp = I8F8::from_bits(1);
        assert_eq!(
            half_ulp.saturating_mul_nearest(I8F8::from_num(0.5)),
            I8F8::from_bits(1)
        ); // 0.5 ulp rounds up
        assert_eq!(I8F8::MAX.saturating_mul_nearest(I8F8::MAX), I8F8::MAX);
        assert_eq!(I8F8::MIN.saturating_mul_nearest(I8F8::MAX), I8F8::MIN);
        assert_eq!(I8F8::MIN.saturating_mul_nearest(I8F8::MIN), I8F8::MAX);
        assert_eq!(I32F32::MIN.saturating_mul_nearest(I32F32::MIN), I32F32::MAX);
    }

    #[test]
    fn scaled_diff_of_extremes_does_not_overflow() {
        let d = I16F16::MAX.saturating_scaled_diff(I16F16::MIN, 1);
        assert_eq!(d, I16F16::MAX); // (2^16 − ulp)/2 rounds up to 2^15, clamps
        let d = I16F16::MAX.saturating_scaled_diff(I16F16::MIN, 2);
        assert_eq!(d.to_f64(), 16384.0);
        let d = I16F16::MIN.saturating_scaled_diff(I16F16::MAX, 2);
        assert_eq!(d.to_f64(), -16384.0);
        // Scaling up saturates instead of wrapping.
        assert_eq!(
            I16F16::from_num(3).saturating_scaled_diff(I16F16::ZERO, -20),
            I16F16::MAX
        );
        assert_eq!(
            I16F16::from_num(-3).saturating_scaled_diff(I16F16::ZERO, -200),
            I16F16::MIN
        );
        assert_eq!(
            I16F16::from_num(3).saturating_scaled_diff(I16F16::ZERO, 200),
            I16F16::ZERO
        );
        let big = f32::MAX.saturating_scaled_diff(f32::MIN, 1);
        assert_eq!(big, f32::MAX);
    }

    #[test]
    fn floats_saturate_at_infinity_as_ieee_overflows() {
        // The trait's saturation for floats: IEEE 754's own, at ±∞, with
        // no clamp per operation; fixed point stops at MAX.
        assert_eq!(f32::MAX.saturating_add(f32::MAX), f32::INFINITY);
        assert_eq!(f32::MIN.saturating_sub(f32::MAX), f32::NEG_INFINITY);
        assert_eq!(f64::MAX.saturating_mul_nearest(2.0), f64::INFINITY);
        assert_eq!(f32::MAX.saturating_mul_ratio(3, 2), f32::INFINITY);
        assert_eq!(<f32 as Real>::saturating_pow2(200), f32::INFINITY);
        assert_eq!(I16F16::MAX.saturating_add(I16F16::MAX), I16F16::MAX);
        // Within the working magnitude (W = 1 for floats) nothing comes
        // near: 3·W² of a dot product is exact arithmetic's 3.
        let w = <f32 as Real>::saturating_pow2(f32::WORK_EXP);
        assert_eq!(
            w.saturating_mul_nearest(w)
                .saturating_add(w)
                .saturating_add(w),
            3.0
        );
    }

    #[test]
    fn reciprocal_quotients_are_the_divisions() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut divisors = std::vec![1u32, 2, 3, 7, 0xffff, 0x1_0000, 1 << 31, (1 << 31) + 1];
        divisors.extend([u32::MAX, u32::MAX - 1, (1 << 31) - 1]);
        for _ in 0..2_000 {
            // Every magnitude of divisor.
            let seed = next();
            divisors.push(((seed >> (seed % 32)) as u32).max(1));
        }
        for d in divisors {
            let reciprocal = Reciprocal::new(core::num::NonZeroU32::new(d).unwrap());
            let limit = u64::from(d) << 32; // the first u whose quotient is 2^32
            let mut numerators = std::vec![0, 1, u64::from(d) - 1, u64::from(d), limit - 1];
            numerators.extend([limit - u64::from(d), limit - u64::from(d) - 1]);
            for _ in 0..200 {
                let u = next() % limit;
                // Multiples of d and their neighbours: the corrections' edges.
                let k = u / u64::from(d) * u64::from(d);
                numerators.extend([u, k, k.saturating_sub(1), (k + 1).min(limit - 1)]);
            }
            for u in numerators {
                assert_eq!(
                    reciprocal.quotient(u),
                    Some((u / u64::from(d)) as u32),
                    "{u}/{d}"
                );
            }
            for u in [limit, limit + 1, u64::MAX] {
                assert_eq!(reciprocal.quotient(u), None, "{u}/{d}");
            }
        }
    }

    /// Normalized divisors at the seeds' interval edges, at both ends of
    /// the range, and at random.
    fn normalized_divisors() -> std::vec::Vec<u32> {
        let mut next = xorshift(0x5851_f42d_4c95_7f2d);
        let mut divisors = std::vec![1 << 31, (1 << 31) + 1, u32::MAX, u32::MAX - 1];
        for i in 0..256u32 {
            let start = (256 + i) << 23;
            divisors.extend([start, start + 1, start.wrapping_sub(1), start | 0x3f_ffff]);
        }
        // The first Newton step's clamp: within 2^12 of 2^32.
        divisors.extend((0..4096u32).map(|k| u32::MAX - k));
        divisors.extend((0..20_000).map(|_| next() as u32 | 1 << 31));
        divisors.retain(|&d| d >= 1 << 31);
        divisors
    }

    #[test]
    fn scaling_down_is_the_scaled_difference_from_zero() {
        macro_rules! check {
            ($T:ty, $bits:expr) => {{
                let mut next = xorshift(0x243f_6a88_85a3_08d3 ^ $bits);
                let mut raws = std::vec![0i64, 1, -1, 2, -2, 3, -3];
                raws.extend([i64::MAX >> (64 - $bits), i64::MIN >> (64 - $bits)]);
                raws.extend([
                    (i64::MAX >> (64 - $bits)) - 1,
                    (i64::MIN >> (64 - $bits)) + 1,
                ]);
                for _ in 0..400 {
                    let seed = next();
                    raws.push((seed as i64) >> (64 - $bits) >> (seed % $bits));
                }
                for raw in raws {
                    let x = <$T>::checked_from_raw_bits(raw).unwrap();
                    for shift in -70..=70 {
                        assert_eq!(
                            x.saturating_scale_down(shift),
                            x.saturating_scaled_diff(<$T>::ZERO, shift),
                            "{raw} >> {shift}"
                        );
                    }
                }
            }};
        }
        check!(I8F8, 16);
        check!(I0F16, 16);
        check!(I16F16, 32);
        check!(I16F0, 16);
        check!(I32F32, 64);
    }

    #[test]
    fn leading_zeros_are_counted() {
        let mut next = xorshift(0xb7e1_5162_8aed_2a6b);
        let mut values = std::vec![0u64, 1, u64::MAX, 1 << 32, (1 << 32) - 1];
        values.extend((0..64).flat_map(|k| [1u64 << k, (1u64 << k) - 1, (1u64 << k) + 1]));
        values.extend((0..10_000).map(|_| {
            let seed = next();
            seed >> (seed % 64)
        }));
        for x in values {
            assert_eq!(leading_zeros_u64(x), x.leading_zeros(), "{x:#x}");
            assert_eq!(
                leading_zeros_u32(x as u32),
                (x as u32).leading_zeros(),
                "{x:#x}"
            );
            let halving = leading_zeros_by_halving(x as u32);
            assert_eq!(halving, (x as u32).leading_zeros(), "{x:#x}");
        }
    }

    #[test]
    fn newtons_root_is_the_integer_root() {
        let mut next = xorshift(0x6a09_e667_f3bc_c908);
        let mut values = std::vec![
            1u64,
            2,
            3,
            4,
            u64::MAX,
            u64::MAX - 1,
            1 << 62,
            (1 << 62) - 1
        ];
        for k in 1..32u64 {
            // Squares and their neighbours, at every magnitude.
            let r = (1u64 << k) + k;
            values.extend([r * r, r * r - 1, r * r + 1]);
        }
        for _ in 0..200_000 {
            let seed = next();
            values.push(seed >> (seed % 64));
            let root = next() >> 32;
            values.extend([root * root, (root * root).wrapping_sub(1)]);
        }
        for x in values {
            let expected = (x != 0).then(|| x.isqrt() as u32);
            assert_eq!(floor_sqrt_u64_by_newton(x), expected, "{x}");
            assert_eq!(floor_sqrt_u64(x), x.isqrt() as u32, "{x}");
        }
        // Each seed's interval at both ends, and the top of the range.
        for j in 64..256u64 {
            for y in [j << 56, (j << 56) | ((1 << 56) - 1)] {
                assert_eq!(newton_root(y), Some(y.isqrt() as u32), "{y}");
            }
        }
        assert_eq!(newton_root(1 << 61), None);
    }

    /// Every top half `a` of a normalized `y`, with three low halves:
    /// about 5 min in release (`cargo test --release --lib -- --ignored
    /// every_top_half`).
    #[test]
    #[ignore = "exhaustive: run in release"]
    fn newton_root_is_exact_for_every_top_half() {
        for a in (1u64 << 30)..(1 << 32) {
            for low in [0, u64::from(u32::MAX), (a * 2_654_435_761) & 0xffff_ffff] {
                let y = (a << 32) | low;
                assert_eq!(newton_root(y), Some(y.isqrt() as u32), "{y}");
            }
        }
    }

    #[test]
    fn newtons_inverse_is_the_divided_inverse() {
        for d in normalized_divisors() {
            assert_eq!(newton_inverse(d), divided_inverse(d), "d = {d:#x}");
        }
        assert_eq!(divided_inverse(1 << 31), u32::MAX);
        assert_eq!(divided_inverse(u32::MAX), 1);
    }

    /// Every normalized divisor, 2^31 of them: about 20 s in release
    /// (`cargo test --release --lib -- --ignored every_divisor`).
    #[test]
    #[ignore = "exhaustive: run in release"]
    fn newton_inverse_is_exact_for_every_divisor() {
        for d in (1u32 << 31)..=u32::MAX {
            let exact = (u64::MAX / u64::from(d) - (1 << 32)) as u32;
            assert_eq!(newton_inverse(d), exact, "d = {d:#x}");
        }
    }

    #[test]
    fn division_by_reciprocal_is_the_64_bit_division() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        for _ in 0..200_000 {
            let (a, b) = (next(), next());
            // Every divisor width and quotient width.
            let d = (b >> (b % 32)) as u32;
            let n = a >> (a % 64);
            let expected = (d != 0 && n >> 32 < u64::from(d))
                .then(|| ((n / u64::from(d)) as u32, (n % u64::from(d)) as u32));
            assert_eq!(div_u64_by_reciprocal(n, d), expected, "{n} / {d}");
            if let Some(qr) = expected {
                assert_eq!(div_u64_by_u32(n, d), qr, "{n} / {d}");
                assert_eq!(div_u64_by_u32_long(n, d), qr, "{n} / {d}");
            }
        }
    }

    #[test]
    fn a_divisor_divides_as_checked_mul_div() {
        macro_rules! check {
            ($T:ty, $bits:expr) => {{
                let mut next = xorshift(0x2545_f491_4f6c_dd1d ^ $bits);
                let edge = |raw: i64| <$T>::checked_from_raw_bits(raw).unwrap();
                let extremes = [0, 1, -1, i64::MAX >> (64 - $bits), i64::MIN >> (64 - $bits)];
                let mut values: std::vec::Vec<$T> = extremes.iter().map(|&r| edge(r)).collect();
                for _ in 0..3_000 {
                    // Every magnitude, both signs, of the format's raw range.
                    let seed = next();
                    values.push(edge((seed as i64) >> (64 - $bits) >> (seed % $bits)));
                }
                for (i, &den) in values.iter().enumerate() {
                    let divisor = Divisor::with_reciprocal(den, true);
                    for k in 0..12 {
                        let a = values[(i * 7 + k * 13) % values.len()];
                        let b = values[(i * 11 + k * 5 + 3) % values.len()];
                        assert_eq!(
                            divisor.checked_mul_div(a, b),
                            a.checked_mul_div(b, den),
                            "{a:?}·{b:?}/{den:?}"
                        );
                        assert_eq!(
                            Divisor::new(den).checked_mul_div(a, b),
                            a.checked_mul_div(b, den)
                        );
                    }
                }
            }};
        }
        check!(I8F8, 16);
        check!(I0F16, 16);
        check!(I16F16, 32);
        check!(fixed::types::I11F21, 32);
        check!(fixed::types::I0F32, 32);
        check!(I32F32, 64);
        // Floats divide as the method does.
        for (a, b, d) in [(1.5f32, 2.0, 3.0), (1.0, 1.0, 0.0), (-2.0, 3.0, 7.0)] {
            assert_eq!(
                Divisor::new(d).checked_mul_div(a, b),
                a.checked_mul_div(b, d)
            );
        }
    }

    #[test]
    fn mul_ratio_is_exact_to_half_an_ulp() {
        let x = I8F8::from_bits(-32768);
        assert_eq!(x.saturating_mul_ratio(32767, 32768).to_bits(), -32767);
        assert_eq!(I16F16::MAX.saturating_mul_ratio(1, 2).to_bits(), 1 << 30);
        assert_eq!(
            I64F0::MAX.saturating_mul_ratio(32767, 32768).to_bits(),
            9_223_090_561_878_065_151
        );
        assert_eq!(I8F8::ONE.saturating_mul_ratio(1, 0), I8F8::ZERO);
        assert_eq!(3.0f32.saturating_mul_ratio(1, 3), 1.0);
    }

    /// `⌊(2·raw·num + den)/(2·den)⌋` at full width: the rounding the
    /// split form must reproduce.
    fn nearest_ratio(raw: i64, num: u32, den: u32) -> i128 {
        let (n, d) = (i128::from(raw) * i128::from(num), i128::from(den));
        (2 * n + d).div_euclid(2 * d)
    }

    #[test]
    fn the_split_ratio_is_the_wide_ratio_at_every_edge() {
        let raws = [
            i64::MIN,
            i64::MIN + 1,
            -(1 << 62) - 1,
            -(1 << 31),
            -257,
            -256,
            -255,
            -1,
            0,
            1,
            255,
            256,
            (1 << 31) - 1,
            1 << 62,
            i64::MAX - 1,
            i64::MAX,
        ];
        // The sample ratios' dens (2·cells up to 2·MAX_RESOLUTION), the
        // largest den of the 32-bit form, and beyond it.
        let dens = [
            1u32,
            2,
            3,
            256,
            1 << 15,
            46_340,
            1 << 16,
            (1 << 31) + 1,
            u32::MAX,
        ];
        let mut next = xorshift(0x5851_f42d_4c95_7f2d);
        let mut cases = 0;
        for &den in &dens {
            let mut nums = std::vec![
                0,
                1,
                2,
                den / 2,
                den.saturating_sub(1),
                den,
                den.saturating_add(1)
            ];
            nums.extend((0..8).map(|_| (next() as u32) % den.saturating_add(1)));
            nums.push(u32::MAX);
            let mut all_raws = raws.to_vec();
            all_raws.extend((0..16).map(|_| next() as i64 >> (next() % 64)));
            for &raw in &all_raws {
                let split = RawRatio::new(raw, den);
                for &num in &nums {
                    assert_eq!(
                        split.nearest(num),
                        nearest_ratio(raw, num, den),
                        "{raw}·{num}/{den}"
                    );
                    cases += 1;
                }
            }
        }
        assert!(cases > 3000);
        assert_eq!(RawRatio::new(5, 0).nearest(3), 0);
    }

    /// `check::<S>(next)` in each 32-bit split that the roots' reciprocal
    /// paths are tested in: the lit bench's `auto` formats (i5f27 now,
    /// i11f21 before), the 16-bit integer part, and the extremes either
    /// side.
    macro_rules! each_32_bit_split {
        ($check:ident, $next:expr) => {{
            use fixed::types::{I0F32, I5F27, I8F24, I11F21, I16F16, I20F12};
            [
                $check::<I5F27>($next),
                $check::<I11F21>($next),
                $check::<I16F16>($next),
                $check::<I8F24>($next),
                $check::<I20F12>($next),
                $check::<I0F32>($next),
            ]
        }};
    }

    /// The quotient by a root from the root's reciprocal is the method's
    /// steps' (root, quotient, fraction) wherever it answers, in 32-bit
    /// formats of every split, on shading-like terms (a cosine's dividend
    /// and radicand near `W` and `W²`) and on random raw values; and it
    /// answers for nearly all of the former.
    #[test]
    fn a_fraction_over_a_root_is_the_methods() {
        fn check<S: Real>(next: &mut impl FnMut() -> u64) -> (usize, usize) {
            let (mut answered, mut cases) = (0, 0);
            let w = S::saturating_pow2(S::WORK_EXP);
            let frac = S::FORMAT.frac_bits().map_or(0, u32::from);
            let shift = frac as i32 + S::WORK_EXP - 16;
            for k in 0..4000 {
                let bits = [next(), next()];
                let (a, c) = if k % 2 == 0 {
                    // cos = a·W/√c with c in [(1 − w)², 3/2]·W², a ≤ √c.
                    let [u, v] = bits.map(|x| (x >> 11) as f64 / (1u64 << 53) as f64);
                    let c = w.to_f64() * w.to_f64() * (0.01 + 1.49 * u);
                    (libm::sqrt(c) * v, c)
                } else {
                    let [a, c] = bits.map(|x| {
                        S::checked_from_raw_bits(i64::from(x as i32)).map_or(0.0, S::to_f64)
                    });
                    (a, c)
                };
                let [Some(a), Some(c)] = [a, c].map(S::checked_from_f64) else {
                    continue;
                };
                cases += 1;
                let expected = a
                    .checked_mul_div(w, c.clamped_sqrt())
                    .map(S::unit_fraction_q16);
                let (Some(ar), Some(cr)) = (a.raw_bits(), c.raw_bits()) else {
                    continue;
                };
                if let Some(fraction) = fraction_over_root(ar, cr, frac, shift) {
                    assert_eq!(Some(fraction), expected, "{}: {a:?}·W/√{c:?}", S::FORMAT);
                    answered += usize::from(k % 2 == 0);
                }
                assert_eq!(a.unit_fraction_over_root(c), expected);
            }
            (answered, cases)
        }
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        for (answered, cases) in each_32_bit_split!(check, &mut next) {
            assert!(cases > 3000, "{cases}");
            // Of the ~2000 cosine-like cases, nearly all are answered here
            // (the rest are fractions at 2^16 and roots below 2^16).
            assert!(answered > 1800, "{answered} of {cases}");
        }
    }

    /// A ray length's quotients from its root's reciprocal are the
    /// method's (the root and `value·W/root`) wherever they answer, in
    /// 32-bit formats of every split, for lengths of every size and
    /// components of either sign; and they answer for nearly all.
    #[test]
    fn a_root_divisors_quotients_are_the_methods() {
        fn check<S: Real>(next: &mut impl FnMut() -> u64) -> (usize, usize) {
            let (mut answered, mut cases) = (0, 0);
            let w = S::saturating_pow2(S::WORK_EXP);
            let w2 = w.to_f64() * w.to_f64();
            for k in 0..3000 {
                // A ray's d·d (from a third of W² to W²) half the time, and
                // every magnitude (a random raw value shifted right).
                let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
                let radicand = if k % 2 == 0 {
                    S::checked_from_f64(w2 * (0.3 + 0.7 * unit))
                } else {
                    S::checked_from_raw_bits(i64::from(next() as u32 >> (1 + k % 31)))
                };
                let Some(radicand) = radicand else {
                    continue;
                };
                let ray = k % 2 == 0;
                let length = radicand.clamped_sqrt();
                let divisor = RootDivisor::by_inverse(radicand);
                if let Some(divisor) = divisor {
                    assert_eq!(divisor.length, length, "{}: √{radicand:?}", S::FORMAT);
                }
                assert_eq!(RootDivisor::new(radicand).length, length);
                // Components up to the length, and beyond (None there).
                for _ in 0..4 {
                    let scale = 1 + (next() % 3) as i64;
                    let c = length.raw_bits().unwrap_or(0) * scale / 2;
                    let c = if next().is_multiple_of(2) { c } else { -c };
                    let Some(c) = S::checked_from_raw_bits(c >> (next() % 8)) else {
                        continue;
                    };
                    cases += usize::from(ray);
                    let expected = c.checked_mul_div(w, length);
                    if let Some(divisor) = divisor
                        && let Some(inverse) = divisor.inverse
                        && let Some(raw) = c.raw_bits()
                    {
                        let scale =
                            (i32::from(S::FORMAT.frac_bits().unwrap()) + S::WORK_EXP) as u32;
                        if let Some(q) = inverse.quotient(raw, scale) {
                            assert_eq!(
                                S::checked_from_raw_bits(q),
                                expected,
                                "{}: {c:?}·W/{length:?}",
                                S::FORMAT
                            );
                            answered += usize::from(ray);
                        }
                    }
                    assert_eq!(RootDivisor::new(radicand).checked_quotient(c), expected);
                }
            }
            (answered, cases)
        }
        let mut next = xorshift(0xda94_2042_e4dd_58b5);
        for (answered, cases) in each_32_bit_split!(check, &mut next) {
            // Of the rays' components, nearly all are answered here.
            assert!(cases > 4000, "{cases}");
            assert!(answered * 100 > cases * 95, "{answered} of {cases}");
        }
    }

    /// The word-wise shift is the plain one, at every amount.
    #[test]
    fn a_word_shift_is_a_shift() {
        let mut next = xorshift(0x1234_5678_9abc_def1);
        for _ in 0..200 {
            let x = next();
            for n in 0..64 {
                assert_eq!(shl_u64(x, n), x << n, "{x:#x} << {n}");
            }
        }
    }

    #[test]
    fn a_ratio_walk_is_nearest_at_every_step() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut steps = 0;
        for den in [1u32, 2, 3, 7, 256, 255, 2 * 128, 2 * 16384, (1 << 29) - 1] {
            for _ in 0..40 {
                let raw = next() as i64 >> (next() % 64);
                let split = RawRatio::new(raw, den);
                let start = (next() as u32) % (den + 1);
                let Some(mut walk) = split.walk_from(start) else {
                    panic!("no walk for {raw}/{den} from {start}");
                };
                // Up to 300 steps, past den only while the term fits
                // an i64 (it is at most |raw| up to den).
                for k in 0..300 {
                    let num = start + 2 * k;
                    if num > den && raw.unsigned_abs() >= 1 << 40 {
                        break;
                    }
                    assert_eq!(
                        i128::from(walk.value()),
                        split.nearest(num),
                        "{raw}·{num}/{den}"
                    );
                    walk.advance();
                    steps += 1;
                }
            }
        }
        assert!(steps > 10_000, "{steps}");
        assert_eq!(RawRatio::new(5, 0).walk_from(1), None);
        assert_eq!(RawRatio::new(5, 1 << 29).walk_from(1), None);
        assert_eq!(RawRatio::new(5, 8).walk_from(9), None);
    }

    #[test]
    fn a_prepared_ratio_is_the_methods_ratio_in_every_format() {
        fn check<S: Real>(values: &[S]) {
            for &value in values {
                for den in [1u32, 2, 7, 256, 2 * 16384] {
                    let ratio = MulRatio::new(value, den);
                    for num in [0, 1, den / 3, den - 1, den, den + 1, 3 * den] {
                        let (got, want) = (
                            ratio.saturating_at(num),
                            value.saturating_mul_ratio(num, den),
                        );
                        // Bit for bit (NaN-free inputs: plain equality).
                        assert!(got == want, "{value:?}·{num}/{den}: {got:?} ≠ {want:?}");
                    }
                }
            }
        }
        check(&[
            I8F8::MIN,
            I8F8::from_bits(-1),
            I8F8::ZERO,
            I8F8::DELTA,
            I8F8::MAX,
        ]);
        check(&[
            I16F16::MIN,
            I16F16::from_bits(-12345),
            I16F16::ONE,
            I16F16::MAX,
        ]);
        check(&[
            I32F32::MIN,
            I32F32::from_bits(-(1 << 40) - 3),
            I32F32::DELTA,
            I32F32::MAX,
        ]);
        check(&[I64F0::MIN, I64F0::MAX, I64F0::from_bits(-7)]);
        check(&[-3.5f32, 0.0, 1.0e-30, f32::MAX]);
        check(&[-3.5f64, 0.0, 1.0e-300, f64::MAX]);
    }
    use fixed::types::I64F0;

    #[test]
    fn scaled_lt_is_exact() {
        let a = I16F16::from_num(1);
        assert!(!a.scaled_lt(3, I16F16::from_num(8), 0)); // 8 < 8 is false
        assert!(a.scaled_lt(3, I16F16::from_num(8) + I16F16::DELTA, 0));
        assert!(I16F16::DELTA.scaled_lt(-100, I16F16::DELTA, -99));
        assert!(!I16F16::DELTA.scaled_lt(100, I16F16::MAX, -100));
        assert!(I16F16::ZERO.scaled_lt(100, I16F16::DELTA, -100));
        assert!(!1.0f32.scaled_lt(3, 8.0, 0));
        assert!(1.0f32.scaled_lt(-200, 1.0, -199));
        assert!(!1.0f64.scaled_lt(2000, f64::MAX, 0));
    }

    #[test]
    fn mul_div_uses_a_wide_intermediate() {
        let big = I16F16::from_num(30000);
        assert_eq!(big.checked_mul_div(big, big), Some(big));
        assert_eq!(big.checked_mul_div(big, I16F16::ZERO), None);
        assert_eq!(big.checked_mul_div(big, I16F16::ONE), None);
        assert_eq!(1.0f32.checked_mul_div(1.0, 0.0), None);
    }

    #[test]
    fn conversions_refuse_what_does_not_fit() {
        assert_eq!(
            I8F8::checked_from_f64(127.99),
            Some(I8F8::from_num(127.9883))
        );
        assert_eq!(I8F8::checked_from_f64(128.0), None);
        assert_eq!(I8F8::checked_from_f64(f64::NAN), None);
        assert_eq!(f32::checked_from_f64(1e39), None);
        assert_eq!(f64::checked_from_f64(f64::INFINITY), None);
        assert_eq!(I16F16::checked_from_f64(-32768.0), Some(I16F16::MIN));
    }

    #[test]
    fn integer_root_equals_fixeds_sqrt() {
        macro_rules! check {
            ($t:ty, $raws:expr) => {
                for raw in $raws {
                    let x = <$t>::from_bits(raw);
                    let expected = if x > <$t>::ZERO {
                        x.checked_sqrt().unwrap_or(<$t>::MAX)
                    } else {
                        <$t>::ZERO
                    };
                    assert_eq!(Real::clamped_sqrt(x), expected, "{x:?}");
                }
            };
        }
        let edges16 = [-1i16, 0, 1, 2, 3, 255, 256, 257, 0x3fff, 0x4000, i16::MAX];
        check!(I8F8, edges16);
        check!(I0F16, edges16);
        check!(I16F0, edges16);
        check!(I16F16, (0..20000i32).map(|i| i.wrapping_mul(107_374)));
        check!(fixed::types::I0F32, [1i32, 2, i32::MAX, i32::MAX - 1]);
        check!(fixed::types::I1F31, [1i32, 2, i32::MAX]);
        check!(I32F32, [1i64, 3, i64::MAX, 1 << 40]);
        check!(
            I32F32,
            (0..20000i64).map(|i| i.wrapping_mul(0x0001_2345_6789_abcd))
        );
        check!(fixed::types::I0F64, [1i64, i64::MAX]);
        check!(
            fixed::types::I0F64,
            (0..20000i64).map(|i| i.wrapping_mul(0x0007_6543_210f_edcb))
        );
    }

    #[test]
    fn sqrt_saturates_and_never_panics() {
        assert_eq!(I8F8::MIN.clamped_sqrt(), I8F8::ZERO);
        assert_eq!(I0F16::MAX.clamped_sqrt(), I0F16::MAX);
        assert_eq!(
            I0F16::from_num(0.0625).clamped_sqrt(),
            I0F16::from_num(0.25)
        );
        assert_eq!(I16F16::from_num(4).clamped_sqrt(), I16F16::from_num(2));
        assert_eq!(I16F16::MAX.clamped_sqrt().to_bits(), 11_863_283); // floor(√(2^31−1)·2^8)... exact root of the raw value
        assert_eq!((-1.0f32).clamped_sqrt(), 0.0);
    }

    /// Fixed point's `hits_ahead` (no root) is the root's own decision, the
    /// trait's default: on random raw values, on tangents (Δ a square, so
    /// ⌊√Δ⌋ = −b + 1 exactly at the edge), at b = 0, ±1, MIN and MAX, and
    /// with the squares' sum saturated.
    #[test]
    fn hitting_ahead_is_the_roots_decision() {
        fn by_root<S: Real>(r: S, p: [S; 3], b: S) -> bool {
            r.checked_root_of_squares_diff(p).is_some_and(|root| {
                b.saturating_sub(root) > S::ZERO || b.saturating_add(root) > S::ZERO
            })
        }
        macro_rules! check {
            ($T:ty, $Raw:ty, $next:expr) => {{
                let next = $next;
                let raw = |v: u64| <$T>::from_bits(v as $Raw);
                let (mut hits, mut misses) = (0, 0);
                for k in 0..20_000u32 {
                    // Narrowed magnitudes: tangents and near misses.
                    let shift = (next() % u64::from(<$Raw>::BITS)) as u32;
                    let small = |v: u64| raw(((v as $Raw) >> shift) as u64);
                    let r = small(next()).abs();
                    let p = [small(next()), small(next()), small(next())];
                    let b = match k % 5 {
                        0 => <$T>::ZERO,
                        1 => <$T>::from_bits(-1),
                        2 => <$T>::MIN,
                        3 => <$T>::MAX,
                        _ => small(next()),
                    };
                    // And b right at the far root's edge: −⌊√Δ⌋ and one past.
                    let mut bs = std::vec![b];
                    if let Some(root) = r.checked_root_of_squares_diff(p) {
                        bs.extend([
                            <$T>::ZERO.saturating_sub(root),
                            <$T>::from_bits(1).saturating_sub(root),
                        ]);
                    }
                    for b in bs {
                        let expected = by_root(r, p, b);
                        assert_eq!(r.hits_ahead(p, b), expected, "{r:?} {p:?} {b:?}");
                        hits += usize::from(expected);
                        misses += usize::from(!expected);
                    }
                }
                assert!(hits > 2000 && misses > 2000, "{hits} {misses}");
                // Saturated squares: a miss.
                assert!(!<$T>::MAX.hits_ahead([<$T>::MIN; 3], <$T>::MAX));
                assert!(
                    <$T>::MAX.hits_ahead(
                        [<$T>::ZERO; 3],
                        <$T>::MIN.saturating_add(<$T>::from_bits(1))
                    ) == by_root(
                        <$T>::MAX,
                        [<$T>::ZERO; 3],
                        <$T>::MIN.saturating_add(<$T>::from_bits(1))
                    )
                );
            }};
        }
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        check!(I8F8, i16, &mut next);
        check!(I16F16, i32, &mut next);
        check!(I0F16, i16, &mut next);
        check!(fixed::types::I32F32, i64, &mut next);
        check!(I64F0, i64, &mut next);
    }

    #[test]
    fn root_of_squares_diff_is_exact_at_the_edges() {
        let d = I8F8::DELTA;
        // r = 2 ulp, p = (0, 0, 2 ulp): tangent, a hit at root 0; one more
        // ulp of p is a miss, though r² and p² both round to 0 in I8F8.
        assert_eq!(
            d.saturating_add(d).checked_root_of_squares_diff([
                I8F8::ZERO,
                I8F8::ZERO,
                d.saturating_add(d)
            ]),
            Some(I8F8::ZERO)
        );
        assert_eq!(
            d.saturating_add(d).checked_root_of_squares_diff([d, d, d]),
            Some(d)
        ); // √(4 − 3) ulp
        assert_eq!(
            d.saturating_add(d)
                .checked_root_of_squares_diff([d, I8F8::ZERO, d.saturating_add(d)]),
            None
        );
        assert_eq!(
            I16F16::from_num(5).checked_root_of_squares_diff([
                I16F16::from_num(3),
                I16F16::ZERO,
                I16F16::ZERO
            ]),
            Some(I16F16::from_num(4))
        );
        // Extremes saturate the sum instead of overflowing.
        assert_eq!(
            I64F0::MAX.checked_root_of_squares_diff([I64F0::MIN; 3]),
            None
        );
        assert_eq!(
            I64F0::MIN.checked_root_of_squares_diff([I64F0::ZERO; 3]),
            Some(I64F0::MAX)
        );
        assert_eq!(
            I32F32::MAX.checked_root_of_squares_diff([I32F32::MAX, I32F32::ZERO, I32F32::ZERO]),
            Some(I32F32::ZERO)
        );
        assert_eq!(3.0f32.checked_root_of_squares_diff([0.0, 0.0, 5.0]), None);
        assert_eq!(
            5.0f32.checked_root_of_squares_diff([0.0, 3.0, 0.0]),
            Some(4.0)
        );
        assert_eq!(f64::MAX.checked_root_of_squares_diff([f64::MAX; 3]), None);
    }

    #[test]
    fn pow2_saturates() {
        assert_eq!(I8F8::saturating_pow2(2).to_f64(), 4.0);
        assert_eq!(I8F8::saturating_pow2(7), I8F8::MAX);
        assert_eq!(I8F8::saturating_pow2(-9), I8F8::DELTA); // half an ulp rounds up
        assert_eq!(I8F8::saturating_pow2(-10), I8F8::ZERO);
        assert_eq!(f32::saturating_pow2(-3), 0.125);
    }
}
