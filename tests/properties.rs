//! Random scenes, drawn inside each format's accepted range, meet the
//! guarantee against the f64 reference: no pixel farther than
//! `max(⌈bound⌉, 1)` from a reference silhouette shows another sphere, and
//! a bound under one pixel means only silhouette pixels differ. Where the
//! sampled reference has no silhouette near a wrong pixel (a feature
//! smaller than a pixel, or one just outside the image), a reference
//! sampled 7 times finer per axis, on a view plane extended by the bound,
//! decides whether the exact image changes within the bound.
//!
//! `PROPTEST_CASES` overrides the number of cases per format (default 40:
//! the whole file then runs in well under a minute in debug).

use crate::common;

use fixed::types::{I5F11, I8F8, I12F20, I16F16, I32F32};
use fixray::{Analysis, Camera, Comparison, Real, Reference, SEARCH_RADIUS, Scene, Sphere, Vec3};
use proptest::prelude::*;

/// The scene type's capacity: the other integration tests' (8), so that
/// the one test binary instantiates the renderer in each of the 117
/// formats once for all of them, not once more for a capacity of its own.
const N: usize = 8;
/// The most spheres a generated scene has: few keep each case fast.
const MAX_BALLS: usize = 4;
/// Small grids keep each case fast; the bound scales with the grid anyway.
const SIZE: u32 = 24;

/// A sphere relative to the camera: offset from the eye in units of the
/// camera's scale (x, y across, z along the view), and radius.
type Ball = ((f64, f64, f64), f64);

/// A camera like the lecture's (view plane one `scale` in front of the eye,
/// ±`scale` wide) at `eye`, with spheres placed relative to it.
fn build(eye: (f64, f64, f64), scale: f64, balls: &[Ball]) -> Option<Scene<f64, N>> {
    let e = Vec3::new(eye.0, eye.1, eye.2);
    let at =
        |x: f64, y: f64, z: f64| Vec3::new(eye.0 + scale * x, eye.1 + scale * y, eye.2 + scale * z);
    let corners = [
        at(-1.0, 1.0, 1.0),
        at(1.0, 1.0, 1.0),
        at(1.0, -1.0, 1.0),
        at(-1.0, -1.0, 1.0),
    ];
    let mut scene = Scene::new(
        Camera::new(e, corners, SIZE, SIZE).ok()?,
        [0.45; 3],
        [0.0; 3],
    )
    .ok()?;
    for (i, &((x, y, z), r)) in balls.iter().enumerate() {
        let rho = [i as f64 / 10.0, 0.45 - i as f64 / 10.0, 0.2];
        scene
            .push(Sphere::new(at(x, y, z), scale * r, rho).ok()?)
            .ok()?;
    }
    Some(scene)
}

/// Balls in front of, around and (a few) behind the eye.
fn balls() -> impl Strategy<Value = Vec<Ball>> {
    let ball = ((-4.0..4.0f64, -4.0..4.0f64, -2.0..12.0f64), 0.05..3.0f64);
    prop::collection::vec(ball, 1..=MAX_BALLS)
}

/// Sub-samples per pixel and axis of the fine reference (odd, so that
/// every pixel centre is a fine sample).
const FINE: u32 = 7;

/// `scene` on a grid `FINE` times finer, its view plane extended by
/// `margin` pixels on every side: a boundary just outside the image still
/// counts (a sliver of a sphere at the border).
fn fine(scene: &Scene<f64, N>, margin: u32) -> Scene<f64, N> {
    let cam = scene.camera();
    let [tl, tr, br, bl] = cam.view_plane();
    let m = f64::from(margin);
    let across = tr.minus(tl).scale(m / f64::from(cam.width()));
    let down = bl.minus(tl).scale(m / f64::from(cam.height()));
    let corners = [
        tl.minus(across).minus(down),
        tr.plus(across).minus(down),
        br.plus(across).plus(down),
        bl.minus(across).plus(down),
    ];
    let (w, h) = (
        (cam.width() + 2 * margin) * FINE,
        (cam.height() + 2 * margin) * FINE,
    );
    let camera = Camera::new(cam.eye(), corners, w, h).expect("finer grid");
    let mut out = Scene::new(camera, scene.ambient(), scene.background()).expect("same light");
    for s in scene.spheres() {
        out.push(*s).expect("same capacity");
    }
    out
}

/// Whether the exact image changes within `radius` pixels (Chebyshev) of
/// pixel (`row`, `col`)'s centre, sampled `FINE` times per pixel; `fine`
/// has a margin of `radius` pixels.
///
/// The comparison's silhouettes are those of the sampled reference: a
/// feature narrower than a pixel (a far sphere, a sliver at the border) may
/// cover no sample and so have none. This is the guarantee for it.
fn exact_boundary_near(fine: &Reference<'_, N>, row: u32, col: u32, radius: u32) -> bool {
    let centre = |i: u32| i64::from((i + radius) * FINE + FINE / 2);
    let (r0, c0) = (centre(row), centre(col));
    let here = fine.trace(r0 as u32, c0 as u32);
    let reach = i64::from(radius * FINE);
    (r0 - reach..=r0 + reach)
        .any(|r| (c0 - reach..=c0 + reach).any(|c| fine.trace(r as u32, c as u32) != here))
}

/// Checks the guarantee for `scene` rendered in `S`.
fn check<S: Real>(scene: &Scene<f64, N>) -> Result<(), TestCaseError> {
    let Ok(converted) = scene.to_format::<S, N>() else {
        // Rounding may make the camera or a radius invalid: not this test.
        return Ok(());
    };
    let analysis = Analysis::new(scene, S::FORMAT);
    let bound = analysis.silhouette_bound;
    let reference = Reference::new(scene);
    // A span-only build renders only what the span path takes.
    let Ok(renderer) = common::renderer(&converted) else {
        return Ok(());
    };
    // The analysis bounds the path the renderer takes: both must agree.
    prop_assert_eq!(analysis.path, renderer.path(), "{}", S::FORMAT);
    let cmp = Comparison::new(&reference, &renderer);
    let allowed = bound.ceil().max(1.0);
    let distance_ok =
        allowed > f64::from(SEARCH_RADIUS) || f64::from(cmp.max_silhouette_distance) <= allowed;
    if distance_ok && (bound >= 1.0 || cmp.interior_mismatches == 0) {
        return Ok(());
    }
    // Some wrong pixel is far from every sampled silhouette: it must still
    // be within the bound of the exact image's boundary.
    let radius = allowed.min(f64::from(SEARCH_RADIUS)) as u32;
    let fine_scene = fine(scene, radius);
    let fine_reference = Reference::new(&fine_scene);
    for row in 0..SIZE {
        for col in 0..SIZE {
            if renderer.trace(row, col) != reference.trace(row, col) {
                prop_assert!(
                    exact_boundary_near(&fine_reference, row, col, radius),
                    "{}: pixel ({row}, {col}) is wrong farther than {radius} px from any boundary, bound {bound:.3}: {cmp}",
                    S::FORMAT
                );
            }
        }
    }
    Ok(())
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40)
}

/// One property per format: the eye anywhere in the middle half of the
/// range, a camera scale from a few ulps' worth up to an eighth of it (so
/// that every sphere stays inside the range).
macro_rules! property {
    ($name:ident, $S:ty, $range:expr, $min_scale:expr) => {
        proptest! {
            #![proptest_config(ProptestConfig::with_cases(cases()))]
            #[test]
            fn $name(
                ex in -0.25..0.25f64, ey in -0.25..0.25f64, ez in -0.25..0.25f64,
                log_scale in 0.0..1.0f64,
                balls in balls(),
            ) {
                let range: f64 = $range;
                let min_scale: f64 = $min_scale;
                // Offsets reach 12 scales: at most an eighth of the range
                // away from the eye keeps every value inside.
                let max_scale = range / 8.0 / 12.0;
                let scale = min_scale * (max_scale / min_scale).powf(log_scale);
                if let Some(scene) = build((ex * range, ey * range, ez * range), scale, &balls) {
                    check::<$S>(&scene)?;
                }
            }
        }
    };
}

property!(random_scenes_in_i8f8, I8F8, 128.0, 0.05);
// The bench scene's auto format: mostly the exact span path.
property!(random_scenes_in_i5f11, I5F11, 16.0, 0.01);
property!(random_scenes_in_i16f16, I16F16, 32768.0, 1e-3);
property!(random_scenes_in_i12f20, I12F20, 2048.0, 1e-4);
property!(random_scenes_in_i32f32, I32F32, 2147483648.0, 1e-5);
// f32 holds far more, but the f64 reference (textbook B² − AC) is only
// trustworthy to about 1e9 relative; stay inside that.
property!(random_scenes_in_f32, f32, 1e7, 1e-4);

// ---------------------------------------------------------------------------
// Issue 11: one validator. "The analysis accepts the format" and "the scene
// converts and renders" are one fact, at every magnitude, integer scenes
// included; a scene whose values a format holds exactly is never refused.

/// Grid of the all-formats property: 117 formats per case.
const SMALL: u32 = 12;

/// A scene like [`build`]'s on a `SMALL` grid; with `integer`, every value
/// rounded to an integer (the scale at least 1), as a scene measured in
/// centimetres or millimetres is written.
fn build_any(
    eye: (f64, f64, f64),
    scale: f64,
    balls: &[Ball],
    integer: bool,
) -> Option<Scene<f64, N>> {
    let round = |x: f64| if integer { x.round() } else { x };
    let scale = if integer {
        scale.round().max(1.0)
    } else {
        scale
    };
    let eye = (round(eye.0), round(eye.1), round(eye.2));
    let at = |x: f64, y: f64, z: f64| {
        Vec3::new(
            round(eye.0 + scale * x),
            round(eye.1 + scale * y),
            round(eye.2 + scale * z),
        )
    };
    let corners = [
        at(-1.0, 1.0, 1.0),
        at(1.0, 1.0, 1.0),
        at(1.0, -1.0, 1.0),
        at(-1.0, -1.0, 1.0),
    ];
    let e = Vec3::new(eye.0, eye.1, eye.2);
    // Colours that no binary format holds exactly, and 1.0.
    let mut scene = Scene::new(
        Camera::new(e, corners, SMALL, SMALL).ok()?,
        [0.9, 1.0, 0.7],
        [0.1; 3],
    )
    .ok()?;
    for (i, &((x, y, z), r)) in balls.iter().enumerate() {
        let rho = [184.0 / 255.0, i as f64 / 10.0, 0.9 - i as f64 / 10.0];
        let radius = if integer {
            (scale * r).round().max(1.0)
        } else {
            scale * r
        };
        scene
            .push(Sphere::new(at(x, y, z), radius, rho).ok()?)
            .ok()?;
    }
    Some(scene)
}

/// What the visited format does with a scene: the conversion's error, or
/// the render's visible sphere and colour per pixel.
struct ConvertAndRender<'a>(&'a Scene<f64, N>);

type Pixels = Vec<(Option<usize>, embedded_graphics_core::pixelcolor::Rgb888)>;

impl fixray::FormatVisitor for ConvertAndRender<'_> {
    /// `None`: a span-only build, whose span path refuses the scene.
    type Output = Result<Option<Pixels>, fixray::SceneError>;

    fn visit<S: Real>(self) -> Self::Output {
        let converted = self.0.to_format::<S, N>()?;
        let Ok(r) = common::renderer(&converted) else {
            return Ok(None);
        };
        let cam = self.0.camera();
        let (w, h) = (cam.width(), cam.height());
        Ok(Some(
            (0..h)
                .flat_map(|row| (0..w).map(move |col| (row, col)))
                .map(|(row, col)| (r.trace(row, col), r.color(row, col)))
                .collect(),
        ))
    }
}

/// Checks `format` on `scene`: the analysis and the conversion agree, an
/// accepted format renders, and one whose bound is under a pixel gives
/// every interior pixel of the reference its colour within one level (or
/// is within one pixel of the exact image's boundary, for features finer
/// than the sampling).
fn accepted_means_renders(
    scene: &Scene<f64, N>,
    format: fixray::Format,
    reference: &[(Option<usize>, embedded_graphics_core::pixelcolor::Rgb888)],
) -> Result<(), TestCaseError> {
    use embedded_graphics_core::pixelcolor::RgbColor;
    let analysis = Analysis::new(scene, format);
    let rendered = fixray::with_format(format, ConvertAndRender(scene));
    let image = match (analysis.refusal, rendered) {
        (None, Ok(Some(image))) => image,
        (None, Ok(None)) => return Ok(()),
        (Some(refusal), Err(e)) => {
            prop_assert_eq!(refusal, e, "{}", format);
            return Ok(());
        }
        (refusal, rendered) => {
            return Err(TestCaseError::fail(format!(
                "{format}: the analysis says {refusal:?}, the conversion {:?}",
                rendered.err()
            )));
        }
    };
    if analysis.silhouette_bound >= 1.0 {
        return Ok(());
    }
    let w = SMALL as usize;
    let at = |row: u32, col: u32| reference[row as usize * w + col as usize];
    let mut fine_reference = None;
    for row in 1..SMALL - 1 {
        for col in 1..SMALL - 1 {
            let (here, want) = at(row, col);
            let interior =
                (row - 1..=row + 1).all(|r| (col - 1..=col + 1).all(|c| at(r, c).0 == here));
            if !interior {
                continue;
            }
            let (got, color) = image[row as usize * w + col as usize];
            let close = [
                want.r().abs_diff(color.r()),
                want.g().abs_diff(color.g()),
                want.b().abs_diff(color.b()),
            ]
            .iter()
            .all(|&d| d <= 1);
            if got == here && close {
                continue;
            }
            // A sub-pixel feature of the exact image may have no sampled
            // silhouette here: then it must lie within one pixel.
            let fine_scene = fine_reference.get_or_insert_with(|| fine(scene, 1));
            prop_assert!(
                got != here && exact_boundary_near(&Reference::new(fine_scene), row, col, 1),
                "{}: interior pixel ({}, {}) shows {:?} {:?}, the reference {:?} {:?}; bound {}",
                format,
                row,
                col,
                got,
                color,
                here,
                want,
                analysis.silhouette_bound
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases().min(12).max(cases_big())))]
    /// Every magnitude from 10^−3 to 10^8, the eye up to 10^4 scales from
    /// the origin, half the cases all-integer.
    #[test]
    fn auto_and_every_accepted_format_render(
        ex in -1.0..1.0f64, ey in -1.0..1.0f64, ez in -1.0..1.0f64,
        log_offset in 0.0..4.0f64,
        log_scale in -3.0..8.0f64,
        integer in any::<bool>(),
        balls in balls(),
    ) {
        let scale = 10f64.powf(log_scale);
        let offset = scale * 10f64.powf(log_offset);
        let Some(scene) = build_any((ex * offset, ey * offset, ez * offset), scale, &balls, integer) else {
            return Ok(());
        };
        let reference = fixray::with_format(fixray::Format::F64, ConvertAndRender(&scene));
        let reference_image: Pixels = {
            let r = Reference::new(&scene);
            (0..SMALL).flat_map(|row| (0..SMALL).map(move |col| (row, col)))
                .map(|(row, col)| (r.trace(row, col), r.color(row, col)))
                .collect()
        };
        prop_assert!(reference.is_ok(), "f64 refuses its own scene");
        let auto = fixray::auto_format(&scene);
        prop_assert!(Analysis::new(&scene, auto).accepted(), "auto picked {} which refuses", auto);
        for format in fixray::CANDIDATE_FORMATS {
            accepted_means_renders(&scene, format, &reference_image)?;
        }
    }
}

/// Whether `x` is a value of `format`, exactly.
fn exact_in(format: fixray::Format, x: f64) -> bool {
    format.fits(x)
        && match format.frac_bits() {
            Some(frac) => (x * 2f64.powi(i32::from(frac))).fract() == 0.0,
            None => format != fixray::Format::F32 || f64::from(x as f32) == x,
        }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases().min(64).max(cases_big())))]
    /// Values `integer · 2^−shift`: a scene of them is refused by no format
    /// that holds every one exactly, however close the eye is to the view
    /// plane (down to one unit).
    #[test]
    fn exact_values_are_never_refused(
        shift in 0i32..=12,
        log_reach in 0u32..=40,
        eye in prop::array::uniform3(-1.0..1.0f64),
        depth in 0.0..1.0f64,
        half in 0.0..1.0f64,
        spheres in prop::collection::vec((prop::array::uniform3(-1.0..1.0f64), 0.0..1.0f64), 0..=MAX_BALLS),
    ) {
        let unit = 2f64.powi(-shift);
        let reach = 2f64.powi(log_reach as i32);
        let int = |x: f64| (x * reach).round();
        let e = eye.map(|x| int(x) * unit);
        // The plane `d` units in front, `h` units wide each way (both ≥ 1).
        let (d, h) = ((depth * reach).round().max(1.0) * unit, (half * reach).round().max(1.0) * unit);
        let corner = |sx: f64, sy: f64| Vec3::new(e[0] + sx * h, e[1] + sy * h, e[2] + d);
        let plane = [corner(-1.0, 1.0), corner(1.0, 1.0), corner(1.0, -1.0), corner(-1.0, -1.0)];
        let camera = Camera::new(Vec3::new(e[0], e[1], e[2]), plane, 8, 8);
        prop_assert!(camera.is_ok(), "{:?}", camera);
        let Ok(camera) = camera else { return Ok(()) };
        let mut scene = Scene::<f64, N>::new(camera, [0.9; 3], [0.0; 3]).expect("light");
        for (c, r) in &spheres {
            let center = Vec3::new(int(c[0]) * unit, int(c[1]) * unit, int(c[2]) * unit);
            let radius = (r * reach).round().max(1.0) * unit;
            scene.push(Sphere::new(center, radius, [0.3; 3]).expect("sphere")).expect("capacity");
        }
        let mut values: Vec<f64> = plane.iter().flat_map(|p| p.to_array()).chain(e).collect();
        for s in scene.spheres() {
            values.extend(s.center().to_array());
            values.push(s.radius());
        }
        let mut exact_formats = 0;
        for format in fixray::CANDIDATE_FORMATS {
            if values.iter().all(|&x| exact_in(format, x)) {
                exact_formats += 1;
                prop_assert_eq!(scene.check_format(format), Ok(()), "{}", format);
                let converted = fixray::with_format(format, ConvertAndRender(&scene));
                prop_assert!(converted.is_ok(), "{}: {:?}", format, converted.err());
            }
        }
        // f64 always, and f32 or some fixed format for all but the widest.
        prop_assert!(exact_formats >= 1);
    }
}

/// `PROPTEST_BIG` raises the two properties above past their defaults.
fn cases_big() -> u32 {
    std::env::var("PROPTEST_BIG")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}
