//! Lights: every format against the f64 reference on lit scenes.

use fixed::types::{I8F8, I12F20, I16F16, I32F32};
use fixray::{Camera, Real, Reference, Renderer, Scene, Sphere, Vec3};

type Lit = Scene<f64, 8, 4>;

/// scenes/bench.toml's spheres with ρd = ρa, Ia = 0.2, and two lights, the
/// first casting sphere 2's shadow onto sphere 0.
fn lit_bench(size: u32) -> Lit {
    let mut scene = Lit::new(Camera::lecture(size, size).unwrap(), [0.2; 3], [0.0; 3]).unwrap();
    let spheres = [
        ([0.0, 0.0, 3.0], 1.0, [0.9, 0.2, 0.2]),
        ([-1.2, 0.6, 4.0], 0.8, [0.2, 0.9, 0.2]),
        ([1.1, -0.5, 2.5], 0.6, [0.2, 0.3, 0.9]),
        ([0.4, 1.0, 5.0], 1.2, [0.9, 0.8, 0.2]),
        ([-0.6, -1.1, 3.5], 0.7, [0.7, 0.3, 0.8]),
        ([0.0, 0.0, 12.0], 6.0, [0.3, 0.3, 0.3]),
    ];
    for (c, r, rho) in spheres {
        let s = Sphere::new(Vec3::new(c[0], c[1], c[2]), r, rho)
            .unwrap()
            .with_diffuse(rho)
            .unwrap();
        scene.push(s).unwrap();
    }
    scene
        .push_light_values(Vec3::new(4.0, -2.0, 0.5), [0.8; 3])
        .unwrap();
    scene
        .push_light_values(Vec3::new(-3.0, 4.0, -2.0), [0.5, 0.5, 0.6])
        .unwrap();
    scene
}

/// The largest channel error on lit pixels that are neither on a reference
/// silhouette nor on a shadow edge, and how many pixels differ in which
/// sphere they show.
fn lit_error<S: Real>(scene: &Lit) -> (u8, u64, u64) {
    let reference = Reference::new(scene);
    let converted = scene.to_format::<S, 8>().unwrap();
    let render = Renderer::new(&converted);
    let size = scene.camera().size();
    let (mut worst, mut edge_pixels, mut lit) = (0u8, 0u64, 0u64);
    for row in 0..size.height {
        for col in 0..size.width {
            let Some((mask, _)) = reference.lighting(row, col) else {
                continue;
            };
            let here = reference.trace(row, col);
            let edge = (row.saturating_sub(1)..=(row + 1).min(size.height - 1)).any(|r| {
                (col.saturating_sub(1)..=(col + 1).min(size.width - 1)).any(|c| {
                    reference.trace(r, c) != here
                        || reference.lighting(r, c).map(|l| l.0) != Some(mask)
                })
            });
            if edge {
                edge_pixels += 1;
                continue;
            }
            lit += 1;
            let want = reference.color(row, col);
            let have = render.color(row, col);
            use embedded_graphics::pixelcolor::RgbColor;
            for (a, b) in [
                (want.r(), have.r()),
                (want.g(), have.g()),
                (want.b(), have.b()),
            ] {
                worst = worst.max(a.abs_diff(b));
            }
        }
    }
    (worst, edge_pixels, lit)
}

#[test]
fn lit_bench_in_every_format() {
    let scene = lit_bench(128);
    for (name, result) in [
        ("f64", lit_error::<f64>(&scene)),
        ("f32", lit_error::<f32>(&scene)),
        ("i32f32", lit_error::<I32F32>(&scene)),
        ("i16f16", lit_error::<I16F16>(&scene)),
        ("i12f20", lit_error::<I12F20>(&scene)),
        ("i8f8", lit_error::<I8F8>(&scene)),
    ] {
        println!("{name}: {result:?}");
    }
}
