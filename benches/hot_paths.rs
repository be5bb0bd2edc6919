//! Criterion benches of the hot paths, per format and for the baselines:
//!
//! - `intersection/…`: one ray against one sphere — `Renderer::trace` of
//!   the centre pixel of a one-sphere scene (the baselines, which have no
//!   per-pixel entry point, render that scene at 1×1: one ray, one sphere,
//!   plus their per-call setup);
//! - `row/…`: the middle row of the bench scene (`Renderer::colors` over a
//!   one-row rectangle);
//! - `frame/…`: the whole bench scene into a target that hashes pixels.
//!
//! `cargo bench --features baselines` runs them in about a minute;
//! `cargo bench --features baselines -- frame/` picks one group.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::Rectangle;
use fixray::fixed::types::{I8F8, I16F16, I32F32};
use fixray::{Camera, FileScene, Real, Renderer, SCENE_FILE_CAPACITY, Scene, Sphere, Vec3};

// The report's hash target and baseline wrappers, shared rather than
// copied; the report-only items in that file are unused here.
#[allow(dead_code)]
#[path = "../examples/tradeoff/measure.rs"]
mod measure;

use measure::Baseline;

fn bench_scene() -> Option<FileScene> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bench.toml");
    match fixray::load_scene(&path) {
        Ok(scene) => Some(scene),
        Err(e) => {
            eprintln!("hot_paths: {e}");
            None
        }
    }
}

/// One sphere straight ahead, in a frame of `size × size`.
fn one_sphere(size: u32) -> Result<FileScene, fixray::SceneError> {
    let mut scene = Scene::new(Camera::lecture(size, size)?, [1.0; 3], [0.0; 3])?;
    scene.push(Sphere::new(
        Vec3::new(0.1, -0.1, 3.0),
        1.0,
        [0.9, 0.2, 0.2],
    )?)?;
    Ok(scene)
}

/// The three benches of one format.
fn format<S: Real>(c: &mut Criterion, name: &str, bench: &FileScene) {
    let Ok(single) = one_sphere(9).and_then(|s| s.to_format::<S, SCENE_FILE_CAPACITY>()) else {
        eprintln!("hot_paths: {name} cannot hold the one-sphere scene");
        return;
    };
    let renderer = Renderer::new(&single);
    c.bench_function(&format!("intersection/{name}"), |b| {
        b.iter(|| renderer.trace(black_box(4), black_box(4)))
    });

    let Ok(scene) = bench.to_format::<S, SCENE_FILE_CAPACITY>() else {
        eprintln!("hot_paths: {name} cannot hold the bench scene");
        return;
    };
    let renderer = Renderer::new(&scene);
    let size = renderer.size();
    let row = Rectangle::new(
        Point::new(0, (size.height / 2) as i32),
        Size::new(size.width, 1),
    );
    c.bench_function(&format!("row/{name}"), |b| {
        b.iter(|| {
            renderer
                .colors(black_box(&row))
                .fold(0u32, |h, c| h.rotate_left(5) ^ u32::from(c.r()))
        })
    });
    c.bench_function(&format!("frame/{name}"), |b| {
        b.iter(|| measure::render_frame(black_box(&scene)))
    });
}

fn hot_paths(c: &mut Criterion) {
    let Some(bench) = bench_scene() else { return };
    format::<f64>(c, "f64", &bench);
    format::<f32>(c, "f32", &bench);
    format::<I16F16>(c, "i16f16", &bench);
    format::<I32F32>(c, "i32f32", &bench);
    format::<I8F8>(c, "i8f8", &bench);
    let Ok(single) = one_sphere(1) else { return };
    for baseline in Baseline::ALL {
        c.bench_function(&format!("intersection/{}", baseline.name()), |b| {
            b.iter(|| baseline.frame(black_box(&single)))
        });
        c.bench_function(&format!("frame/{}", baseline.name()), |b| {
            b.iter(|| baseline.frame(black_box(&bench)))
        });
    }
}

criterion_group! {
    name = benches;
    // Short runs: a change should be judged in seconds, not minutes.
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = hot_paths
}
criterion_main!(benches);
