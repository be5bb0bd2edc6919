//! # fixray
//!
//! A ray tracer for spheres that runs on microcontrollers in fixed-point
//! arithmetic, with no heap and no frame buffer: the lecture's algorithm
//! (a camera, a grid of primary rays, the nearest sphere hit, ambient
//! colour `Ia·ρa`), generic over the number format and streaming pixels to
//! any [`embedded-graphics`](https://docs.rs/embedded-graphics) `DrawTarget`.
//!
//! - [`Real`] is the one numeric abstraction: `f32`, `f64` and every signed
//!   fixed-point type of 16, 32 and 64 bits ([`fixed`]).
//! - [`Scene`] holds a [`Camera`], the light and up to `N` [`Sphere`]s in a
//!   fixed-capacity list; every constructor validates and returns a typed
//!   [`SceneError`]. Geometry is in the number format; colours are not
//!   (they are kept in `f32` whatever the format). A scene in `f64` is the plain description, and
//!   [`Scene::to_format`] the one conversion to a format, whose check
//!   [`Scene::check_format`] the analysis asks.
//! - [`Renderer`] prepares a scene and draws it, whole or a sub-rectangle:
//!   on the exact integer span path ([`RenderPath::Spans`]) where the
//!   format and scene allow, else per pixel (eye-relative, rescaled per
//!   sphere so that no step can overflow). The per-pixel path is the
//!   default feature `per-pixel`; without it, [`Renderer::try_spans`]
//!   builds on the span path or names why it cannot, and a firmware links
//!   none of the per-pixel path.
//! - [`Reference`] is an independent, plain f64 implementation, and
//!   [`Comparison`] measures a render against it.
//! - [`Analysis`] bounds a format's silhouette error for a scene before
//!   rendering, and [`auto_format`] picks the cheapest format that renders
//!   the scene correctly.
//!
//! ```
//! use embedded_graphics::mock_display::MockDisplay;
//! use embedded_graphics::pixelcolor::Rgb565;
//! use fixed::types::I16F16;
//! use fixray::{Camera, Renderer, Scene, Sphere, Vec3};
//!
//! // Build the scene in f64, then pick the format to render in.
//! let mut scene = Scene::<f64, 8>::new(Camera::lecture(8, 6)?, [1.0; 3], [0.0; 3])?;
//! scene.push(Sphere::new(Vec3::new(-0.6, 0.0, 2.0), 1.2, [0.0, 1.0, 0.0])?)?;
//! scene.push(Sphere::new(Vec3::new(0.9, 0.0, 4.0), 2.5, [0.0, 0.0, 1.0])?)?;
//! let fixed = scene.to_format::<I16F16, 8>()?;
//!
//! // Stream it to any DrawTarget whose colour converts from Rgb888.
//! let mut display = MockDisplay::<Rgb565>::new();
//! Renderer::new(&fixed).draw(&mut display)?;
//! display.assert_pattern(&[
//!     "KKKKKKKK",
//!     "KKKKBBKK",
//!     "KGGGGBBK",
//!     "KGGGGBBK",
//!     "KKKKBBKK",
//!     "KKKKKKKK",
//! ]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![warn(missing_debug_implementations)]

mod analysis;
#[cfg(feature = "baselines")]
pub mod baseline;
mod camera;
mod checksum;
mod color;
mod compare;
mod dispatch;
mod dither;
mod error;
mod format;
mod image;
mod light;
mod product;
mod real;
mod reference;
mod render;
mod scene;
#[cfg(feature = "scene-file")]
mod scene_file;
mod span;
mod sphere;
mod validate;
mod vector;

#[cfg(feature = "per-pixel")]
pub use analysis::Prepared;
pub use analysis::{
    Analysis, CANDIDATE_FORMATS, auto_format, auto_format_shaded_with, auto_format_with,
    smallest_accepting_format,
};
pub use camera::{Camera, MAX_RESOLUTION};
pub use checksum::FrameChecksum;
pub use color::{dither_on, quantize, shade};
pub use compare::{Comparison, SEARCH_RADIUS, ring_distance};
pub use dispatch::{FormatVisitor, with_format};
pub use dither::Dithered;
pub use error::{Field, SceneError};
pub use format::{Format, ParseFormatError};
pub use light::Light;
pub use real::Real;
pub use reference::Reference;
pub use render::{RenderPath, Renderer, ShadedRefusal};
pub use scene::Scene;
#[cfg(feature = "scene-file")]
pub use scene_file::{
    FileScene, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS, SceneFileError, load_scene, parse_scene,
};
pub use span::SpanRefusal;
pub use sphere::Sphere;
pub use vector::Vec3;

pub use fixed;

/// The README's code blocks, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
