//! Accuracy against the f64 reference.
//!
//! Formats are measured with `fixray::Comparison`, which compares sphere
//! indices. The baselines report only colours, so they are compared here
//! colour by colour with the same definitions (a wrong pixel is interior or
//! on a reference silhouette; its distance is the Chebyshev distance to the
//! nearest silhouette pixel, capped like `Comparison`'s). Two spheres of
//! the same colour would hide a wrong pixel from this colour comparison;
//! no scene of the set has two.
//!
//! On a lit scene a baseline's pixel is wrong when a channel is more than
//! one level from the reference's (every lit loop rounds its shading
//! differently, by a level here and there), and a wrong pixel on a
//! silhouette or a shadow edge counts as a silhouette one.
//!
//! Lit scenes also get the colour error of the analysis' `color_bound`
//! ([`LitError`]), on the pixels where that bound holds: those showing a
//! sphere with no neighbour showing another sphere or seeing another set
//! of lights, as `tests/lights.rs` checks it.

use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use fixray::{Comparison, FileScene, Real, Reference, Renderer, ring_distance};

/// The reference's frame, computed once per scene.
#[derive(Debug)]
pub struct ReferenceImage {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The visible sphere per pixel, row-major.
    pub index: Vec<Option<usize>>,
    /// The colour per pixel, row-major (`Reference::color`: shaded where
    /// the scene is lit).
    pub colors: Vec<Rgb888>,
    /// Whether the pixel is on a reference silhouette, row-major.
    pub silhouette: Vec<bool>,
    /// Whether the pixel is on a silhouette or a shadow edge (a neighbour
    /// sees another set of lights), row-major; the same as `silhouette`
    /// for an unlit scene.
    pub edge: Vec<bool>,
    /// Per pixel, row-major, the reference's unclamped colour
    /// (`Reference::lighting`) where the colour bound applies: a lit
    /// scene's sphere pixels off every edge. Empty for an unlit scene.
    pub lit_values: Vec<Option<[f64; 3]>>,
}

impl ReferenceImage {
    /// Traces every pixel of `scene` with `fixray::Reference`.
    pub fn new(scene: &FileScene) -> Self {
        let reference = Reference::new(scene);
        let (width, height) = (scene.camera().width(), scene.camera().height());
        let lit = scene.is_lit();
        let (mut index, mut colors) = (Vec::new(), Vec::new());
        let mut lighting = Vec::new();
        for row in 0..height {
            for col in 0..width {
                index.push(reference.trace(row, col));
                colors.push(reference.color(row, col));
                if lit {
                    lighting.push(reference.lighting(row, col));
                }
            }
        }
        // The reference's own definitions, so that the report's marks and
        // the tests' (`tests/lights.rs`) are one rule.
        let every_pixel = |mark: &dyn Fn(u32, u32) -> bool| -> Vec<bool> {
            (0..height)
                .flat_map(|row| (0..width).map(move |col| (row, col)))
                .map(|(row, col)| mark(row, col))
                .collect()
        };
        let silhouette = every_pixel(&|row, col| reference.is_silhouette(row, col));
        let (edge, lit_values) = if lit {
            // A sphere and the lights it sees: a change of either is an edge.
            let edge = every_pixel(&|row, col| reference.is_edge(row, col));
            let values = lighting
                .iter()
                .zip(&edge)
                .map(|(l, &on_edge)| l.filter(|_| !on_edge).map(|(_, value)| value))
                .collect();
            (edge, values)
        } else {
            (silhouette.clone(), Vec::new())
        };
        Self {
            width,
            height,
            index,
            colors,
            silhouette,
            edge,
            lit_values,
        }
    }

    /// Whether the scene is lit (the colour bound applies somewhere).
    pub fn lit(&self) -> bool {
        !self.lit_values.is_empty()
    }

    /// Pixels in the frame.
    pub fn pixels(&self) -> usize {
        self.index.len()
    }

    /// The Chebyshev distance from pixel `i` to the nearest silhouette
    /// pixel, searched ring by ring up to `SEARCH_RADIUS` (`SEARCH_RADIUS
    /// + 1` past it), as `fixray::Comparison` does.
    fn silhouette_distance(&self, i: usize) -> u32 {
        let w = self.width as usize;
        let (row, col) = ((i / w) as u32, (i % w) as u32);
        ring_distance(row, col, self.height, self.width, |r, c| {
            self.silhouette
                .get(r as usize * w + c as usize)
                .copied()
                .unwrap_or(false)
        })
    }
}

/// How a pixel differs from the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Same sphere (or, for a baseline, the same colour).
    Right,
    /// Wrong, on a reference silhouette.
    Silhouette,
    /// Wrong, away from every reference silhouette.
    Interior,
}

/// The accuracy columns of one row, plus the per-pixel marks for the
/// heat map.
#[derive(Debug, Clone)]
pub struct Accuracy {
    /// Wrong pixels away from silhouettes.
    pub interior: u64,
    /// Wrong pixels on silhouettes.
    pub silhouette: u64,
    /// The largest 8-bit channel difference.
    pub max_channel_error: u8,
    /// PSNR over all channels in dB (infinite when identical).
    pub psnr: f64,
    /// The farthest a wrong pixel lies from a reference silhouette, px.
    pub max_silhouette_distance: u32,
    /// The colour error where the colour bound applies (lit scenes only).
    pub lit: Option<LitError>,
    /// Per pixel, row-major.
    pub marks: Vec<Mark>,
}

impl Accuracy {
    /// Wrong pixels in all.
    pub fn wrong(&self) -> u64 {
        self.interior + self.silhouette
    }
}

/// The colour error of a render on the pixels where the analysis'
/// `color_bound` applies (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LitError {
    /// Pixels measured.
    pub pixels: u64,
    /// The largest difference of one 8-bit channel from the reference's
    /// quantized colour.
    pub max_channel_error: u8,
    /// The largest `|level − 255·v| − ½` over every channel, `v` the
    /// reference's value clamped to [0, 1]: how far past its own rounding
    /// a level is, the figure `color_bound` bounds; 0 when every level is
    /// within rounding of the reference's value.
    pub max_excess: f64,
}

/// The [`LitError`] of `colors` (row-major, one per pixel) against the
/// reference's `values` (from [`ReferenceImage::lit_values`]); `None` when
/// no pixel has a value.
pub fn lit_error(
    values: &[Option<[f64; 3]>],
    colors: impl IntoIterator<Item = Rgb888>,
) -> Option<LitError> {
    let mut error = LitError {
        pixels: 0,
        max_channel_error: 0,
        max_excess: 0.0,
    };
    for (value, have) in values.iter().zip(colors) {
        let Some(value) = value else {
            continue;
        };
        error.pixels += 1;
        for (level, v) in [have.r(), have.g(), have.b()].into_iter().zip(value) {
            let exact = 255.0 * v.clamp(0.0, 1.0);
            // The reference's quantization, floor(255c + ½).
            let want = (exact + 0.5).floor();
            let diff = (f64::from(level) - want).abs();
            error.max_channel_error = error.max_channel_error.max(diff.min(255.0) as u8);
            error.max_excess = error.max_excess.max((f64::from(level) - exact).abs() - 0.5);
        }
    }
    (error.pixels > 0).then_some(error)
}

/// A format's accuracy: the metrics from `fixray::Comparison`, the marks
/// from the renderer's sphere index against the reference's.
pub fn of_renderer<S: Real, const N: usize, const L: usize>(
    scene: &FileScene,
    image: &ReferenceImage,
    renderer: &Renderer<S, N, L>,
) -> Accuracy {
    let cmp = Comparison::new(&Reference::new(scene), renderer);
    let mut marks = Vec::with_capacity(image.pixels());
    let mut colors = Vec::new();
    for row in 0..image.height {
        for col in 0..image.width {
            let i = (row * image.width + col) as usize;
            let expected = image.index.get(i).copied().flatten();
            marks.push(mark(
                expected == renderer.trace(row, col),
                image.silhouette.get(i).copied().unwrap_or(false),
            ));
            if image.lit() {
                colors.push(renderer.color(row, col));
            }
        }
    }
    Accuracy {
        interior: cmp.interior_mismatches,
        silhouette: cmp.silhouette_mismatches,
        max_channel_error: cmp.max_channel_error,
        psnr: cmp.psnr(),
        max_silhouette_distance: cmp.max_silhouette_distance,
        lit: lit_error(&image.lit_values, colors),
        marks,
    }
}

/// A baseline's accuracy, from its colours (see the module docs).
pub fn of_colors(image: &ReferenceImage, colors: &[Rgb888]) -> Accuracy {
    let mut acc = Accuracy {
        interior: 0,
        silhouette: 0,
        max_channel_error: 0,
        psnr: f64::INFINITY,
        max_silhouette_distance: 0,
        lit: lit_error(&image.lit_values, colors.iter().copied()),
        marks: Vec::with_capacity(image.pixels()),
    };
    // A lit loop's shading may round a level away from the reference's.
    let tolerance = u8::from(image.lit());
    let mut squared = 0u64;
    for (i, (&want, &have)) in image.colors.iter().zip(colors).enumerate() {
        let mut worst = 0;
        for (a, b) in [
            (want.r(), have.r()),
            (want.g(), have.g()),
            (want.b(), have.b()),
        ] {
            let diff = a.abs_diff(b);
            worst = worst.max(diff);
            squared += u64::from(diff) * u64::from(diff);
        }
        acc.max_channel_error = acc.max_channel_error.max(worst);
        let on_edge = image.edge.get(i).copied().unwrap_or(false);
        let m = mark(worst <= tolerance, on_edge);
        match m {
            Mark::Right => {}
            Mark::Silhouette => acc.silhouette += 1,
            Mark::Interior => {
                acc.interior += 1;
                acc.max_silhouette_distance = acc
                    .max_silhouette_distance
                    .max(image.silhouette_distance(i));
            }
        }
        acc.marks.push(m);
    }
    if squared > 0 && !colors.is_empty() {
        let mse = squared as f64 / (3.0 * colors.len() as f64);
        acc.psnr = 10.0 * (255.0f64 * 255.0 / mse).log10();
    }
    acc
}

fn mark(right: bool, on_edge: bool) -> Mark {
    match (right, on_edge) {
        (true, _) => Mark::Right,
        (false, true) => Mark::Silhouette,
        (false, false) => Mark::Interior,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lit_error_measures_past_the_rounding() {
        // 255·0.5 = 127.5: 127 and 128 are both half a level off, so
        // within rounding; the reference quantizes to 128.
        let values = [Some([0.5, 0.0, 1.0]), None, Some([0.2, 0.2, 0.2])];
        let exact = [
            Rgb888::new(128, 0, 255),
            Rgb888::new(9, 9, 9),
            Rgb888::new(51, 51, 51),
        ];
        let e = lit_error(&values, exact).unwrap();
        assert_eq!((e.pixels, e.max_channel_error), (2, 0));
        assert_eq!(e.max_excess, 0.0);
        let low = [
            Rgb888::new(127, 0, 255),
            Rgb888::new(0, 0, 0),
            Rgb888::new(51, 51, 51),
        ];
        let e = lit_error(&values, low).unwrap();
        assert_eq!(e.max_channel_error, 1);
        assert!(e.max_excess.abs() < 1e-9, "{}", e.max_excess);
        // 51 = 255·0.2 exactly: 53 is two levels off, 1.5 past rounding.
        let far = [
            Rgb888::new(128, 0, 255),
            Rgb888::new(0, 0, 0),
            Rgb888::new(51, 53, 51),
        ];
        let e = lit_error(&values, far).unwrap();
        assert_eq!(e.max_channel_error, 2);
        assert!((e.max_excess - 1.5).abs() < 1e-9, "{}", e.max_excess);
    }

    #[test]
    fn lit_error_clamps_the_reference_and_needs_a_pixel() {
        // An unclamped 1.3 is shown as 255, exactly.
        let e = lit_error(&[Some([1.3, -0.2, 0.0])], [Rgb888::new(255, 0, 0)]).unwrap();
        assert_eq!((e.max_channel_error, e.max_excess), (0, 0.0));
        assert_eq!(lit_error(&[None, None], [Rgb888::BLACK; 2]), None);
        assert_eq!(lit_error(&[], [Rgb888::BLACK]), None);
    }
}
