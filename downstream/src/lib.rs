//! A firmware's drawing code, as a user of fixray writes it: the renderer
//! is an embedded-graphics image, placed with `Image::new` next to a frame
//! and a caption, on any Rgb565 panel (an ST7789 through mipidsi here).
#![no_std]
#![forbid(unsafe_code)]

use embedded_graphics::image::Image;
use embedded_graphics::mono_font::MonoTextStyle;
use embedded_graphics::mono_font::ascii::FONT_6X10;
use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::{PrimitiveStyle, Rectangle};
use embedded_graphics::text::{Baseline, Text};
use embedded_hal::digital::OutputPin;
use fixray::fixed::types::I16F16;
use fixray::{Camera, Renderer, Scene, SceneError, Sphere, Vec3};
use mipidsi::interface::{Interface, InterfacePixelFormat};
use mipidsi::models::ST7789;

/// Two spheres, green in front of blue, `width`×`height`, in I16F16.
pub fn scene(width: u32, height: u32) -> Result<Scene<I16F16, 2>, SceneError> {
    let mut scene = Scene::<f64, 2>::new(Camera::lecture(width, height)?, [1.0; 3], [0.0; 3])?;
    scene.push(Sphere::new(
        Vec3::new(-0.6, 0.0, 2.0),
        1.2,
        [0.0, 1.0, 0.0],
    )?)?;
    scene.push(Sphere::new(Vec3::new(0.9, 0.0, 4.0), 2.5, [0.0, 0.0, 1.0])?)?;
    scene.to_format()
}

/// Draws `scene` at `at` on an Rgb565 panel: the renderer's Rgb888 image
/// is converted on the way (`color_converted`).
pub fn draw_at<D>(display: &mut D, scene: &Scene<I16F16, 2>, at: Point) -> Result<(), D::Error>
where
    D: DrawTarget<Color = Rgb565>,
{
    let renderer = Renderer::new(scene);
    Image::new(&renderer, at).draw(&mut display.color_converted())
}

/// A framed render with a caption under it, as a status screen would be.
pub fn status_screen<D>(display: &mut D, scene: &Scene<I16F16, 2>) -> Result<(), D::Error>
where
    D: DrawTarget<Color = Rgb565>,
{
    let size = scene.camera().size();
    Rectangle::new(Point::zero(), size + Size::new(4, 4))
        .into_styled(PrimitiveStyle::with_stroke(Rgb565::WHITE, 1))
        .draw(display)?;
    draw_at(display, scene, Point::new(2, 2))?;
    let caption = Point::new(0, i32::try_from(size.height).unwrap_or(i32::MAX) + 6);
    Text::with_baseline(
        "fixray",
        caption,
        MonoTextStyle::new(&FONT_6X10, Rgb565::WHITE),
        Baseline::Top,
    )
    .draw(display)?;
    Ok(())
}

/// The same on an ST7789 driven by mipidsi 0.10: only the types change.
pub fn on_st7789<DI, RST>(
    display: &mut mipidsi::Display<DI, ST7789, RST>,
    scene: &Scene<I16F16, 2>,
) -> Result<(), DI::Error>
where
    DI: Interface,
    Rgb565: InterfacePixelFormat<DI::Word>,
    RST: OutputPin,
{
    status_screen(display, scene)
}
