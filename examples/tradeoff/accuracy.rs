//! Accuracy against the f64 reference.
//!
//! Formats are measured with `fixray::Comparison`, which compares sphere
//! indices. The baselines report only colours, so they are compared here
//! colour by colour with the same definitions (a wrong pixel is interior or
//! on a reference silhouette; its distance is the Chebyshev distance to the
//! nearest silhouette pixel, capped like `Comparison`'s). Two spheres of
//! the same colour would hide a wrong pixel from this colour comparison;
//! no scene of the set has two.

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
    /// The colour per pixel, row-major.
    pub colors: Vec<Rgb888>,
    /// Whether the pixel is on a reference silhouette, row-major.
    pub silhouette: Vec<bool>,
}

impl ReferenceImage {
    /// Traces every pixel of `scene` with `fixray::Reference`.
    pub fn new(scene: &FileScene) -> Self {
        let reference = Reference::new(scene);
        let (width, height) = (scene.camera().width(), scene.camera().height());
        let mut index = Vec::with_capacity(width as usize * height as usize);
        for row in 0..height {
            for col in 0..width {
                index.push(reference.trace(row, col));
            }
        }
        let colors = index.iter().map(|&i| reference.color_of(i)).collect();
        let at = |r: i64, c: i64| -> Option<Option<usize>> {
            let inside = r >= 0 && c >= 0 && r < i64::from(height) && c < i64::from(width);
            inside.then(|| {
                index
                    .get(r as usize * width as usize + c as usize)
                    .copied()
                    .flatten()
            })
        };
        let mut silhouette = Vec::with_capacity(index.len());
        for row in 0..i64::from(height) {
            for col in 0..i64::from(width) {
                let here = at(row, col).flatten();
                let edge = (-1..=1)
                    .flat_map(|dr| (-1..=1).map(move |dc| (dr, dc)))
                    .filter(|&d| d != (0, 0))
                    .any(|(dr, dc)| at(row + dr, col + dc).is_some_and(|other| other != here));
                silhouette.push(edge);
            }
        }
        Self {
            width,
            height,
            index,
            colors,
            silhouette,
        }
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
    /// Per pixel, row-major.
    pub marks: Vec<Mark>,
}

impl Accuracy {
    /// Wrong pixels in all.
    pub fn wrong(&self) -> u64 {
        self.interior + self.silhouette
    }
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
    for row in 0..image.height {
        for col in 0..image.width {
            let i = (row * image.width + col) as usize;
            let expected = image.index.get(i).copied().flatten();
            marks.push(mark(
                expected == renderer.trace(row, col),
                image.silhouette.get(i).copied().unwrap_or(false),
            ));
        }
    }
    Accuracy {
        interior: cmp.interior_mismatches,
        silhouette: cmp.silhouette_mismatches,
        max_channel_error: cmp.max_channel_error,
        psnr: cmp.psnr(),
        max_silhouette_distance: cmp.max_silhouette_distance,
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
        marks: Vec::with_capacity(image.pixels()),
    };
    let mut squared = 0u64;
    for (i, (&want, &have)) in image.colors.iter().zip(colors).enumerate() {
        for (a, b) in [
            (want.r(), have.r()),
            (want.g(), have.g()),
            (want.b(), have.b()),
        ] {
            let diff = a.abs_diff(b);
            acc.max_channel_error = acc.max_channel_error.max(diff);
            squared += u64::from(diff) * u64::from(diff);
        }
        let on_edge = image.silhouette.get(i).copied().unwrap_or(false);
        let m = mark(want == have, on_edge);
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
