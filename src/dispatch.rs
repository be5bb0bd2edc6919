//! From a run-time [`Format`] to the compile-time type that implements it.
//!
//! The renderer is generic over [`Real`]; a tool that reads the format from
//! its command line (or firmware that picks it from a scene) has a value,
//! not a type. [`with_format`] bridges the two: it calls the visitor's
//! generic method with the type named by the format, so that callers write
//! their code once, generically, and never match on formats themselves.

use fixed::types::extra::{
    U0, U1, U2, U3, U4, U5, U6, U7, U8, U9, U10, U11, U12, U13, U14, U15, U16, U17, U18, U19, U20,
    U21, U22, U23, U24, U25, U26, U27, U28, U29, U30, U31, U32, U33, U34, U35, U36, U37, U38, U39,
    U40, U41, U42, U43, U44, U45, U46, U47, U48, U49, U50, U51, U52, U53, U54, U55, U56, U57, U58,
    U59, U60, U61, U62, U63, U64,
};
use fixed::{FixedI16, FixedI32, FixedI64};

use crate::format::{Format, Kind};
use crate::real::Real;

/// Code that is generic over the number format, run by [`with_format`] for
/// a format chosen at run time.
///
/// ```
/// use fixray::{with_format, Format, FormatVisitor, Real};
///
/// /// The working magnitude's exponent of a format.
/// struct WorkExp;
/// impl FormatVisitor for WorkExp {
///     type Output = i32;
///     fn visit<S: Real>(self) -> i32 {
///         S::WORK_EXP
///     }
/// }
/// let format: Format = "i16f16".parse().unwrap();
/// assert_eq!(with_format(format, WorkExp), 6);
/// ```
pub trait FormatVisitor {
    /// What the visit returns.
    type Output;

    /// Runs with `S`, the type that implements the chosen format.
    fn visit<S: Real>(self) -> Self::Output;
}

/// Generates the match from a format to its type. Each fraction width and
/// its type-level number are written once: the 16-bit layouts use the first
/// group and then `U16`, 32-bit the first two and then `U32`, 64-bit all
/// three and then `U64`.
///
/// The match is total without a fallback to another format: a [`Format`]
/// holds only valid layouts, so the last arm of each width (written `_`,
/// because the compiler cannot see that invariant) is exactly
/// `frac = bits`.
macro_rules! dispatch {
    (
        $format:expr, $visitor:expr;
        [$($f16:literal $u16:ident)*] [$($f32:literal $u32:ident)*] [$($f64:literal $u64:ident)*]
    ) => {
        match $format.0 {
            Kind::F32 => $visitor.visit::<f32>(),
            Kind::F64 => $visitor.visit::<f64>(),
            Kind::Fixed { bits: 16, frac } => match frac {
                $($f16 => $visitor.visit::<FixedI16<$u16>>(),)*
                _ => $visitor.visit::<FixedI16<U16>>(),
            },
            Kind::Fixed { bits: 32, frac } => match frac {
                $($f16 => $visitor.visit::<FixedI32<$u16>>(),)*
                $($f32 => $visitor.visit::<FixedI32<$u32>>(),)*
                _ => $visitor.visit::<FixedI32<U32>>(),
            },
            // `bits` is 64 here: 16 and 32 are matched above.
            Kind::Fixed { frac, .. } => match frac {
                $($f16 => $visitor.visit::<FixedI64<$u16>>(),)*
                $($f32 => $visitor.visit::<FixedI64<$u32>>(),)*
                $($f64 => $visitor.visit::<FixedI64<$u64>>(),)*
                _ => $visitor.visit::<FixedI64<U64>>(),
            },
        }
    };
}

/// Runs `visitor` with the type that implements `format`: `f32`, `f64`,
/// or `FixedI16<Frac>`, `FixedI32<Frac>`, `FixedI64<Frac>` for its
/// fraction bits (all 115 fixed layouts). Every [`Format`] names one, so
/// there is no fallback.
///
/// ```
/// use fixray::{with_format, Camera, Format, FormatVisitor, Real, Renderer, Scene, Sphere, Vec3};
///
/// /// Traces the centre pixel of a scene in the visited format.
/// struct Centre<'a>(&'a Scene<f64, 4>);
/// impl FormatVisitor for Centre<'_> {
///     type Output = Result<Option<usize>, fixray::SceneError>;
///     fn visit<S: Real>(self) -> Self::Output {
///         let scene = self.0.to_format::<S, 4>()?;
///         Ok(Renderer::new(&scene).trace(2, 2))
///     }
/// }
/// let mut scene = Scene::<f64, 4>::new(Camera::lecture(5, 5)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 1.0, [0.5; 3])?)?;
/// for name in ["f32", "i8f8", "i16f16", "i40f24"] {
///     let format: Format = name.parse().unwrap();
///     assert_eq!(with_format(format, Centre(&scene))?, Some(0), "{name}");
/// }
/// # Ok::<(), fixray::SceneError>(())
/// ```
pub fn with_format<V: FormatVisitor>(format: Format, visitor: V) -> V::Output {
    dispatch!(
        format, visitor;
        [0 U0 1 U1 2 U2 3 U3 4 U4 5 U5 6 U6 7 U7 8 U8 9 U9 10 U10 11 U11 12 U12 13 U13 14 U14 15 U15]
        [16 U16 17 U17 18 U18 19 U19 20 U20 21 U21 22 U22 23 U23 24 U24 25 U25 26 U26 27 U27 28 U28 29 U29
         30 U30 31 U31]
        [32 U32 33 U33 34 U34 35 U35 36 U36 37 U37 38 U38 39 U39 40 U40 41 U41 42 U42 43 U43 44 U44 45 U45
         46 U46 47 U47 48 U48 49 U49 50 U50 51 U51 52 U52 53 U53 54 U54 55 U55 56 U56 57 U57 58 U58 59 U59
         60 U60 61 U61 62 U62 63 U63]
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::CANDIDATE_FORMATS;

    /// Returns the visited type's own format.
    struct FormatOf;
    impl FormatVisitor for FormatOf {
        type Output = Format;
        fn visit<S: Real>(self) -> Format {
            S::FORMAT
        }
    }

    #[test]
    fn every_candidate_maps_to_its_own_type() {
        for format in CANDIDATE_FORMATS {
            assert_eq!(with_format(format, FormatOf), format);
        }
    }

    #[test]
    fn every_layout_is_a_candidate() {
        // 17 + 33 + 65 fixed layouts, f32 and f64, each once.
        let mut seen = 0;
        for bits in [16u8, 32, 64] {
            for frac in 0..=bits {
                let format = Format::fixed(bits - frac, frac).expect("a layout");
                assert!(CANDIDATE_FORMATS.contains(&format), "{format}");
                assert_eq!(with_format(format, FormatOf), format);
                seen += 1;
            }
        }
        assert_eq!(seen, 115);
        assert_eq!(CANDIDATE_FORMATS.len(), seen + 2);
    }
}
