//! Issue 11: one validator. A format accepts a scene iff the one
//! conversion (`Scene::to_format`, checked by `Scene::check_format`) does;
//! an exactly representable valid scene is never refused; a refusal is
//! about values that really are invalid after rounding; colours are not
//! values of the geometry's format.

use crate::common;

use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
use fixed::types::{I1F15, I8F8, I16F0, I32F0, I64F0};
use fixray::{
    Analysis, Camera, Field, Format, FormatVisitor, Real, Reference, Scene, SceneError, Sphere,
    Vec3, auto_format, load_scene, with_format,
};

const N: usize = 8;
type Scene64 = Scene<f64, N>;

fn v([x, y, z]: [f64; 3]) -> Vec3<f64> {
    Vec3::new(x, y, z)
}

/// The lecture's camera shape: the eye at `eye`, the view plane `d` in
/// front of it (along +z), `half` wide each way.
fn camera(eye: [f64; 3], d: f64, half: f64, size: u32) -> Camera<f64> {
    let [x, y, z] = eye;
    let corner = |sx: f64, sy: f64| v([x + sx * half, y + sy * half, z + d]);
    let plane = [
        corner(-1.0, 1.0),
        corner(1.0, 1.0),
        corner(1.0, -1.0),
        corner(-1.0, -1.0),
    ];
    Camera::new(v(eye), plane, size, size).expect("valid camera")
}

fn scene(camera: Camera<f64>, balls: &[([f64; 3], f64, [f64; 3])]) -> Scene64 {
    let mut s = Scene64::new(camera, [1.0; 3], [0.1, 0.2, 0.3]).expect("valid light");
    for &(c, r, rho) in balls {
        s.push(Sphere::new(v(c), r, rho).expect("valid sphere"))
            .expect("capacity");
    }
    s
}

/// The visible sphere and colour per pixel, row-major, of `scene` converted
/// to the visited format; the conversion's error if it refuses.
struct Render<'a>(&'a Scene64);

type Image = Vec<(Option<usize>, Rgb888)>;

impl FormatVisitor for Render<'_> {
    /// `None`: a span-only build, whose span path refuses the scene.
    type Output = Result<Option<Image>, SceneError>;

    fn visit<S: Real>(self) -> Self::Output {
        let converted = self.0.to_format::<S, N>()?;
        let Ok(r) = common::renderer(&converted) else {
            return Ok(None);
        };
        let (w, h) = (self.0.camera().width(), self.0.camera().height());
        Ok(Some(
            (0..h)
                .flat_map(|row| (0..w).map(move |col| (row, col)))
                .map(|(row, col)| (r.trace(row, col), r.color(row, col)))
                .collect(),
        ))
    }
}

/// Renders `scene` in `format`, which the analysis must accept, and checks
/// that every interior pixel of the reference (its 3×3 neighbourhood shows
/// one sphere) has the reference's colour within one level when the
/// analysis bounds the silhouette error under one pixel. Returns the
/// number of interior pixels checked.
fn renders_as_the_reference(name: &str, scene: &Scene64, format: Format) -> usize {
    let analysis = Analysis::new(scene, format);
    assert_eq!(analysis.refusal, None, "{name} in {format}");
    let image = with_format(format, Render(scene))
        .unwrap_or_else(|e| panic!("{name}: the analysis accepts {format}, the conversion: {e}"));
    let Some(image) = image.filter(|_| analysis.silhouette_bound < 1.0) else {
        return 0;
    };
    let reference = Reference::new(scene);
    let (w, h) = (scene.camera().width(), scene.camera().height());
    let mut interior = 0;
    for row in 1..h - 1 {
        for col in 1..w - 1 {
            let here = reference.trace(row, col);
            let uniform = (row - 1..=row + 1)
                .all(|r| (col - 1..=col + 1).all(|c| reference.trace(r, c) == here));
            if !uniform {
                continue;
            }
            interior += 1;
            let (got, color) = image[(row * w + col) as usize];
            let want = reference.color_of(here);
            let off = [
                want.r().abs_diff(color.r()),
                want.g().abs_diff(color.g()),
                want.b().abs_diff(color.b()),
            ];
            assert!(
                got == here && off.iter().all(|&d| d <= 1),
                "{name} in {format}: interior pixel ({row}, {col}) shows {got:?} {color:?}, the reference {here:?} {want:?}"
            );
        }
    }
    interior
}

#[test]
fn bench_renders_in_i16f0() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bench.toml");
    let bench = load_scene(&path).expect("bench.toml");
    // The eye (0, 0, −1) and the plane z = 0 are exact in i16f0: one unit
    // apart is not "in the plane".
    let i16f0 = I16F0::FORMAT;
    assert_eq!(bench.check_format(i16f0), Ok(()));
    assert_eq!(Analysis::new(&bench, i16f0).refusal, None);
    let converted = bench.to_format::<I16F0, 64>().expect("bench in i16f0");
    assert_eq!(converted.camera().eye().z, I16F0::from_num(-1));
    // Renders (coarsely: the radii 0.6 and 0.8 round to 1) without a panic.
    let mut seen = 0;
    let r = common::renderer(&converted).expect("the span path");
    for row in 0..128 {
        for col in 0..128 {
            seen += usize::from(r.trace(row, col).is_some());
        }
    }
    assert!(seen > 0);
}

#[test]
fn large_integer_scene_renders_under_auto_in_its_own_colours() {
    // A sphere of radius 3000 centred 40000 units away, and a smaller one
    // in front of it, under the lecture's camera; the colours are ordinary
    // fractions (184, 107, 15)/255 and 0.9, which no format may round.
    let rho = [184.0 / 255.0, 107.0 / 255.0, 15.0 / 255.0];
    let s = scene(
        camera([0.0, 0.0, -1.0], 1.0, 1.0, 48),
        &[
            ([2000.0, -1000.0, 38000.0], 1500.0, [0.9, 0.5, 0.1]),
            ([0.0, 0.0, 40000.0], 3000.0, rho),
        ],
    );
    let auto = auto_format(&s);
    assert_eq!(Analysis::new(&s, auto).refusal, None, "{auto}");
    assert!(renders_as_the_reference("large integer scene", &s, auto) > 100);
    // In i32f0 too (no fraction bits at all): the colours stay exact.
    let i32f0 = I32F0::FORMAT;
    assert!(renders_as_the_reference("large integer scene", &s, i32f0) > 100);
    let converted = s.to_format::<I32F0, N>().expect("i32f0");
    let r = common::renderer(&converted).expect("the span path");
    assert_eq!(r.sphere_color(1), Rgb888::new(184, 107, 15));
    let reference = Reference::new(&s);
    assert_eq!(r.sphere_color(0), reference.color_of(Some(0)));
    assert_eq!(r.background(), reference.color_of(None));
    assert_eq!(r.background(), Rgb888::new(26, 51, 77));
}

/// An integer scene whose values reach `max` (the format's largest value):
/// the eye `gap` units in front of the view plane at the far edge, on the
/// format's minimum, the plane as wide as the range, and two spheres.
fn edge_scene(max: f64, gap: f64) -> Scene64 {
    let m = max;
    let eye = [0.0, 0.0, -m - gap];
    let plane = [[-m, m, -m], [m, m, -m], [m, -m, -m], [-m, -m, -m]].map(v);
    let camera = Camera::new(v(eye), plane, 16, 16).expect("edge camera");
    let q = (m / 4.0).floor();
    scene(
        camera,
        &[
            ([0.0, 0.0, m], (m / 2.0).floor(), [0.9, 0.2, 0.2]),
            ([q, -q, 0.0], q, [0.2, 0.9, 0.2]),
        ],
    )
}

#[test]
fn integer_scenes_at_the_edge_of_i16f0_i32f0_i64f0() {
    for (name, format, max, gap) in [
        ("i16f0", I16F0::FORMAT, f64::from(i16::MAX), 1.0),
        ("i32f0", I32F0::FORMAT, f64::from(i32::MAX), 1.0),
        // i64::MAX is not an f64: 2^63 − 1024 is the largest f64 below
        // 2^63, and the eye at −2^63 (the minimum) is 1024 units in front.
        ("i64f0", I64F0::FORMAT, 9_223_372_036_854_774_784.0, 1024.0),
    ] {
        let s = edge_scene(max, gap);
        assert_eq!(s.camera().eye().z, -max - gap, "{name}: exact in f64");
        // Every value is an integer in range: exact, so accepted.
        assert_eq!(s.check_format(format), Ok(()), "{name}");
        renders_as_the_reference(name, &s, format);
        // One past the edge does not fit.
        let mut over = edge_scene(max, gap);
        over.push(Sphere::new(v([0.0, 0.0, 2.0 * max + 2.0]), 1.0, [0.5; 3]).unwrap())
            .unwrap();
        assert!(
            matches!(
                over.check_format(format),
                Err(SceneError::DoesNotFit {
                    field: Field::SphereCenter(Some(2)),
                    ..
                })
            ),
            "{name}: {:?}",
            over.check_format(format)
        );
        // The converted camera holds the eye on the format's minimum.
        let wide = s.to_format::<I64F0, N>().expect("fits i64f0 too");
        assert_eq!(wide.camera().eye().z.to_num::<f64>(), -max - gap);
    }
}

#[test]
fn each_refusal_is_of_really_invalid_rounded_values() {
    let i16f0 = I16F0::FORMAT;
    // The eye 0.4 in front of the plane z = 0 rounds onto it in i16f0.
    let s = scene(camera([0.0, 0.0, -0.4], 0.4, 1.0, 8), &[]);
    assert_eq!(I16F0::checked_from_f64(-0.4), Some(I16F0::ZERO));
    assert_eq!(s.check_format(i16f0), Err(SceneError::EyeInViewPlane));
    // One unit in front is not in it.
    assert_eq!(Camera::<I16F0>::lecture(8, 8).unwrap().eye().z, -1);
    let rounded = s.to_format::<I8F8, N>().expect("i8f8 keeps 0.4 apart");
    assert!(rounded.camera().eye().z < 0);
    assert_eq!(s.to_format::<I16F0, N>(), Err(SceneError::EyeInViewPlane));
    // Corners ±0.2 round to one point: the plane is degenerate.
    assert_eq!(I16F0::checked_from_f64(0.2), Some(I16F0::ZERO));
    let tiny = scene(camera([0.0, 0.0, -2.0], 2.0, 0.2, 8), &[]);
    assert_eq!(
        tiny.check_format(i16f0),
        Err(SceneError::DegenerateViewPlane)
    );
    // A radius of 0.3 rounds to 0 (not negative: "rounds to zero"): one error, from the analysis and the
    // conversion alike, naming the sphere as it is made.
    let r = scene(
        Camera::lecture(8, 8).unwrap(),
        &[([0.0, 0.0, 3.0], 0.3, [0.5; 3])],
    );
    let expected = SceneError::RadiusRoundsToZero {
        field: Field::SphereRadius(Some(0)),
        value: 0.3,
        format: i16f0,
    };
    assert_eq!(Analysis::new(&r, i16f0).refusal, Some(expected));
    assert_eq!(r.to_format::<I16F0, N>(), Err(expected));
    assert_eq!(r.check_format(i16f0), Err(expected));
}

#[test]
fn no_format_refuses_or_changes_a_colour() {
    // Geometry inside (−1, 1), colours at 1.0: I1F15 holds the geometry
    // and used to refuse the colour.
    let s = scene(
        camera([0.0, 0.0, -0.5], 0.5, 0.5, 8),
        &[([0.0, 0.0, 0.75], 0.2, [1.0, 0.9, 0.0])],
    );
    assert_eq!(Analysis::new(&s, I1F15::FORMAT).refusal, None);
    let converted = s.to_format::<I1F15, N>().expect("i1f15");
    assert_eq!(converted.ambient(), [1.0; 3]);
    assert_eq!(converted.spheres()[0].ambient(), s.spheres()[0].ambient());
    assert_eq!(
        common::renderer(&converted)
            .expect("the span path")
            .sphere_color(0),
        Reference::new(&s).color_of(Some(0))
    );
}
