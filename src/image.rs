//! The renderer as an embedded-graphics image: [`ImageDrawable`] and
//! [`OriginDimensions`] for [`Renderer`], so that
//! `Image::new(&renderer, Point::new(x, y))` places the frame anywhere,
//! `sub_image` crops it, and it mixes with text and shapes.
//!
//! The image's colour is [`Rgb888`], the renderer's own quantized colour:
//! an `ImageDrawable` has exactly one colour type, and a panel of another
//! colour adapts with embedded-graphics' `color_converted()` (Rgb565, Gray8)
//! or with [`crate::Dithered`] (BinaryColor).
//!
//! ```
//! use embedded_graphics::image::Image;
//! use embedded_graphics::mock_display::MockDisplay;
//! use embedded_graphics::pixelcolor::Rgb565;
//! use embedded_graphics::prelude::*;
//! use fixray::{Camera, Renderer, Scene, Sphere, Vec3};
//!
//! let mut scene = Scene::<f32, 1>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.0; 3])?;
//! scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 2.0, [0.0, 1.0, 0.0])?)?;
//! let renderer = Renderer::new(&scene);
//!
//! // An Rgb565 panel: convert on the way; the frame lands at (2, 1).
//! let mut display = MockDisplay::<Rgb565>::new();
//! Image::new(&renderer, Point::new(2, 1)).draw(&mut display.color_converted())?;
//! display.assert_pattern(&[
//!     "      ",
//!     "  KKKK",
//!     "  KGGK",
//!     "  KGGK",
//!     "  KKKK",
//! ]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Dimensions, OriginDimensions, Size};
use embedded_graphics_core::image::ImageDrawable;
use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::primitives::Rectangle;

use crate::real::Real;
use crate::render::Renderer;

impl<S: Real, const N: usize> OriginDimensions for Renderer<S, N> {
    /// The frame's size, columns × rows ([`Renderer::size`]).
    fn size(&self) -> Size {
        Renderer::size(self)
    }
}

impl<S: Real, const N: usize> ImageDrawable for Renderer<S, N> {
    type Color = Rgb888;

    /// Streams the whole frame, with its top-left pixel at the target's
    /// origin (an `Image` has already translated the target).
    fn draw<D>(&self, target: &mut D) -> Result<(), D::Error>
    where
        D: DrawTarget<Color = Rgb888>,
    {
        Renderer::draw(self, target)
    }

    /// Streams the part of the frame inside `area` (clipped to the frame),
    /// with `area`'s top-left pixel at the target's origin.
    fn draw_sub_image<D>(&self, target: &mut D, area: &Rectangle) -> Result<(), D::Error>
    where
        D: DrawTarget<Color = Rgb888>,
    {
        let clipped = area.intersection(&self.bounding_box());
        if clipped.is_zero_sized() {
            return Ok(());
        }
        // A crop that starts above or left of the frame keeps its origin:
        // the visible part lands where it lies inside `area`.
        let at = Rectangle::new(clipped.top_left - area.top_left, clipped.size);
        target.fill_contiguous(&at, self.colors(&clipped))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::test_renderer;
    use crate::{Camera, Scene, Sphere, Vec3};
    use embedded_graphics::image::{Image, ImageDrawableExt};
    use embedded_graphics::mock_display::MockDisplay;
    use embedded_graphics::pixelcolor::Rgb565;
    use embedded_graphics::prelude::*;
    use fixed::types::I16F16;

    /// The README's scene: a green sphere in front of a blue one, 8×6.
    fn scene() -> Scene<I16F16, 8> {
        let mut scene =
            Scene::<f64, 8>::new(Camera::lecture(8, 6).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        for (center, radius, rho) in [
            (Vec3::new(-0.6, 0.0, 2.0), 1.2, [0.0, 1.0, 0.0]),
            (Vec3::new(0.9, 0.0, 4.0), 2.5, [0.0, 0.0, 1.0]),
        ] {
            scene
                .push(Sphere::new(center, radius, rho).unwrap())
                .unwrap();
        }
        scene.to_format().unwrap()
    }

    #[test]
    fn image_at_an_offset() {
        let scene = scene();
        let renderer = test_renderer(&scene);
        assert_eq!(renderer.bounding_box().size, Size::new(8, 6));
        let mut display = MockDisplay::<Rgb888>::new();
        Image::new(&renderer, Point::new(3, 2))
            .draw(&mut display)
            .unwrap();
        display.assert_pattern(&[
            "           ",
            "           ",
            "   KKKKKKKK",
            "   KKKKBBKK",
            "   KGGGGBBK",
            "   KGGGGBBK",
            "   KKKKBBKK",
            "   KKKKKKKK",
        ]);
    }

    #[test]
    fn colour_converted_to_rgb565() {
        let scene = scene();
        let renderer = test_renderer(&scene);
        let mut display = MockDisplay::<Rgb565>::new();
        Image::new(&renderer, Point::new(1, 0))
            .draw(&mut display.color_converted())
            .unwrap();
        display.assert_pattern(&[
            " KKKKKKKK",
            " KKKKBBKK",
            " KGGGGBBK",
            " KGGGGBBK",
            " KKKKBBKK",
            " KKKKKKKK",
        ]);
    }

    #[test]
    fn sub_image_crops() {
        let scene = scene();
        let renderer = test_renderer(&scene);
        let crop = renderer.sub_image(&Rectangle::new(Point::new(4, 1), Size::new(3, 4)));
        let mut display = MockDisplay::<Rgb888>::new();
        Image::new(&crop, Point::new(1, 0))
            .draw(&mut display)
            .unwrap();
        display.assert_pattern(&[
            " BBK", //
            " GBB", " GBB", " BBK",
        ]);
    }

    #[test]
    fn sub_image_past_the_frame_is_clipped() {
        let scene = scene();
        let renderer = test_renderer(&scene);
        // embedded-graphics clips a crop to the image: one column left of
        // the frame and two past its right edge leaves columns 0..=1.
        let crop = renderer.sub_image(&Rectangle::new(Point::new(-1, 2), Size::new(3, 2)));
        let mut display = MockDisplay::<Rgb888>::new();
        Image::new(&crop, Point::zero()).draw(&mut display).unwrap();
        display.assert_pattern(&[
            "KG", //
            "KG",
        ]);
        // Called directly with an unclipped area, the visible part lands
        // where it lies inside the area: columns 0..=1 at x = 1..=2.
        let mut display = MockDisplay::<Rgb888>::new();
        let area = Rectangle::new(Point::new(-1, 2), Size::new(3, 2));
        ImageDrawable::draw_sub_image(&renderer, &mut display, &area).unwrap();
        display.assert_pattern(&[
            " KG", //
            " KG",
        ]);
        // Wholly outside: nothing is drawn.
        let mut display = MockDisplay::<Rgb888>::new();
        let area = Rectangle::new(Point::new(8, 0), Size::new(2, 2));
        ImageDrawable::draw_sub_image(&renderer, &mut display, &area).unwrap();
        display.assert_pattern(&[]);
    }
}
