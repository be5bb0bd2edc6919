//! Every scene in `scenes/`, rendered in f64, f32, i16f16, i32f32 and
//! `auto`, against the f64 reference: the visible sphere may differ only at
//! silhouette pixels. Run with `--nocapture` to see the counts.
#![cfg(feature = "scene-file")]

use crate::common;

use std::path::{Path, PathBuf};

use fixray::{
    Analysis, Comparison, FileScene, Format, FormatVisitor, Light, Real, Reference,
    SCENE_FILE_CAPACITY, Sphere, Vec3, auto_format, load_scene, with_format,
};

/// The scene files under `scenes/`, subfolders included, sorted by path.
fn scene_files() -> Vec<PathBuf> {
    fn collect(dir: &Path, files: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                collect(&path, files);
            } else if path.extension().is_some_and(|e| e == "toml") {
                files.push(path);
            }
        }
    }
    let mut files = Vec::new();
    collect(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"),
        &mut files,
    );
    files.sort();
    files
}

/// Debug builds trace about 30 times slower; scenes above this many pixels
/// are left to the release run (`cargo test --release`), which CI also runs.
const DEBUG_PIXEL_LIMIT: u64 = 1 << 18;

fn load(name: &str) -> FileScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_scene(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Renders the scene in the visited format and compares it (`None`: a
/// span-only build, whose span path refuses the scene).
struct CompareIn<'a>(&'a FileScene);

impl FormatVisitor for CompareIn<'_> {
    type Output = Option<Comparison>;
    fn visit<S: Real>(self) -> Option<Comparison> {
        let scene = self
            .0
            .to_format::<S, SCENE_FILE_CAPACITY>()
            .unwrap_or_else(|e| panic!("{}: {e}", S::FORMAT));
        let renderer = common::renderer(&scene).ok()?;
        Some(Comparison::new(&Reference::new(self.0), &renderer))
    }
}

#[test]
fn every_scene_differs_from_the_reference_only_at_silhouettes() {
    let files = scene_files();
    assert!(!files.is_empty());
    let mut failures = Vec::new();
    for path in &files {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let name = path.strip_prefix(&root).unwrap_or(path).to_string_lossy();
        let scene = load_scene(path).unwrap_or_else(|e| panic!("{e}"));
        let pixels = u64::from(scene.camera().width()) * u64::from(scene.camera().height());
        if cfg!(debug_assertions) && pixels > DEBUG_PIXEL_LIMIT {
            println!("{name}: {pixels} pixels, checked by the release run only");
            continue;
        }
        let auto = auto_format(&scene);
        let formats = [
            ("f64", Format::F64),
            ("f32", Format::F32),
            ("i16f16", fixed(16, 16)),
            ("i32f32", fixed(32, 32)),
        ];
        for (label, format) in formats.into_iter().chain([("auto", auto)]) {
            let analysis = Analysis::new(&scene, format);
            if let Some(refusal) = analysis.refusal {
                // A format may refuse a scene whose values it cannot hold;
                // auto and f64 never do.
                assert!(
                    label != "auto" && label != "f64",
                    "{name}: {label} refused: {refusal}"
                );
                println!("{name:20} {label:6}            refused: {refusal}");
                continue;
            }
            let Some(c) = with_format(format, CompareIn(&scene)) else {
                println!("{name:20} {label:6}            not on the span path");
                continue;
            };
            println!(
                "{name:20} {label:6} = {:7} interior {:3}  silhouette {:4}  of {:6}  max channel error {:3}  bound {:.2e} px",
                format.to_string(),
                c.interior_mismatches,
                c.silhouette_mismatches,
                c.pixels,
                c.max_channel_error,
                analysis.silhouette_bound
            );
            if c.interior_mismatches != 0 {
                failures.push(format!("{name} in {label} ({format}): {c}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "interior mismatches:\n{}",
        failures.join("\n")
    );
}

fn fixed(int: u8, frac: u8) -> Format {
    Format::fixed(int, frac).expect("a fixed layout")
}

#[test]
fn the_required_scenes_exist_and_cover_their_cases() {
    let names: Vec<String> = scene_files()
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for required in [
        "demo.toml",
        "bench.toml",
        "many.toml",
        "wide.toml",
        "tiny.toml",
        "rotated.toml",
        "lit-bench.toml",
    ] {
        assert!(
            names.iter().any(|n| n == required),
            "scenes/{required} is missing"
        );
    }
    assert!(load("many.toml").spheres().len() >= 40);
    let wide = load("wide.toml");
    assert_ne!(wide.camera().width(), wide.camera().height());
    let tiny = load("tiny.toml");
    assert_eq!((tiny.camera().width(), tiny.camera().height()), (1, 1));
    let demo = load("demo.toml");
    assert_eq!((demo.camera().width(), demo.camera().height()), (160, 120));
    // The README's picture shows shaded spheres (issue 13).
    assert!(demo.is_lit() && demo.lights().len() == 2);
    // The rotated plane's normal is along no axis: every component matters.
    let [tl, tr, _, bl] = load("rotated.toml").camera().view_plane();
    let normal = tr.minus(tl).cross(bl.minus(tl));
    let unit = normal.scale(1.0 / normal.length());
    assert!(
        [unit.x, unit.y, unit.z].iter().all(|c| c.abs() > 0.1),
        "{unit:?}"
    );
}

#[test]
fn bench_scene_is_exactly_the_firmware_benchmark() {
    let bench = load("bench.toml");
    assert_eq!(
        (bench.camera().width(), bench.camera().height()),
        (128, 128)
    );
    assert_eq!(bench.camera(), &fixray::Camera::lecture(128, 128).unwrap());
    assert_eq!(bench.ambient(), [1.0; 3]);
    assert_eq!(bench.background(), [0.0; 3]);
    let spec = [
        ([0.0, 0.0, 3.0], 1.0, [0.9, 0.2, 0.2]),
        ([-1.2, 0.6, 4.0], 0.8, [0.2, 0.9, 0.2]),
        ([1.1, -0.5, 2.5], 0.6, [0.2, 0.3, 0.9]),
        ([0.4, 1.0, 5.0], 1.2, [0.9, 0.8, 0.2]),
        ([-0.6, -1.1, 3.5], 0.7, [0.7, 0.3, 0.8]),
        ([0.0, 0.0, 12.0], 6.0, [0.3, 0.3, 0.3]),
    ];
    let expected: Vec<Sphere<f64>> = spec
        .iter()
        .map(|&(c, r, rho)| Sphere::new(Vec3::new(c[0], c[1], c[2]), r, rho).unwrap())
        .collect();
    assert_eq!(bench.spheres(), expected.as_slice());
}

#[test]
fn lit_bench_is_the_bench_scene_lit() {
    let bench = load("bench.toml");
    let lit = load("lit-bench.toml");
    assert_eq!(lit.camera(), bench.camera());
    assert_eq!(lit.background(), bench.background());
    assert_eq!(lit.ambient(), [0.2f32 as f64; 3]);
    // bench.toml's spheres, each with ρd = ρa.
    let expected: Vec<Sphere<f64>> = bench
        .spheres()
        .iter()
        .map(|s| s.with_diffuse(s.ambient()).unwrap())
        .collect();
    assert_eq!(lit.spheres(), expected.as_slice());
    // The lights of tests/lights.rs's `lit_bench`.
    let lights = [
        Light::new(Vec3::new(4.0, -2.0, 0.5), [0.8; 3]).unwrap(),
        Light::new(Vec3::new(-3.0, 4.0, -2.0), [0.5, 0.5, 0.6]).unwrap(),
    ];
    assert_eq!(lit.lights(), &lights);
}
