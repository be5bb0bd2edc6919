//! How far a render is from the f64 reference.

use core::fmt;

use embedded_graphics_core::pixelcolor::RgbColor;

use crate::real::Real;
use crate::reference::{Reference, neighbours};
use crate::render::Renderer;

/// The farthest a wrong pixel's distance to a reference silhouette is
/// searched. A farther one is reported as `SEARCH_RADIUS + 1`: past this,
/// the render is wrong in bulk and the exact distance tells nothing more.
pub const SEARCH_RADIUS: u32 = 32;

/// Metrics of one render against the reference.
///
/// ```
/// use fixed::types::I16F16;
/// use fixray::{Camera, Comparison, Reference, Renderer, Scene, Sphere, Vec3};
/// let mut scene = Scene::<f64, 2>::new(Camera::lecture(16, 16)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.2, 0.0, 3.0), 1.0, [0.5, 0.5, 0.5])?)?;
/// let fixed = scene.to_format::<I16F16, 2>()?;
/// let cmp = Comparison::new(&Reference::new(&scene), &Renderer::new(&fixed));
/// assert_eq!(cmp.interior_mismatches, 0);
/// # Ok::<(), fixray::SceneError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Pixels compared.
    pub pixels: u64,
    /// Pixels showing another sphere than the reference, where no
    /// neighbour shows another sphere in the reference.
    pub interior_mismatches: u64,
    /// Pixels showing another sphere than the reference, on a reference
    /// silhouette (a neighbour shows another sphere).
    pub silhouette_mismatches: u64,
    /// The largest difference of one 8-bit channel.
    pub max_channel_error: u8,
    /// The sum of squared channel differences, for [`Comparison::psnr`].
    pub squared_error: u64,
    /// The largest Chebyshev distance, in pixels, from a pixel showing the
    /// wrong sphere to the nearest reference silhouette pixel (0 when every
    /// wrong pixel is on a silhouette), capped at `SEARCH_RADIUS + 1`.
    pub max_silhouette_distance: u32,
}

impl Comparison {
    /// Compares every pixel of `render` with `reference`.
    pub fn new<S: Real, const N: usize, const M: usize, const L: usize, const K: usize, H: Real>(
        reference: &Reference<'_, N, L>,
        render: &Renderer<S, M, K, H>,
    ) -> Self {
        let camera = reference.scene().camera();
        let (rows, cols) = (camera.height(), camera.width());
        let mut cmp = Comparison {
            pixels: u64::from(rows) * u64::from(cols),
            interior_mismatches: 0,
            silhouette_mismatches: 0,
            max_channel_error: 0,
            squared_error: 0,
            max_silhouette_distance: 0,
        };
        for row in 0..rows {
            for col in 0..cols {
                let expected = reference.trace(row, col);
                let got = render.trace(row, col);
                let want = reference.color(row, col);
                let have = render.color(row, col);
                for (a, b) in [
                    (want.r(), have.r()),
                    (want.g(), have.g()),
                    (want.b(), have.b()),
                ] {
                    let diff = a.abs_diff(b);
                    cmp.max_channel_error = cmp.max_channel_error.max(diff);
                    cmp.squared_error += u64::from(diff) * u64::from(diff);
                }
                if expected == got {
                    continue;
                }
                let on_edge = neighbours(row, col, rows, cols)
                    .any(|(r, c)| reference.trace(r, c) != expected);
                if on_edge {
                    cmp.silhouette_mismatches += 1;
                } else {
                    cmp.interior_mismatches += 1;
                    let distance = silhouette_distance(reference, row, col);
                    cmp.max_silhouette_distance = cmp.max_silhouette_distance.max(distance);
                }
            }
        }
        cmp
    }

    /// Pixels showing another sphere than the reference.
    pub const fn mismatches(&self) -> u64 {
        self.interior_mismatches + self.silhouette_mismatches
    }

    /// Peak signal-to-noise ratio over all channels, in dB; infinite for
    /// an identical image.
    pub fn psnr(&self) -> f64 {
        if self.squared_error == 0 || self.pixels == 0 {
            return f64::INFINITY;
        }
        let mse = self.squared_error as f64 / (3.0 * self.pixels as f64);
        10.0 * libm::log10(255.0 * 255.0 / mse)
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} of {} pixels show another sphere than the f64 reference ({} interior, {} silhouette); \
             farthest from a silhouette: {} px; largest channel error {}; PSNR ",
            self.mismatches(),
            self.pixels,
            self.interior_mismatches,
            self.silhouette_mismatches,
            self.max_silhouette_distance,
            self.max_channel_error,
        )?;
        let psnr = self.psnr();
        if psnr.is_finite() {
            write!(f, "{psnr:.1} dB")
        } else {
            f.write_str("inf dB")
        }
    }
}

/// The Chebyshev distance from (`row`, `col`) to the nearest reference
/// silhouette pixel, searched ring by ring up to [`SEARCH_RADIUS`].
fn silhouette_distance<const N: usize, const L: usize>(
    reference: &Reference<'_, N, L>,
    row: u32,
    col: u32,
) -> u32 {
    let camera = reference.scene().camera();
    ring_distance(row, col, camera.height(), camera.width(), |r, c| {
        reference.is_silhouette(r, c)
    })
}

/// The Chebyshev distance from (`row`, `col`) to the nearest pixel of a
/// `rows × cols` grid for which `hit(row, col)` holds, searched ring by
/// ring out to [`SEARCH_RADIUS`]; `SEARCH_RADIUS + 1` if there is none that
/// close. The pixel itself is not tested (distance 0 is the caller's case).
///
/// ```
/// // The nearest pixel in column 5, seen from (2, 1): four columns away.
/// assert_eq!(fixray::ring_distance(2, 1, 8, 8, |_, c| c == 5), 4);
/// assert_eq!(fixray::ring_distance(2, 1, 8, 8, |_, _| false), fixray::SEARCH_RADIUS + 1);
/// ```
pub fn ring_distance(
    row: u32,
    col: u32,
    rows: u32,
    cols: u32,
    mut hit: impl FnMut(u32, u32) -> bool,
) -> u32 {
    let (rows, cols) = (i64::from(rows), i64::from(cols));
    let (row, col) = (i64::from(row), i64::from(col));
    for radius in 1..=i64::from(SEARCH_RADIUS) {
        for dr in -radius..=radius {
            for dc in -radius..=radius {
                if dr.abs() != radius && dc.abs() != radius {
                    continue; // inside the ring: already searched
                }
                let (r, c) = (row + dr, col + dc);
                if r >= 0 && c >= 0 && r < rows && c < cols && hit(r as u32, c as u32) {
                    return radius as u32;
                }
            }
        }
    }
    SEARCH_RADIUS + 1
}
