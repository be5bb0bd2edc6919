//! Lights: every format against the f64 reference on lit scenes.

use crate::common;

use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::Point;
use embedded_graphics::primitives::Rectangle;
use fixed::types::{I8F8, I12F20, I16F16, I32F32};
use fixray::{
    Analysis, Camera, FileScene, Format, Real, Reference, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS,
    Scene, Sphere, Vec3,
};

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

/// Checks the colour bound on every lit pixel of `scene` in `S` that is
/// neither on a reference silhouette nor on a shadow edge: each channel's
/// level is within `0.5 + bound` of the reference's value (255·c before
/// quantization). Returns the bound, the largest excess of
/// `|level − value| − 0.5` seen, and the pixels checked.
fn check_bound<S: Real, const N: usize, const L: usize>(
    scene: &Scene<f64, N, L>,
) -> (f64, f64, u64) {
    check_shaded_bound::<S, N, L, S>(scene)
}

/// [`check_bound`] with the lit pixels shaded in `H`
/// ([`fixray::Renderer::shaded`]), against [`Analysis::shaded`]'s bound.
fn check_shaded_bound<S: Real, const N: usize, const L: usize, H: Real>(
    scene: &Scene<f64, N, L>,
) -> (f64, f64, u64) {
    let format = S::FORMAT;
    let analysis = Analysis::shaded(scene, format, H::FORMAT);
    let reference = Reference::new(scene);
    let Ok(converted) = scene.to_format::<S, N>() else {
        assert!(
            !analysis.accepted(),
            "{format}: accepted but does not convert"
        );
        return (f64::INFINITY, 0.0, 0);
    };
    // A span-only build renders only what the span path takes.
    let Some(render) = common::shaded_renderer::<S, N, L, H>(&converted) else {
        return (f64::INFINITY, 0.0, 0);
    };
    let format = if H::FORMAT == format {
        format.to_string()
    } else {
        format!("{format} shaded in {}", H::FORMAT)
    };
    let size = scene.camera().size();
    let (mut worst, mut checked) = (0.0f64, 0u64);
    for row in 0..size.height {
        for col in 0..size.width {
            let Some((_, value)) = reference.lighting(row, col) else {
                continue;
            };
            if reference.is_edge(row, col) {
                continue;
            }
            checked += 1;
            let have = render.color(row, col);
            for (level, v) in [have.r(), have.g(), have.b()].into_iter().zip(value) {
                let excess = (f64::from(level) - 255.0 * v.clamp(0.0, 1.0)).abs() - 0.5;
                worst = worst.max(excess);
            }
        }
    }
    assert!(
        worst <= analysis.color_bound,
        "{format}: a lit channel is {worst:.4} levels past its rounding, over the bound {:.4}",
        analysis.color_bound
    );
    (analysis.color_bound, worst, checked)
}

/// [`check_bound`] in every format of the report.
fn check_every_format<const L: usize>(name: &str, scene: &Scene<f64, 8, L>) {
    let results = [
        ("f64", check_bound::<f64, 8, L>(scene)),
        ("f32", check_bound::<f32, 8, L>(scene)),
        ("i32f32", check_bound::<I32F32, 8, L>(scene)),
        ("i16f16", check_bound::<I16F16, 8, L>(scene)),
        ("i12f20", check_bound::<I12F20, 8, L>(scene)),
        ("i8f8", check_bound::<I8F8, 8, L>(scene)),
    ];
    for (format, (bound, worst, checked)) in results {
        if checked == 0 && bound.is_infinite() {
            println!("{name} {format}: refused");
            continue;
        }
        println!("{name} {format}: bound {bound:.4} measured {worst:.4} on {checked} pixels");
        assert!(checked > 0, "{name}: no lit pixel off the edges");
    }
}

#[test]
fn lit_bench_within_the_bound_in_every_format() {
    let scene = lit_bench(128);
    check_every_format("lit bench", &scene);
    // The good formats are within a level; i8f8 is not, and says so.
    for format in ["f32", "i16f16", "i12f20", "i32f32"] {
        assert!(
            Analysis::new(&scene, format.parse().unwrap()).color_bound < 1.0,
            "{format}"
        );
    }
    assert!(Analysis::new(&scene, "i8f8".parse().unwrap()).color_bound > 1.0);
}

/// Shading in a float behind a fixed-point format's span path: the
/// visible sphere is the format's, exactly, and the colour within
/// [`Analysis::shaded`]'s bound, which counts the inputs' rounding into
/// the format and then into the float (f32 rounds i11f21's 32-bit
/// values once more).
/// Whether `renderer`'s draw streams the colour each pixel has alone
/// (`Renderer::color`): on the per-pixel path a draw shades a lit pixel
/// with the tracer's ray where the shading is in the tracer's format, and
/// forms the shading's own elsewhere; a single pixel always forms its own.
fn draw_is_pixels<S: Real, const N: usize, const L: usize, H: Real>(
    renderer: &fixray::Renderer<S, N, L, H>,
) -> bool {
    let size = renderer.size();
    let pixels = (0..size.height)
        .flat_map(|row| (0..size.width).map(move |col| (row, col)))
        .map(|(row, col)| renderer.color(row, col));
    renderer
        .colors(&Rectangle::new(Point::zero(), size))
        .eq(pixels)
}

#[test]
fn a_lit_draw_shows_each_pixels_own_colour() {
    fn check<S: Real, H: Real>(scene: &Lit) {
        let converted = scene.to_format::<S, 8>().unwrap();
        if let Some(renderer) = common::shaded_renderer::<S, 8, 4, H>(&converted) {
            assert!(
                draw_is_pixels(&renderer),
                "{} shaded in {}",
                S::FORMAT,
                H::FORMAT
            );
        }
    }
    // 61 × 47: rows and columns of lit pixels at every silhouette and
    // shadow edge, odd sizes for the column walk's restarts.
    let scene = lit_bench(61).with_size(61, 47).unwrap();
    check::<f64, f64>(&scene);
    check::<f32, f32>(&scene);
    check::<I32F32, I32F32>(&scene);
    check::<I16F16, I16F16>(&scene);
    check::<I8F8, I8F8>(&scene);
    // Shaded in another format: the shading forms its own ray.
    check::<I32F32, f64>(&scene);
    check::<f32, f64>(&scene);
    check::<I16F16, f32>(&scene);
}

#[test]
fn float_shading_behind_the_span_path_is_within_its_bound() {
    use fixed::types::{I5F11, I11F21};
    let scene = lit_bench(96);
    let i11f21: Format = "i11f21".parse().unwrap();
    let mut checked = 0;
    for (name, (bound, worst, pixels)) in [
        (
            "i11f21/f32",
            check_shaded_bound::<I11F21, 8, 4, f32>(&scene),
        ),
        (
            "i11f21/f64",
            check_shaded_bound::<I11F21, 8, 4, f64>(&scene),
        ),
        (
            "i16f16/f32",
            check_shaded_bound::<I16F16, 8, 4, f32>(&scene),
        ),
        (
            "i16f16/f64",
            check_shaded_bound::<I16F16, 8, 4, f64>(&scene),
        ),
        ("i5f11/f64", check_shaded_bound::<I5F11, 8, 4, f64>(&scene)),
        ("i8f8/f32", check_shaded_bound::<I8F8, 8, 4, f32>(&scene)),
    ] {
        println!("{name}: bound {bound:.4} measured {worst:.4} on {pixels} pixels");
        checked += pixels;
    }
    assert!(checked > 0);
    // Where the format's own shading and f64's are both within a level,
    // the silhouettes are the same fact: one analysis decides them.
    let own = Analysis::new(&scene, i11f21);
    let shaded = Analysis::shaded(&scene, i11f21, Format::F64);
    assert_eq!(own.silhouette_bound, shaded.silhouette_bound);
    assert_eq!(shaded.shading, Format::F64);
    assert!(shaded.correct() && shaded.color_bound < own.color_bound);
    // f32 rounds i11f21's values again: its bound counts that, and is
    // still under a level.
    let f32_shaded = Analysis::shaded(&scene, i11f21, Format::F32);
    assert!(f32_shaded.correct(), "{f32_shaded:?}");
    // A 16-bit format's inputs are too coarse for a level, whatever
    // shades them.
    assert!(!Analysis::shaded(&scene, "i5f11".parse().unwrap(), Format::F64).correct());
    assert_eq!(
        fixray::auto_format_shaded_with(&scene, Some(Format::F64), |_| ()),
        fixray::auto_format(&scene)
    );
}

/// A float-shaded renderer on the span path draws the format's visible
/// spheres, and its shaded pixels' colours: the same frame as the
/// format's own shading but where a lit colour rounds differently.
#[test]
fn float_shading_keeps_the_span_paths_silhouettes() {
    use fixed::types::I11F21;
    let scene = lit_bench(64).to_format::<I11F21, 8>().unwrap();
    let own = common::renderer(&scene).unwrap();
    let shaded = common::shaded_renderer::<I11F21, 8, 4, f32>(&scene).unwrap();
    assert_eq!(shaded.path(), fixray::RenderPath::Spans);
    let (mut differ, mut lit) = (0, 0);
    for row in 0..64 {
        for col in 0..64 {
            assert_eq!(own.trace(row, col), shaded.trace(row, col));
            let (a, b) = (own.color(row, col), shaded.color(row, col));
            let ambient = own
                .trace(row, col)
                .map_or(own.background(), |index| own.sphere_color(index));
            lit += u32::from(a != ambient);
            if a != b {
                differ += 1;
                for (x, y) in [(a.r(), b.r()), (a.g(), b.g()), (a.b(), b.b())] {
                    assert!(x.abs_diff(y) <= 1, "({row}, {col}): {a:?} against {b:?}");
                }
            }
        }
    }
    assert!(lit > 500, "{lit} lit pixels");
    assert!(differ * 20 < lit, "{differ} of {lit} lit pixels differ");
}

#[test]
fn auto_keeps_lit_colours_within_a_level() {
    let scene = lit_bench(64);
    let format = fixray::auto_format(&scene);
    let analysis = Analysis::new(&scene, format);
    assert!(
        analysis.correct() && analysis.color_bound < 1.0,
        "{format}: {analysis:?}"
    );
    // The unlit bench picks a coarser format: lights make it pay for colour.
    let mut unlit = scene.clone();
    for sphere in unlit.spheres_mut() {
        *sphere = sphere.with_diffuse([0.0; 3]).unwrap();
    }
    assert!(!unlit.is_lit());
    assert_eq!(Analysis::new(&unlit, format).color_bound, 0.0);
}

/// One sphere under one light at `light`, seen from the lecture camera.
fn one_light(light: [f64; 3], spheres: &[([f64; 3], f64)]) -> Scene<f64, 8, 1> {
    let mut scene = Scene::new(Camera::lecture(48, 48).unwrap(), [0.1; 3], [0.0; 3]).unwrap();
    for &(c, r) in spheres {
        let s = Sphere::new(Vec3::new(c[0], c[1], c[2]), r, [0.3, 0.5, 0.7])
            .unwrap()
            .with_diffuse([0.9, 0.7, 0.5])
            .unwrap();
        scene.push(s).unwrap();
    }
    scene
        .push_light_values(Vec3::new(light[0], light[1], light[2]), [1.0; 3])
        .unwrap();
    scene
}

#[test]
fn light_at_the_surface() {
    // On the sphere, facing the eye: it lights nothing of its own sphere
    // (N·L ≤ 0 there), exactly, and the sphere behind it normally.
    let scene = one_light(
        [0.0, 0.0, 2.0],
        &[([0.0, 0.0, 3.0], 1.0), ([0.0, 0.0, 8.0], 4.0)],
    );
    let reference = Reference::new(&scene);
    let render = common::renderer(&scene.to_format::<I16F16, 8>().unwrap()).expect("the span path");
    let ambient = reference.color_of(Some(0));
    for (row, col) in [(24, 24), (20, 26), (26, 22)] {
        assert_eq!(reference.trace(row, col), Some(0));
        assert_eq!(reference.color(row, col), ambient);
        assert_eq!(render.color(row, col), ambient);
    }
    check_every_format("light at the surface", &scene);
}

#[test]
fn grazing_light() {
    // In the plane tangent to the sphere's limb seen from the light: most
    // lit points see it at a grazing angle.
    let scene = one_light([3.0, 0.0, 3.0], &[([0.0, 0.0, 3.0], 1.0)]);
    check_every_format("grazing light", &scene);
}

#[test]
fn light_inside_a_sphere() {
    // Inside sphere 1: hidden from every point outside it, so sphere 0 is
    // ambient only; sphere 1 itself is unlit (N·L < 0 everywhere).
    let scene = one_light(
        [2.0, 0.0, 6.0],
        &[([0.0, 0.0, 3.0], 1.0), ([2.0, 0.0, 6.0], 1.5)],
    );
    let reference = Reference::new(&scene);
    let render = common::renderer(&scene.to_format::<I16F16, 8>().unwrap()).expect("the span path");
    for row in 0..48 {
        for col in 0..48 {
            if let Some((mask, _)) = reference.lighting(row, col) {
                // Sphere 0 cannot see the light; sphere 1 sees it from
                // behind its own surface.
                let visible = reference.trace(row, col);
                assert_eq!(mask, u32::from(visible == Some(1)));
                let ambient = reference.color_of(reference.trace(row, col));
                assert_eq!(
                    render.color(row, col),
                    ambient,
                    "({row}, {col}) {:?}",
                    reference.trace(row, col)
                );
            }
        }
    }
}

#[test]
fn occluder_touching_the_shadow_ray() {
    // Sphere 1 touches the segment from sphere 0's nearest point to the
    // light: the shadow edge passes through the lit area.
    let scene = one_light(
        [0.0, 3.0, 0.0],
        &[([0.0, 0.0, 3.0], 1.0), ([0.5, 1.8, 1.9], 0.3)],
    );
    check_every_format("occluder touching", &scene);
}

#[test]
fn far_light() {
    // A light 10^4 units away: w = r/ℓ ≈ 10^−4, cos = N·ĥ.
    let scene = one_light([6000.0, 8000.0, -3000.0], &[([0.0, 0.0, 3.0], 1.0)]);
    check_every_format("far light", &scene);
}

/// A random lit scene: up to four spheres in front of the lecture camera
/// and one or two lights anywhere around them, some inside or on spheres.
fn random_lit(
    balls: &[((f64, f64, f64), f64)],
    lights: &[(f64, f64, f64)],
    on_surface: bool,
) -> Option<Scene<f64, 8, 2>> {
    let mut scene = Scene::new(Camera::lecture(24, 24).ok()?, [0.15; 3], [0.0; 3]).ok()?;
    for (i, &((x, y, z), r)) in balls.iter().enumerate() {
        let rho = [0.2 + i as f64 / 5.0, 0.9 - i as f64 / 5.0, 0.5];
        let s = Sphere::new(Vec3::new(x, y, z), r, [0.3; 3])
            .ok()?
            .with_diffuse(rho)
            .ok()?;
        scene.push(s).ok()?;
    }
    for (k, &(x, y, z)) in lights.iter().enumerate() {
        let mut at = Vec3::new(x, y, z);
        if on_surface && k == 0 {
            // On sphere 0's surface, towards the eye's side.
            let s = scene.spheres()[0];
            at = s.center().plus(Vec3::new(0.0, 0.0, -s.radius()));
        }
        scene.push_light_values(at, [0.9, 0.8, 0.7]).ok()?;
    }
    Some(scene)
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(24)
    ))]

    /// Random lit scenes stay within the colour bound in every format,
    /// in either profile, with no panic and no overflow.
    #[test]
    fn random_lit_scenes_stay_within_the_bound(
        balls in proptest::collection::vec(
            ((-2.5..2.5f64, -2.5..2.5f64, 1.5..9.0f64), 0.2..2.0f64), 1..=4),
        lights in proptest::collection::vec((-8.0..8.0f64, -8.0..8.0f64, -4.0..10.0f64), 1..=2),
        on_surface in proptest::bool::ANY,
    ) {
        if let Some(scene) = random_lit(&balls, &lights, on_surface) {
            check_bound::<f32, 8, 2>(&scene);
            check_bound::<I16F16, 8, 2>(&scene);
            check_bound::<fixed::types::I13F19, 8, 2>(&scene);
            check_bound::<I12F20, 8, 2>(&scene);
            check_bound::<I32F32, 8, 2>(&scene);
            check_bound::<I8F8, 8, 2>(&scene);
            check_bound::<fixed::types::I5F11, 8, 2>(&scene);
        }
    }
}

/// Renders a lit scene in the visited format with every pixel's colour
/// asked for (debug builds trap any overflow), and checks the colour
/// bound where the format accepts the scene.
///
/// The scene file's type ([`FileScene`]), as `tests/scenes.rs` renders in
/// every format too: this binary then instantiates the lit renderer in
/// each of the 117 formats once.
struct LitRender<'a>(&'a FileScene);

impl fixray::FormatVisitor for LitRender<'_> {
    type Output = ();

    fn visit<S: Real>(self) {
        let analysis = Analysis::new(self.0, S::FORMAT);
        let Ok(converted) = self.0.to_format::<S, SCENE_FILE_CAPACITY>() else {
            return;
        };
        let Ok(renderer) = common::renderer(&converted) else {
            return;
        };
        // Every pixel's colour asked for, and a draw's the same.
        assert!(
            draw_is_pixels(&renderer),
            "{}: a draw's colours are not its pixels'",
            S::FORMAT
        );
        if analysis.color_bound.is_finite() && analysis.silhouette_bound < 1.0 {
            check_bound::<S, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS>(self.0);
        }
    }
}

/// A copy of `scene` with every sphere diffuse and lights at `lights`.
fn lit_copy<const N: usize>(scene: &Scene<f64, N>, lights: &[[f64; 3]]) -> Option<FileScene> {
    let camera = *scene.camera();
    let mut lit = Scene::new(camera, [0.2; 3], [0.0; 3]).ok()?;
    for s in scene.spheres() {
        lit.push(s.with_diffuse([0.8, 0.6, 0.4]).ok()?).ok()?;
    }
    for &[x, y, z] in lights {
        lit.push_light_values(Vec3::new(x, y, z), [1.0; 3]).ok()?;
    }
    Some(lit)
}

#[test]
fn lit_extremes_of_every_fixed_format() {
    // The numerics issue's extremes: the eye at the format's MIN, spheres
    // at its MAX and corners, with lights at the opposite corners and on
    // the axis; rendered in the format itself and in f32 and f64.
    for format in fixray::CANDIDATE_FORMATS.iter().copied() {
        let Some((lo, hi)) = format.range() else {
            continue;
        };
        let hi = {
            let mut h = hi;
            while !format.fits(h) {
                h = h.next_down();
            }
            h
        };
        let p = -lo / 4.0;
        let z = lo + p;
        let corners =
            [[-p, p, z], [p, p, z], [p, -p, z], [-p, -p, z]].map(|[x, y, z]| Vec3::new(x, y, z));
        let Ok(camera) = Camera::new(Vec3::new(0.0, 0.0, lo), corners, 12, 12) else {
            continue;
        };
        let mut base = Scene::<f64, 8>::new(camera, [0.2; 3], [0.0; 3]).unwrap();
        for (c, r) in [
            ([0.0, 0.0, hi], 2.0 * p),
            ([hi, lo, 0.0], p),
            ([lo, hi, hi], p / 2.0),
            ([hi, hi, lo + p / 4.0], p / 8.0),
        ] {
            base.push(Sphere::new(Vec3::new(c[0], c[1], c[2]), r, [0.5; 3]).unwrap())
                .unwrap();
        }
        let lights = [[lo, lo, lo], [hi, hi, 0.0], [0.0, 0.0, lo / 2.0]];
        let Some(lit) = lit_copy(&base, &lights) else {
            continue;
        };
        fixray::with_format(format, LitRender(&lit));
        if format.bits() == 16 {
            fixray::with_format(Format::F32, LitRender(&lit));
        }
    }
}

#[test]
fn no_lit_render_panics_on_hostile_scenes() {
    // Huge and tiny radii, lights at the eye, at a centre, at 1e300 and on
    // a surface: only the absence of panics (and overflow traps) matters.
    let mut hostile =
        Scene::<f64, 8>::new(Camera::lecture(8, 8).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
    for (c, r) in [
        ([0.0, 0.0, -1.0], 1e-9),
        ([0.0, 0.0, 0.0], 1.0),
        ([1e300, -1e300, 1e300], 1e300),
        ([0.0, 0.0, 2.0], 3.0),
    ] {
        hostile
            .push(Sphere::new(Vec3::new(c[0], c[1], c[2]), r, [0.5; 3]).unwrap())
            .unwrap();
    }
    let lights = [[0.0, 0.0, -1.0], [0.0, 0.0, 0.0], [-1e300, 1e300, 1e300]];
    let lit = lit_copy(&hostile, &lights).unwrap();
    for &format in &fixray::CANDIDATE_FORMATS {
        let _ = Analysis::new(&lit, format);
        struct Draw<'a>(&'a FileScene);
        impl fixray::FormatVisitor for Draw<'_> {
            type Output = ();
            fn visit<S: Real>(self) {
                if let Ok(s) = self.0.to_format::<S, SCENE_FILE_CAPACITY>()
                    && let Ok(r) = common::renderer(&s)
                {
                    for row in 0..8 {
                        for col in 0..8 {
                            let _ = r.color(row, col);
                        }
                    }
                }
            }
        }
        fixray::with_format(format, Draw(&lit));
    }
}

#[test]
fn a_blocker_in_the_masks_high_half_casts_the_same_shadow() {
    // The shadow tests walk the blocker mask's set bits in two 32-bit
    // halves: the same blocker, as sphere 1 or as sphere 33, must shadow
    // the same pixels, and it must shadow some.
    let rho = [0.8, 0.6, 0.4];
    let lit = |s: Sphere<f64>| s.with_diffuse(rho).unwrap();
    let big = lit(Sphere::new(Vec3::new(0.0, 0.0, 6.0), 2.0, rho).unwrap());
    // Across the segment from the light to (0, 1.41, 4.59), the big
    // sphere's point facing both the eye and the light; out of view.
    let blocker = lit(Sphere::new(Vec3::new(0.0, 5.0, 2.0), 0.6, rho).unwrap());
    let scene = |blocker_index: Option<usize>| {
        let camera = Camera::lecture(40, 40).unwrap();
        let mut scene = Scene::<f64, 64, 1>::new(camera, [0.2; 3], [0.0; 3]).unwrap();
        scene.push(big).unwrap();
        for i in 1..34 {
            if Some(i) == blocker_index {
                scene.push(blocker).unwrap();
            } else {
                // Behind the eye, far from the light's segments: in no
                // pixel and in no blocker mask.
                let x = 30.0 + 3.0 * i as f64;
                scene
                    .push(Sphere::new(Vec3::new(x, 0.0, -40.0), 0.5, rho).unwrap())
                    .unwrap();
            }
        }
        scene
            .push_light_values(Vec3::new(0.0, 8.0, 0.0), [1.0; 3])
            .unwrap();
        scene
    };
    /// Each pixel's visible sphere and colour, the colours as a draw
    /// streams them.
    fn pixels<S: Real>(scene: &Scene<f64, 64, 1>) -> Vec<(Option<usize>, Rgb888)> {
        let converted = scene.to_format::<S, 64>().unwrap();
        let renderer = common::renderer(&converted).unwrap();
        let size = renderer.size();
        let all = Rectangle::new(Point::zero(), size);
        (0..size.height)
            .flat_map(|row| (0..size.width).map(move |col| (row, col)))
            .map(|(row, col)| renderer.trace(row, col))
            .zip(renderer.colors(&all))
            .collect()
    }
    fn check<S: Real>(low: &Scene<f64, 64, 1>, high: &Scene<f64, 64, 1>, open: &Scene<f64, 64, 1>) {
        let colors = |pixels: &[(Option<usize>, Rgb888)]| -> Vec<Rgb888> {
            pixels.iter().map(|&(_, color)| color).collect()
        };
        let high_pixels = pixels::<S>(high);
        assert_eq!(
            colors(&pixels::<S>(low)),
            colors(&high_pixels),
            "{}",
            S::FORMAT
        );
        // The big sphere's pixels that the blocker darkens (not those it
        // covers).
        let shadowed = high_pixels
            .iter()
            .zip(pixels::<S>(open))
            .filter(|(with, without)| {
                with.0 == Some(0) && without.0 == Some(0) && with.1 != without.1
            })
            .count();
        assert!(shadowed > 20, "{}: {shadowed} pixels shadowed", S::FORMAT);
        check_bound::<S, 64, 1>(high);
    }
    let (low, high, open) = (scene(Some(1)), scene(Some(33)), scene(None));
    // f32 renders per pixel, which a span-only build does not link.
    if cfg!(feature = "per-pixel") {
        check::<f32>(&low, &high, &open);
    }
    check::<I16F16>(&low, &high, &open);
    check::<I12F20>(&low, &high, &open);
}
