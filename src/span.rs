//! Exact row spans: the fast path for scenes in narrow fixed-point formats.
//!
//! # Exact in integers
//!
//! In a fixed-point format with `F` fraction bits every scene value is an
//! integer multiple of `2^−F`. Multiplying the sample point
//! `TL + ((2j + 1)/(2·cols))·(TR − TL) + ((2i + 1)/(2·rows))·(BL − TL)` by
//! `2·rows·cols/g` (`g = gcd(rows, cols)`) makes every ray direction an
//! integer vector, affine in the pixel's column `j` and row `i`:
//!
//! ```text
//! D(i, j) = origin + j·across + i·down
//! ```
//!
//! The hit test is homogeneous in `D`, so that scale changes nothing. With
//! `f = q − e` and `C = |f|² − r² > 0` (the eye outside the sphere),
//! `a = D·f` and `A = D·D`, the ray hits iff `a > 0` and `a² ≥ A·C`: the
//! lecture's `B² − AC ≥ 0` with `B = −a`, and the positive root. All of it
//! is evaluated exactly in `i128`, so the image is the exact image of the
//! scene's values in the format: no rounding happens after the inputs.
//! Construction refuses ([`Spans::decide`] returns the [`SpanRefusal`])
//! any scene whose magnitudes could leave `i128`, and the renderer then
//! takes the per-pixel path.
//!
//! # Row spans
//!
//! The rays of one row lie in a plane through the eye; the rays that hit a
//! sphere form a convex cone; so the columns a sphere covers in a row are
//! one interval. [`Spans::span_in`] finds it from the previous row's span
//! or, without one, from a floating-point estimate of the quadratic's
//! roots, then checks and moves each end with the exact test, so the hint
//! only decides how fast, never what. A pixel then costs nothing for a
//! sphere that does not cover it.
//!
//! # Depth order
//!
//! Along any ray that hits two disjoint spheres, the nearer one has the
//! smaller `C` (the product of its two roots, for unit `A`, and both roots
//! of one precede both of the other). Only pixels covered by two
//! intersecting spheres need a depth test, and [`Spans::in_front`] decides
//! it exactly without a square root, through the radical plane of the two
//! spheres (see there).

use embedded_graphics_core::geometry::Size;
use heapless::Vec;

use crate::format::Format;
use crate::product::{
    mul_i64, mul_i128_i64, mul_u64, outlined_where_products_are_long, wide_mul,
    wrapping_mul_u128_u64,
};
use crate::real::Real;
use crate::scene::Scene;
use crate::validate::rounded;

/// Every exact sum of products stays below this magnitude (checked at
/// construction), so that no `i128` step can overflow: each polynomial
/// the tests evaluate is a sum of at most nine terms below it (a row's
/// quadratic in Horner form), and `2^127` is the type's limit.
const LIMIT: i128 = 1 << 122;

/// The depth test's `P` (see [`PairTerms`]) stays below `2^WIDE_LIMIT_EXP`
/// (checked at construction): its forward differences along a row are
/// then below `2^252`, inside [`Wide`]'s `2^255`.
const WIDE_LIMIT_EXP: i32 = 250;

/// Why a scene renders per pixel instead of on the exact span path: the
/// reason [`crate::RenderPath::PerPixel`] carries, and `render --explain`
/// prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpanRefusal {
    /// The format is floating point, or fixed point wider than 32 bits:
    /// its values are not integers of at most 32 bits.
    NotNarrowFixedPoint,
    /// A value is not an integer multiple of the format's step within 32
    /// bits (a value the format itself cannot hold).
    OffGrid,
    /// The eye is on or inside this sphere (by index): its rays start
    /// inside and take the far root, which the span path does not model.
    EyeInSphere {
        /// The sphere's index in the scene.
        sphere: usize,
    },
    /// A product of the exact tests could leave `i128` (`2^122`, or
    /// `2^250` for the depth test's 256-bit term), or a direction or
    /// offset could leave `i64`: the scene's magnitudes, times the grid's
    /// scale, are too large for this many fraction bits.
    ProductsTooLarge,
    /// The grid has no rows or no columns.
    EmptyGrid,
    /// More spheres than the capacity, or than the span path's 65 536 (a
    /// row's walk keeps sphere indices in 16 bits, for a microcontroller's
    /// stack).
    CapacityExceeded,
}

impl core::fmt::Display for SpanRefusal {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NotNarrowFixedPoint => {
                f.write_str("the format is not fixed point of at most 32 bits")
            }
            Self::OffGrid => {
                f.write_str("a value is not a multiple of the format's step within 32 bits")
            }
            Self::EyeInSphere { sphere } => write!(f, "the eye is on or inside sphere {sphere}"),
            Self::ProductsTooLarge => f.write_str(
                "a product of the exact tests could leave its integer type (the magnitudes are too large for the fraction bits)",
            ),
            Self::EmptyGrid => f.write_str("the grid is empty"),
            Self::CapacityExceeded => f.write_str("more spheres than the capacity"),
        }
    }
}

impl core::error::Error for SpanRefusal {}

/// A sphere of the integer scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SpanSphere {
    /// `f = q − e`, in units of `2^−F` (32 bits keep a microcontroller's
    /// scene state small; `new` refuses a wider one).
    offset: [i32; 3],
    /// `r`, in units of `2^−F`.
    radius: i32,
    /// `C = |f|² − r² > 0`, in units of `2^−2F`.
    power: i64,
}

/// A scene in exact integers, ready for row spans.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Spans<const N: usize> {
    size: Size,
    /// `D(0, 0)`.
    origin: [i64; 3],
    /// `D(i, j + 1) − D(i, j)`.
    across: [i64; 3],
    /// `D(i + 1, j) − D(i, j)`.
    down: [i64; 3],
    spheres: Vec<SpanSphere, N>,
    /// Bit `k` of entry `i`: spheres `i` and `k` are disjoint balls (for
    /// `k < 64`; [`Spans::disjoint`] decides the rest directly). Decided
    /// once here, because every run through two spheres asks.
    apart: Vec<u64, N>,
    /// The depth test's arithmetic for this scene.
    pair_width: PairWidth,
}

/// The plain values a [`Spans`] is built from: the scene's values in
/// `f64` (exactly, for the fixed-point formats of at most 32 bits).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpanInput {
    /// Fraction bits `F` of the format.
    pub frac: u32,
    /// The eye and the corners TL, TR, BL.
    pub eye: [f64; 3],
    /// Top-left corner.
    pub tl: [f64; 3],
    /// Top-right corner.
    pub tr: [f64; 3],
    /// Bottom-left corner.
    pub bl: [f64; 3],
    /// The grid.
    pub size: Size,
}

/// `x·2^frac` as an integer, if it is one and fits 32 bits signed (every
/// value of a fixed-point format of at most 32 bits does).
fn raw(x: f64, frac: u32) -> Option<i64> {
    let scaled = x * crate::real::pow2_f64(frac as i32);
    let fits = libm::fabs(scaled) <= 2_147_483_648.0 && libm::floor(scaled) == scaled;
    // In range and integral, so the cast is exact.
    fits.then_some(scaled as i64)
}

fn raw3(v: [f64; 3], frac: u32) -> Result<[i64; 3], SpanRefusal> {
    let raw = |x| raw(x, frac).ok_or(SpanRefusal::OffGrid);
    Ok([raw(v[0])?, raw(v[1])?, raw(v[2])?])
}

fn sub3(a: [i64; 3], b: [i64; 3]) -> [i64; 3] {
    // Both within ±2^31: the difference within ±2^32.
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The exact dot product. Callers keep each vector within the bounds
/// checked in [`Spans::decide`], so the sum stays far inside `i128`.
fn dot(a: [i64; 3], b: [i64; 3]) -> i128 {
    wide_mul(a[0], b[0]) + wide_mul(a[1], b[1]) + wide_mul(a[2], b[2])
}

outlined_where_products_are_long! {
    /// The exact dot product of two directions or a direction and an
    /// offset, in `i64`: [`Spans::decide`] keeps `a`, `A` and the row sums
    /// below `2^63`. One copy on ARMv6-M, whose products from halves are
    /// long inline (flash within its budget, at no measurable cost in
    /// instructions).
    fn dot64(a: [i64; 3], b: [i64; 3]) -> i64 {
        mul_i64(a[0], b[0]) + mul_i64(a[1], b[1]) + mul_i64(a[2], b[2])
    }
}

/// A sphere's offset as a vector of the directions' type.
#[inline(always)]
fn wide(v: [i32; 3]) -> [i64; 3] {
    v.map(i64::from)
}

fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The three coefficient vectors of D divided by the largest power of two
/// that divides all nine (unchanged if they are all zero). A power of two,
/// as the grid's values are multiples of the format's step `2^−F`: the
/// factor is found by `trailing_zeros` and divided out by shifts, which
/// are exact here, with no 64-bit division on a microcontroller.
#[inline(never)]
fn without_common_factor(
    origin: [i64; 3],
    across: [i64; 3],
    down: [i64; 3],
) -> ([i64; 3], [i64; 3], [i64; 3]) {
    let shift = [origin, across, down]
        .iter()
        .flatten()
        .fold(0, |bits, &c| bits | c)
        .trailing_zeros()
        // All zero: 64, no shift.
        % 64;
    let divided = |v: [i64; 3]| v.map(|c| c >> shift);
    (divided(origin), divided(across), divided(down))
}

/// Whether two spheres are disjoint balls.
// Kept out of line, for flash: the masks' loop would unroll it.
#[inline(never)]
fn balls_disjoint(x: &SpanSphere, y: &SpanSphere) -> bool {
    let gap = sub3(wide(x.offset), wide(y.offset));
    // Radii within 2^31, gaps within ±2^33: i64 holds both.
    let reach = i64::from(x.radius) + i64::from(y.radius);
    // Apart along one axis by more than the radii: then the squares' sum
    // is larger too, and most pairs of a scene are decided here.
    if gap.iter().any(|&g| g.abs() > reach) {
        return true;
    }
    let reach = i128::from(reach);
    // Offsets within ±2^32: squares below 2^67.
    dot(gap, gap) > reach * reach
}

/// [`Spans::apart`]: each sphere's disjoint partners among the first 64.
///
/// Balls whose extents along x do not overlap are disjoint, so only the
/// pairs that overlap there are tested: the spheres sorted by the low end
/// of their extent, each is tested against the following ones until one
/// starts past its high end.
fn apart_masks<const N: usize>(spheres: &[SpanSphere]) -> Vec<u64, N> {
    // Offsets and radii within ±2^32 and 2^31: the ends within ±2^33.
    let low = |i: u16| {
        spheres
            .get(usize::from(i))
            .map_or(i64::MAX, |s| i64::from(s.offset[0]) - i64::from(s.radius))
    };
    let high = |i: u16| {
        spheres
            .get(usize::from(i))
            .map_or(i64::MIN, |s| i64::from(s.offset[0]) + i64::from(s.radius))
    };
    // The spheres by the low end of their extent, keyed: within ±2^33.
    let mut order: Vec<i64, N> = Vec::new();
    let mut masks: Vec<u64, N> = Vec::new();
    // The first 64 spheres' bits: every pair disjoint until a test says not.
    let all = u64::MAX >> 64usize.saturating_sub(spheres.len()).min(63);
    let all = if spheres.is_empty() { 0 } else { all };
    for i in 0..spheres.len() {
        // One entry per sphere, fewer than 2^16 (`decide` refuses more),
        // within the same capacity: the pushes cannot fail.
        let _ = order.push(keyed(low(i as u16), i as u16));
        // No ball is disjoint from itself.
        let _ = masks.push(all & !1u64.checked_shl(i as u32).unwrap_or(0));
    }
    sort_keys(&mut order);
    for (position, &i) in order.iter().enumerate() {
        let (i, high_i) = (index_of(i), high(index_of(i)));
        for &k in order.get(position + 1..).unwrap_or_default() {
            // The key's high bits are the low end.
            let (low_k, k) = (k >> 16, index_of(k));
            if low_k > high_i {
                break; // and so for every later one
            }
            let (Some(x), Some(y)) = (spheres.get(usize::from(i)), spheres.get(usize::from(k)))
            else {
                continue;
            };
            if !balls_disjoint(x, y) {
                for (a, b) in [(i, k), (k, i)] {
                    if let (Some(mask), Some(bit)) = (
                        masks.get_mut(usize::from(a)),
                        1u64.checked_shl(u32::from(b)),
                    ) {
                        *mask &= !bit;
                    }
                }
            }
        }
    }
    masks
}

/// The first `i` in `lo..=hi` (`lo ≤ hi < 2^31`) where `test` holds, or
/// `hi + 1` if none: `test` is false, then true. It gallops from `guess`
/// (clamped into the range), then bisects, so a guess that is right costs
/// two tests and one that is `d` rows off about `2·log₂ d`.
// One copy for every search (a `dyn` test), for flash.
#[inline(never)]
fn first_row(lo: u32, hi: u32, guess: u32, test: &mut dyn FnMut(u32) -> bool) -> u32 {
    // `test` is false below `below` (or below == lo) and true from
    // `from` on (or from == hi + 1).
    // `max` then `min`, not `clamp`: `clamp` has a panic path.
    let guess = guess.max(lo).min(hi);
    let (mut below, mut from) = (lo, hi + 1);
    let mut step = 1;
    if test(guess) {
        from = guess;
        while from > lo {
            let probe = from.saturating_sub(step).max(lo);
            if test(probe) {
                from = probe;
                step = step.saturating_mul(2);
            } else {
                below = probe + 1;
                break;
            }
        }
    } else {
        below = guess + 1;
        while below <= hi {
            let probe = (below - 1).saturating_add(step).min(hi);
            if test(probe) {
                from = probe;
                break;
            }
            below = probe + 1;
            step = step.saturating_mul(2);
        }
    }
    while below < from {
        let mid = below + (from - below) / 2;
        if test(mid) {
            from = mid;
        } else {
            below = mid + 1;
        }
    }
    below
}

/// Sorts `keys`, without a panic path: a Shell sort (Ciura's gaps), so
/// that a scene's spheres in no particular order cost about `n^1.3`
/// comparisons rather than insertion's `n²/4`. Not stable; callers pack an
/// index into each key's low 16 bits ([`keyed`]), which makes the keys
/// distinct and the order unique.
// One copy for every sort, for flash.
#[inline(never)]
fn sort_keys(keys: &mut [i64]) {
    for gap in [701, 301, 132, 57, 23, 10, 4, 1] {
        sort_pass(keys, gap);
    }
}

/// One pass of [`sort_keys`]: an insertion sort of the keys `gap` apart
/// (with gap 1 a plain one, so the order is complete for any length).
// One copy for the eight gaps, for flash.
#[inline(never)]
fn sort_pass(keys: &mut [i64], gap: usize) {
    for k in gap..keys.len() {
        let Some(&key) = keys.get(k) else { break };
        // Shift every earlier key of the chain that is larger up by one.
        let mut j = k;
        while let Some(&before) = j.checked_sub(gap).and_then(|b| keys.get(b)) {
            if before <= key {
                break;
            }
            if let Some(slot) = keys.get_mut(j) {
                *slot = before;
            }
            j -= gap;
        }
        if let Some(slot) = keys.get_mut(j) {
            *slot = key;
        }
    }
}

/// `key` (within ±2^46) with `index` in its low 16 bits: ordered by key,
/// then index. [`index_of`] takes the index back.
const fn keyed(key: i64, index: u16) -> i64 {
    (key << 16) | index as i64
}

/// The index of a [`keyed`] key.
const fn index_of(key: i64) -> u16 {
    (key & 0xFFFF) as u16
}

/// The sign of `x`: −1, 0 or 1.
fn sign(x: i128) -> i32 {
    x.signum() as i32
}

impl<const N: usize> Spans<N> {
    /// The integer scene, or why there is none ([`SpanRefusal`]): a value
    /// that is not an integer multiple of `2^−F` within 32 bits, the eye on
    /// or inside a sphere, or a product of the exact tests that could leave
    /// [`LIMIT`] ([`Spans::decide`], complete).
    #[cfg(test)]
    pub(crate) fn new<I>(input: &SpanInput, spheres: I) -> Result<Self, SpanRefusal>
    where
        I: IntoIterator<Item = ([f64; 3], f64)>,
    {
        Self::decide(input, spheres, true)
    }

    /// The one test of whether the span path applies: the integer scene,
    /// or the reason it does not apply. With `masks` it is complete for a
    /// renderer ([`Spans::for_scene`]); without, the pairs' disjointness
    /// masks ([`Spans::apart`]) stay empty, the `O(N²)` part that the
    /// decision does not need ([`Spans::check_scene`], for the analysis).
    /// One test either way, so renderer and analysis cannot disagree.
    // Once per scene: kept out of line, for flash.
    #[inline(never)]
    fn decide<I>(input: &SpanInput, spheres: I, masks: bool) -> Result<Self, SpanRefusal>
    where
        I: IntoIterator<Item = ([f64; 3], f64)>,
    {
        let frac = input.frac;
        let eye = raw3(input.eye, frac)?;
        let tl = raw3(input.tl, frac)?;
        let tr = raw3(input.tr, frac)?;
        let bl = raw3(input.bl, frac)?;
        let (rows, cols) = (input.size.height, input.size.width);
        if rows == 0 || cols == 0 {
            return Err(SpanRefusal::EmptyGrid);
        }
        let g = gcd(rows, cols);
        let (kr, kc) = (i64::from(rows / g), i64::from(cols / g));
        // Raw values within ±2^31, so differences within ±2^32; with
        // 2·rows·cols/g ≤ 2^29 and rows/g, cols/g ≤ 2^14, every component
        // below stays under 2^62: no step can overflow i64.
        let lcm2 = 2 * kr * i64::from(cols);
        let (along, over) = (sub3(tr, tl), sub3(bl, tl));
        let to_tl = sub3(tl, eye);
        let origin = [0, 1, 2].map(|k| lcm2 * to_tl[k] + kr * along[k] + kc * over[k]);
        // A one-column (one-row) grid never steps across (down); zero keeps
        // the step out of the bounds below.
        let across = along.map(|c| if cols > 1 { 2 * kr * c } else { 0 });
        let down = over.map(|c| if rows > 1 { 2 * kc * c } else { 0 });
        // Every test below is homogeneous in D: the hit test a² − A·C and
        // the depth tests scale by λ² (λ⁴, λ⁶) for D → λ·D, and t by 1/λ
        // for every sphere alike. So D divided by a common factor of its
        // nine coefficients takes the same decisions, exactly, with
        // products smaller by that factor's powers: a camera on the
        // format's coarser grid (the lecture's, in i12f20 at 1024²) then
        // fits the integers below instead of being refused.
        let (origin, across, down) = without_common_factor(origin, across, down);

        // D is affine in (i, j), so each component is largest at a corner
        // of the grid; every step |across|, |down| is then at most 2·d_max.
        // Each term is below 2^62 (j·across ≤ 2^33·rows·cols/g): i128 holds
        // the sums.
        let mut d_max = 0i128;
        for i in [0, i128::from(rows - 1)] {
            for j in [0, i128::from(cols - 1)] {
                for k in 0..3 {
                    let d =
                        i128::from(origin[k]) + j * i128::from(across[k]) + i * i128::from(down[k]);
                    d_max = d_max.max(d.abs());
                }
            }
        }

        let mut out = Vec::new();
        let (mut f_max, mut c_max) = (0i64, 0i64);
        for (index, (center, radius)) in spheres.into_iter().enumerate() {
            let offset = sub3(raw3(center, frac)?, eye);
            let radius = raw(radius, frac).ok_or(SpanRefusal::OffGrid)?;
            // |f_k| ≤ 2^32: the squares sum below 2^67.
            let power = dot(offset, offset) - i128::from(radius) * i128::from(radius);
            if power <= 0 {
                // The eye on or inside: the far root, per pixel.
                return Err(SpanRefusal::EyeInSphere { sphere: index });
            }
            let narrow = |v: i64| i32::try_from(v).map_err(|_| SpanRefusal::ProductsTooLarge);
            let sphere = SpanSphere {
                offset: [narrow(offset[0])?, narrow(offset[1])?, narrow(offset[2])?],
                radius: narrow(radius)?,
                power: i64::try_from(power).map_err(|_| SpanRefusal::ProductsTooLarge)?,
            };
            f_max = offset.iter().fold(f_max, |m, &c| m.max(c.abs()));
            c_max = c_max.max(sphere.power);
            out.push(sphere)
                .map_err(|_| SpanRefusal::CapacityExceeded)?;
            if index > usize::from(u16::MAX) {
                return Err(SpanRefusal::CapacityExceeded);
            }
        }

        // The bounds in f64: every value below is a product of at most
        // seven exact integers, so rounding makes it at most 2^−50 too
        // small; the factor 1 + 2^−40 makes each an upper bound.
        let up = 1.0 + crate::real::pow2_f64(-40);
        let (d, f, c) = (d_max as f64 * up, f_max as f64, c_max as f64);
        // |a| = |D·f| ≤ a_max, A = D·D ≤ big_a_max, |ΔC| ≤ 2·c_max.
        let a_max = 3.0 * d * f * up;
        let big_a_max = 3.0 * d * d * up;
        let (a2, ac) = (a_max * a_max * up, big_a_max * c * up);
        // The hit test a² − A·C and the pair tests of `in_front`:
        // P = A·ΔC² − 4·a·ΔC·Δa + 4·C·Δa² (|Δa| ≤ 2·a_max),
        // M = ΔC·A − 2·Δa·a and Q = a² − A·C − Δa².
        let bounds = [a2 + ac, 2.0 * ac + 4.0 * a2, 5.0 * a2 + ac];
        // P is of degree 6 and kept in 256 bits ([`Wide`]): its bound is
        // WIDE_LIMIT, with room for its forward differences.
        let p_bound = (4.0 * ac * c + 32.0 * a2 * c) * up;
        // a, A and C are kept in i64 on the hot path, and so are a row's
        // sums: across·f ≤ 2·a_max, across·across ≤ 4·big_a_max.
        let i64_limit = crate::real::pow2_f64(63);
        let fits_i64 = [2.0 * a_max, 4.0 * big_a_max, c, 2.0 * d]
            .iter()
            .all(|&x| x < i64_limit);
        let limit = LIMIT as f64;
        // NaN (an infinite bound) is not below the limit either.
        let fits_wide = p_bound < crate::real::pow2_f64(WIDE_LIMIT_EXP);
        if !fits_i64 || !fits_wide || !bounds.iter().all(|&b| b < limit) {
            return Err(SpanRefusal::ProductsTooLarge);
        }
        // P's terms are within p_bound (see PairTerms::at), so below 2^126
        // they and P fit i128.
        let pair_width = if p_bound < crate::real::pow2_f64(126) {
            PairWidth::I128
        } else {
            PairWidth::Wide
        };
        Ok(Self {
            size: input.size,
            pair_width,
            origin,
            across,
            down,
            apart: if masks {
                #[cfg(test)]
                crate::analysis::count::BUILDS.with(|n| n.set(n.get() + 1));
                apart_masks(&out)
            } else {
                Vec::new()
            },
            spheres: out,
        })
    }

    /// The integer scene of `scene` rendered in `format`: its values
    /// rounded to the format, as [`Scene::to_format`] rounds them; or why
    /// the span path refuses it. The renderer's; the decision is
    /// [`Spans::decide`]'s.
    pub(crate) fn for_scene<T: Real, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
    ) -> Result<Self, SpanRefusal> {
        Self::with_input(scene, format, true)
    }

    /// Whether the span path applies to `scene` in `format`, or why not:
    /// [`Spans::for_scene`]'s answer, by the same test, without building
    /// what only a renderer needs. The analysis asks this for every format
    /// it considers.
    pub(crate) fn check_scene<T: Real, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
    ) -> Result<(), SpanRefusal> {
        Self::with_input(scene, format, false).map(drop)
    }

    /// [`Spans::decide`] of `scene`'s values rounded to `format`.
    fn with_input<T: Real, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
        masks: bool,
    ) -> Result<Self, SpanRefusal> {
        let frac = format.frac_bits().ok_or(SpanRefusal::NotNarrowFixedPoint)?;
        if format.bits() > 32 {
            return Err(SpanRefusal::NotNarrowFixedPoint);
        }
        // As the conversion rounds (exactly, from a 64-bit fixed-point scene).
        let round = |v: crate::Vec3<T>| v.to_array().map(|x| rounded(x, format));
        let camera = scene.camera();
        let [tl, tr, _, bl] = camera.view_plane();
        let input = SpanInput {
            frac: u32::from(frac),
            eye: round(camera.eye()),
            tl: round(tl),
            tr: round(tr),
            bl: round(bl),
            size: camera.size(),
        };
        let spheres = scene
            .spheres()
            .iter()
            .map(|s| (round(s.center()), rounded(s.radius(), format)));
        Self::decide(&input, spheres, masks)
    }

    /// The direction `D(row, col)`; within ±`d_max` inside the grid.
    fn direction(&self, row: u32, col: u32) -> [i64; 3] {
        let (i, j) = (i64::from(row), i64::from(col));
        // Constant indices: no bounds check survives however the closure
        // is inlined (the panic-free proof).
        let at = |k: [i64; 3]| k[0] + mul_i64(j, k[1]) + mul_i64(i, k[2]);
        let (o, a, d) = (self.origin, self.across, self.down);
        [
            at([o[0], a[0], d[0]]),
            at([o[1], a[1], d[1]]),
            at([o[2], a[2], d[2]]),
        ]
    }

    /// The exact hit test of sphere `s` on ray `d`.
    fn hits(s: &SpanSphere, d: [i64; 3]) -> bool {
        // |a| ≤ a_max < 2^63, A ≤ 3·d_max² < 2^63: both fit i64, and
        // a² − A·C stays below LIMIT.
        let a = dot64(d, wide(s.offset));
        if a <= 0 {
            return false;
        }
        wide_mul(a, a) >= wide_mul(dot64(d, d), s.power)
    }

    /// Whether sphere `index` covers pixel (`row`, `col`) of the grid.
    pub(crate) fn covers(&self, index: usize, row: u32, col: u32) -> bool {
        self.spheres
            .get(index)
            .is_some_and(|s| Self::hits(s, self.direction(row, col)))
    }

    /// The sphere visible at (`row`, `col`) of the grid: the same answer as
    /// a [`RowWalk`] of that row gives.
    // Kept out of line, for flash: draws use a `RowWalk` instead.
    #[inline(never)]
    pub(crate) fn trace(&self, row: u32, col: u32) -> Option<usize> {
        let mut cover: Vec<usize, N> = Vec::new();
        for index in 0..self.len() {
            if self.covers(index, row, col) {
                // One entry per sphere: the push cannot fail.
                let _ = cover.push(index);
            }
        }
        nearest(self, cover.iter().copied(), row, col)
    }

    /// `C` of sphere `index` (the largest value for no such sphere).
    fn power(&self, index: usize) -> i64 {
        self.spheres.get(index).map_or(i64::MAX, |s| s.power)
    }

    /// The number of spheres.
    pub(crate) fn len(&self) -> usize {
        self.spheres.len()
    }

    /// What every sphere's row quadratic shares in `row`.
    fn row_start(&self, row: u32) -> RowStart {
        let start = self.direction(row, 0);
        RowStart {
            start,
            // |D| ≤ d_max and |U| ≤ 2·d_max: both within the i64 bound of `new`.
            along: dot64(start, self.across),
            square: dot64(start, start),
        }
    }

    /// Sphere `s`'s row-independent terms.
    fn sphere_terms(&self, s: &SpanSphere) -> SphereTerms {
        let a1 = dot64(self.across, wide(s.offset));
        let alpha = wide_mul(a1, a1) - wide_mul(s.power, dot64(self.across, self.across));
        SphereTerms { a1, alpha }
    }

    /// Sphere `s`'s hit test along a row as a quadratic in the column,
    /// from the row's shared terms and the sphere's own (`a1`, `α`).
    fn row_quad(s: &SpanSphere, terms: SphereTerms, row: &RowStart) -> RowQuad {
        let a0 = dot64(row.start, wide(s.offset));
        RowQuad {
            a0,
            a1: terms.a1,
            alpha: terms.alpha,
            beta: wide_mul(a0, terms.a1) - wide_mul(s.power, row.along),
            gamma: wide_mul(a0, a0) - wide_mul(s.power, row.square),
        }
    }

    /// `R(row) = β² − α·γ` of sphere `s`'s row quadratic, exactly: the
    /// row's quadratic has a real root iff `R ≥ 0` (for `α < 0`).
    /// `|β|, |α·γ| < 2^124` (see [`RowQuad`]), so `R` stays below `2^249`.
    fn row_power(&self, s: &SpanSphere, terms: SphereTerms, row: u32) -> Wide {
        let q = Self::row_quad(s, terms, &self.row_start(row));
        Wide::product(q.beta, q.beta).minus(Wide::product(q.alpha, q.gamma))
    }

    /// The rows `first..=last` in which sphere `s` can cover a column:
    /// outside them its row quadratic has no real root, so no column of
    /// the row is hit. Exact (no rounding): where the rows' quadratic
    /// `α` is negative and `R(row)` (see [`Spans::row_power`], a quadratic
    /// in the row) is strictly concave, the rows with `R ≥ 0` are one
    /// interval, found by exact sign tests of `R` that start where an f64
    /// estimate of its roots puts the ends ([`first_row`]), so the estimate
    /// decides how many tests, never the rows; otherwise every row. An
    /// empty interval has `first > last`.
    // Once per sphere and draw: kept out of line, for flash.
    #[inline(never)]
    fn row_range(&self, s: &SpanSphere, terms: SphereTerms) -> (u32, u32) {
        let rows = self.size.height;
        let every = (0, rows.saturating_sub(1));
        // Three rows at least, to take the second difference inside the grid.
        if rows < 3 || terms.alpha >= 0 {
            return every;
        }
        let exact = |row: u32| self.row_power(s, terms, row);
        let (r0, r1, r2) = (exact(0), exact(1), exact(2));
        // 2·(R's leading coefficient); |R| < 2^249, so no step overflows.
        let (d1, d2) = (r1.minus(r0), r2.minus(r1).minus(r1.minus(r0)));
        if d2.is_non_negative() {
            return every;
        }
        // R(i) = r0 + i·d1 + (i(i − 1)/2)·d2 exactly, as R is a quadratic
        // in the row: the terms can pass 2^256, but every step is a ring
        // operation mod 2^256 and R(i) of a row of the grid lies within
        // ±2^249, so the wrapped sum is R(i) itself. Two short products
        // instead of a row's quadratic and two full ones.
        let r = |row: u32| Wide::quadratic_at(r0, d1, d2, row);
        // Strictly concave: R rises to its peak row, then falls. Its roots
        // and peak, estimated in f64 from the three exact values, only
        // tell each search where to start; the exact tests decide.
        let (d1, d2) = (d1.to_f64(), d2.to_f64());
        // R(i) = r0 + d1·i + d2·i(i − 1)/2 = qa·i² + qb·i + r0, qa < 0.
        let (qa, qb) = (d2 / 2.0, d1 - d2 / 2.0);
        let disc = qb * qb - 4.0 * qa * r0.to_f64();
        let root = libm::sqrt(disc.max(0.0));
        // An f64 cast saturates (NaN to 0); the searches clamp.
        let row_at = |x: f64| x as u32;
        let last_row = rows - 1;
        let top = -qb / (2.0 * qa);
        // A row with R ≥ 0: the estimated peak's, or else the exact peak
        // (the first i with R(i + 1) ≤ R(i), as the differences fall
        // strictly, or the last row), or none.
        let near_top = row_at(libm::round(top)).min(last_row);
        let inside = if r(near_top).is_non_negative() {
            near_top
        } else {
            let peak = first_row(0, last_row, row_at(libm::ceil(top - 0.5)), &mut |i| {
                i >= last_row || r(i + 1) <= r(i)
            });
            if !r(peak).is_non_negative() {
                return (1, 0);
            }
            peak
        };
        // The rows with R ≥ 0 are one interval around `inside`: its first
        // row in 0..=inside, where R ≥ 0 turns true, and the first row
        // after it, where R < 0 turns true (qa < 0, so the smaller root is
        // (−qb + root)/(2qa)).
        let first = first_row(
            0,
            inside,
            row_at(libm::ceil((-qb + root) / (2.0 * qa))),
            &mut |i| r(i).is_non_negative(),
        );
        let after_guess = row_at(libm::floor((-qb - root) / (2.0 * qa))).saturating_add(1);
        let after = first_row(inside, last_row, after_guess, &mut |i| {
            !r(i).is_non_negative()
        });
        // `after` > inside, since R(inside) ≥ 0.
        (first, after - 1)
    }

    /// Every sphere's [`Spans::row_range`].
    #[cfg(test)]
    pub(crate) fn row_ranges(&self) -> RowRanges<N> {
        let mut ranges = RowRanges::EMPTY;
        self.fill_row_ranges(&mut ranges);
        ranges
    }

    /// Makes `ranges` every sphere's [`Spans::row_range`], in place: the
    /// draw's own field, since a value returned was copied twice on the
    /// draw's stack (272 B each for eight spheres on a Cortex-M0).
    pub(crate) fn fill_row_ranges(&self, ranges: &mut RowRanges<N>) {
        let RowRanges { spheres, by_first } = ranges;
        spheres.clear();
        by_first.clear();
        for (index, s) in self.spheres.iter().enumerate() {
            let terms = self.sphere_terms(s);
            let (first, last) = self.row_range(s, terms);
            // Rows < 16384 fit u16, and indices do (`decide` refuses more
            // spheres); one entry per sphere: the pushes cannot fail.
            let _ = spheres.push(SphereRows {
                first: first.min(u32::from(u16::MAX)) as u16,
                last: last as u16,
                terms,
            });
            if first <= last {
                let _ = by_first.push(index as u16);
            }
        }
        // Rows below 2^16, keyed.
        let mut keys: Vec<i64, N> = Vec::new();
        for &index in by_first.iter() {
            let first = spheres.get(usize::from(index)).map_or(0, |r| r.first);
            // One entry per sphere: the push cannot fail.
            let _ = keys.push(keyed(i64::from(first), index));
        }
        sort_keys(&mut keys);
        for (slot, &key) in by_first.iter_mut().zip(&keys) {
            *slot = index_of(key);
        }
    }

    /// The columns `lo..=hi` that sphere `index` covers in `row`, exactly.
    #[cfg(test)]
    pub(crate) fn span(&self, index: usize, row: u32) -> Option<(u32, u32)> {
        self.span_near(index, row, None)
    }

    /// [`Spans::span_near`] from scratch, for tests.
    #[cfg(test)]
    pub(crate) fn span_near(
        &self,
        index: usize,
        row: u32,
        hint: Option<(u32, u32)>,
    ) -> Option<(u32, u32)> {
        let terms = self.sphere_terms(self.spheres.get(index)?);
        self.span_in(index, terms, &self.row_start(row), hint)
    }

    /// The columns `lo..=hi` that sphere `index` covers in the row of
    /// `row`, exactly, for the sphere's `terms` ([`Spans::sphere_terms`]),
    /// starting from `hint`, the sphere's span in a neighbouring row: where the middle of `hint` is still covered and
    /// each end has moved by at most [`HINT_STEPS`] columns, the exact
    /// tests alone settle the span; otherwise the estimate decides where
    /// they start. Either way the result is exact.
    // Once per sphere and row, inlined into the row's loop; the estimate
    // is kept out of line, for flash.
    #[inline(always)]
    fn span_in(
        &self,
        index: usize,
        terms: SphereTerms,
        row: &RowStart,
        hint: Option<(u32, u32)>,
    ) -> Option<(u32, u32)> {
        let s = self.spheres.get(index)?;
        let cols = self.size.width;
        let quad = Self::row_quad(s, terms, row);
        if let Some(found) = hint.and_then(|hint| quad.span_from_hint(hint, cols)) {
            return Some(found);
        }
        Self::span_estimated(&quad, cols)
    }

    /// [`Spans::span_in`] without a hint (or with one too far off): from
    /// the estimate of the quadratic's roots.
    #[inline(never)]
    fn span_estimated(quad: &RowQuad, cols: u32) -> Option<(u32, u32)> {
        let (alpha, beta, gamma) = (quad.alpha, quad.beta, quad.gamma);
        let hit = |j: u32| quad.hits(j);
        let (fa, fb, fg) = (alpha as f64, beta as f64, gamma as f64);

        // A column inside the span, or certainty that there is none.
        let inside = if alpha < 0 {
            // Concave: disc peaks at j* = −β/α. Each of α, β is exact and
            // rounded once to f64, so the estimate is within |j*|·2^−50 of
            // j*: the integer peak (⌊j*⌋ or ⌈j*⌉, clamped) is among the
            // estimate's rounding and its two neighbours.
            let peak = -fb / fa;
            let top = fg - fb * (fb / fa);
            // The peak value, rounded four times from exact inputs: less
            // than −2^−40 of its terms' size means it is surely negative.
            let scale = libm::fabs(fg) + libm::fabs(fb * (fb / fa));
            if top < -scale * 1e-12 {
                return None;
            }
            let last = f64::from(cols - 1);
            let k = libm::floor(peak + 0.5).clamp(0.0, last) as u32;
            [k, k.saturating_sub(1), (k + 1).min(cols - 1)]
                .into_iter()
                .find(|&j| hit(j))?
        } else {
            // α ≥ 0: the row meets the front cone in a half-line (or not at
            // all), which contains a column only if it contains an end.
            [0, cols - 1].into_iter().find(|&j| hit(j))?
        };

        // The roots of disc, estimated; then each end moved, exactly, to
        // the last covered column.
        let roots = if fa != 0.0 {
            let d = fb * fb - fa * fg;
            let root = libm::sqrt(d.max(0.0));
            [(-fb - root) / fa, (-fb + root) / fa]
        } else if fb != 0.0 {
            [-fg / (2.0 * fb); 2]
        } else {
            [f64::NAN; 2]
        };
        let below = roots
            .iter()
            .filter(|&&r| r <= f64::from(inside))
            .fold(0.0f64, |m, &r| m.max(libm::ceil(r)));
        let above = roots
            .iter()
            .filter(|&&r| r >= f64::from(inside))
            .fold(f64::from(cols - 1), |m, &r| m.min(libm::floor(r)));
        // Clamped into [0, inside] and [inside, cols − 1]; NaN becomes the
        // bound (`clamp` keeps NaN, `max`/`min` do not).
        let lo_guess = below.max(0.0).min(f64::from(inside)) as u32;
        let hi_guess = above.min(f64::from(cols - 1)).max(f64::from(inside)) as u32;
        // Each end walked from its guess to the last covered column, by
        // forward differences; a walk towards `inside` ends there at the
        // latest (`None` cannot happen: `inside` is covered).
        let walk = |guess: u32, up: bool| quad.end_walk(guess, up, cols);
        Some((walk(lo_guess, false)?, walk(hi_guess, true)?))
    }

    /// Whether spheres `a` and `b` (by index) are disjoint balls: then the
    /// one with the smaller `C` is in front wherever both show.
    pub(crate) fn disjoint(&self, a: usize, b: usize) -> bool {
        if b < 64
            && let Some(mask) = self.apart.get(a)
        {
            return (mask >> b) & 1 == 1;
        }
        match (self.spheres.get(a), self.spheres.get(b)) {
            (Some(x), Some(y)) => balls_disjoint(x, y),
            _ => false,
        }
    }

    /// Whether sphere `a` is in front of sphere `b` at (`row`, `col`), both
    /// covering it: its near root is smaller, or equal with `a < b` (the
    /// first-listed wins a tie, as in the reference).
    ///
    /// On the ray, the powers `A·t² − 2a·t + C` of the two spheres differ
    /// by a linear function, zero where the ray crosses their radical
    /// plane, at `t_H = ΔC/(2Δa)` (`Δ` = a's minus b's). At `a`'s near root
    /// `t₁`, `b`'s power is `2Δa·t₁ − ΔC`: negative iff `t₁` lies inside
    /// `b` (then `b` is nearer). Its sign is that of `Δa·(t₁ − t_H)`, and
    /// where `t_H` lies against `a`'s roots follows from `a`'s power at
    /// `t_H` (`P`, times `4Δa²`) and `t_H` against `a`'s midpoint (`M`):
    /// polynomials in the inputs, with no square root. When `t₁` lies
    /// outside `b`, `a` is nearer iff `t₁` precedes `b`'s midpoint.
    // Once per row or run: kept out of line, for flash.
    #[inline(never)]
    pub(crate) fn in_front(&self, a: usize, b: usize, row: u32, col: u32) -> bool {
        let (Some(x), Some(y)) = (self.spheres.get(a), self.spheres.get(b)) else {
            return false;
        };
        if self.disjoint(a, b) {
            return (x.power, a) < (y.power, b);
        }
        let terms = PairTerms::at(self.direction(row, col), x, y, self.pair_width);
        // Both powers in (0, 2^63): the difference fits i64.
        terms.x_nearer(x.power - y.power, a < b)
    }
}

/// The arithmetic the depth test's `P` needs in a scene: decided once in
/// [`Spans::decide`] from its bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PairWidth {
    /// `P` and its terms stay below `2^126`: `i128` products (the 16-bit
    /// formats on the bench scene).
    I128,
    /// `P` needs up to `2^WIDE_LIMIT_EXP`: 256-bit products ([`Wide`]).
    Wide,
}

/// The exact quantities of the depth test of sphere `x` against `y` on one
/// ray (see [`Spans::in_front`]). Each is a polynomial of degree at most 2
/// in the column, so along a row they also follow by forward differences.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct PairTerms {
    /// `P = A·ΔC² − 4·a_x·ΔC·Δa + 4·C_x·Δa²`: `x`'s power at `t_H`, times
    /// `4Δa²`. Of degree 6 in the inputs, so in 256 bits: with 16 or 20
    /// fraction bits it passes `2^122`.
    p: Wide,
    /// `M = ΔC·A − 2·Δa·a_x`: `t_H` against `x`'s midpoint.
    m: i128,
    /// `Q = a_x² − A·C_x − Δa²`: `x`'s near root against `y`'s midpoint.
    q: i128,
    /// `Δa = a_x − a_y`.
    da: i128,
}

impl PairTerms {
    // Once per row or run: kept out of line, for flash.
    #[inline(never)]
    fn at(d: [i64; 3], x: &SpanSphere, y: &SpanSphere, width: PairWidth) -> Self {
        // Every product below is bounded in `Spans::decide`: a_x, a_y and
        // A below 2^62 (2·a_max and 4·A_max under 2^63), C_x, C_y in
        // (0, 2^63).
        let big_a = dot64(d, d);
        let (ax, ay) = (dot64(d, wide(x.offset)), dot64(d, wide(y.offset)));
        let cx = x.power;
        // |Δa| ≤ 2·a_max and |ΔC| < C_max: both fit i64, so every product
        // of two of these is one signed 64×64-bit multiply (a library call
        // fewer per product on a Cortex-M0 than an i128 one).
        let (da, dc) = (ax - ay, cx - y.power);
        // P = ΔC·(ΔC·A) − 4·Δa·(a_x·ΔC − C_x·Δa), the same polynomial as
        // A·ΔC² − 4·a_x·ΔC·Δa + 4·C_x·Δa² with two products fewer.
        // |ΔC·A| ≤ 2·ac < 2^122 and |a_x·ΔC − C_x·Δa| ≤ 4·a_max·C_max < 2^127;
        // the two terms of P are within its bound, `p_bound` in `decide`.
        let dc_a = wide_mul(dc, big_a);
        let cross = wide_mul(ax, dc) - wide_mul(cx, da);
        let p = match width {
            // p_bound < 2^126: both terms and their difference fit i128.
            PairWidth::I128 => Wide::from(mul_i128_i64(dc_a, dc) - 4 * mul_i128_i64(cross, da)),
            PairWidth::Wide => {
                let da_cross = Wide::product_i64(da, cross);
                let two = da_cross.plus(da_cross);
                Wide::product_i64(dc, dc_a).minus(two.plus(two))
            }
        };
        Self {
            p,
            m: dc_a - 2 * wide_mul(da, ax),
            q: wide_mul(ax, ax) - wide_mul(big_a, cx) - wide_mul(da, da),
            da: i128::from(da),
        }
    }

    /// Term by term: a forward-difference step (the bounds of `Spans::decide`
    /// keep every sum in range).
    fn plus(self, other: Self) -> Self {
        Self {
            p: self.p.plus(other.p),
            m: self.m + other.m,
            q: self.q + other.q,
            da: self.da + other.da,
        }
    }

    /// One step of a quadratic term's first difference by its second.
    fn plus_curve(self, curve: PairCurve) -> Self {
        Self {
            p: self.p.plus(curve.p),
            m: self.m + curve.m,
            q: self.q + curve.q,
            da: self.da,
        }
    }

    fn minus(self, other: Self) -> Self {
        Self {
            p: self.p.minus(other.p),
            m: self.m - other.m,
            q: self.q - other.q,
            da: self.da - other.da,
        }
    }

    /// Whether `x`'s near root is smaller than `y`'s (`dc = C_x − C_y`),
    /// or equal and `x_first`.
    fn x_nearer(self, dc: i64, x_first: bool) -> bool {
        let Self { p, m, q, da } = self;
        let outside_y = if da == 0 {
            -(dc.signum() as i32)
        } else {
            let past_mid = sign(m) * sign(da);
            let t1_minus_th = match p.signum() {
                -1 => -1,
                1 if past_mid < 0 => 1,
                1 => -1,
                _ if past_mid <= 0 => 0,
                _ => -1,
            };
            sign(da) * t1_minus_th
        };
        // t₁ before y's midpoint a_y/A: Δa < √(a_x² − A·C_x).
        match outside_y {
            1 => da < 0 || q > 0,
            0 => (da <= 0 || q >= 0) && x_first,
            _ => false,
        }
    }
}

/// A pair of intersecting spheres that both cover a run, with its depth
/// test stepped along the row: two additions per term and pixel.
#[derive(Debug, Clone, Copy)]
struct SteppedPair {
    /// The lower index `x` and the higher `y` (below 2^16: `decide`
    /// refuses more spheres).
    x: u16,
    y: u16,
    /// `C_x − C_y`: both powers in (0, 2^63), so it fits i64.
    dc: i64,
    now: PairTerms,
    step: PairTerms,
    /// The second difference: constant for a quadratic, and 0 for the
    /// linear `Δa`, which it leaves out (a smaller walk on the stack).
    curve: PairCurve,
}

impl SteppedPair {
    /// Whether this is the pair of spheres `x < y`.
    fn is(&self, x: usize, y: usize) -> bool {
        usize::from(self.x) == x && usize::from(self.y) == y
    }
}

/// The second difference of [`PairTerms`]' quadratic terms along a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct PairCurve {
    p: Wide,
    m: i128,
    q: i128,
}

impl From<PairTerms> for PairCurve {
    /// The quadratic terms of a second difference (its `Δa` is 0).
    fn from(t: PairTerms) -> Self {
        Self {
            p: t.p,
            m: t.m,
            q: t.q,
        }
    }
}

/// Pairs a run steps; a run with more intersecting pairs tests each pixel
/// directly. Three covers every pair of three mutually intersecting
/// spheres, and keeps the row's state small on a microcontroller.
const STEPPED_PAIRS: usize = 3;

/// A 256-bit signed integer, `hi·2^128 + lo`: the row powers of
/// [`Spans::row_range`] and the depth test's `P`, sums of products of two
/// `i128`s. The derived order
/// (`hi` first, then `lo`) is the numeric order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Wide {
    hi: i128,
    lo: u128,
}

impl From<i128> for Wide {
    /// The value, sign-extended into 256 bits.
    fn from(v: i128) -> Self {
        Self {
            hi: if v < 0 { -1 } else { 0 },
            lo: v as u128,
        }
    }
}

impl Wide {
    /// `a·b`, exactly (`|a·b| < 2^254`).
    fn product(a: i128, b: i128) -> Self {
        let (x, y) = (a.unsigned_abs(), b.unsigned_abs());
        let half = |v: u128| ((v >> 64) as u64, v as u64);
        let ((x1, x0), (y1, y0)) = (half(x), half(y));
        // Four 64×64-bit partial products, each below 2^128.
        let (low, mid1, mid2, high) = (
            mul_u64(x0, y0),
            mul_u64(x0, y1),
            mul_u64(x1, y0),
            mul_u64(x1, y1),
        );
        let (lo, carry1) = low.overflowing_add(mid1 << 64);
        let (lo, carry2) = lo.overflowing_add(mid2 << 64);
        // |a|, |b| ≤ 2^127, so the high half stays below 2^126: no wrap.
        let hi = high
            .wrapping_add(mid1 >> 64)
            .wrapping_add(mid2 >> 64)
            .wrapping_add(u128::from(carry1) + u128::from(carry2));
        let magnitude = Self { hi: hi as i128, lo };
        if (a < 0) != (b < 0) {
            magnitude.negated()
        } else {
            magnitude
        }
    }

    /// `a·b`, exactly, for a factor of 64 bits: two 64×64-bit partial
    /// products instead of [`Wide::product`]'s four.
    fn product_i64(a: i64, b: i128) -> Self {
        let (x, y) = (a.unsigned_abs(), b.unsigned_abs());
        let (y1, y0) = ((y >> 64) as u64, y as u64);
        // x, y0 < 2^64: low < 2^128; y1 ≤ 2^63: mid < 2^127.
        let (low, mid) = (mul_u64(x, y0), mul_u64(x, y1));
        let (lo, carry) = low.overflowing_add(mid << 64);
        // The high half is below 2^63 + 1: no wrap.
        let hi = (mid >> 64) + u128::from(carry);
        let magnitude = Self { hi: hi as i128, lo };
        if (a < 0) != (b < 0) {
            magnitude.negated()
        } else {
            magnitude
        }
    }

    fn negated(self) -> Self {
        let lo = (!self.lo).wrapping_add(1);
        Self {
            hi: (!self.hi).wrapping_add(i128::from(lo == 0)),
            lo,
        }
    }

    /// `self − other`; callers keep both below `2^252` in magnitude, so
    /// the difference cannot wrap.
    fn minus(self, other: Self) -> Self {
        let (lo, borrow) = self.lo.overflowing_sub(other.lo);
        Self {
            hi: self
                .hi
                .wrapping_sub(other.hi)
                .wrapping_sub(i128::from(borrow)),
            lo,
        }
    }

    /// `self + other`; callers keep the sum below `2^255` in magnitude.
    fn plus(self, other: Self) -> Self {
        let (lo, carry) = self.lo.overflowing_add(other.lo);
        Self {
            hi: self
                .hi
                .wrapping_add(other.hi)
                .wrapping_add(i128::from(carry)),
            lo,
        }
    }

    /// `r0 + i·d1 + (i(i − 1)/2)·d2` mod 2^256, at `i = row`: a quadratic
    /// from its value and first two differences at 0 (exact where the
    /// value lies within ±2^255, see [`Spans::row_range`]).
    // Each row test of a row range. On a microcontroller one copy, for
    // flash (inlined into each search it costs 4 KB on a Cortex-M0); a
    // host inlines it, for the setup's time.
    #[cfg_attr(not(target_pointer_width = "64"), inline(never))]
    fn quadratic_at(r0: Self, d1: Self, d2: Self, row: u32) -> Self {
        // row < 16384 (MAX_RESOLUTION): row·(row − 1) < 2^28 fits u32.
        let pairs = row * row.saturating_sub(1) / 2;
        r0.plus(d1.wrapping_times(u64::from(row)))
            .plus(d2.wrapping_times(u64::from(pairs)))
    }

    /// `self·k` mod 2^256 (two's complement): exact when the product lies
    /// within ±2^255, and a term of an exact sum mod 2^256 otherwise.
    fn wrapping_times(self, k: u64) -> Self {
        let (lo0, lo1) = (self.lo as u64, (self.lo >> 64) as u64);
        // Each partial product of a 64-bit half and k is below 2^128.
        let (low, mid) = (mul_u64(lo0, k), mul_u64(lo1, k));
        let (lo, carry) = low.overflowing_add(mid << 64);
        // hi·k mod 2^128, in two's complement.
        let hi = (wrapping_mul_u128_u64(self.hi as u128, k) as i128)
            .wrapping_add((mid >> 64) as i128)
            .wrapping_add(i128::from(carry));
        Self { hi, lo }
    }

    /// The value in f64, rounded (twice at most: `hi·2^128` is exact).
    /// From the magnitude: a small negative value has `hi = −1` and `lo`
    /// near 2^128, whose sum in f64 cancels to 0 (−2^75 came out as 0).
    // Three calls a row range: one copy on a microcontroller, for flash.
    #[cfg_attr(not(target_pointer_width = "64"), inline(never))]
    fn to_f64(self) -> f64 {
        let (sign, magnitude) = if self.is_non_negative() {
            (1.0, self)
        } else {
            (-1.0, self.negated())
        };
        // −2^255 negates to itself; as u128 its high half is 2^127, right.
        let high = magnitude.hi as u128 as f64;
        sign * (high * crate::real::pow2_f64(128) + magnitude.lo as f64)
    }

    const fn is_non_negative(self) -> bool {
        self.hi >= 0
    }

    /// −1, 0 or 1.
    fn signum(self) -> i32 {
        if self.hi < 0 {
            -1
        } else {
            i32::from(self.hi != 0 || self.lo != 0)
        }
    }
}

/// Each sphere's [`Spans::row_range`], as `(first, last)` rows: a draw
/// computes them once, and a row then skips every sphere outside its range
/// without an exact test.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct RowRanges<const N: usize> {
    /// Each sphere's rows and terms, by index.
    spheres: Vec<SphereRows, N>,
    /// The spheres with some row, by increasing first row: a walk down the
    /// rows admits them in this order.
    by_first: Vec<u16, N>,
}

/// What a draw keeps of one sphere for its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct SphereRows {
    /// The sphere's [`Spans::row_range`].
    first: u16,
    last: u16,
    terms: SphereTerms,
}

/// A sphere's terms of its row quadratics that no row changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct SphereTerms {
    /// `a1 = U·f`: the step of `a` from column to column.
    a1: i64,
    /// `α = a1² − C·(U·U)`: the quadratic's leading coefficient.
    alpha: i128,
}

impl<const N: usize> RowRanges<N> {
    /// No spheres: what [`Spans::fill_row_ranges`] fills.
    pub(crate) const EMPTY: Self = Self {
        spheres: Vec::new(),
        by_first: Vec::new(),
    };

    /// Sphere `index`'s rows and terms.
    fn get(&self, index: u16) -> Option<&SphereRows> {
        self.spheres.get(usize::from(index))
    }

    /// Whether sphere `index` can cover a column of `row`.
    fn admits(&self, index: u16, row: u32) -> bool {
        self.get(index)
            .is_some_and(|r| u32::from(r.first) <= row && row <= u32::from(r.last))
    }
}

/// The terms every sphere's row quadratic shares in one row.
#[derive(Debug, Clone, Copy)]
struct RowStart {
    /// `D(row, 0)`.
    start: [i64; 3],
    /// `D(row, 0)·U`.
    along: i64,
    /// `D(row, 0)·D(row, 0)`.
    square: i64,
}

/// One sphere's hit test along one row, exactly: `a(j) = a0 + j·a1` and
/// `disc(j) = a(j)² − A(j)·C = α·j² + 2β·j + γ`. α, β and γ are sums of
/// products below `4·LIMIT` (`|a1·j| ≤ 2·a_max` and `|U·j| ≤ 2·d_max`
/// within the row), and the Horner form of `hits` stays within `9·LIMIT`.
#[derive(Debug, Clone, Copy)]
struct RowQuad {
    /// `a(0)` and `a1`: `|a(j)| ≤ a_max` in the row and `|j·a1| ≤ 2·a_max`,
    /// below 2^63 (`Spans::decide`), so `a` is stepped in i64.
    a0: i64,
    a1: i64,
    alpha: i128,
    beta: i128,
    gamma: i128,
}

/// How far [`Spans::span_in`] walks each end of a hint, in columns,
/// before it asks the estimate instead: ends move by a column or two
/// between rows except near a sphere's top and bottom.
const HINT_STEPS: u32 = 4;

impl RowQuad {
    /// The row's covered columns `lo..=hi`, found by walking from `hint`'s
    /// ends, or `None` if an end is more than [`HINT_STEPS`] columns away.
    /// Each walk stops at a covered column whose outer neighbour is not
    /// covered (or is off the row); the covered columns are one interval
    /// (see the module docs), so two such columns are its two ends.
    // Once per hinted span, inlined into `span_in`: the quadratic stays
    // in registers.
    #[inline(always)]
    fn span_from_hint(&self, (lo, hi): (u32, u32), cols: u32) -> Option<(u32, u32)> {
        let hi = hi.min(cols - 1);
        let lo = lo.min(hi);
        let lo = self.end_from(lo, false, cols, HINT_STEPS)?;
        let hi = self.end_from(hi, true, cols, HINT_STEPS)?;
        Some((lo, hi))
    }

    /// The span's end on the side `up` (towards higher columns) or down,
    /// walked from column `j < cols` by forward differences in at most
    /// `steps` columns: from a covered `j` away from the span to its last
    /// covered column, from an uncovered one towards the span to its first
    /// covered column. `None` if the walk needs more steps, or leaves the
    /// row uncovered. Every column tested is in the row, where the bounds
    /// of `Spans::decide` hold.
    // Twice per hinted span: inlined into `span_from_hint`, where the two
    // ends then share one call and the quadratic's loads.
    #[inline(always)]
    fn end_from(&self, j: u32, up: bool, cols: u32, steps: u32) -> Option<u32> {
        let k = i64::from(j);
        let alpha_k = mul_i128_i64(self.alpha, k);
        let mut a = self.a0 + mul_i64(k, self.a1);
        let mut disc = mul_i128_i64(alpha_k + 2 * self.beta, k) + self.gamma;
        let inside = a > 0 && disc >= 0;
        // The walk's direction: away from the span from inside it, towards
        // it from outside.
        let walk_up = inside == up;
        // disc(j ± 1) − disc(j) = ±2(αj + β) + α: |α|(2j + 1) and 2|β|
        // keep it below 20·LIMIT for every column of the row (see
        // `RowQuad`), and each step adds 2α, to the next column's.
        let slope = 2 * (alpha_k + self.beta);
        let (mut rise, a_step) = if walk_up {
            (slope + self.alpha, self.a1)
        } else {
            (self.alpha - slope, -self.a1)
        };
        let mut at = j;
        for _ in 0..steps {
            let next = if walk_up {
                Some(at + 1).filter(|&n| n < cols)
            } else {
                at.checked_sub(1)
            };
            // Off the row: a covered edge column is the span's end.
            let Some(next) = next else {
                return inside.then_some(at);
            };
            a += a_step;
            disc += rise;
            rise += 2 * self.alpha;
            if (a > 0 && disc >= 0) != inside {
                return Some(if inside { at } else { next });
            }
            at = next;
        }
        None
    }

    /// [`RowQuad::end_from`] with no limit on the steps: for the estimate's
    /// guesses.
    // Twice per unhinted span: kept out of line, for flash.
    #[inline(never)]
    fn end_walk(&self, j: u32, up: bool, cols: u32) -> Option<u32> {
        self.end_from(j, up, cols, u32::MAX)
    }

    /// Whether column `j` of the row is hit: in front of the eye and
    /// `disc ≥ 0` (Horner, within `9·LIMIT`).
    fn hits(&self, j: u32) -> bool {
        let k = i128::from(j);
        self.a0 + i64::from(j) * self.a1 > 0
            && (self.alpha * k + 2 * self.beta) * k + self.gamma >= 0
    }
}

/// What a run of columns shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Run {
    /// The same sphere (or the background) in every column of the run.
    Shows(Option<usize>),
    /// Two or more spheres, some intersecting: a depth test per pixel,
    /// stepped (the pairs in `RowWalk::pairs`) or direct.
    Resolve { stepped: bool },
}

/// A sphere of a walk's row, with its span there (`lo > hi`: none), the
/// next row's hint.
#[derive(Debug, Clone, Copy)]
struct Active {
    index: u16,
    lo: u16,
    hi: u16,
}

impl Active {
    /// Sphere `index`, with no span yet.
    const fn new(index: u16) -> Self {
        Self {
            index,
            lo: 1,
            hi: 0,
        }
    }
}

/// One row of a render on the span path: the spans of every sphere in the
/// row, and the run of columns with the same covering spheres that the
/// current column is in. Each sphere's span costs `O(1)` exact tests per
/// row; a pixel then costs a comparison, plus a depth test per pair of
/// intersecting spheres that both cover it.
#[derive(Debug, Clone)]
pub(crate) struct RowWalk<const N: usize> {
    row: u32,
    /// The columns `lo..=hi` each sphere covers (only spheres that cover
    /// some column of the area), in index order: the next row finds its
    /// hints in step with its own loop over the spheres.
    spans: Vec<(u16, u16, u16), N>,
    /// The positions in `spans` by increasing `lo`: the order in which a
    /// walk along the row meets the spans' starts.
    by_start: Vec<u16, N>,
    /// How many of `by_start` the walk has met.
    started: usize,
    /// The spans covering the current run, as positions in `spans` (so in
    /// index order).
    cover: Vec<u16, N>,
    /// The first column after the current run.
    run_end: u32,
    run: Run,
    /// The first column after the area.
    right: u32,
    /// The intersecting pairs of a stepped run, at the current column:
    /// the first `live_pairs`. The rest are pairs of earlier runs, kept for
    /// their second differences, which are the same on every ray of the
    /// frame (see [`SteppedPair::curve`]; a walk serves one [`Spans`]): a
    /// run through a pair met before evaluates its terms twice instead of
    /// three times.
    pairs: Vec<SteppedPair, STEPPED_PAIRS>,
    live_pairs: usize,
    /// The spheres that `row`'s range admits, in index order, kept from
    /// row to row (those whose range ends leave, those whose range starts
    /// join), each with its span in `row`: the next row's hint.
    active: Vec<Active, N>,
    /// How many of [`RowRanges::by_first`] start by `row`.
    admitted: usize,
}

impl<const N: usize> RowWalk<N> {
    /// A walk on no row yet: [`RowWalk::next_row`] starts it, with no
    /// hints (no row precedes `u32::MAX + 1`).
    pub(crate) const fn empty() -> Self {
        Self {
            row: u32::MAX,
            spans: Vec::new(),
            by_start: Vec::new(),
            started: 0,
            cover: Vec::new(),
            run_end: 0,
            run: Run::Shows(None),
            right: 0,
            pairs: Vec::new(),
            live_pairs: 0,
            active: Vec::new(),
            admitted: 0,
        }
    }

    /// Row `row`, for the columns `left..right` of the grid.
    #[cfg(test)]
    pub(crate) fn new(
        spans: &Spans<N>,
        ranges: &RowRanges<N>,
        row: u32,
        left: u32,
        right: u32,
    ) -> Self {
        let mut walk = Self::empty();
        walk.next_row(spans, ranges, row, left, right);
        walk
    }

    /// Moves the walk to `row`, in place (a walk is the larger part of a
    /// draw's stack, so it is never copied). The spans of the row it held,
    /// if that was `row − 1`, are the hints ([`Spans::span_in`]). Every
    /// row of a walk takes the same `ranges`.
    // Once per row: kept out of line, for flash.
    #[inline(never)]
    pub(crate) fn next_row(
        &mut self,
        spans: &Spans<N>,
        ranges: &RowRanges<N>,
        row: u32,
        left: u32,
        right: u32,
    ) {
        let hinted = self.row.checked_add(1) == Some(row);
        self.admit(ranges, row, hinted);
        let start = spans.row_start(row);
        self.spans.clear();
        for active in &mut self.active {
            let Some(terms) = ranges.get(active.index).map(|r| r.terms) else {
                continue; // active holds indices of spheres only
            };
            let index = usize::from(active.index);
            let hint =
                (active.lo <= active.hi).then(|| (u32::from(active.lo), u32::from(active.hi)));
            let found = spans.span_in(index, terms, &start, hint);
            // Columns < 16384 fit u16; no span is the empty hint (1, 0).
            (active.lo, active.hi) = found.map_or((1, 0), |(lo, hi)| (lo as u16, hi as u16));
            if let Some((lo, hi)) = found {
                // One entry per sphere, so the push cannot fail.
                if hi >= left && lo < right {
                    let _ = self.spans.push((active.lo, active.hi, active.index));
                }
            }
        }
        self.row = row;
        self.by_start.clear();
        let spans_now = &self.spans;
        for (position, &(lo, _, _)) in spans_now.iter().enumerate() {
            // One entry per span, fewer than 2^16 (one per sphere): the
            // push cannot fail, nor the position wrap.
            let _ = self.by_start.push(position as u16);
            // Inserted after every earlier span that starts no later: a
            // stable order by `lo`, and rows hold a few spans.
            for j in (1..self.by_start.len()).rev() {
                let Some([a, b]) = self.by_start.get_mut(j - 1..=j) else {
                    break;
                };
                if spans_now
                    .get(usize::from(*a))
                    .is_none_or(|&(l, _, _)| l <= lo)
                {
                    break;
                }
                core::mem::swap(a, b);
            }
        }
        self.started = 0;
        self.cover.clear();
        self.run_end = left;
        self.run = Run::Shows(None);
        self.right = right;
        self.live_pairs = 0;
    }

    /// Sets `active` and `admitted` for `row`: from those of `row − 1`
    /// (`next`), or from every sphere's range.
    fn admit(&mut self, ranges: &RowRanges<N>, row: u32, next: bool) {
        if !next {
            self.active.clear();
            for index in 0..ranges.spheres.len() {
                // Fewer than 2^16 spheres (`decide`): no index wraps.
                let index = index as u16;
                if ranges.admits(index, row) {
                    // One entry per sphere: the push cannot fail.
                    let _ = self.active.push(Active::new(index));
                }
            }
            self.admitted = ranges
                .by_first
                .iter()
                .take_while(|&&i| ranges.get(i).is_some_and(|r| u32::from(r.first) <= row))
                .count();
            return;
        }
        self.active.retain(|a| ranges.admits(a.index, row));
        while let Some(&index) = ranges.by_first.get(self.admitted) {
            if ranges.get(index).is_none_or(|r| u32::from(r.first) > row) {
                break;
            }
            self.admitted += 1;
            // A range that starts at `row` (the earlier ones were admitted
            // by `row − 1`), inserted in index order; one entry per
            // sphere: the push cannot fail.
            if ranges.admits(index, row) && self.active.push(Active::new(index)).is_ok() {
                for j in (1..self.active.len()).rev() {
                    let Some([a, b]) = self.active.get_mut(j - 1..=j) else {
                        break;
                    };
                    if a.index < b.index {
                        break;
                    }
                    core::mem::swap(a, b);
                }
            }
        }
    }

    /// The sphere visible at column `col` (columns in increasing order),
    /// and for how many columns from `col` on that answer holds (at least
    /// one): a run that shows one sphere or the background is answered
    /// once, so a caller pays per run, not per pixel.
    pub(crate) fn visible_run(&mut self, spans: &Spans<N>, col: u32) -> (Option<usize>, u32) {
        let shown = self.visible(spans, col);
        match self.run {
            // `visible` started or continued the run that holds `col`.
            Run::Shows(_) => (shown, self.run_end.saturating_sub(col).max(1)),
            Run::Resolve { .. } => (shown, 1),
        }
    }

    /// The sphere visible at column `col` (columns in increasing order).
    pub(crate) fn visible(&mut self, spans: &Spans<N>, col: u32) -> Option<usize> {
        if col >= self.run_end {
            self.start_run(spans, col);
        } else if let Run::Resolve { stepped: true } = self.run {
            for pair in self.pairs.iter_mut().take(self.live_pairs) {
                // Within the run, so every value stays below LIMIT.
                pair.now = pair.now.plus(pair.step);
                pair.step = pair.step.plus_curve(pair.curve);
            }
        }
        match self.run {
            Run::Shows(visible) => visible,
            Run::Resolve { stepped: false } => {
                nearest(spans, covering(&self.cover, &self.spans), self.row, col)
            }
            Run::Resolve { stepped: true } => {
                let pairs = self.pairs.get(..self.live_pairs).unwrap_or_default();
                covering(&self.cover, &self.spans).reduce(|best, next| {
                    let (x, y) = (best.min(next), best.max(next));
                    let x_nearer = match pairs.iter().find(|p| p.is(x, y)) {
                        Some(p) => p.now.x_nearer(p.dc, true),
                        // Disjoint: the smaller power is in front.
                        None => spans.power(x) <= spans.power(y),
                    };
                    if x_nearer == (x == next) { next } else { best }
                })
            }
        }
    }

    /// Starts the most common runs without the general bookkeeping of
    /// [`RowWalk::start_run`], and says whether it did: nothing covers
    /// `col` from before, and the next span either starts after `col` (a
    /// run of the background up to it) or covers `col` and ends before the
    /// span after it starts (a run of its sphere alone). The run, cover
    /// and position are those `start_run` would set.
    fn start_alone(&mut self, col: u32) -> bool {
        let row_spans = &self.spans;
        let span = |k: usize| {
            self.by_start
                .get(k)
                .and_then(|&p| row_spans.get(usize::from(p)).map(|&s| (p, s)))
        };
        let carried = match self.cover.as_slice() {
            [] => false,
            [p] => row_spans
                .get(usize::from(*p))
                .is_none_or(|&(_, hi, _)| u32::from(hi) >= col),
            _ => true,
        };
        if carried {
            return false;
        }
        let (end, shown) = match span(self.started) {
            None => (self.right, None),
            Some((_, (lo, _, _))) if u32::from(lo) > col => (u32::from(lo).min(self.right), None),
            Some((p, (_, hi, index))) => {
                let following =
                    span(self.started + 1).map_or(u32::MAX, |(_, (lo, _, _))| u32::from(lo));
                if u32::from(hi) < col || following <= u32::from(hi) {
                    return false;
                }
                self.cover.clear();
                // Capacity N ≥ 1, as a span exists: the push cannot fail.
                let _ = self.cover.push(p);
                self.started += 1;
                // hi < 16384: no overflow.
                (
                    (u32::from(hi) + 1).min(self.right),
                    Some(usize::from(index)),
                )
            }
        };
        if shown.is_none() {
            self.cover.clear();
        }
        self.run_end = end;
        self.run = Run::Shows(shown);
        // The earlier runs' pairs stay, for their second differences.
        self.live_pairs = 0;
        true
    }

    // Once per row or run: kept out of line, for flash.
    #[inline(never)]
    fn start_run(&mut self, spans: &Spans<N>, col: u32) {
        if self.start_alone(col) {
            return;
        }
        // Columns come in increasing order, so the cover changes only where
        // spans end or start: those that ended before `col` leave, those
        // that start by `col` join, in index order.
        let row_spans = &self.spans;
        // The run ends where the next span starts or a covering one ends.
        let mut end = self.right;
        let mut kept = 0;
        for k in 0..self.cover.len() {
            let Some(&p) = self.cover.get(k) else { break };
            let hi = row_spans
                .get(usize::from(p))
                .map_or(0, |&(_, hi, _)| u32::from(hi));
            if col <= hi {
                // hi < 16384: no overflow.
                end = end.min(hi + 1);
                if let Some(slot) = self.cover.get_mut(kept) {
                    *slot = p;
                }
                kept += 1;
            }
        }
        self.cover.truncate(kept);
        while let Some(&position) = self.by_start.get(self.started) {
            let Some(&(lo, hi, _)) = row_spans.get(usize::from(position)) else {
                break; // by_start holds positions in spans only
            };
            if u32::from(lo) > col {
                end = end.min(u32::from(lo));
                break;
            }
            if col <= u32::from(hi) {
                end = end.min(u32::from(hi) + 1);
                // One entry per span: the push cannot fail.
                let _ = self.cover.push(position);
                for j in (1..self.cover.len()).rev() {
                    let Some([a, b]) = self.cover.get_mut(j - 1..=j) else {
                        break;
                    };
                    if *a < *b {
                        break;
                    }
                    core::mem::swap(a, b);
                }
            }
            self.started += 1;
        }
        self.run_end = end;
        self.live_pairs = 0;
        let mut stepped = end - col >= 3;
        let mut all_disjoint = true;
        let row_spans = &self.spans;
        // Positions in `spans` only: the sentinel never shows.
        let index_at = |p: u16| {
            row_spans
                .get(usize::from(p))
                .map_or(usize::MAX, |&(_, _, index)| usize::from(index))
        };
        for (k, &px) in self.cover.iter().enumerate() {
            let x = index_at(px);
            for &py in self.cover.get(k + 1..).unwrap_or_default() {
                let y = index_at(py);
                if spans.disjoint(x, y) {
                    continue;
                }
                all_disjoint = false;
                if stepped {
                    let (Some(sx), Some(sy)) = (spans.spheres.get(x), spans.spheres.get(y)) else {
                        continue; // cover holds indices of spheres only
                    };
                    // The terms and their first difference at the run's
                    // start, exactly; the second difference from an earlier
                    // run through the pair, or from a third column.
                    let at = |j: u32| {
                        PairTerms::at(spans.direction(self.row, j), sx, sy, spans.pair_width)
                    };
                    let (t0, t1) = (at(col), at(col + 1));
                    let step = t1.minus(t0);
                    let live = self.live_pairs;
                    let cached = self
                        .pairs
                        .iter()
                        .skip(live)
                        .position(|p| p.is(x, y))
                        .map(|i| live + i);
                    let curve = match cached.and_then(|i| self.pairs.get(i)) {
                        Some(pair) => pair.curve,
                        None => at(col + 2).minus(t1).minus(step).into(),
                    };
                    let pair = SteppedPair {
                        // Sphere indices are below 2^16 (see `SteppedPair`).
                        x: x as u16,
                        y: y as u16,
                        dc: sx.power - sy.power,
                        now: t0,
                        step,
                        curve,
                    };
                    stepped = make_live(&mut self.pairs, &mut self.live_pairs, pair, cached);
                }
            }
        }
        self.run = if all_disjoint {
            // Pairwise disjoint: the smallest power is in front everywhere.
            Run::Shows(
                self.cover
                    .iter()
                    .map(|&p| index_at(p))
                    .min_by_key(|&i| (spans.power(i), i)),
            )
        } else {
            Run::Resolve { stepped }
        };
    }
}

/// Makes `pair` the next live one of `pairs` (the first `live` are the
/// current run's): in the slot `cached` that an earlier run left it in,
/// else in a free slot, else over an earlier run's pair. `false` if the run
/// has more intersecting pairs than are stepped.
fn make_live(
    pairs: &mut Vec<SteppedPair, STEPPED_PAIRS>,
    live: &mut usize,
    pair: SteppedPair,
    cached: Option<usize>,
) -> bool {
    let next = *live;
    if next >= STEPPED_PAIRS {
        return false;
    }
    let slot = match cached {
        Some(i) => i,
        None if pairs.len() < STEPPED_PAIRS => {
            // Below the capacity: the push cannot fail.
            let _ = pairs.push(pair);
            pairs.len() - 1
        }
        // Full, and fewer than the capacity live: an earlier run's pair
        // gives way.
        None => next,
    };
    // Slots below `next` are live, so `slot ≥ next`: move it to `next`.
    if let Some([first, .., last]) = pairs.get_mut(next..=slot) {
        core::mem::swap(first, last);
    }
    if let Some(entry) = pairs.get_mut(next) {
        *entry = pair;
    }
    *live = next + 1;
    true
}

/// The spheres of the spans at the positions `cover` in `spans`.
fn covering<'a>(
    cover: &'a [u16],
    spans: &'a [(u16, u16, u16)],
) -> impl Iterator<Item = usize> + 'a {
    cover.iter().filter_map(|&p| {
        spans
            .get(usize::from(p))
            .map(|&(_, _, index)| usize::from(index))
    })
}

/// The nearest of the spheres `cover` (all covering the pixel), by the
/// exact depth order.
#[inline(never)]
pub(crate) fn nearest<const N: usize>(
    spans: &Spans<N>,
    cover: impl Iterator<Item = usize>,
    row: u32,
    col: u32,
) -> Option<usize> {
    cover.reduce(|best, next| {
        if spans.in_front(next, best, row, col) {
            next
        } else {
            best
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(width: u32, height: u32) -> SpanInput {
        SpanInput {
            frac: 8,
            eye: [0.0, 0.0, -1.0],
            tl: [-1.0, 1.0, 0.0],
            tr: [1.0, 1.0, 0.0],
            bl: [-1.0, -1.0, 0.0],
            size: Size::new(width, height),
        }
    }

    /// A view plane whose right edge is one step of `2^−frac` further
    /// out, so that D's coefficients share no factor of two: `decide`
    /// divides that out, and the lecture's view plane would leave products
    /// 2^13 times smaller at 4096² than the magnitudes suggest.
    fn odd_view(frac: u32) -> SpanInput {
        let step = crate::real::pow2_f64(-(frac as i32));
        SpanInput {
            frac,
            tr: [1.0 + step, 1.0, 0.0],
            ..input(1, 1)
        }
    }

    /// The f64 ray of the reference for (row, col).
    fn ray(inp: &SpanInput, row: u32, col: u32) -> [f64; 3] {
        let a = (f64::from(col) + 0.5) / f64::from(inp.size.width);
        let b = (f64::from(row) + 0.5) / f64::from(inp.size.height);
        [0, 1, 2].map(|k| {
            inp.tl[k] + a * (inp.tr[k] - inp.tl[k]) + b * (inp.bl[k] - inp.tl[k]) - inp.eye[k]
        })
    }

    /// The near root in f64, for a sphere the ray hits.
    fn near(inp: &SpanInput, d: [f64; 3], c: [f64; 3], r: f64) -> Option<f64> {
        let f = [0, 1, 2].map(|k| c[k] - inp.eye[k]);
        let dd: f64 = (0..3).map(|k| d[k] * d[k]).sum();
        let a: f64 = (0..3).map(|k| d[k] * f[k]).sum();
        let cc: f64 = (0..3).map(|k| f[k] * f[k]).sum::<f64>() - r * r;
        let disc = a * a - dd * cc;
        (disc >= 0.0 && a > 0.0).then(|| (a - libm::sqrt(disc)) / dd)
    }

    #[test]
    fn a_common_factor_of_the_directions_changes_no_decision() {
        // `decide` divides D by its coefficients' common power of two.
        // Every test is homogeneous in D, so D times 2^5 traces the same
        // frame, sphere by sphere and row range by row range.
        let spheres = [
            ([0.0, 0.0, 3.0], 1.0),
            ([-1.25, 0.5, 4.0], 0.75),
            ([0.25, 0.125, 2.5], 0.5), // in front of the first two
            ([3.0, 0.0, 0.5], 1.0),    // partly beside the eye
            ([0.0, 0.0, -4.0], 1.0),   // behind the eye
            ([0.0, 0.5, 3.0], 0.5),    // tangent to the middle row of an odd grid
        ];
        for (w, h) in [(7, 5), (64, 48), (33, 128)] {
            let s = Spans::<8>::new(&input(w, h), spheres).unwrap();
            // No factor of two is left: some coefficient is odd.
            let bits = [s.origin, s.across, s.down]
                .iter()
                .flatten()
                .fold(0, |b, &c| b | c);
            assert_eq!(bits & 1, 1, "{w}x{h}");
            let up = |v: [i64; 3]| v.map(|c| c << 5);
            let scaled = Spans {
                origin: up(s.origin),
                across: up(s.across),
                down: up(s.down),
                // The depth tests' terms grow by 2^30: the wide ones hold them.
                pair_width: PairWidth::Wide,
                ..s.clone()
            };
            // The rows, not the terms (which scale by 2^5 and 2^10).
            let rows = |ranges: RowRanges<8>| {
                let first_last: std::vec::Vec<_> =
                    ranges.spheres.iter().map(|r| (r.first, r.last)).collect();
                (first_last, ranges.by_first)
            };
            assert_eq!(rows(scaled.row_ranges()), rows(s.row_ranges()), "{w}x{h}");
            for row in 0..h {
                for col in 0..w {
                    assert_eq!(
                        scaled.trace(row, col),
                        s.trace(row, col),
                        "{w}x{h} ({row}, {col})"
                    );
                    for index in 0..s.len() {
                        assert_eq!(scaled.covers(index, row, col), s.covers(index, row, col));
                    }
                }
            }
        }
    }

    #[test]
    fn the_lecture_camera_at_1024_squared_fits_twenty_fraction_bits() {
        // Undivided, D's coefficients reach 2^32 in units of 2^−20 and
        // A = D·D leaves i64: the fine trade-off scene in i12f20 was refused.
        let inp = SpanInput {
            frac: 20,
            size: Size::new(1024, 1024),
            ..input(1, 1)
        };
        let spheres = [([-0.5, 0.0, 3.0], 0.5), ([0.0, 0.0, 12.0], 6.0)];
        assert!(Spans::<8>::new(&inp, spheres).is_ok());
    }

    #[test]
    fn a_wide_value_converts_to_f64_from_its_magnitude() {
        for v in [
            0i128,
            1,
            -1,
            -(1 << 75),
            (1 << 75) + 1,
            -(1 << 100) - 3,
            i128::MIN,
            i128::MAX,
        ] {
            assert_eq!(Wide::from(v).to_f64(), v as f64, "{v}");
        }
        let big = Wide::product(i64::MAX.into(), i64::MAX.into()).wrapping_times(1 << 40);
        assert_eq!(big.to_f64(), (i64::MAX as f64).powi(2) * 2f64.powi(40));
        assert_eq!(big.negated().to_f64(), -big.to_f64());
    }

    #[test]
    fn spans_are_exactly_the_covered_columns() {
        let spheres = [
            ([0.0, 0.0, 3.0], 1.0),
            ([-1.25, 0.5, 4.0], 0.75),
            ([3.0, 0.0, 0.5], 1.0),   // partly beside the eye: a half-line
            ([0.0, 0.0, -4.0], 1.0),  // behind the eye
            ([0.0, 40.0, 0.0], 39.0), // nearly tangent to the plane of rows
            ([0.0, 0.5, 3.0], 0.5),   // tangent to the middle row of an odd grid
        ];
        for (w, h) in [(1, 1), (7, 5), (64, 48), (33, 128)] {
            let inp = input(w, h);
            let s = Spans::<8>::new(&inp, spheres).unwrap();
            for index in 0..s.len() {
                for row in 0..h {
                    let expected: std::vec::Vec<u32> =
                        (0..w).filter(|&col| s.covers(index, row, col)).collect();
                    let got = s.span(index, row);
                    match got {
                        None => assert!(expected.is_empty(), "{w}x{h} s{index} r{row}"),
                        Some((lo, hi)) => {
                            assert_eq!(expected, (lo..=hi).collect::<std::vec::Vec<_>>())
                        }
                    }
                    // Any hint gives the same span: the neighbours' spans,
                    // shifted ones, the whole row, one column, nonsense.
                    let mut hints = std::vec![(0, w - 1), (w / 2, w / 2), (w + 5, 3 * w), (9, 2)];
                    for r in [row.wrapping_sub(1), row + 1]
                        .into_iter()
                        .filter(|&r| r < h)
                    {
                        if let Some((lo, hi)) = s.span(index, r) {
                            hints.extend([(lo, hi), (lo + 2, hi + 3), (lo.saturating_sub(5), hi)]);
                        }
                    }
                    for hint in hints {
                        assert_eq!(s.span_near(index, row, Some(hint)), got, "hint {hint:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn row_ranges_hold_every_covered_row_and_prune_the_rest() {
        let spheres = [
            ([0.0, 0.0, 3.0], 1.0),
            ([-1.25, 0.5, 4.0], 0.75),
            ([3.0, 0.0, 0.5], 1.0),    // partly beside the eye: every row
            ([0.0, 0.0, -4.0], 1.0),   // behind the eye
            ([0.0, 40.0, 0.0], 39.0),  // nearly tangent to the plane of rows
            ([0.0, 0.875, 3.0], 0.25), // a few rows at the top
        ];
        for (w, h) in [(1, 1), (7, 5), (64, 48), (33, 128), (3, 3)] {
            let s = Spans::<8>::new(&input(w, h), spheres).unwrap();
            for index in 0..s.len() {
                let sphere = &s.spheres[index];
                let (first, last) = s.row_range(sphere, s.sphere_terms(sphere));
                for row in 0..h {
                    if s.span(index, row).is_some() {
                        assert!(first <= row && row <= last, "{w}x{h} s{index} r{row}");
                    }
                }
            }
        }
        // The pruning bites: the small sphere near the top edge keeps a
        // handful of the 128 rows, with a row of margin at most each side.
        let s = Spans::<8>::new(&input(33, 128), spheres).unwrap();
        let (first, last) = s.row_range(&s.spheres[5], s.sphere_terms(&s.spheres[5]));
        let covered: std::vec::Vec<u32> = (0..128).filter(|&r| s.span(5, r).is_some()).collect();
        assert!(covered.len() > 4, "{covered:?}");
        assert!(first + 1 >= covered[0] && last <= covered[covered.len() - 1] + 1);
        // Behind the eye the rows of the cone's other nappe are kept (the
        // range is only a superset); `span` then finds no column in them.
        assert!((0..128).all(|r| s.span(3, r).is_none()));
    }

    #[test]
    fn first_row_finds_the_switch_from_any_guess() {
        for lo in 0..4 {
            for hi in lo..lo + 12 {
                for switch in lo..=hi + 1 {
                    for guess in (0..hi + 6).chain([u32::MAX]) {
                        let mut asked = std::vec::Vec::new();
                        let found = first_row(lo, hi, guess, &mut |i| {
                            asked.push(i);
                            i >= switch
                        });
                        assert_eq!(found, switch, "{lo}..={hi} guess {guess}");
                        // Only rows of the range are tested.
                        assert!(asked.iter().all(|&i| lo <= i && i <= hi), "{asked:?}");
                    }
                }
            }
        }
        // A right guess costs two tests; a far one a few more, not a walk.
        let mut tests = 0;
        assert_eq!(
            first_row(0, 4095, 1000, &mut |i| {
                tests += 1;
                i >= 1000
            }),
            1000
        );
        assert_eq!(tests, 2);
        tests = 0;
        assert_eq!(
            first_row(0, 4095, 0, &mut |i| {
                tests += 1;
                i >= 3000
            }),
            3000
        );
        assert!(tests <= 26, "{tests}");
    }

    #[test]
    fn row_ranges_are_the_rows_of_a_real_root() {
        // Where R is strictly concave the range is exactly the rows with
        // R ≥ 0, as every row's exact R gives it: spheres across the grid,
        // touching its first and last rows, above and below it (no row),
        // tiny, and one whose rim passes between two rows.
        let mut spheres = std::vec![
            ([0.0, 0.0, 3.0], 1.0),
            ([0.0, 0.875, 3.0], 0.25),
            ([0.25, -1.0, 3.0], 0.5), // cut by the last row's ray
            ([-0.5, 1.0, 3.0], 0.5),  // cut by the first row's ray
            ([0.0, 3.0, 3.0], 0.5),   // above the grid
            ([0.0, -3.0, 3.0], 0.5),  // below it
            ([0.5, 0.5, 7.0], 0.0625),
            ([0.0, 0.0, -4.0], 1.0), // behind the eye
            // Tangent to the plane y = 0 through the eye, from above and
            // below: the middle row of an odd grid has R = 0 exactly.
            ([0.0, 0.5, 3.0], 0.5),
            ([0.25, -0.25, 4.0], 0.25),
        ];
        for k in 0..24 {
            // Small spheres stepped across the grid's top edge.
            let y = 0.75 + f64::from(k) / 32.0;
            spheres.push(([0.0, y, 3.0], 0.5));
        }
        // Concave ranges at the first row, at the last, empty ones, and
        // ends where R = 0.
        let mut edges = [0; 4];
        for (w, h) in [(3, 3), (7, 5), (33, 128), (64, 48), (16, 1000)] {
            let s = Spans::<40>::new(&input(w, h), spheres.iter().copied()).unwrap();
            for (index, sphere) in s.spheres.iter().enumerate() {
                let terms = s.sphere_terms(sphere);
                let got = s.row_range(sphere, terms);
                let r = |row| s.row_power(sphere, terms, row);
                let concave =
                    terms.alpha < 0 && !r(2).minus(r(1)).minus(r(1).minus(r(0))).is_non_negative();
                let rows: std::vec::Vec<u32> = (0..h).filter(|&i| r(i).is_non_negative()).collect();
                let expected = match (concave, rows.first(), rows.last()) {
                    (false, _, _) => (0, h - 1),
                    (true, Some(&first), Some(&last)) => (first, last),
                    (true, _, _) => (1, 0),
                };
                assert_eq!(got, expected, "{w}x{h} sphere {index}");
                if concave {
                    edges[0] += usize::from(got.0 == 0);
                    edges[1] += usize::from(got.1 == h - 1);
                    edges[2] += usize::from(got.0 > got.1);
                    let tangent = |row| row < h && r(row).signum() == 0;
                    edges[3] += usize::from(tangent(got.0) || tangent(got.1));
                    // One interval.
                    assert_eq!(
                        rows.len() as u32,
                        (expected.1 + 1).saturating_sub(expected.0)
                    );
                }
            }
        }
        assert!(edges.iter().all(|&n| n > 0), "{edges:?}");
    }

    #[test]
    fn disjoint_pairs_are_decided_once_as_directly() {
        let spheres = [
            ([0.0, 0.0, 3.0], 1.0),
            ([0.5, 0.25, 3.5], 1.0), // intersects the first
            ([0.0, 0.0, 3.0], 0.5),  // nested in the first
            ([2.0, 0.0, 3.0], 1.0),  // touches the first: not disjoint
            ([0.0, 3.0, 9.0], 1.0),  // apart from all
        ];
        let s = Spans::<8>::new(&input(8, 8), spheres).unwrap();
        for a in 0..s.len() {
            for b in 0..s.len() {
                let direct = balls_disjoint(&s.spheres[a], &s.spheres[b]);
                assert_eq!(s.disjoint(a, b), direct, "{a} {b}");
            }
        }
        assert!(!s.disjoint(0, 3) && s.disjoint(0, 4) && !s.disjoint(0, 2));
        // Past the masks' 64 spheres, and pairs apart along one axis by
        // more, exactly or less than the radii (the quick test's edge).
        let many: std::vec::Vec<([f64; 3], f64)> = (0..70u32)
            .map(|k| {
                // Multiples of 1/16: exact in the format and in f64.
                let at = |v: u32| f64::from(v) / 16.0;
                let (x, y) = (at(k * 7 % 32) - 1.0, at(k * 5 % 24) - 0.75);
                ([x, y, 3.0 + at(2 * k)], 0.25 + at(k % 3))
            })
            .chain([
                ([0.0, 0.0, 20.0], 0.5),
                ([1.0, 0.0, 20.0], 0.5),
                ([1.0, 0.5, 20.0], 0.5),
            ])
            .collect();
        let s = Spans::<80>::new(&input(8, 8), many.iter().copied()).unwrap();
        for a in 0..s.len() {
            for b in 0..s.len() {
                let direct = balls_disjoint(&s.spheres[a], &s.spheres[b]);
                assert_eq!(s.disjoint(a, b), direct, "{a} {b}");
                let d = |k: usize| many[a].0[k] - many[b].0[k];
                let exact = d(0) * d(0) + d(1) * d(1) + d(2) * d(2);
                let reach = many[a].1 + many[b].1;
                assert_eq!(direct, exact > reach * reach, "{a} {b}");
            }
        }
        assert!(!s.disjoint(70, 71) && s.disjoint(70, 72));
    }

    #[test]
    fn narrow_wide_products_are_the_wide_products() {
        let a_values = [0i64, 1, -1, 7, -12_345, i64::MAX, i64::MIN + 1, i64::MIN];
        let b_values = [
            0i128,
            1,
            -1,
            3,
            i128::from(u64::MAX),
            -i128::from(u64::MAX) - 1,
            i128::MAX,
            i128::MIN + 1,
            i128::MIN,
        ];
        for a in a_values {
            for b in b_values {
                // Both sides exact: 2^63·2^127 = 2^190 < 2^254.
                assert_eq!(
                    Wide::product_i64(a, b),
                    Wide::product(i128::from(a), b),
                    "{a}·{b}"
                );
            }
        }
        for v in [0, 1, -1, i128::MAX, i128::MIN] {
            assert_eq!(Wide::from(v), Wide::product(v, 1), "{v}");
        }
    }

    #[test]
    fn pair_terms_in_i128_are_the_wide_terms_up_to_the_bound() {
        // Directions, offsets and powers from small to where the depth
        // test's bound (`p_bound` of `Spans::decide`, from these values)
        // reaches 2^126: there, and only there, `decide` takes i128.
        let mut checked = [0usize; 2];
        for d_exp in [0u32, 8, 16, 22, 26, 30] {
            for f_exp in [0u32, 10, 20, 30] {
                for c_exp in [0u32, 20, 40, 60, 62] {
                    let d = [1i64 << d_exp, -(3 << d_exp) / 2, (1 << d_exp) - 1];
                    let offset = |s: i64| {
                        let f = (1i64 << f_exp) - 1;
                        [f, s * (f / 3), -(f / 2)].map(|c| c as i32)
                    };
                    let power = |k: i64| ((1i64 << c_exp) - 1 - k).max(1);
                    let x = SpanSphere {
                        offset: offset(1),
                        radius: 1,
                        power: power(0),
                    };
                    let y = SpanSphere {
                        offset: offset(-1),
                        radius: 1,
                        power: power(1 << c_exp.saturating_sub(1)),
                    };
                    let (a_max, big_a, c) = (
                        3.0 * 2f64.powi(d_exp as i32 + f_exp as i32 + 1),
                        3.0 * 2f64.powi(2 * d_exp as i32 + 2),
                        2f64.powi(c_exp as i32),
                    );
                    let bound = 4.0 * big_a * c * c + 32.0 * a_max * a_max * c;
                    let wide = PairTerms::at(d, &x, &y, PairWidth::Wide);
                    if bound < 2f64.powi(126) {
                        checked[0] += 1;
                        assert_eq!(PairTerms::at(d, &x, &y, PairWidth::I128), wide);
                    } else {
                        checked[1] += 1;
                    }
                }
            }
        }
        // Both sides of the threshold were reached.
        assert!(checked[0] > 20 && checked[1] > 20, "{checked:?}");
    }

    #[test]
    fn keyed_sorts_order_by_key_then_index() {
        let edge = (1i64 << 46) - 1;
        let pairs = [
            (3, 7),
            (-edge, 2),
            (edge, 0),
            (3, 1),
            (-1, 65535),
            (0, 0),
            (-1, 0),
        ];
        let mut keys: std::vec::Vec<i64> = pairs.iter().map(|&(k, i)| keyed(k, i)).collect();
        sort_keys(&mut keys);
        // Longer than the first gaps, in reverse, and shuffled.
        let mut long: std::vec::Vec<i64> = (0..2000)
            .rev()
            .map(|k| keyed(k % 37 - 18, k as u16))
            .collect();
        let mut sorted = long.clone();
        sorted.sort();
        sort_keys(&mut long);
        assert_eq!(long, sorted);
        let mut expected = pairs.to_vec();
        expected.sort();
        let back: std::vec::Vec<(i64, u16)> =
            keys.iter().map(|&k| (k >> 16, index_of(k))).collect();
        assert_eq!(back, expected);
        sort_keys(&mut []);
    }

    #[test]
    fn wide_products_are_exact() {
        let small = [
            0i128,
            1,
            -1,
            3,
            -7,
            i128::from(i64::MAX),
            i128::from(i64::MIN) + 1,
        ];
        for a in small {
            for b in small {
                let p = a * b;
                // A product that fits i128 sign-extends into 256 bits.
                let expected = Wide {
                    hi: if p < 0 { -1 } else { 0 },
                    lo: p as u128,
                };
                assert_eq!(Wide::product(a, b), expected, "{a}·{b}");
                assert_eq!(Wide::product(a, b).minus(expected), Wide { hi: 0, lo: 0 });
            }
        }
        // (2^127 − 1)² = 2^254 − 2^128 + 1.
        let m = i128::MAX;
        let square = Wide {
            hi: (1 << 126) - 1,
            lo: 1,
        };
        assert_eq!(Wide::product(m, m), square);
        assert_eq!(Wide::product(-m, m), square.negated());
        assert_eq!(Wide::product(-m, -m), square);
        assert!(Wide::product(-m, m) < Wide::product(-1, 1));
        assert_eq!(square.minus(square.negated()).hi, i128::MAX - 1);
        assert_eq!(square.negated().plus(square), Wide { hi: 0, lo: 0 });
        assert_eq!(square.plus(square), square.minus(square.negated()));
        let signs = [
            square.signum(),
            square.negated().signum(),
            Wide::product(0, m).signum(),
        ];
        assert_eq!(signs, [1, -1, 0]);
        // Short products mod 2^256: exact where the product fits (every
        // product of an i128 and a u64 does), and wrapped sums that land in
        // range exact too.
        let ks = [0u64, 1, 2, 3, 1 << 63, u64::MAX];
        for a in small.into_iter().chain([m, -m, i128::MIN + 1]) {
            for k in ks {
                let w = Wide::product(a, 1).wrapping_times(k);
                let expected = Wide::product(a, 1)
                    .wrapping_times(k / 2)
                    .plus(Wide::product(a, 1).wrapping_times(k - k / 2));
                assert_eq!(w, expected, "{a}·{k}");
                assert_eq!(w, Wide::product(a, i128::from(k)), "{a}·{k}");
            }
        }
        // (2^254 − 2^128 + 1)·4 wraps past 2^256; minus its own triple
        // (also wrapped), it is the square again.
        let big = square.wrapping_times(4).minus(square.wrapping_times(3));
        assert_eq!(big, square);
        assert_eq!(
            square.negated().wrapping_times(2),
            square.plus(square).negated()
        );
        // A carry out of the low half.
        let carry = Wide {
            hi: 0,
            lo: u128::MAX,
        }
        .plus(Wide { hi: 0, lo: 1 });
        assert_eq!(carry, Wide { hi: 1, lo: 0 });
    }

    #[test]
    fn depth_order_matches_f64_where_it_is_clear() {
        // Intersecting pairs at many angles, and a disjoint pair.
        let spheres = [
            ([0.0, 0.0, 3.0], 1.0),
            ([0.5, 0.25, 3.5], 1.0),
            ([-0.75, 0.0, 2.5], 0.5),
            ([0.0, 0.0, 3.0], 0.5), // nested in the first
            ([0.25, -1.5, 6.0], 1.0),
        ];
        let inp = input(64, 64);
        let s = Spans::<8>::new(&inp, spheres).unwrap();
        let mut decided = 0;
        for row in 0..64 {
            for col in 0..64 {
                let d = ray(&inp, row, col);
                for a in 0..spheres.len() {
                    for b in 0..spheres.len() {
                        if a == b || !s.covers(a, row, col) || !s.covers(b, row, col) {
                            continue;
                        }
                        let ta = near(&inp, d, spheres[a].0, spheres[a].1).unwrap();
                        let tb = near(&inp, d, spheres[b].0, spheres[b].1).unwrap();
                        assert_eq!(
                            s.in_front(a, b, row, col),
                            !s.in_front(b, a, row, col),
                            "antisymmetric"
                        );
                        if libm::fabs(ta - tb) > 1e-9 {
                            assert_eq!(s.in_front(a, b, row, col), ta < tb, "{a} {b} {row} {col}");
                            decided += 1;
                        }
                    }
                }
            }
        }
        assert!(decided > 500, "{decided}");
    }

    #[test]
    fn row_walks_show_what_trace_shows() {
        // Intersecting triples (stepped runs), a nested pair, a disjoint
        // one, and four mutually intersecting spheres (more pairs than
        // are stepped: direct tests).
        let spheres = [
            ([0.0, 0.0, 3.0], 1.0),
            ([0.5, 0.25, 3.5], 1.0),
            ([-0.75, 0.0, 2.5], 0.5),
            ([0.0, 0.0, 3.0], 0.5),
            ([0.25, -1.5, 6.0], 1.0),
            ([0.0, 0.5, 3.25], 0.75),
        ];
        for (w, h) in [(64, 64), (5, 3), (97, 40)] {
            let s = Spans::<8>::new(&input(w, h), spheres).unwrap();
            let ranges = s.row_ranges();
            for (left, right) in [(0, w), (1, w - 1), (w / 2, w / 2 + 1)] {
                // One walk moved down the rows, as a draw moves it: each
                // row starts from the previous row's spans.
                let mut walk = RowWalk::new(&s, &ranges, 0, left, right);
                for row in 0..h {
                    walk.next_row(&s, &ranges, row, left, right);
                    for col in left..right {
                        assert_eq!(
                            walk.visible(&s, col),
                            s.trace(row, col),
                            "{w}x{h} ({row}, {col})"
                        );
                    }
                }
                // Answered run by run, as a draw asks: every column of a
                // run shows its answer, and a run ends only where the
                // covering spheres change (or the area does).
                let cover = |row, col| {
                    (0..s.len())
                        .filter(|&i| s.covers(i, row, col))
                        .collect::<std::vec::Vec<_>>()
                };
                for row in 0..h {
                    walk.next_row(&s, &ranges, row, left, right);
                    let mut col = left;
                    while col < right {
                        let (shown, length) = walk.visible_run(&s, col);
                        for c in col..col + length {
                            assert_eq!(shown, s.trace(row, c), "{w}x{h} ({row}, {c})");
                        }
                        let end = walk.run_end;
                        assert!(end > col && end <= right, "{w}x{h} ({row}, {col})");
                        if end < right {
                            assert_ne!(
                                cover(row, end - 1),
                                cover(row, end),
                                "{w}x{h} ({row}, {end})"
                            );
                        }
                        col += length;
                    }
                }
            }
        }
    }

    #[test]
    fn at_the_largest_accepted_magnitude_nothing_overflows() {
        // The finest format the span path accepts for a far, large scene
        // at 4096²: the bound on the tests' products is then within a
        // factor 2^6 of LIMIT (the largest are of degree 6 in the inputs).
        // Debug builds check every i128 step for overflow, so walking rows
        // through intersecting spheres there exercises the bounds.
        let spheres = [
            ([0.0, 0.0, 12.0], 6.0),
            ([1.0, 0.5, 10.0], 5.0),
            ([-2.0, 0.0, 9.0], 1.0),
        ];
        let at = |frac: u32| SpanInput {
            frac,
            size: Size::new(4096, 4096),
            ..odd_view(frac)
        };
        let finest = (0..=24)
            .rev()
            .find(|&f| Spans::<4>::new(&at(f), spheres).is_ok())
            .unwrap();
        assert!(Spans::<4>::new(&at(finest + 1), spheres).is_err());
        let s = Spans::<4>::new(&at(finest), spheres).unwrap();
        let ranges = s.row_ranges();
        for row in (0..4096).step_by(97).chain([0, 2047, 4095]) {
            let mut walk = RowWalk::new(&s, &ranges, row, 0, 4096);
            for col in 0..4096 {
                let shown = walk.visible(&s, col);
                if col % 61 == 0 || col == 4095 {
                    assert_eq!(shown, s.trace(row, col), "({row}, {col})");
                }
            }
        }
    }

    #[test]
    fn identical_spheres_tie_to_the_first() {
        let inp = input(3, 3);
        let s = Spans::<2>::new(&inp, [([0.0, 0.0, 3.0], 1.0); 2]).unwrap();
        assert!(s.in_front(0, 1, 1, 1));
        assert!(!s.in_front(1, 0, 1, 1));
    }

    #[test]
    fn refuses_what_it_cannot_do_exactly() {
        let inp = input(8, 8);
        let refusal = |inp: &SpanInput, spheres: &[([f64; 3], f64)]| {
            Spans::<1>::new(inp, spheres.iter().copied()).err()
        };
        // The eye inside or on a sphere, named by its index.
        let inside = Some(SpanRefusal::EyeInSphere { sphere: 0 });
        assert_eq!(refusal(&inp, &[([0.0, 0.0, -1.0], 0.5)]), inside);
        assert_eq!(refusal(&inp, &[([0.0, 0.0, 0.0], 1.0)]), inside);
        // A value between the format's steps.
        let off_grid = Some(SpanRefusal::OffGrid);
        assert_eq!(refusal(&inp, &[([0.001, 0.0, 3.0], 1.0)]), off_grid);
        // Products past LIMIT: far spheres at a fine resolution.
        let fine = SpanInput {
            size: Size::new(4096, 4096),
            ..odd_view(24)
        };
        let large = Some(SpanRefusal::ProductsTooLarge);
        assert_eq!(refusal(&fine, &[([0.0, 0.0, 100.0], 1.0)]), large);
        // Too many spheres for the capacity.
        let full = Some(SpanRefusal::CapacityExceeded);
        assert_eq!(refusal(&inp, &[([0.0, 0.0, 3.0], 1.0); 2]), full);
        // More spheres than a walk's 16-bit indices hold, whatever the
        // capacity (in a thread with room for so large a scene).
        let many = std::thread::Builder::new()
            .stack_size(1 << 28)
            .spawn(|| {
                let spheres = (0..65537).map(|k| ([f64::from(k) / 256.0, 0.0, 3.0], 0.25));
                Spans::<65540>::new(&input(8, 8), spheres).err()
            })
            .unwrap()
            .join()
            .unwrap();
        assert_eq!(many, full);
        // Every reason reads as a sentence for `--explain`.
        let sphere = SpanRefusal::EyeInSphere { sphere: 2 }.to_string();
        assert_eq!(sphere, "the eye is on or inside sphere 2");
    }
}
