//! Names of number formats: `f32`, `f64` and `iNfM`.

use crate::real::pow2_f64;
use core::fmt;
use core::str::FromStr;

/// A number format, as named on the command line and in reports.
///
/// Opaque and valid by construction: `f32`, `f64`, or a signed fixed-point
/// layout of 16, 32 or 64 bits with `0..=bits` fraction bits, each of which
/// [`crate::with_format`] runs with its own type. Build one by parsing a
/// name, with [`Format::fixed`], or from a type with [`Format::of`].
///
/// ```
/// use fixed::types::I12F20;
/// use fixray::Format;
///
/// let f: Format = "i12f20".parse().unwrap();
/// assert_eq!(f, Format::fixed(12, 20).unwrap());
/// assert_eq!(f, Format::of::<I12F20>());
/// assert_eq!((f.bits(), f.frac_bits(), f.int_bits()), (32, Some(20), Some(12)));
/// assert_eq!(f.to_string(), "i12f20");
/// assert!("i12f21".parse::<Format>().is_err()); // 33 bits
/// assert_eq!(Format::fixed(12, 21), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Format(pub(crate) Kind);

/// The layout behind a [`Format`]; only this module builds one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Kind {
    /// IEEE 754 single precision.
    F32,
    /// IEEE 754 double precision.
    F64,
    /// A signed fixed-point type of `bits` bits (16, 32 or 64), `frac` of
    /// them after the binary point (`0..=bits`).
    Fixed { bits: u8, frac: u8 },
}

impl Format {
    /// IEEE 754 single precision.
    pub const F32: Format = Format(Kind::F32);

    /// IEEE 754 double precision.
    pub const F64: Format = Format(Kind::F64);

    /// The signed fixed-point format `i{int_bits}f{frac_bits}`; `None`
    /// unless `int_bits + frac_bits` is 16, 32 or 64.
    pub const fn fixed(int_bits: u8, frac_bits: u8) -> Option<Format> {
        match int_bits.checked_add(frac_bits) {
            Some(bits @ (16 | 32 | 64)) => Some(Format(Kind::Fixed {
                bits,
                frac: frac_bits,
            })),
            _ => None,
        }
    }

    /// The format that the number type `T` implements.
    pub const fn of<T: crate::Real>() -> Format {
        T::FORMAT
    }

    /// A fixed layout of `bits` bits, `frac` fraction bits, for the
    /// crate's own types, whose layouts are valid (`frac ≤ bits`, bits 16,
    /// 32 or 64).
    pub(crate) const fn fixed_layout(bits: u8, frac: u8) -> Format {
        Format(Kind::Fixed { bits, frac })
    }

    /// Total width of one number in bits: 16, 32 or 64.
    pub const fn bits(self) -> u8 {
        match self.0 {
            Kind::F32 => 32,
            Kind::F64 => 64,
            Kind::Fixed { bits, .. } => bits,
        }
    }

    /// Whether this is a fixed-point format.
    pub const fn is_fixed(self) -> bool {
        matches!(self.0, Kind::Fixed { .. })
    }

    /// Storage size of one number, in bytes.
    pub const fn size_bytes(self) -> usize {
        match self.0 {
            Kind::F32 => 4,
            Kind::F64 => 8,
            Kind::Fixed { bits, .. } => bits as usize / 8,
        }
    }

    /// The smallest and largest representable values; `None` for f64,
    /// which holds every finite input.
    pub fn range(self) -> Option<(f64, f64)> {
        match self.0 {
            Kind::F32 => Some((f64::from(f32::MIN), f64::from(f32::MAX))),
            Kind::F64 => None,
            Kind::Fixed { bits, frac } => {
                let int = i32::from(bits) - i32::from(frac);
                let top = crate::real::pow2_f64(int - 1);
                Some((-top, top - crate::real::pow2_f64(-i32::from(frac))))
            }
        }
    }

    /// `x` rounded to the nearest value of the format (ties to even, as
    /// the conversions do), for an `x` that fits.
    pub(crate) fn round(self, x: f64) -> f64 {
        match self.0 {
            Kind::F32 => f64::from(x as f32),
            Kind::F64 => x,
            Kind::Fixed { frac, .. } => {
                libm::rint(x * pow2_f64(i32::from(frac))) * pow2_f64(-i32::from(frac))
            }
        }
    }

    /// Whether `x` is finite and, after rounding to this format, in range.
    ///
    /// ```
    /// use fixray::Format;
    /// let i8f8 = Format::fixed(8, 8).unwrap();
    /// assert!(i8f8.fits(127.998));
    /// assert!(!i8f8.fits(127.999)); // rounds up to 128
    /// assert!(i8f8.fits(-128.0));
    /// assert!(!Format::F32.fits(1e39));
    /// assert!(!Format::F64.fits(f64::NAN));
    /// ```
    pub fn fits(self, x: f64) -> bool {
        if !x.is_finite() {
            return false;
        }
        match self.0 {
            Kind::F32 => (x as f32).is_finite(),
            Kind::F64 => true,
            Kind::Fixed { bits, frac } => {
                // Scaling by 2^frac is exact; rint rounds ties to even like
                // the fixed crate's conversion does.
                let raw = libm::rint(x * crate::real::pow2_f64(i32::from(frac)));
                let top = crate::real::pow2_f64(i32::from(bits) - 1);
                raw >= -top && raw < top
            }
        }
    }

    /// The spacing of representable values near magnitude `m`.
    pub fn ulp_at(self, m: f64) -> f64 {
        let relative = |mantissa_bits: i32| {
            let (_, exp) = libm::frexp(m);
            crate::real::pow2_f64(exp - 1 - mantissa_bits)
        };
        match self.0 {
            Kind::F32 => relative(23),
            Kind::F64 => relative(52),
            Kind::Fixed { frac, .. } => crate::real::pow2_f64(-i32::from(frac)),
        }
    }

    /// `log2` of the working magnitude `W` (see [`crate::Real`]).
    ///
    /// With `I` integer bits (sign included) a fixed format holds magnitudes
    /// below `2^(I−1)`. `W = 2^(floor((I−1)/2) − 1)` gives
    /// `3·W² ≤ ¾·2^(I−1)`: a three-term dot product of scaled lengths fits.
    /// Floats carry their own exponent; `W = 1` keeps squares far from
    /// both overflow and underflow.
    pub const fn work_exp(self) -> i32 {
        match self.0 {
            Kind::F32 | Kind::F64 => 0,
            Kind::Fixed { bits, frac } => (bits as i32 - frac as i32 - 1).div_euclid(2) - 1,
        }
    }

    /// The spacing of representable values near `W`, divided by `W`: the
    /// relative resolution every rescaled quantity has (an upper bound for
    /// floats, whose spacing just above 1 is `2^−23` or `2^−52`).
    pub const fn relative_resolution(self) -> f64 {
        match self.0 {
            Kind::F32 => crate::real::pow2_f64(-23),
            Kind::F64 => crate::real::pow2_f64(-52),
            Kind::Fixed { frac, .. } => crate::real::pow2_f64(-(frac as i32) - self.work_exp()),
        }
    }

    /// Fraction bits (`i8f8` → 8); `None` for floats.
    pub const fn frac_bits(self) -> Option<u8> {
        match self.0 {
            Kind::Fixed { frac, .. } => Some(frac),
            _ => None,
        }
    }

    /// Integer bits, sign included (`i8f8` → 8); `None` for floats.
    pub const fn int_bits(self) -> Option<u8> {
        match self.0 {
            Kind::Fixed { bits, frac } => Some(bits - frac),
            _ => None,
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Kind::F32 => f.write_str("f32"),
            Kind::F64 => f.write_str("f64"),
            Kind::Fixed { bits, frac } => write!(f, "i{}f{}", bits - frac, frac),
        }
    }
}

/// A format name that is not `f32`, `f64` or `iNfM` with N + M ∈ {16, 32, 64}.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParseFormatError;

impl fmt::Display for ParseFormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("expected f32, f64 or iNfM with N + M = 16, 32 or 64 (e.g. i16f16)")
    }
}

impl core::error::Error for ParseFormatError {}

impl FromStr for Format {
    type Err = ParseFormatError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "f32" => return Ok(Format::F32),
            "f64" => return Ok(Format::F64),
            _ => {}
        }
        let rest = s.strip_prefix('i').ok_or(ParseFormatError)?;
        let (int, frac) = rest.split_once('f').ok_or(ParseFormatError)?;
        let digits =
            |t: &str| !t.is_empty() && t.len() <= 2 && t.bytes().all(|b| b.is_ascii_digit());
        if !digits(int) || !digits(frac) {
            return Err(ParseFormatError);
        }
        let int: u8 = int.parse().map_err(|_| ParseFormatError)?;
        let frac: u8 = frac.parse().map_err(|_| ParseFormatError)?;
        let bits = int.checked_add(frac).ok_or(ParseFormatError)?;
        match bits {
            16 | 32 | 64 => Ok(Format(Kind::Fixed { bits, frac })),
            _ => Err(ParseFormatError),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_fixed_layout() {
        for bits in [16u8, 32, 64] {
            for frac in 0..=bits {
                let f = Format::fixed(bits - frac, frac).unwrap();
                let name = f.to_string();
                assert_eq!(name.parse::<Format>(), Ok(f), "{name}");
            }
        }
        assert_eq!(
            "i0f16".parse(),
            Ok(Format(Kind::Fixed { bits: 16, frac: 16 }))
        );
        assert_eq!(
            "i64f0".parse(),
            Ok(Format(Kind::Fixed { bits: 64, frac: 0 }))
        );
        assert_eq!(Format::fixed(8, 9), None);
        assert_eq!(Format::fixed(255, 255), None);
        assert_eq!(Format::fixed(0, 64).map(Format::bits), Some(64));
    }

    #[test]
    fn refuses_malformed_names() {
        for bad in [
            "", "f16", "i16", "i16f", "if16", "i8f9", "i+8f8", "i008f8", "I16F16", "i16f16 ",
            "auto", "i255f255",
        ] {
            assert_eq!(bad.parse::<Format>(), Err(ParseFormatError), "{bad:?}");
        }
    }
}
