//! Arbitrary bytes through the scene parser, the validator (conversion into
//! several formats), the analysis and a small render: none may panic.

#![no_main]

use fixray::fixed::types::{
    I0F16, I1F15, I1F31, I8F8, I12F20, I16F0, I16F16, I24F40, I32F32, I64F0,
};
use fixray::{
    Analysis, Camera, Comparison, FileScene, Real, Reference, Renderer, SCENE_FILE_CAPACITY, Scene,
    auto_format, parse_scene, smallest_accepting_format,
};
use embedded_graphics_core::geometry::Point;
use embedded_graphics_core::primitives::Rectangle;
use libfuzzer_sys::fuzz_target;

/// Renders are clamped to this many columns and rows: the render path is
/// the same per pixel, and throughput matters more than size.
const MAX_SIDE: u32 = 16;

/// Converts, renders every pixel (and one outside), checks that a draw
/// streams the same colours, and compares with the reference, in `S`.
fn render<S: Real>(scene: &FileScene) {
    let Ok(converted) = scene.to_format::<S, SCENE_FILE_CAPACITY>() else {
        return;
    };
    let renderer = Renderer::new(&converted);
    let size = renderer.size();
    let pixels = (0..size.height)
        .flat_map(|row| (0..size.width).map(move |col| (row, col)))
        .map(|(row, col)| renderer.color(row, col));
    // A draw shades a lit per-pixel pixel from the tracer's hit, a single
    // pixel from its own: the same colours, or a bug.
    let area = Rectangle::new(Point::zero(), size);
    assert!(
        renderer.colors(&area).eq(pixels),
        "{}: a draw's colours are not its pixels'",
        S::FORMAT
    );
    let _ = renderer.trace(size.height, size.width);
    let _ = Comparison::new(&Reference::new(scene), &renderer);
}

/// Formats at the edges of the layouts: the narrowest, the widest, no
/// fraction or no integer bits, and the floats. Named types rather than
/// `with_format`, which would build all 117 under the sanitizer.
macro_rules! each_format {
    ($scene:expr, $small:expr; $($t:ty),*) => {$(
        let _ = Analysis::new($scene, <$t as Real>::FORMAT);
        render::<$t>($small);
    )*};
}

/// `scene` with its grid clamped to `MAX_SIDE` (its spheres, with their
/// `ρd`, and its lights kept).
fn small(scene: &FileScene) -> Option<FileScene> {
    let cam = scene.camera();
    let (w, h) = (cam.width().min(MAX_SIDE), cam.height().min(MAX_SIDE));
    let camera = Camera::new(cam.eye(), cam.view_plane(), w, h).ok()?;
    let mut out = Scene::new(camera, scene.ambient(), scene.background()).ok()?;
    for sphere in scene.spheres() {
        out.push(*sphere).ok()?;
    }
    for light in scene.lights() {
        out.push_light(*light).ok()?;
    }
    Some(out)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scene) = parse_scene(text) else { return };
    // The analysis runs on the scene as given (any grid size).
    let _ = auto_format(&scene);
    let _ = smallest_accepting_format(&scene);
    let Some(small) = small(&scene) else { return };
    each_format!(&scene, &small; I8F8, I0F16, I1F15, I16F0, I16F16, I12F20, I1F31, I32F32, I64F0, I24F40, f32, f64);
});
