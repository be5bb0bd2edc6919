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

use fixed::types::{I5F11, I8F8, I12F20, I16F16, I32F32};
use fixray::{
    Analysis, Camera, Comparison, Real, Reference, Renderer, SEARCH_RADIUS, Scene, Sphere, Vec3,
};
use proptest::prelude::*;

const N: usize = 4;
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
    prop::collection::vec(ball, 1..=N)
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
    let renderer = Renderer::new(&converted);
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
