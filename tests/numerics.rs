//! Named numerical extremes (issue 3), each rendered in every format that
//! accepts it and checked against the f64 reference:
//!
//! - no pixel farther than `max(⌈bound⌉, 1)` pixels from a reference
//!   silhouette shows another sphere than the reference, where `bound` is
//!   [`Analysis::silhouette_bound`] for the scene and the format;
//! - a format whose bound is under one pixel differs only at silhouette
//!   pixels.
//!
//! Every render also runs with overflow checks in the debug profile, so an
//! overflow anywhere in the render path fails the test instead of wrapping.

use crate::common;

use fixray::{
    Analysis, CANDIDATE_FORMATS, Camera, Comparison, Format, FormatVisitor, Real, Reference,
    SEARCH_RADIUS, Scene, Sphere, Vec3, auto_format, with_format,
};

/// Room for every scene below.
const N: usize = 8;
type Scene64 = Scene<f64, N>;

/// A sphere: centre and radius (colours are irrelevant: comparisons use
/// the index of the visible sphere).
type Ball = ([f64; 3], f64);

fn lecture(width: u32, height: u32) -> Camera<f64> {
    Camera::lecture(width, height).expect("the lecture camera is valid in f64")
}

fn camera(eye: [f64; 3], corners: [[f64; 3]; 4], width: u32, height: u32) -> Camera<f64> {
    let v = |c: [f64; 3]| Vec3::new(c[0], c[1], c[2]);
    Camera::new(v(eye), corners.map(v), width, height).expect("test camera is valid")
}

fn scene(camera: Camera<f64>, balls: &[Ball]) -> Scene64 {
    // Light and colours below 1/2, so that I0F16 holds them.
    let mut scene = Scene64::new(camera, [0.45; 3], [0.0; 3]).expect("valid light");
    for (i, &(c, r)) in balls.iter().enumerate() {
        // Distinct colours, so that a wrong sphere is also a wrong colour.
        let rho = [
            (i % 3) as f64 / 5.0,
            ((i / 3) % 3) as f64 / 5.0,
            0.45 - i as f64 / 20.0,
        ];
        scene
            .push(Sphere::new(Vec3::new(c[0], c[1], c[2]), r, rho).expect("valid sphere"))
            .expect("capacity");
    }
    scene
}

/// The same scene with every coordinate and radius multiplied by `k`.
fn scaled(s: &Scene64, k: f64) -> Scene64 {
    let cam = s.camera();
    let v = |p: Vec3<f64>| p.map(|c| c * k);
    let camera = Camera::new(
        v(cam.eye()),
        cam.view_plane().map(v),
        cam.width(),
        cam.height(),
    )
    .expect("scaled camera");
    let mut out = Scene64::new(camera, s.ambient(), s.background()).expect("light");
    for b in s.spheres() {
        out.push(Sphere::new(v(b.center()), b.radius() * k, b.ambient()).expect("scaled sphere"))
            .expect("capacity");
    }
    out
}

/// One format's render of a scene.
#[derive(Debug)]
struct Outcome {
    format: Format,
    bound: f64,
    cmp: Comparison,
    /// The visible sphere per pixel, row-major.
    image: Vec<Option<usize>>,
}

/// Converts the scene into the visited format (`None` if refused, or on
/// a span-only build if the span path refuses it), renders
/// it and compares it with the reference.
struct Render<'a>(&'a Scene64);

impl FormatVisitor for Render<'_> {
    type Output = Option<(Comparison, Vec<Option<usize>>)>;

    fn visit<S: Real>(self) -> Self::Output {
        let converted = self.0.to_format::<S, N>().ok()?;
        // A span-only build renders only what the span path takes.
        let renderer = common::renderer(&converted).ok()?;
        let cmp = Comparison::new(&Reference::new(self.0), &renderer);
        let (w, h) = (self.0.camera().width(), self.0.camera().height());
        let image = (0..h)
            .flat_map(|row| (0..w).map(move |col| (row, col)))
            .map(|(r, c)| renderer.trace(r, c))
            .collect();
        Some((cmp, image))
    }
}

/// Renders `scene` in `format` and checks the guarantee; `None` if the
/// format refuses the scene.
fn check(name: &str, scene: &Scene64, format: Format) -> Option<Outcome> {
    let analysis = Analysis::new(scene, format);
    let (cmp, image) = with_format(format, Render(scene))?;
    let bound = analysis.silhouette_bound;
    let allowed = bound.ceil().max(1.0);
    // Past the search radius the comparison only says "far": nothing to check.
    if allowed <= f64::from(SEARCH_RADIUS) {
        assert!(
            f64::from(cmp.max_silhouette_distance) <= allowed,
            "{name} in {format}: a wrong pixel {} px from a silhouette, bound {bound:.3} px\n{cmp}",
            cmp.max_silhouette_distance
        );
    }
    if bound < 1.0 {
        assert_eq!(
            cmp.interior_mismatches, 0,
            "{name} in {format}: bound {bound:.3} px < 1 but\n{cmp}"
        );
    }
    Some(Outcome {
        format,
        bound,
        cmp,
        image,
    })
}

/// Checks `scene` in every format that accepts it; returns the outcomes.
fn check_all(name: &str, scene: &Scene64) -> Vec<Outcome> {
    let outcomes: Vec<Outcome> = CANDIDATE_FORMATS
        .iter()
        .filter_map(|&f| check(name, scene, f))
        .collect();
    assert!(!outcomes.is_empty(), "{name}: no format accepts the scene");
    outcomes
}

fn outcome<'a>(outcomes: &'a [Outcome], format: &str) -> &'a Outcome {
    let format: Format = format.parse().expect("format name");
    outcomes
        .iter()
        .find(|o| o.format == format)
        .unwrap_or_else(|| panic!("{format} refused the scene"))
}

#[test]
fn far_sphere_whose_naive_c_overflows_i16f16() {
    // C = |e − q|² − r² ≈ 3.4e8 is far past I16F16's 32768.
    let s = scene(
        lecture(32, 32),
        &[
            ([0.0, 0.0, 20000.0], 8000.0),
            ([3000.0, 2000.0, 15000.0], 2500.0),
        ],
    );
    let outcomes = check_all("far sphere", &s);
    let i16f16 = outcome(&outcomes, "i16f16");
    assert!(i16f16.bound < 1.0, "i16f16 bound {}", i16f16.bound);
    assert!(i16f16.image.contains(&Some(0)) && i16f16.image.contains(&Some(1)));
}

// The per-pixel path's formats or scenes (a span-only build has none).
#[cfg(feature = "per-pixel")]
#[test]
fn far_spheres_near_a_million_in_i32f32() {
    // C ≈ 1e12 overflows I32F32 (2^31 ≈ 2.1e9) by nearly three orders.
    let s = scene(
        lecture(32, 32),
        &[([0.0, 0.0, 1.0e6], 4.0e5), ([2.5e5, -1.5e5, 9.0e5], 1.2e5)],
    );
    let outcomes = check_all("spheres near 1e6", &s);
    let i32f32 = outcome(&outcomes, "i32f32");
    assert!(i32f32.bound < 1.0, "i32f32 bound {}", i32f32.bound);
    assert_eq!(i32f32.cmp.interior_mismatches, 0);
    assert!(i32f32.image.contains(&Some(0)) && i32f32.image.contains(&Some(1)));
}

// The per-pixel path's formats or scenes (a span-only build has none).
#[cfg(feature = "per-pixel")]
#[test]
fn eye_far_behind_the_view_plane() {
    // Nearly parallel rays: the whole view plane spans 2e-4 rad.
    let corners = [
        [-1.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [-1.0, -1.0, 0.0],
    ];
    let cam = camera([0.0, 0.0, -1.0e4], corners, 32, 32);
    let s = scene(cam, &[([0.0, 0.0, 3.0], 0.6), ([0.5, 0.4, 5.0], 0.5)]);
    let outcomes = check_all("eye far behind", &s);
    let i32f32 = outcome(&outcomes, "i32f32");
    assert!(i32f32.bound < 1.0, "i32f32 bound {}", i32f32.bound);
    assert!(i32f32.image.contains(&Some(0)) && i32f32.image.contains(&Some(1)));
}

#[test]
fn tiny_sphere_just_in_front_of_the_eye() {
    // Radius 0.02 at 0.1 from the eye (−1): it covers a good part of the
    // image, in front of a large sphere behind it.
    let s = scene(
        lecture(32, 32),
        &[([0.02, 0.0, -0.9], 0.02), ([0.0, 0.0, 4.0], 2.0)],
    );
    let outcomes = check_all("tiny near sphere", &s);
    let i16f16 = outcome(&outcomes, "i16f16");
    assert!(
        i16f16.image.contains(&Some(0)),
        "the tiny sphere is visible"
    );
    assert!(i16f16.bound < 1.0, "i16f16 bound {}", i16f16.bound);
}

// The per-pixel path's formats or scenes (a span-only build has none).
#[cfg(feature = "per-pixel")]
#[test]
fn eye_inside_a_sphere() {
    let s = scene(
        lecture(16, 16),
        &[([0.0, 0.5, 0.0], 5.0), ([0.0, 0.0, 30.0], 1.0)],
    );
    for o in check_all("eye inside", &s) {
        assert!(
            o.image.iter().all(|&v| v == Some(0)),
            "{}: every pixel shows the inside",
            o.format
        );
    }
}

#[test]
fn spheres_wholly_behind_the_eye() {
    let s = scene(
        lecture(16, 16),
        &[
            ([0.0, 0.0, -5.0], 1.0),
            ([2.0, 1.0, -3.0], 1.5),
            ([0.0, 0.0, -1.5], 0.4),
        ],
    );
    for o in check_all("behind the eye", &s) {
        assert!(
            o.image.iter().all(Option::is_none),
            "{}: nothing behind the eye is visible",
            o.format
        );
    }
}

// The per-pixel path's formats or scenes (a span-only build has none).
#[cfg(feature = "per-pixel")]
#[test]
fn sphere_straddling_the_eyes_plane() {
    // Centre level with the eye (z = −1), to its right: the front half
    // shows on the right of the image.
    let s = scene(lecture(32, 32), &[([1.5, 0.0, -1.0], 1.2)]);
    let outcomes = check_all("straddling", &s);
    let f64 = outcome(&outcomes, "f64");
    assert!(f64.image.contains(&Some(0)) && f64.image.contains(&None));
}

#[test]
fn ray_exactly_tangent_to_a_sphere() {
    // The one ray of a 1×1 grid runs along z through x = 0; the sphere of
    // radius 1 at x = 1 touches it. Scaled by powers of two so that even
    // I0F16 holds it: every value is then a power of two or a small
    // multiple, exact in every format that holds it.
    let base = scene(lecture(1, 1), &[([1.0, 0.0, 3.0], 1.0)]);
    assert_eq!(Reference::new(&base).trace(0, 0), Some(0));
    for shift in 0..4 {
        let s = scaled(&base, f64::from(1u32 << shift).recip());
        for &format in &CANDIDATE_FORMATS {
            let Some(o) = check("tangent ray", &s, format) else {
                continue;
            };
            // The scaled geometry is 2^(W−3) and its square 2^(2W−6): exact
            // when that is a multiple of the format's ulp.
            let exact = match format.frac_bits() {
                Some(frac) => 2 * format.work_exp() - 6 + i32::from(frac) >= 0,
                None => true,
            };
            if exact {
                assert_eq!(
                    o.image,
                    [Some(0)],
                    "{format} (scale 2^-{shift}): a tangent ray is a hit"
                );
            }
        }
    }
}

#[test]
fn identical_spheres_first_wins() {
    let s = scene(
        lecture(24, 24),
        &[
            ([0.3, 0.0, 3.0], 1.0),
            ([-0.5, 0.2, 4.0], 2.0),
            ([0.3, 0.0, 3.0], 1.0),
            ([-0.5, 0.2, 4.0], 2.0),
        ],
    );
    for o in check_all("identical spheres", &s) {
        assert!(
            o.image.iter().all(|&v| v != Some(2) && v != Some(3)),
            "{}: a later twin showed",
            o.format
        );
        assert!(o.image.contains(&Some(0)) || o.bound >= 1.0, "{}", o.format);
    }
}

#[test]
fn one_by_one_grid() {
    let s = scene(lecture(1, 1), &[([0.0, 0.0, 3.0], 0.5)]);
    for o in check_all("1x1", &s) {
        assert_eq!(o.image, [Some(0)], "{}", o.format);
    }
}

#[test]
fn very_fine_grid_in_i8f8() {
    // 512×512 asks for far more than I8F8 resolves: it renders, and the
    // bound says how far off it is.
    let balls = [([0.3, 0.1, 3.0], 1.0), ([-0.6, -0.2, 2.5], 0.7)];
    let s = scene(lecture(512, 512), &balls);
    let i8f8: Format = "i8f8".parse().expect("format");
    let o = check("512x512", &s, i8f8).expect("i8f8 accepts the scene");
    assert!(
        o.bound >= 1.0,
        "the bound admits that i8f8 does not resolve 512 px: {}",
        o.bound
    );
    assert!(o.image.contains(&Some(0)) && o.image.contains(&Some(1)));
    let i16f16 = check("512x512", &s, "i16f16".parse().expect("format")).expect("i16f16 accepts");
    assert!(
        i16f16.bound < 1.0,
        "i16f16 resolves 512 px: {}",
        i16f16.bound
    );
    // A coarser grid of the same scene is resolved by more formats.
    let coarse = scene(lecture(64, 64), &balls);
    check_all("64x64", &coarse);
}

/// The largest and smallest values of `format` that an f64 holds exactly.
fn extremes(format: Format) -> (f64, f64) {
    let (lo, mut hi) = format.range().unwrap_or((f64::MIN, f64::MAX));
    // 64-bit layouts have more significant bits than an f64: MAX rounds up
    // out of range, so step down to the largest f64 that fits.
    while !format.fits(hi) {
        hi = hi.next_down();
    }
    (lo, hi)
}

/// A scene with coordinates at `format`'s MIN and MAX: the eye at z = MIN,
/// spheres at z = MAX and at corners of the range.
fn extreme_scene(format: Format) -> Scene64 {
    let (lo, hi) = extremes(format);
    // A power of two, a quarter of the range: the view plane's size.
    let p = -lo / 4.0;
    let z = lo + p;
    let corners = [[-p, p, z], [p, p, z], [p, -p, z], [-p, -p, z]];
    let balls = [
        ([0.0, 0.0, hi], 2.0 * p),
        ([hi, lo, 0.0], p),
        ([lo, hi, hi], p / 2.0),
        ([hi, hi, lo + p / 4.0], p / 8.0),
    ];
    scene(camera([0.0, 0.0, lo], corners, 16, 16), &balls)
}

#[test]
fn coordinates_at_the_formats_min_and_max() {
    for format in CANDIDATE_FORMATS.iter().copied() {
        let Some(frac) = format.frac_bits() else {
            continue;
        };
        let s = extreme_scene(format);
        let name = format!("MIN/MAX of {format}");
        // A span-only build renders only the formats whose span path
        // takes the extremes: no overflow there either.
        let Some(own) = check(&name, &s, format) else {
            #[cfg(feature = "per-pixel")]
            panic!("{format} refuses its extremes");
            #[cfg(not(feature = "per-pixel"))]
            continue;
        };
        assert!(
            own.image.contains(&Some(0)),
            "{format}: the far sphere is visible"
        );
        // The same values in the wider layouts with as many fraction bits,
        // and in the floats (all formats would take minutes in debug).
        let layout = |bits: u8| {
            bits.checked_sub(frac)
                .and_then(|int| Format::fixed(int, frac))
        };
        for wider in [layout(32), layout(64), Some(Format::F32), Some(Format::F64)]
            .into_iter()
            .flatten()
        {
            if wider != format && frac <= 32 {
                check(&name, &s, wider);
            }
        }
    }
}

// The per-pixel path's formats or scenes (a span-only build has none).
#[cfg(feature = "per-pixel")]
#[test]
fn float_extremes_render_like_the_scene_scaled_down() {
    // The renderer is invariant under power-of-two scaling in floating
    // point; the f64 reference overflows near f64::MAX, so the scaled-down
    // scene is the reference.
    let base = scene(
        lecture(16, 16),
        &[([0.0, 0.0, 3.0], 1.0), ([1.0, 0.5, 5.0], 2.0)],
    );
    for (format, k) in [
        ("f32", 2f64.powi(120)),
        ("f32", 2f64.powi(-120)),
        ("f64", 2f64.powi(200)),
        ("f64", 2f64.powi(-200)),
    ] {
        let format: Format = format.parse().expect("format");
        let big = scaled(&base, k);
        let (_, small) = with_format(format, Render(&base)).expect("accepted");
        let (_, large) = with_format(format, Render(&big)).expect("accepted");
        assert_eq!(small, large, "{format} scaled by {k:e}");
    }
}

#[test]
fn narrowest_formats() {
    // Two overlapping spheres; scaled by 2^-3 so that I0F16 (±0.5) holds
    // the camera.
    let base = scene(
        lecture(32, 32),
        &[([0.5, 0.0, 3.0], 1.0), ([-0.5, 0.2, 2.5], 0.9)],
    );
    let small = scaled(&base, 0.125);
    for name in ["i8f8", "i4f12", "i2f14", "i1f15", "i0f16", "i16f0"] {
        let format: Format = name.parse().expect("format");
        let mut shown = false;
        for s in [&base, &small] {
            if let Some(o) = check(&format!("narrow {name}"), s, format) {
                shown |= o.image.contains(&Some(0)) && o.image.contains(&Some(1));
            }
        }
        if name != "i16f0" {
            assert!(shown, "{name} renders both spheres");
        }
    }
    check_all("narrow, scaled", &small);
}

#[test]
fn sphere_at_z_40000_refused_by_i16f16_rendered_by_auto() {
    let s = scene(
        lecture(48, 48),
        &[
            ([0.0, 0.0, 40000.0], 20000.0),
            ([500.0, 300.0, 30000.0], 4000.0),
        ],
    );
    let i16f16: Format = "i16f16".parse().expect("format");
    let refusal = Analysis::new(&s, i16f16)
        .refusal
        .expect("40000 does not fit i16f16");
    assert!(refusal.to_string().contains("40000"), "{refusal}");
    assert!(check("z = 40000", &s, i16f16).is_none());
    let auto = auto_format(&s);
    let o = check("z = 40000", &s, auto).expect("auto's format accepts the scene");
    assert!(o.bound < 1.0);
    assert_eq!(o.cmp.interior_mismatches, 0, "{auto}: {}", o.cmp);
}

#[test]
fn auto_renders_the_lecture_scenes_with_only_silhouette_errors() {
    let scenes = [
        scene(
            lecture(64, 48),
            &[([-0.6, 0.0, 2.0], 1.2), ([0.9, 0.0, 4.0], 2.5)],
        ),
        scene(
            lecture(128, 128),
            &[
                ([0.5, 0.0, 3.0], 1.0),
                ([-0.5, 0.0, 2.0], 1.0),
                ([0.0, 0.4, 2.5], 0.8),
            ],
        ),
    ];
    for s in &scenes {
        let auto = auto_format(s);
        let o = check("auto", s, auto).expect("accepted");
        assert!(
            o.bound < 1.0 && o.cmp.interior_mismatches == 0,
            "{auto}: {}",
            o.cmp
        );
    }
}

#[test]
fn no_render_panics_on_hostile_scenes() {
    // Values at the edges of every format, eyes on sphere surfaces, huge and
    // tiny radii: each render must finish (debug builds check overflow).
    let hostile = [
        scene(
            lecture(8, 8),
            &[
                ([0.0, 0.0, -1.0], 1e-9),
                ([0.0, 0.0, 0.0], 1.0),
                ([1e300, -1e300, 1e300], 1e300),
            ],
        ),
        scene(
            lecture(8, 8),
            &[
                ([0.0, 0.0, 1e-300], 1e-300),
                ([0.0, 1.0, -1.0], 1.0),
                ([3.0, 0.0, 0.0], 1e-5),
            ],
        ),
        scene(
            lecture(8, 8),
            &[
                ([-1e9, 1e9, 1e18], 5e17),
                ([0.0, 0.0, 2.0], 3.0),
                ([0.0, 0.0, 2.0], 3.0),
            ],
        ),
        scene(
            camera(
                [0.0, 0.0, -0.01],
                [
                    [-1e6, 1e6, 0.0],
                    [1e6, 1e6, 0.0],
                    [1e6, -1e6, 0.0],
                    [-1e6, -1e6, 0.0],
                ],
                9,
                7,
            ),
            &[([0.0, 0.0, 1.0], 0.5), ([1e5, 0.0, 1.0], 1e4)],
        ),
    ];
    for (i, s) in hostile.iter().enumerate() {
        for &format in &CANDIDATE_FORMATS {
            // Only the absence of panics is checked: the f64 reference
            // itself is not reliable on these.
            let _ = with_format(format, Render(s));
            let _ = Analysis::new(s, format);
            let _ = (i, format);
        }
    }
}
