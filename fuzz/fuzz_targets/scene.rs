//! Arbitrary bytes through the scene parser, the validator (conversion into
//! several formats), the analysis and a small render: none may panic.

#![no_main]

use fixray::{
    Analysis, Camera, Comparison, FileScene, Format, FormatVisitor, Real, Reference, Renderer, SCENE_FILE_CAPACITY,
    Scene, auto_format, parse_scene, smallest_accepting_format, with_format,
};
use libfuzzer_sys::fuzz_target;

/// Renders are clamped to this many columns and rows: the render path is
/// the same per pixel, and throughput matters more than size.
const MAX_SIDE: u32 = 16;

/// Formats at the edges of the layouts: the narrowest, the widest, no
/// fraction or no integer bits, and the floats.
const FORMATS: [&str; 12] =
    ["i8f8", "i0f16", "i1f15", "i16f0", "i16f16", "i12f20", "i1f31", "i32f32", "i64f0", "i24f40", "f32", "f64"];

/// Converts, renders every pixel (and one outside) and compares with the
/// reference.
struct Render<'a>(&'a FileScene);

impl FormatVisitor for Render<'_> {
    type Output = ();

    fn visit<S: Real>(self) {
        let Ok(scene) = self.0.to_format::<S, SCENE_FILE_CAPACITY>() else { return };
        let renderer = Renderer::new(&scene);
        let size = renderer.size();
        for row in 0..size.height {
            for col in 0..size.width {
                let _ = renderer.color(row, col);
            }
        }
        let _ = renderer.trace(size.height, size.width);
        let _ = Comparison::new(&Reference::new(self.0), &renderer);
    }
}

/// `scene` with its grid clamped to `MAX_SIDE`.
fn small(scene: &FileScene) -> Option<FileScene> {
    let cam = scene.camera();
    let (w, h) = (cam.width().min(MAX_SIDE), cam.height().min(MAX_SIDE));
    let camera = Camera::new(cam.eye(), cam.view_plane(), w, h).ok()?;
    let mut out = Scene::new(camera, scene.ambient(), scene.background()).ok()?;
    for sphere in scene.spheres() {
        out.push(*sphere).ok()?;
    }
    Some(out)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(scene) = parse_scene(text) else { return };
    // The analysis runs on the scene as given (any grid size).
    let auto = auto_format(&scene);
    let _ = smallest_accepting_format(&scene);
    let Some(small) = small(&scene) else { return };
    for name in FORMATS {
        let Ok(format) = name.parse::<Format>() else { continue };
        let _ = Analysis::new(&scene, format);
        with_format(format, Render(&small));
    }
    with_format(auto, Render(&small));
});
