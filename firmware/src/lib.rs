//! Support code for running fixray on Cortex-M: the bench scene compiled in
//! from `scenes/bench.toml`, a `DrawTarget` that hashes the frame instead of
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
}

// `Num`, `FORMAT_NAME`, `MACHINE`, `CORE_CLOCK_HZ`, `CAPACITY` and `BENCH`,
// written by build.rs from scenes/bench.toml and the format feature.
include!(concat!(env!("OUT_DIR"), "/bench_scene.rs"));
// `OledNum`, `OLED_FORMAT_NAME` and `OLED`, from scenes/oled.toml.
include!(concat!(env!("OUT_DIR"), "/oled_scene.rs"));

impl SceneData {
    /// The scene in format `S` with capacity `N`: the library's
    /// `Scene::from_f64_values`, which `Scene::to_format` uses on the host,
    /// straight from the constants (no f64 copy of the scene on the stack).
    pub fn to_scene<S: Real, const N: usize>(&self) -> Result<Scene<S, N>, SceneError> {
        let v = |[x, y, z]: [f64; 3]| Vec3::new(x, y, z);
        Scene::from_f64_values(
            v(self.eye),
            self.view_plane.map(v),
            self.width,
            self.height,
            self.ambient,
            self.background,
            self.spheres
                .iter()
                .map(|s| (v(s.center), s.radius, s.ambient)),
        )
    }
}
