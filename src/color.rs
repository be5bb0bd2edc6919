//! Colour: quantizing `Ia·ρa` to 8 bits, and ordered dithering for 1-bit
//! panels.

use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, Rgb888};

/// Quantizes a colour component in `[0, 1]` to 8 bits as
/// `floor(255·c + 0.5)`.
///
/// ```
/// assert_eq!(fixray::quantize(0.0), 0);
/// assert_eq!(fixray::quantize(0.5), 128);
/// assert_eq!(fixray::quantize(1.0), 255);
/// ```
pub fn quantize(c: f64) -> u8 {
    // c ∈ [0, 1] gives [0.5, 255.5): the cast never truncates a value
    // above 255. A NaN casts to 0; validated scenes have none.
    libm::floor(255.0 * c.clamp(0.0, 1.0) + 0.5) as u8
}

/// `Ia·ρa` per channel, quantized.
///
/// The product is formed in `f64` from the scene's stored values: colours
/// are not values of the geometry's number format (see [`crate::Scene`]),
/// so every format gets the reference's colour exactly. Colour is a
/// per-sphere constant, computed once per frame, so its cost does not
/// scale with pixels.
///
/// ```
/// use embedded_graphics_core::pixelcolor::Rgb888;
/// // 255 · 0.9 = 229.5 (just above, in f64): rounds up, as the reference does.
/// assert_eq!(fixray::shade([1.0; 3], [0.9, 0.5, 0.0]), Rgb888::new(230, 128, 0));
/// ```
pub fn shade(light: [f64; 3], coefficients: [f64; 3]) -> Rgb888 {
    let [l0, l1, l2] = light;
    let [c0, c1, c2] = coefficients;
    Rgb888::new(quantize(l0 * c0), quantize(l1 * c1), quantize(l2 * c2))
}

/// A quantized colour with no light applied (the background).
pub fn quantize_rgb(color: [f64; 3]) -> Rgb888 {
    let [r, g, b] = color;
    Rgb888::new(quantize(r), quantize(g), quantize(b))
}

/// The 4×4 Bayer matrix: each entry is the rank at which that cell turns on.
const BAYER_4X4: [[u8; 4]; 4] = [[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]];

/// Whether pixel `(x, y)` of a 1-bit panel is on, dithering the colour's
/// luma with a 4×4 ordered (Bayer) pattern.
///
/// A 4×4 cell of luma `L` has `round(16·L/255)` pixels on, so ambient
/// shades stay distinguishable on a monochrome OLED; black is all off and
/// white all on.
///
/// ```
/// use embedded_graphics_core::pixelcolor::Rgb888;
/// use fixray::dither_on;
/// let count = |c| (0..4).flat_map(|y| (0..4).map(move |x| (x, y))).filter(|&(x, y)| dither_on(c, x, y)).count();
/// assert_eq!(count(Rgb888::new(0, 0, 0)), 0);
/// assert_eq!(count(Rgb888::new(128, 128, 128)), 8);
/// assert_eq!(count(Rgb888::new(255, 255, 255)), 16);
/// ```
pub fn dither_on(color: Rgb888, x: u32, y: u32) -> bool {
    let luma = u32::from(Gray8::from(color).luma());
    let rank = u32::from(BAYER_4X4[(y % 4) as usize][(x % 4) as usize]);
    // On iff rank < 16·L/255 rounded: compare 255·(2·rank + 1) < 32·L
    // in integers.
    255 * (2 * rank + 1) < 32 * luma
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantize_rounds_half_up() {
        assert_eq!(quantize(0.2), 51);
        assert_eq!(quantize(0.9), 230); // 229.50000000000000566 in f64
        assert_eq!(quantize(0.9f32 as f64), 229); // 0.9f32 is below 0.9
        assert_eq!(quantize(1.0 / 255.0 * 0.5), 1);
        assert_eq!(quantize(1.0 / 255.0 * 0.49), 0);
    }

    #[test]
    fn dither_levels_are_monotonic() {
        let mut last = 0;
        for l in 0..=255u8 {
            let c = Rgb888::new(l, l, l);
            let on = (0..16).filter(|i| dither_on(c, i % 4, i / 4)).count();
            assert!(on >= last);
            last = on;
        }
    }
}
