//! Criterion benches of the hot paths, per format and for the baselines:
//!
//! - `intersection/…`: one ray against one sphere — `Renderer::trace` of
//!   the centre pixel of a one-sphere scene (the baselines, which have no
//!   per-pixel entry point, render that scene at 1×1: one ray, one sphere,
//!   plus their per-call setup);
//! - `row/…`: the middle row of the bench scene (`Renderer::colors` over a
//!   one-row rectangle);
//! - `frame/…`: the whole bench scene into a target that hashes pixels.
//! - `spans/…`: where the exact span path's time goes, in i5f11 (the bench
//!   scene's `auto`): `prepare` (the integer scene), `row-setup` (one row's
//!   spans: the middle row clipped to one column), `row` (the same row in
//!   full: setup plus 128 pixels, so `(row − row-setup)/127` is a pixel),
//!   `bands-{128,8,1}` (the whole frame drawn in bands of that many rows,
//!   one call each: each call first finds every sphere's row range), and
//!   `frame-{128,512,2048}` (the bench scene at three resolutions: the
//!   time per pixel should stay flat).
//!
//! `cargo bench --features baselines` runs them in about a minute;
//! `cargo bench --features baselines -- frame/` picks one group.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::Rectangle;
use fixray::fixed::types::{I5F11, I8F8, I16F16, I20F12, I32F32};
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

/// The span path's costs, split (see the module docs).
fn spans(c: &mut Criterion, bench: &FileScene) {
    let Ok(scene) = bench.to_format::<I5F11, SCENE_FILE_CAPACITY>() else {
        eprintln!("hot_paths: i5f11 cannot hold the bench scene");
        return;
    };
    c.bench_function("spans/prepare", |b| {
        b.iter(|| Renderer::new(black_box(&scene)))
    });
    let renderer = Renderer::new(&scene);
    let size = renderer.size();
    let middle = (size.height / 2) as i32;
    let hash = |colors: &mut dyn Iterator<Item = embedded_graphics::pixelcolor::Rgb888>| {
        colors.fold(0u32, |h, c| h.rotate_left(5) ^ u32::from(c.r()))
    };
    let one = Rectangle::new(Point::new(0, middle), Size::new(1, 1));
    c.bench_function("spans/row-setup", |b| {
        b.iter(|| hash(&mut renderer.colors(black_box(&one))))
    });
    let row = Rectangle::new(Point::new(0, middle), Size::new(size.width, 1));
    c.bench_function("spans/row", |b| {
        b.iter(|| hash(&mut renderer.colors(black_box(&row))))
    });
    // The whole frame in bands of `rows` rows, one call each: a call finds
    // every sphere's row range first, so thin bands pay that per band.
    for rows in [128, 8, 1] {
        c.bench_function(&format!("spans/bands-{rows}"), |b| {
            b.iter(|| {
                (0..size.height)
                    .step_by(rows as usize)
                    .fold(0u32, |h, top| {
                        let band =
                            Rectangle::new(Point::new(0, top as i32), Size::new(size.width, rows));
                        h ^ hash(&mut renderer.colors(black_box(&band)))
                    })
            })
        });
    }
    for side in [128, 512, 2048] {
        // i20f12 is auto's choice at 2048² (i5f11's bound passes 1 px).
        let Ok(frame) = bench
            .with_size(side, side)
            .and_then(|s| s.to_format::<I20F12, SCENE_FILE_CAPACITY>())
        else {
            return;
        };
        c.bench_function(&format!("spans/frame-{side}"), |b| {
            b.iter(|| measure::render_frame(black_box(&frame)))
        });
    }
}

fn hot_paths(c: &mut Criterion) {
    let Some(bench) = bench_scene() else { return };
    spans(c, &bench);
    format::<f64>(c, "f64", &bench);
    format::<f32>(c, "f32", &bench);
    format::<I16F16>(c, "i16f16", &bench);
    format::<I32F32>(c, "i32f32", &bench);
    format::<I8F8>(c, "i8f8", &bench);
    format::<I5F11>(c, "i5f11", &bench);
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
