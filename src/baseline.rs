//! What a user would write instead: the anchors every speed claim is a
//! ratio against (feature `baselines`).
//!
//! - [`textbook_f32`] and [`textbook_f64`]: the lecture's formulas in a
//!   straightforward float loop, `B² − AC` and all, with libm's square root
//!   taken only on a hit.
//! - [`textbook_q16`]: a hand-rolled Q16.16 version: `i32` values, `i64`
//!   products, a bitwise integer square root and an `i64` division.
//!
//! Each is the loop a competent user writes: the scene converted to the
//! loop's number type once, the per-sphere constants (`f = e − q` and
//! `C = f·f − r²`) and the display colours computed once, the sample grid
//! stepped by precomputed cell vectors (no division to place a sample),
//! and per pixel only the lecture's arithmetic in that type. They stream
//! to any [`DrawTarget`] exactly like [`crate::Renderer`], so a benchmark
//! of each measures the same work: trace every pixel, emit it.
//!
//! They make none of the renderer's guarantees: the Q16.16 one overflows
//! silently (wrapping) once a product leaves ±2^47, as a naive port would.
//!
//! They are the lecture's ambient-only loops: they take a scene of any
//! light capacity but read none of its lights, so a lit scene
//! ([`Scene::is_lit`]) renders as if unlit. A lit scene's anchor is a lit
//! loop, not one of these.

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::Point;
use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::primitives::Rectangle;

use crate::color::{quantize_rgb, shade};
use crate::scene::Scene;

/// The display colour of each sphere and of the background, computed
/// once before the pixel loop.
fn display_colors<const N: usize, const L: usize, C: From<Rgb888> + Copy>(
    scene: &Scene<f64, N, L>,
) -> (heapless::Vec<C, N>, C) {
    let mut colors = heapless::Vec::new();
    for s in scene.spheres() {
        // Same capacity as the scene: the push cannot fail.
        let _ = colors.push(C::from(shade(scene.ambient(), s.ambient())));
    }
    (colors, C::from(quantize_rgb(scene.background())))
}

macro_rules! textbook {
    ($name:ident, $float:ty, $sqrt:path) => {
        /// Renders `scene` with the textbook formulas in this float type
        /// (ambient only: see the module docs).
        pub fn $name<const N: usize, const L: usize, D>(
            scene: &Scene<f64, N, L>,
            target: &mut D,
        ) -> Result<(), D::Error>
        where
            D: DrawTarget,
            D::Color: From<Rgb888>,
        {
            type F = $float;
            let v = |v: crate::Vec3<f64>| [v.x as F, v.y as F, v.z as F];
            let camera = scene.camera();
            let e = v(camera.eye());
            let [tl, tr, _, bl] = camera.view_plane().map(v);
            let (cols, rows) = (camera.width(), camera.height());
            // One cell across and down, and the ray to the first cell's centre.
            let dx = [0, 1, 2].map(|k| (tr[k] - tl[k]) / cols as F);
            let dy = [0, 1, 2].map(|k| (bl[k] - tl[k]) / rows as F);
            let origin = [0, 1, 2].map(|k| tl[k] - e[k] + 0.5 * dx[k] + 0.5 * dy[k]);
            // Per sphere: f = e − q and C = f·f − r², in F, once.
            let mut spheres: heapless::Vec<([F; 3], F), N> = heapless::Vec::new();
            for s in scene.spheres() {
                let q = v(s.center());
                let r = s.radius() as F;
                let f = [e[0] - q[0], e[1] - q[1], e[2] - q[2]];
                let c = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - r * r;
                // Same capacity as the scene: the push cannot fail.
                let _ = spheres.push((f, c));
            }
            let (colors, background) = display_colors::<N, L, D::Color>(scene);
            let (spheres, colors) = (&spheres, &colors);
            let pixels = (0..rows).flat_map(move |i| {
                // The ray to the row's first cell, stepped one cell at a time.
                let mut d = [0, 1, 2].map(|k| origin[k] + i as F * dy[k] - dx[k]);
                (0..cols).map(move |_| {
                    d = [0, 1, 2].map(|k| d[k] + dx[k]);
                    let aa = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    let mut best: Option<(usize, F)> = None;
                    for (index, &(f, cc)) in spheres.iter().enumerate() {
                        let bb = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
                        let disc = bb * bb - aa * cc;
                        if disc < 0.0 {
                            continue;
                        }
                        let root = $sqrt(disc);
                        let t0 = (-bb - root) / aa;
                        let t = if t0 > 0.0 { t0 } else { (-bb + root) / aa };
                        if t > 0.0 && best.is_none_or(|(_, bt)| t < bt) {
                            best = Some((index, t));
                        }
                    }
                    best.and_then(|(index, _)| colors.get(index).copied())
                        .unwrap_or(background)
                })
            });
            target.fill_contiguous(&Rectangle::new(Point::zero(), camera.size()), pixels)
        }
    };
}

textbook!(textbook_f32, f32, libm::sqrtf);
textbook!(textbook_f64, f64, libm::sqrt);

macro_rules! lit_loop {
    ($name:ident, $float:ty, $sqrt:path) => {
        /// Renders a lit `scene` ([`Scene`]'s model) with the textbook
        /// formulas in this float type: the nearest hit as in the unlit
        /// loop, then per light `N·L` and, where it is positive, the
        /// shadow quadratic (`0 < t < 1`) against every other sphere.
        pub fn $name<const N: usize, const L: usize, D>(
            scene: &Scene<f64, N, L>,
            target: &mut D,
        ) -> Result<(), D::Error>
        where
            D: DrawTarget,
            D::Color: From<Rgb888>,
        {
            type F = $float;
            let v = |v: crate::Vec3<f64>| [v.x as F, v.y as F, v.z as F];
            let dot = |a: [F; 3], b: [F; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let camera = scene.camera();
            let e = v(camera.eye());
            let [tl, tr, _, bl] = camera.view_plane().map(v);
            let (cols, rows) = (camera.width(), camera.height());
            let dx = [0, 1, 2].map(|k| (tr[k] - tl[k]) / cols as F);
            let dy = [0, 1, 2].map(|k| (bl[k] - tl[k]) / rows as F);
            let origin = [0, 1, 2].map(|k| tl[k] - e[k] + 0.5 * dx[k] + 0.5 * dy[k]);
            // Per sphere, once: f = e − q, C = f·f − r², q, r², 1/r, and
            // the colour terms 255·Ia·ρa and 255·Ip·ρd per light.
            struct Prepared<F, const L: usize> {
                f: [F; 3],
                c: F,
                q: [F; 3],
                r2: F,
                inv_r: F,
                base: [F; 3],
                gain: [[F; 3]; L],
            }
            let ia = scene.ambient();
            let mut spheres: heapless::Vec<Prepared<F, L>, N> = heapless::Vec::new();
            for s in scene.spheres() {
                let q = v(s.center());
                let r = s.radius() as F;
                let f = [e[0] - q[0], e[1] - q[1], e[2] - q[2]];
                let (ra, rd) = (s.ambient(), s.diffuse());
                let mut gain = [[0.0; 3]; L];
                for (g, light) in gain.iter_mut().zip(scene.lights()) {
                    let ip = light.intensity();
                    *g = [0, 1, 2].map(|k| (255.0 * ip[k] * rd[k]) as F);
                }
                // Same capacity as the scene: the push cannot fail.
                let _ = spheres.push(Prepared {
                    f,
                    c: dot(f, f) - r * r,
                    q,
                    r2: r * r,
                    inv_r: 1.0 / r,
                    base: [0, 1, 2].map(|k| (255.0 * ia[k] * ra[k]) as F),
                    gain,
                });
            }
            let mut lights: heapless::Vec<[F; 3], L> = heapless::Vec::new();
            for light in scene.lights() {
                let _ = lights.push(v(light.position()));
            }
            let background = D::Color::from(quantize_rgb(scene.background()));
            let (spheres, lights) = (&spheres, &lights);
            let pixels = (0..rows).flat_map(move |i| {
                let mut d = [0, 1, 2].map(|k| origin[k] + i as F * dy[k] - dx[k]);
                (0..cols).map(move |_| {
                    d = [0, 1, 2].map(|k| d[k] + dx[k]);
                    let aa = dot(d, d);
                    let mut best: Option<(usize, F)> = None;
                    for (index, s) in spheres.iter().enumerate() {
                        let bb = dot(d, s.f);
                        let disc = bb * bb - aa * s.c;
                        if disc < 0.0 {
                            continue;
                        }
                        let root = $sqrt(disc);
                        let t0 = (-bb - root) / aa;
                        let t = if t0 > 0.0 { t0 } else { (-bb + root) / aa };
                        if t > 0.0 && best.is_none_or(|(_, bt)| t < bt) {
                            best = Some((index, t));
                        }
                    }
                    let Some((index, t)) = best else {
                        return background;
                    };
                    let Some(s) = spheres.get(index) else {
                        return background;
                    };
                    let p = [0, 1, 2].map(|k| e[k] + t * d[k]);
                    let n = [0, 1, 2].map(|k| (p[k] - s.q[k]) * s.inv_r);
                    let mut color = s.base;
                    for (light, gain) in lights.iter().zip(&s.gain) {
                        let to = [0, 1, 2].map(|k| light[k] - p[k]);
                        let n_dot = dot(n, to);
                        if n_dot <= 0.0 {
                            continue;
                        }
                        let a = dot(to, to);
                        let shadowed = spheres.iter().enumerate().any(|(j, o)| {
                            if j == index {
                                return false;
                            }
                            let pq = [0, 1, 2].map(|k| p[k] - o.q[k]);
                            let b = dot(to, pq);
                            let c = dot(pq, pq) - o.r2;
                            let disc = b * b - a * c;
                            if disc < 0.0 {
                                return false;
                            }
                            let root = $sqrt(disc);
                            let (t0, t1) = ((-b - root) / a, (-b + root) / a);
                            (t0 > 0.0 && t0 < 1.0) || (t1 > 0.0 && t1 < 1.0)
                        });
                        if shadowed {
                            continue;
                        }
                        let cos = n_dot / $sqrt(a);
                        for k in 0..3 {
                            color[k] += gain[k] * cos;
                        }
                    }
                    // Clamped to [0, 255] and rounded: the cast saturates.
                    let level = |c: F| (c + 0.5).clamp(0.0, 255.0) as u8;
                    D::Color::from(Rgb888::new(
                        level(color[0]),
                        level(color[1]),
                        level(color[2]),
                    ))
                })
            });
            target.fill_contiguous(&Rectangle::new(Point::zero(), camera.size()), pixels)
        }
    };
}

lit_loop!(lit_f32, f32, libm::sqrtf);
lit_loop!(lit_f64, f64, libm::sqrt);

/// Q16.16: one unit is `2^16`.
const ONE: i64 = 1 << 16;

/// A Q16.16 product, truncated, as a hand-rolled port would write it.
fn q_mul(a: i64, b: i64) -> i64 {
    a.wrapping_mul(b) >> 16
}

/// The integer square root of `x ≥ 0`, bit by bit.
fn isqrt(x: u64) -> u64 {
    let mut op = x;
    let mut res = 0u64;
    let mut one = 1u64 << 62;
    while one > op {
        one >>= 2;
    }
    while one != 0 {
        if op >= res + one {
            op -= res + one;
            res = (res >> 1) + one;
        } else {
            res >>= 1;
        }
        one >>= 2;
    }
    res
}

/// Renders `scene` in hand-rolled Q16.16 (ambient only; see the module
/// docs).
pub fn textbook_q16<const N: usize, const L: usize, D>(
    scene: &Scene<f64, N, L>,
    target: &mut D,
) -> Result<(), D::Error>
where
    D: DrawTarget,
    D::Color: From<Rgb888>,
{
    let q = |x: f64| (x * ONE as f64) as i64;
    let v = |v: crate::Vec3<f64>| [q(v.x), q(v.y), q(v.z)];
    let camera = scene.camera();
    let e = v(camera.eye());
    let [tl, tr, _, bl] = camera.view_plane().map(v);
    let (cols, rows) = (i64::from(camera.width()), i64::from(camera.height()));
    // One cell across and down, and the ray to the first cell's centre.
    let dx = [0, 1, 2].map(|k| (tr[k] - tl[k]) / cols);
    let dy = [0, 1, 2].map(|k| (bl[k] - tl[k]) / rows);
    let origin = [0, 1, 2].map(|k| tl[k] - e[k] + dx[k] / 2 + dy[k] / 2);
    // Per sphere: f = e − q and C = f·f − r², once.
    let mut spheres: heapless::Vec<([i64; 3], i64), N> = heapless::Vec::new();
    for s in scene.spheres() {
        let c = v(s.center());
        let r = q(s.radius());
        let f = [e[0] - c[0], e[1] - c[1], e[2] - c[2]];
        let cc = q_mul(f[0], f[0]) + q_mul(f[1], f[1]) + q_mul(f[2], f[2]) - q_mul(r, r);
        // Same capacity as the scene: the push cannot fail.
        let _ = spheres.push((f, cc));
    }
    let (colors, background) = display_colors::<N, L, D::Color>(scene);
    let (spheres, colors) = (&spheres, &colors);
    let pixels = (0..rows).flat_map(move |i| {
        let row = [0, 1, 2].map(|k| origin[k] + i * dy[k]);
        (0..cols).map(move |j| {
            let d = [0, 1, 2].map(|k| row[k] + j * dx[k]);
            let aa = q_mul(d[0], d[0]) + q_mul(d[1], d[1]) + q_mul(d[2], d[2]);
            let mut best: Option<(usize, i64)> = None;
            for (index, &(f, cc)) in spheres.iter().enumerate() {
                let bb = q_mul(d[0], f[0]) + q_mul(d[1], f[1]) + q_mul(d[2], f[2]);
                let disc = q_mul(bb, bb) - q_mul(aa, cc);
                if disc < 0 || aa == 0 {
                    continue;
                }
                // √(x·2^-16)·2^16 = √(x·2^16).
                let root = isqrt((disc as u64) << 16) as i64;
                let t0 = ((-bb - root) << 16) / aa;
                let t = if t0 > 0 {
                    t0
                } else {
                    ((-bb + root) << 16) / aa
                };
                if t > 0 && best.is_none_or(|(_, bt)| t < bt) {
                    best = Some((index, t));
                }
            }
            best.and_then(|(index, _)| colors.get(index).copied())
                .unwrap_or(background)
        })
    });
    target.fill_contiguous(&Rectangle::new(Point::zero(), camera.size()), pixels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Comparison, Reference, Renderer, Sphere, Vec3};
    use embedded_graphics::mock_display::MockDisplay;
    use embedded_graphics::primitives::PointsIter;

    fn scene() -> Scene<f64, 4> {
        let mut s = Scene::new(Camera::lecture(16, 16).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        s.push(Sphere::new(Vec3::new(0.3, 0.0, 3.0), 1.0, [0.9, 0.2, 0.2]).unwrap())
            .unwrap();
        s.push(Sphere::new(Vec3::new(-0.5, 0.2, 2.0), 0.6, [0.2, 0.9, 0.2]).unwrap())
            .unwrap();
        s
    }

    #[test]
    fn baselines_draw_what_the_reference_draws() {
        let s = scene();
        let mut expected = MockDisplay::<Rgb888>::new();
        Renderer::new(&s).draw(&mut expected).unwrap();
        assert_eq!(
            Comparison::new(&Reference::new(&s), &Renderer::new(&s)).mismatches(),
            0
        );
        for render in [
            textbook_f32::<4, 0, MockDisplay<Rgb888>>,
            textbook_f64,
            textbook_q16,
        ] {
            let mut got = MockDisplay::<Rgb888>::new();
            render(&s, &mut got).unwrap();
            let differing = expected
                .affected_area()
                .points()
                .filter(|&p| got.get_pixel(p) != expected.get_pixel(p))
                .count();
            assert!(differing <= 4, "{differing} pixels differ");
        }
    }

    #[test]
    fn isqrt_is_exact() {
        for x in [0u64, 1, 2, 3, 4, 15, 16, 17, u64::MAX] {
            let r = isqrt(x);
            assert!(
                r * r <= x && (r + 1).checked_mul(r + 1).is_none_or(|s| s > x),
                "{x}"
            );
        }
    }
}
