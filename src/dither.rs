//! Dithering as a draw-target adapter: [`Dithered`] takes [`Rgb888`]
//! pixels and draws them to a 1-bit [`BinaryColor`] target, in the manner
//! of embedded-graphics' own `ColorConverted` and `Clipped`.

use embedded_graphics_core::Pixel;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Dimensions, Point, Size};
use embedded_graphics_core::pixelcolor::{BinaryColor, Rgb888};
use embedded_graphics_core::primitives::Rectangle;

use crate::color::dither_on;

/// A [`DrawTarget`] of [`Rgb888`] that dithers every pixel to the wrapped
/// [`BinaryColor`] target (an SSD1306-class OLED) with the 4×4 Bayer
/// pattern of [`dither_on`].
///
/// The pattern is taken at the pixel's absolute position on the wrapped
/// target, so that bands, tiles, images placed at any offset and later
/// redraws of a part all line up. It works for any area and any drawable:
/// the renderer, an image of it, text or shapes.
///
/// ```
/// use embedded_graphics::image::Image;
/// use embedded_graphics::mock_display::MockDisplay;
/// use embedded_graphics::pixelcolor::BinaryColor;
/// use embedded_graphics::prelude::*;
/// use fixray::{Camera, Dithered, Renderer, Scene};
///
/// // An empty scene with a mid-grey background, 4×4.
/// let scene = Scene::<f32, 1>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.5; 3])?;
/// let mut oled = MockDisplay::<BinaryColor>::new();
/// Image::new(&Renderer::new(&scene), Point::zero()).draw(&mut Dithered::new(&mut oled))?;
/// // Half the pixels of the 4×4 cell are on.
/// let on = oled.affected_area().points().filter(|&p| oled.get_pixel(p) == Some(BinaryColor::On));
/// assert_eq!(on.count(), 8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Dithered<'a, D> {
    target: &'a mut D,
}

impl<'a, D> Dithered<'a, D>
where
    D: DrawTarget<Color = BinaryColor>,
{
    /// Wraps a 1-bit target.
    pub const fn new(target: &'a mut D) -> Self {
        Self { target }
    }
}

/// Whether `color` lights the pixel at `point` (absolute coordinates).
fn dither(point: Point, color: Rgb888) -> BinaryColor {
    // The pattern repeats every 4 pixels; `rem_euclid` keeps it continuous
    // across negative coordinates too (an image partly off the panel).
    let x = point.x.rem_euclid(4).unsigned_abs();
    let y = point.y.rem_euclid(4).unsigned_abs();
    BinaryColor::from(dither_on(color, x, y))
}

impl<D> Dimensions for Dithered<'_, D>
where
    D: DrawTarget<Color = BinaryColor>,
{
    fn bounding_box(&self) -> Rectangle {
        self.target.bounding_box()
    }
}

impl<D> DrawTarget for Dithered<'_, D>
where
    D: DrawTarget<Color = BinaryColor>,
{
    type Color = Rgb888;
    type Error = D::Error;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Rgb888>>,
    {
        self.target.draw_iter(
            pixels
                .into_iter()
                .map(|Pixel(point, color)| Pixel(point, dither(point, color))),
        )
    }

    /// Keeps the stream contiguous, so that a panel driver still writes
    /// the area as one window.
    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Rgb888>,
    {
        // Row-major, the order of `colors`.
        let (origin, width) = (area.top_left, area.size.width);
        let points = (0..area.size.height)
            .flat_map(move |dy| (0..width).map(move |dx| origin + Size::new(dx, dy)));
        let dithered = points
            .zip(colors)
            .map(|(point, color)| dither(point, color));
        self.target.fill_contiguous(area, dithered)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::test_renderer;
    use crate::{Camera, Scene, Sphere, Vec3};
    use embedded_graphics::image::Image;
    use embedded_graphics::mock_display::MockDisplay;
    use embedded_graphics::prelude::*;
    use embedded_graphics::primitives::PrimitiveStyle;
    use fixed::types::I16F16;

    /// An empty scene of one grey, `width`×`height`.
    fn grey(width: u32, height: u32, level: f64) -> Scene<I16F16, 1> {
        Scene::new(
            Camera::lecture(width, height).unwrap(),
            [1.0; 3],
            [level; 3],
        )
        .unwrap()
    }

    /// Every drawn pixel is `dither_on` at its absolute position.
    fn assert_dithered(display: &MockDisplay<BinaryColor>, color: Rgb888) {
        for point in display.affected_area().points() {
            let expected = BinaryColor::from(dither_on(
                color,
                point.x.unsigned_abs(),
                point.y.unsigned_abs(),
            ));
            assert_eq!(display.get_pixel(point), Some(expected), "at {point:?}");
        }
    }

    #[test]
    fn black_white_and_half() {
        for (level, pattern) in [
            (0.0, ["....", "....", "....", "...."]),
            (1.0, ["####", "####", "####", "####"]),
        ] {
            let scene = grey(4, 4, level);
            let mut display = MockDisplay::<BinaryColor>::new();
            test_renderer(&scene)
                .draw(&mut Dithered::new(&mut display))
                .unwrap();
            display.assert_pattern(&pattern);
        }
        let scene = grey(8, 8, 0.5);
        let renderer = test_renderer(&scene);
        let mut display = MockDisplay::<BinaryColor>::new();
        renderer.draw(&mut Dithered::new(&mut display)).unwrap();
        assert_dithered(&display, renderer.background());
    }

    #[test]
    fn pattern_is_absolute_at_any_offset() {
        let scene = grey(5, 3, 0.3);
        let renderer = test_renderer(&scene);
        // Offsets that are not multiples of 4: the pattern must follow the
        // panel, not the image.
        let mut display = MockDisplay::<BinaryColor>::new();
        Image::new(&renderer, Point::new(3, 2))
            .draw(&mut Dithered::new(&mut display))
            .unwrap();
        assert_eq!(
            display.affected_area(),
            Rectangle::new(Point::new(3, 2), Size::new(5, 3))
        );
        assert_dithered(&display, renderer.background());
    }

    #[test]
    fn bands_match_the_whole_frame() {
        let mut scene =
            Scene::<f64, 1>::new(Camera::lecture(8, 8).unwrap(), [1.0; 3], [0.2; 3]).unwrap();
        scene
            .push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 1.5, [0.6, 0.6, 0.6]).unwrap())
            .unwrap();
        let scene = scene.to_format::<I16F16, 1>().unwrap();
        let renderer = test_renderer(&scene);
        let mut whole = MockDisplay::<BinaryColor>::new();
        renderer.draw(&mut Dithered::new(&mut whole)).unwrap();
        let mut banded = MockDisplay::<BinaryColor>::new();
        for top in [0, 3, 5] {
            let band = Rectangle::new(
                Point::new(0, top),
                Size::new(8, if top == 0 { 3 } else { 2 }),
            );
            renderer
                .draw_area(&mut Dithered::new(&mut banded), &band)
                .unwrap();
        }
        let last = Rectangle::new(Point::new(0, 7), Size::new(8, 1));
        renderer
            .draw_area(&mut Dithered::new(&mut banded), &last)
            .unwrap();
        banded.assert_eq(&whole);
        // The renderer's own method is this adapter.
        let mut method = MockDisplay::<BinaryColor>::new();
        renderer.draw_dithered(&mut method).unwrap();
        method.assert_eq(&whole);
    }

    #[test]
    fn shapes_dither_too() {
        let mut display = MockDisplay::<BinaryColor>::new();
        let grey = Rgb888::new(128, 128, 128);
        Rectangle::new(Point::new(1, 1), Size::new(6, 5))
            .into_styled(PrimitiveStyle::with_fill(grey))
            .draw(&mut Dithered::new(&mut display))
            .unwrap();
        assert_dithered(&display, grey);
        assert_eq!(display.affected_area().size, Size::new(6, 5));
    }
}
