//! The f64 reference: the lecture's formulas, written out plainly and kept
//! apart from the generic renderer, so that a bug in one shows against the
//! other.

use embedded_graphics_core::pixelcolor::Rgb888;

use crate::scene::Scene;
use crate::vector::Vec3;

/// Traces a scene in `f64` with the textbook formulas: `A = d·d`,
/// `B = d·(e − q)`, `C = (e − q)·(e − q) − r²`, hit iff `B² − AC ≥ 0`,
/// `t = (−B ± √(B² − AC))/A`, smallest positive `t` wins.
///
/// Nothing is precomputed or rescaled: that is the point.
///
/// ```
/// use fixray::{Camera, Reference, Scene, Sphere, Vec3};
/// let mut scene = Scene::<f64, 1>::new(Camera::lecture(3, 3)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 0.5, [1.0, 0.0, 0.0])?)?;
/// let reference = Reference::new(&scene);
/// assert_eq!(reference.trace(1, 1), Some(0));
/// assert_eq!(reference.trace(0, 0), None);
/// # Ok::<(), fixray::SceneError>(())
/// ```
///
/// Lights ([`Scene`]'s model) are as plain: the hit point `p = e + t·d`, the
/// normal `(p − q)/r`, `L` normalized, and for the shadow the same
/// quadratic for the segment from `p` to the light, `0 < t < 1`, against
/// every sphere but the hit one.
#[derive(Debug, Clone, Copy)]
pub struct Reference<'a, const N: usize, const L: usize = 0> {
    scene: &'a Scene<f64, N, L>,
}

impl<'a, const N: usize, const L: usize> Reference<'a, N, L> {
    /// A reference tracer for `scene`.
    pub const fn new(scene: &'a Scene<f64, N, L>) -> Self {
        Self { scene }
    }

    /// The scene being traced.
    pub const fn scene(&self) -> &'a Scene<f64, N, L> {
        self.scene
    }

    /// The sample point of cell (`row`, `col`):
    /// `s = TL + ((j + 0.5)/cols)·(TR − TL) + ((i + 0.5)/rows)·(BL − TL)`.
    pub fn sample_point(&self, row: u32, col: u32) -> Vec3<f64> {
        let camera = self.scene.camera();
        let [tl, tr, _, bl] = camera.view_plane();
        let a = (f64::from(col) + 0.5) / f64::from(camera.width());
        let b = (f64::from(row) + 0.5) / f64::from(camera.height());
        tl.plus(tr.minus(tl).scale(a)).plus(bl.minus(tl).scale(b))
    }

    /// The index of the sphere visible at (`row`, `col`), or `None` for the
    /// background (and outside the image).
    pub fn trace(&self, row: u32, col: u32) -> Option<usize> {
        self.hit(row, col).map(|(index, _)| index)
    }

    /// The visible sphere at (`row`, `col`) and the ray parameter `t` of
    /// its hit, for the ray `e + t·(s − e)`.
    fn hit(&self, row: u32, col: u32) -> Option<(usize, f64)> {
        let camera = self.scene.camera();
        if row >= camera.height() || col >= camera.width() {
            return None;
        }
        let e = camera.eye();
        let d = self.sample_point(row, col).minus(e);
        let mut best: Option<(usize, f64)> = None;
        for (index, sphere) in self.scene.spheres().iter().enumerate() {
            let Some((t0, t1)) = roots(e, d, sphere.center(), sphere.radius()) else {
                continue;
            };
            let t = if t0 > 0.0 {
                t0
            } else if t1 > 0.0 {
                t1
            } else {
                continue;
            };
            if best.is_none_or(|(_, bt)| t < bt) {
                best = Some((index, t));
            }
        }
        best
    }

    /// Which lights are visible at (`row`, `col`), as a mask (bit `l` for
    /// light `l`; lights past 32 are not reported), and the unclamped
    /// colour `Ia·ρa + Σ Ip·ρd·max(0, N·L)` there; `None` for the
    /// background.
    pub fn lighting(&self, row: u32, col: u32) -> Option<(u32, [f64; 3])> {
        let (index, t) = self.hit(row, col)?;
        let spheres = self.scene.spheres();
        let sphere = spheres.get(index)?;
        let e = self.scene.camera().eye();
        let p = e.plus(self.sample_point(row, col).minus(e).scale(t));
        let n = p.minus(sphere.center()).scale(1.0 / sphere.radius());
        let (ia, ra, rd) = (self.scene.ambient(), sphere.ambient(), sphere.diffuse());
        let mut color = [ia[0] * ra[0], ia[1] * ra[1], ia[2] * ra[2]];
        let mut seen = 0u32;
        for (l, light) in self.scene.lights().iter().enumerate() {
            let to_light = light.position().minus(p);
            let shadowed = spheres.iter().enumerate().any(|(j, other)| {
                j != index
                    && roots(p, to_light, other.center(), other.radius())
                        .is_some_and(|(t0, t1)| (t0 > 0.0 && t0 < 1.0) || (t1 > 0.0 && t1 < 1.0))
            });
            if shadowed {
                continue;
            }
            if l < 32 {
                seen |= 1 << l;
            }
            let length = to_light.length();
            let cos = if length > 0.0 {
                n.dot(to_light) / length
            } else {
                0.0
            };
            let ip = light.intensity();
            for c in 0..3 {
                color[c] += ip[c] * rd[c] * cos.max(0.0);
            }
        }
        Some((seen, color))
    }

    /// The colour of sphere `index` (`Ia·ρa`), or the background for `None`.
    pub fn color_of(&self, visible: Option<usize>) -> Rgb888 {
        let quantize = |c: f64| libm::floor(255.0 * c + 0.5) as u8;
        let (ia, rho) = match visible.and_then(|i| self.scene.spheres().get(i)) {
            Some(sphere) => (self.scene.ambient(), sphere.ambient()),
            None => ([1.0; 3], self.scene.background()),
        };
        Rgb888::new(
            quantize(ia[0] * rho[0]),
            quantize(ia[1] * rho[1]),
            quantize(ia[2] * rho[2]),
        )
    }

    /// The colour at (`row`, `col`): [`Reference::lighting`]'s, clamped and
    /// quantized; the ambient colour ([`Reference::color_of`]) where no
    /// light adds to it.
    pub fn color(&self, row: u32, col: u32) -> Rgb888 {
        let quantize = |c: f64| libm::floor(255.0 * c.clamp(0.0, 1.0) + 0.5) as u8;
        match self.lighting(row, col) {
            None => self.color_of(None),
            Some((_, [r, g, b])) => Rgb888::new(quantize(r), quantize(g), quantize(b)),
        }
    }

    /// Whether (`row`, `col`) is a silhouette pixel: one of its eight
    /// neighbours inside the image shows another sphere (or the background).
    pub fn is_silhouette(&self, row: u32, col: u32) -> bool {
        let here = self.trace(row, col);
        let camera = self.scene.camera();
        neighbours(row, col, camera.height(), camera.width()).any(|(r, c)| self.trace(r, c) != here)
    }

    /// Whether (`row`, `col`) is on a silhouette or a shadow edge: one of
    /// its eight neighbours inside the image shows another sphere or sees
    /// another set of lights. Off these, on a sphere, is where
    /// [`crate::Analysis::color_bound`] holds.
    pub fn is_edge(&self, row: u32, col: u32) -> bool {
        let here = self.lighting(row, col).map(|(mask, _)| mask);
        let (sphere, camera) = (self.trace(row, col), self.scene.camera());
        neighbours(row, col, camera.height(), camera.width()).any(|(r, c)| {
            self.trace(r, c) != sphere || self.lighting(r, c).map(|(mask, _)| mask) != here
        })
    }
}

/// The two roots `t0 ≤ t1` of `|o + t·d − q|² = r²`, the lecture's
/// `A t² + 2B t + C = 0` with `A = d·d`, `B = d·(o − q)`,
/// `C = (o − q)·(o − q) − r²`; `None` if `B² − AC < 0`.
fn roots(o: Vec3<f64>, d: Vec3<f64>, q: Vec3<f64>, r: f64) -> Option<(f64, f64)> {
    let a = d.dot(d);
    let b = d.dot(o.minus(q));
    let c = o.minus(q).dot(o.minus(q)) - r * r;
    let disc = b * b - a * c;
    if disc < 0.0 || a == 0.0 {
        return None;
    }
    let root = libm::sqrt(disc);
    Some(((-b - root) / a, (-b + root) / a))
}

/// The up to eight neighbours of (`row`, `col`) inside a `rows × cols` grid.
pub(crate) fn neighbours(
    row: u32,
    col: u32,
    rows: u32,
    cols: u32,
) -> impl Iterator<Item = (u32, u32)> {
    (-1i64..=1)
        .flat_map(move |dr| (-1i64..=1).map(move |dc| (dr, dc)))
        .filter(|&(dr, dc)| dr != 0 || dc != 0)
        .filter_map(move |(dr, dc)| {
            let r = i64::from(row) + dr;
            let c = i64::from(col) + dc;
            let inside = r >= 0 && c >= 0 && r < i64::from(rows) && c < i64::from(cols);
            inside.then_some((r as u32, c as u32))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Sphere};

    #[test]
    fn tangent_ray_is_a_hit() {
        // The centre ray of a 1×1 grid runs along z through x = 0; a sphere
        // of radius 1 centred at x = 1 touches it at one point.
        let mut scene =
            Scene::<f64, 1>::new(Camera::lecture(1, 1).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        scene
            .push(Sphere::new(Vec3::new(1.0, 0.0, 3.0), 1.0, [1.0; 3]).unwrap())
            .unwrap();
        assert_eq!(Reference::new(&scene).trace(0, 0), Some(0));
    }

    #[test]
    fn neighbours_stay_inside() {
        assert_eq!(neighbours(0, 0, 1, 1).count(), 0);
        assert_eq!(neighbours(0, 0, 2, 2).count(), 3);
        assert_eq!(neighbours(1, 1, 3, 3).count(), 8);
        assert_eq!(neighbours(0, 1, 1, 3).count(), 2);
    }
}
