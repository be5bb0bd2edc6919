//! Scaling curves: host cost against the number of spheres (1 → 64) and
//! against resolution (32² → 1024²), with a fitted growth and a flag on
//! every step that is not linear in pixels × spheres.
//!
//! The MCU is not measured here: the firmware renders the bench scene
//! only, at its fixed size.

use fixray::{
    Camera, FileScene, Format, FormatVisitor, Real, SCENE_FILE_CAPACITY, Scene, SceneError, Sphere,
    Vec3,
};
use indicatif::ProgressBar;

use crate::measure::{self, Baseline};

/// What is varied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Spheres in the scene, at a fixed resolution.
    Spheres,
    /// Pixels in the frame, with the bench scene's spheres.
    Pixels,
}

/// A renderer or baseline followed along a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Series {
    /// A baseline.
    Baseline(Baseline),
    /// A fixed format.
    Format(Format),
    /// `auto_format` of each scene along the curve.
    Auto,
}

impl Series {
    /// The legend name.
    pub fn name(self) -> String {
        match self {
            Series::Baseline(b) => b.name().into(),
            Series::Format(f) => f.to_string(),
            Series::Auto => "auto".into(),
        }
    }
}

/// What to measure.
#[derive(Debug)]
pub struct Plan {
    spheres: Vec<usize>,
    sphere_resolution: u32,
    resolutions: Vec<u32>,
    series: Vec<Series>,
}

impl Plan {
    /// The full plan, or a small one for `--quick`.
    pub fn new(quick: bool) -> Self {
        let series = vec![
            Series::Baseline(Baseline::TextbookF64),
            Series::Baseline(Baseline::TextbookF32),
            Series::Baseline(Baseline::TextbookQ16),
            Series::Format(Format::F32),
            Series::Format(Format::of::<fixray::fixed::types::I16F16>()),
            Series::Format(Format::of::<fixray::fixed::types::I32F32>()),
            Series::Auto,
        ];
        if quick {
            Self {
                spheres: vec![1, 4, 16, 64],
                sphere_resolution: 32,
                resolutions: vec![32, 64, 128],
                series,
            }
        } else {
            Self {
                spheres: vec![1, 2, 4, 8, 16, 32, 64],
                sphere_resolution: 128,
                resolutions: vec![32, 64, 128, 256, 512, 1024],
                series,
            }
        }
    }

    /// Measurements in all, for the progress bar.
    pub fn steps(&self) -> usize {
        (self.spheres.len() + self.resolutions.len()) * self.series.len()
    }
}

/// One measured point.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    /// Spheres or pixels.
    pub x: f64,
    /// Median ns per pixel.
    pub ns_per_pixel: f64,
    /// The format `auto` chose there, for [`Series::Auto`].
    pub format: Option<Format>,
    /// The mean number of spheres covering a pixel (the reference's hit
    /// test, in front of the eye), for the scene of the point.
    pub coverage: f64,
}

/// One curve with its fit.
#[derive(Debug, Clone)]
pub struct Curve {
    /// What is varied.
    pub axis: Axis,
    /// Who is measured.
    pub series: Series,
    /// The points, in increasing `x`.
    pub points: Vec<Point>,
    /// The least-squares slope of log(frame time) against log(x).
    pub exponent: f64,
    /// Per point after the first: the step is not linear (see [`flags`]).
    pub flags: Vec<Option<String>>,
    /// For [`Axis::Spheres`]: the fitted ns/pixel `a + b·n`.
    pub affine: Option<(f64, f64)>,
}

/// How far a step may stray from linear before it is flagged: 25 %, well
/// above the run-to-run noise of a median on a shared machine (a few %).
const TOLERANCE: f64 = 0.25;

/// Measures every curve of `plan`; `bench` gives the resolution curve's
/// spheres and camera.
pub fn measure(
    plan: &Plan,
    bench: &FileScene,
    runs: usize,
    progress: &ProgressBar,
) -> Result<Vec<Curve>, String> {
    let mut curves = Vec::new();
    for &series in &plan.series {
        let mut points = Vec::new();
        for &n in &plan.spheres {
            progress.set_message(format!("scaling: {} with {n} spheres", series.name()));
            let scene = spheres_scene(n, plan.sphere_resolution)
                .map_err(|e| format!("scaling scene: {e}"))?;
            points.push(point(series, &scene, n as f64, runs)?);
            progress.inc(1);
        }
        curves.push(fit(Axis::Spheres, series, points));
    }
    for &series in &plan.series {
        let mut points = Vec::new();
        for &size in &plan.resolutions {
            progress.set_message(format!("scaling: {} at {size}²", series.name()));
            let scene = bench
                .with_size(size, size)
                .map_err(|e| format!("scaling scene: {e}"))?;
            points.push(point(
                series,
                &scene,
                f64::from(size) * f64::from(size),
                runs,
            )?);
            progress.inc(1);
        }
        curves.push(fit(Axis::Pixels, series, points));
    }
    Ok(curves)
}

fn point(series: Series, scene: &FileScene, x: f64, runs: usize) -> Result<Point, String> {
    let pixels = f64::from(scene.camera().width()) * f64::from(scene.camera().height());
    let (frame_ns, format) = match series {
        Series::Baseline(b) => (measure::median_frame_ns(runs, || b.frame(scene)).0, None),
        Series::Format(f) => (time_format(f, scene, runs)?, Some(f)),
        Series::Auto => {
            let f = fixray::auto_format(scene);
            (time_format(f, scene, runs)?, Some(f))
        }
    };
    Ok(Point {
        x,
        ns_per_pixel: frame_ns / pixels,
        format,
        coverage: mean_coverage(scene),
    })
}

/// The mean number of spheres whose textbook hit test (`B² − AC ≥ 0` with
/// a positive root) passes per pixel of `scene`, in f64.
pub fn mean_coverage(scene: &FileScene) -> f64 {
    let reference = fixray::Reference::new(scene);
    let camera = scene.camera();
    let e = camera.eye();
    let mut covered = 0u64;
    for row in 0..camera.height() {
        for col in 0..camera.width() {
            let d = reference.sample_point(row, col).minus(e);
            for sphere in scene.spheres() {
                let f = sphere.center().minus(e);
                let (a, dd) = (d.dot(f), d.dot(d));
                let c = f.dot(f) - sphere.radius() * sphere.radius();
                if a * a - dd * c >= 0.0 && (a > 0.0 || c < 0.0) {
                    covered += 1;
                }
            }
        }
    }
    covered as f64 / (f64::from(camera.width()) * f64::from(camera.height()))
}

/// Issue 10's scaling target: `auto` at the sweep's most spheres against
/// `auto` at its fewest, timed back to back ([`measure::paired_frame_ns`]),
/// as every other host target is against its anchor. The curve's own two
/// points are medians taken minutes apart, whose ratio carries the
/// machine's drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepTarget {
    /// The fewest spheres, and `auto`'s median ns/px there.
    pub few: (usize, f64),
    /// The most spheres, and `auto`'s median ns/px there.
    pub most: (usize, f64),
    /// The median ratio of the pairs' timings, most over few.
    pub ratio: f64,
}

/// Measures [`SweepTarget`] on `plan`'s sweep, in `runs` pairs.
pub fn sweep_target(plan: &Plan, runs: usize) -> Result<SweepTarget, String> {
    let (Some(&few), Some(&most)) = (plan.spheres.first(), plan.spheres.last()) else {
        return Err("the sweep has no points".into());
    };
    let scene = |n| spheres_scene(n, plan.sphere_resolution).map_err(|e| format!("sweep: {e}"));
    let (few_scene, most_scene) = (scene(few)?, scene(most)?);
    let auto = |scene| format_frame(fixray::auto_format(scene), scene);
    let (few_frame, most_frame) = (auto(&few_scene)?, auto(&most_scene)?);
    let paired = measure::paired_frame_ns(runs, &mut || few_frame(), most_frame);
    let pixels = f64::from(plan.sphere_resolution) * f64::from(plan.sphere_resolution);
    Ok(SweepTarget {
        few: (few, paired.anchor_ns / pixels),
        most: (most, paired.frame_ns / pixels),
        ratio: paired.ratio,
    })
}

/// A frame of `scene` in `format` ([`measure::render_frame`]), the scene
/// converted once: what the curves' points and the sweep target time.
fn format_frame(format: Format, scene: &FileScene) -> Result<Box<dyn Fn() -> (u32, u64)>, String> {
    struct Frame<'a>(&'a FileScene);
    impl FormatVisitor for Frame<'_> {
        type Output = Result<Box<dyn Fn() -> (u32, u64)>, SceneError>;
        fn visit<S: Real>(self) -> Self::Output {
            let scene = self.0.to_format::<S, SCENE_FILE_CAPACITY>()?;
            Ok(Box::new(move || measure::render_frame(&scene)))
        }
    }
    fixray::with_format(format, Frame(scene)).map_err(|e| format!("{format}: {e}"))
}

fn time_format(format: Format, scene: &FileScene, runs: usize) -> Result<f64, String> {
    Ok(measure::median_frame_ns(runs, format_frame(format, scene)?).0)
}

/// `n` spheres of radius 0.45 on a golden-angle spiral across the field of
/// view at depths 3 to 8: they overlap more as `n` grows, as a real scene
/// would, and every value fits every format of the curves.
pub fn spheres_scene(n: usize, size: u32) -> Result<FileScene, SceneError> {
    let mut scene = Scene::new(Camera::lecture(size, size)?, [1.0; 3], [0.0; 3])?;
    let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
    for k in 0..n.min(SCENE_FILE_CAPACITY) {
        let t = (k as f64 + 0.5) / SCENE_FILE_CAPACITY as f64;
        let z = 3.0 + 5.0 * ((k * 37) % 64) as f64 / 64.0;
        // The visible half-width at depth z is z + 1 (eye at −1, plane at 0).
        let rho = 0.85 * t.sqrt() * (z + 1.0);
        let angle = golden * k as f64;
        let shade = 0.3 + 0.6 * ((k * 13) % 17) as f64 / 16.0;
        let sphere = Sphere::new(
            Vec3::new(rho * angle.cos(), rho * angle.sin(), z),
            0.45,
            [shade, 1.0 - shade * 0.5, 0.5],
        )?;
        scene.push(sphere)?;
    }
    Ok(scene)
}

/// Fits the growth and flags the steps that are not linear.
///
/// - Spheres: the frame time should be `pixels·(a + b·n)`, a fixed
///   per-pixel cost plus one test per sphere. `a` and `b` are fitted by
///   least squares; a point more than [`TOLERANCE`] off the line is flagged.
/// - Pixels: the cost per pixel should be flat; a step whose ns/pixel
///   changes by more than [`TOLERANCE`] is flagged.
fn fit(axis: Axis, series: Series, points: Vec<Point>) -> Curve {
    let frame = |p: &Point| match axis {
        Axis::Spheres => p.ns_per_pixel,
        Axis::Pixels => p.ns_per_pixel * p.x,
    };
    let logs: Vec<(f64, f64)> = points.iter().map(|p| (p.x.ln(), frame(p).ln())).collect();
    let exponent = slope(&logs);
    let mut flags = vec![None];
    let mut affine = None;
    match axis {
        Axis::Spheres => {
            let line: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.ns_per_pixel)).collect();
            let b = slope(&line);
            let (mx, my) = means(&line);
            let a = my - b * mx;
            affine = Some((a, b));
            for p in points.iter().skip(1) {
                let model = a + b * p.x;
                let off = p.ns_per_pixel / model - 1.0;
                flags.push(
                    (off.abs() > TOLERANCE).then(|| format!("{:+.0} % off a + b·n", 100.0 * off)),
                );
            }
        }
        Axis::Pixels => {
            for pair in points.windows(2) {
                if let [before, after] = pair {
                    let change = after.ns_per_pixel / before.ns_per_pixel - 1.0;
                    flags.push(
                        (change.abs() > TOLERANCE)
                            .then(|| format!("ns/pixel {:+.0} %", 100.0 * change)),
                    );
                }
            }
        }
    }
    Curve {
        axis,
        series,
        points,
        exponent,
        flags,
        affine,
    }
}

fn means(xy: &[(f64, f64)]) -> (f64, f64) {
    let n = xy.len().max(1) as f64;
    (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    )
}

/// The least-squares slope of `y` on `x`.
fn slope(xy: &[(f64, f64)]) -> f64 {
    let (mx, my) = means(xy);
    let sxy: f64 = xy.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xy.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    if sxx > 0.0 { sxy / sxx } else { f64::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [1.0f64, 2.0, 4.0, 8.0]
            .iter()
            .map(|&x| (x.ln(), (3.0 * x * x).ln()))
            .collect();
        assert!((slope(&pts) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn quadratic_sphere_cost_is_flagged() {
        let points = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0].map(|n: f64| Point {
            coverage: 0.0,
            x: n,
            ns_per_pixel: 5.0 + n * n,
            format: None,
        });
        let curve = fit(Axis::Spheres, Series::Auto, points.to_vec());
        assert!(curve.flags.iter().any(Option::is_some));
        let linear = [1.0, 2.0, 4.0, 8.0].map(|n: f64| Point {
            coverage: 0.0,
            x: n,
            ns_per_pixel: 5.0 + 2.0 * n,
            format: None,
        });
        assert!(
            fit(Axis::Spheres, Series::Auto, linear.to_vec())
                .flags
                .iter()
                .all(Option::is_none)
        );
    }
}
