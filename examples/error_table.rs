//! Prints the README's error-bound table: per format, the silhouette error
//! bound in pixels that [`Analysis`] derives for a scene (from its range,
//! its grid and the format's resolution), next to the error measured
//! against the f64 reference.
//!
//! ```text
//! cargo run --release --example error_table
//! ```
//!
//! Columns: `bound` is `Analysis::silhouette_bound` (`-` when the format
//! refuses the scene, `inf` when nothing can be promised); `measured` is
//! the farthest a wrong pixel lies from a reference silhouette
//! (`Comparison::max_silhouette_distance`: 0 when every wrong pixel is a
//! silhouette pixel, 33 for "farther than the search radius"), followed by
//! the number of wrong pixels. The guarantee is `measured ≤ max(⌈bound⌉, 1)`.

// Scene files need the feature `scene-file` (the dev-dependency of the
// crate on itself turns it on for every example); without it there is
// nothing to tabulate (see `main` at the end).
#![cfg_attr(not(feature = "scene-file"), allow(unused))]

#[cfg(feature = "scene-file")]
use fixray::{
    Analysis, Camera, Comparison, FileScene, Format, FormatVisitor, Real, Reference, Renderer,
    SCENE_FILE_CAPACITY, Scene, Sphere, Vec3, auto_format, load_scene, with_format,
};

#[path = "shared/cli.rs"]
mod cli;

#[cfg(feature = "scene-file")]
mod table {
    use super::*;
    use std::path::Path;

    /// The formats of the table: the 16-bit layouts a display controller
    /// likes, the 32-bit ones of a Cortex-M, the widest, and the floats.
    const FORMATS: [&str; 9] = [
        "i8f8", "i4f12", "i16f16", "i12f20", "i24f8", "i32f32", "i24f40", "f32", "f64",
    ];

    /// Renders the scene in the visited format and compares it with the
    /// reference; `None` if the format refuses it.
    struct Measure<'a>(&'a FileScene);

    impl FormatVisitor for Measure<'_> {
        type Output = Option<Comparison>;

        fn visit<S: Real>(self) -> Option<Comparison> {
            let scene = self.0.to_format::<S, SCENE_FILE_CAPACITY>().ok()?;
            Some(Comparison::new(
                &Reference::new(self.0),
                &Renderer::new(&scene),
            ))
        }
    }

    /// The lecture's two overlapping spheres, everything scaled by `range`
    /// (so the scene's coordinates reach about 3·range), on a `size`² grid.
    fn synthetic(range: f64, size: u32) -> Result<FileScene, fixray::SceneError> {
        let lecture = Camera::<f64>::lecture(size, size)?;
        let k = |v: Vec3<f64>| v.map(|c| c * range);
        let camera = Camera::new(k(lecture.eye()), lecture.view_plane().map(k), size, size)?;
        let mut scene = Scene::new(camera, [1.0; 3], [0.0; 3])?;
        scene.push(Sphere::new(
            k(Vec3::new(0.5, 0.0, 3.0)),
            range,
            [1.0, 0.0, 0.0],
        )?)?;
        scene.push(Sphere::new(
            k(Vec3::new(-0.5, 0.2, 2.5)),
            0.9 * range,
            [0.0, 1.0, 0.0],
        )?)?;
        Ok(scene)
    }

    /// The largest absolute input coordinate or radius: the scene's range.
    fn range(scene: &FileScene) -> f64 {
        let cam = scene.camera();
        let points = cam
            .view_plane()
            .into_iter()
            .chain([cam.eye()])
            .chain(scene.spheres().iter().map(Sphere::center));
        let coords = points.fold(0.0f64, |m, p| m.max(p.max_abs()));
        scene
            .spheres()
            .iter()
            .fold(coords, |m, s| m.max(s.radius()))
    }

    fn cell(analysis: &Analysis, cmp: Option<Comparison>) -> String {
        match cmp {
            None => "-".to_string(),
            Some(c) => {
                let b = analysis.silhouette_bound;
                let bound = if b.is_finite() {
                    format!("{b:.3}")
                } else {
                    "inf".to_string()
                };
                format!(
                    "{bound} / {} ({})",
                    c.max_silhouette_distance,
                    c.mismatches()
                )
            }
        }
    }

    pub fn main() -> Result<(), Box<dyn std::error::Error>> {
        let mut scenes: Vec<(String, FileScene)> = Vec::new();
        for name in ["demo", "bench"] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenes")
                .join(format!("{name}.toml"));
            scenes.push((format!("{name}.toml"), load_scene(&path)?));
        }
        for (r, size) in [
            (1.0, 64),
            (1.0, 512),
            (100.0, 64),
            (1.0e4, 64),
            (1.0e4, 512),
        ] {
            scenes.push((format!("2 spheres ×{r:e}"), synthetic(r, size)?));
        }

        let header: Vec<String> = scenes
            .iter()
            .map(|(name, s)| {
                format!(
                    "{name}, range {:.3e}, {}×{}",
                    range(s),
                    s.camera().width(),
                    s.camera().height()
                )
            })
            .collect();
        println!("Silhouette error: bound (px) / measured (px) (wrong pixels)\n");
        println!("| format | {} |", header.join(" | "));
        println!("|---|{}", "---|".repeat(scenes.len()));
        for name in FORMATS {
            let format: Format = name.parse()?;
            let cells: Vec<String> = scenes
                .iter()
                .map(|(_, s)| cell(&Analysis::new(s, format), with_format(format, Measure(s))))
                .collect();
            println!("| {format} | {} |", cells.join(" | "));
        }
        let autos: Vec<String> = scenes
            .iter()
            .map(|(_, s)| {
                let format = auto_format(s);
                format!(
                    "{format}: {}",
                    cell(&Analysis::new(s, format), with_format(format, Measure(s)))
                )
            })
            .collect();
        println!("| auto | {} |", autos.join(" | "));
        Ok(())
    }
}

/// Prints the README's error-bound table: per format and scene, the
/// silhouette error bound next to the error measured against the f64
/// reference.
#[derive(Debug, clap::Parser)]
#[command(name = "error_table", version)]
struct Options {}

#[cfg(feature = "scene-file")]
fn main() -> std::process::ExitCode {
    match cli::parse::<Options>("error_table") {
        // The scenes are the repository's own: a failure is a run-time one.
        Ok(Options {}) => cli::finish("error_table", table::main().map_err(cli::Failure::runtime)),
        Err(code) => code,
    }
}

#[cfg(not(feature = "scene-file"))]
fn main() {
    eprintln!("error_table needs the feature scene-file");
}
