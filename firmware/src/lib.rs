//! Support code for running fixray on Cortex-M: the bench scene compiled in
//! from `scenes/bench.toml` (or, with the feature `lit`, the lit bench
//! `scenes/lit-bench.toml`), a `DrawTarget` that hashes the frame instead of
//! storing it, a SysTick instruction counter for QEMU's `-icount`, stack
//! painting for the peak-stack measurement, a minimal embedded-hal shim
//! for the display-driver examples, and for the `oled` firmware the
//! LM3S6965's SSI0/GPIO registers and an SSD0323 panel driver.
#![no_std]
#![warn(missing_docs)]

pub mod hal_shim;
pub mod hash;
pub mod icount;
pub mod lm3s6965;
pub mod report;
pub mod ssd0323;
pub mod stack;

use fixray::{Real, Scene, SceneError, Vec3};

/// Ends the program through semihosting with QEMU exit code 0 (`success`)
/// or 1; on a board without a debugger it sleeps forever.
pub fn exit(success: bool) -> ! {
    cortex_m_semihosting::debug::exit(if success {
        cortex_m_semihosting::debug::EXIT_SUCCESS
    } else {
        cortex_m_semihosting::debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// A sphere of [`SceneData`], in the f64 values of the scene file.
#[derive(Debug, Clone, Copy)]
pub struct SphereData {
    /// Centre `q`.
    pub center: [f64; 3],
    /// Radius `r`.
    pub radius: f64,
    /// Ambient coefficients `ρa`.
    pub ambient: [f64; 3],
    /// Diffuse coefficients `ρd` (0 in an unlit scene file).
    pub diffuse: [f64; 3],
}

/// A point light of [`SceneData`], in the f64 values of the scene file.
#[derive(Debug, Clone, Copy)]
pub struct LightData {
    /// Position.
    pub position: [f64; 3],
    /// Intensity `Ip`.
    pub intensity: [f64; 3],
}

/// A scene as constants: the f64 values of the scene file, converted to
/// the render's format on the device by the library's one conversion,
/// `Scene::from_f64_values`, exactly as the host converts them (geometry
/// rounded to nearest in the format, colours kept in `f32` whatever the
/// format), with the checks that `Scene::check_format` and the analysis
/// make.
#[derive(Debug, Clone, Copy)]
pub struct SceneData {
    /// Columns of the image.
    pub width: u32,
    /// Rows of the image.
    pub height: u32,
    /// Eye `e`.
    pub eye: [f64; 3],
    /// View-plane corners: top-left, top-right, bottom-right, bottom-left.
    pub view_plane: [[f64; 3]; 4],
    /// Ambient light `Ia`.
    pub ambient: [f64; 3],
    /// Background colour.
    pub background: [f64; 3],
    /// The spheres, in drawing-priority order.
    pub spheres: &'static [SphereData],
    /// The point lights, in file order (none in an unlit scene file).
    pub lights: &'static [LightData],
}

// `Num`, `FORMAT_NAME`, `MACHINE`, `CORE_CLOCK_HZ`, `CAPACITY`, `LIGHTS`,
// `SCENE_FILE` and `BENCH`, written by build.rs from scenes/bench.toml (or
// scenes/lit-bench.toml) and the format feature.
include!(concat!(env!("OUT_DIR"), "/bench_scene.rs"));
// `OledNum`, `OLED_FORMAT_NAME` and `OLED`, from scenes/oled.toml.
include!(concat!(env!("OUT_DIR"), "/oled_scene.rs"));

impl SceneData {
    /// The scene in format `S` with room for `N` spheres and `L` lights:
    /// the library's `Scene::from_f64_values`, which `Scene::to_format`
    /// uses on the host, straight from the constants (no f64 copy of the
    /// scene on the stack); then each sphere's `ρd` by
    /// `Sphere::with_diffuse` and each light by `Scene::push_light_values`,
    /// the checks the scene-file loader makes.
    ///
    /// With `L = 0` the scene can hold no light, so `ρd` could never be
    /// used: it is left at 0 and that code is compiled out (a light then
    /// is `SceneError::LightCapacityExceeded`, as a full list is).
    pub fn to_scene<S: Real, const N: usize, const L: usize>(
        &self,
    ) -> Result<Scene<S, N, L>, SceneError> {
        let v = |[x, y, z]: [f64; 3]| Vec3::new(x, y, z);
        let mut scene = Scene::from_f64_values(
            v(self.eye),
            self.view_plane.map(v),
            self.width,
            self.height,
            self.ambient,
            self.background,
            self.spheres
                .iter()
                .map(|s| (v(s.center), s.radius, s.ambient)),
        )?;
        if L == 0 {
            return match self.lights {
                [] => Ok(scene),
                _ => Err(SceneError::LightCapacityExceeded { capacity: 0 }),
            };
        }
        for (sphere, data) in scene.spheres_mut().iter_mut().zip(self.spheres) {
            *sphere = sphere.with_diffuse(data.diffuse)?;
        }
        for light in self.lights {
            scene.push_light_values(v(light.position), light.intensity)?;
        }
        Ok(scene)
    }
}
