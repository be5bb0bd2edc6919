//! The renderer placed at an offset through `Image::new`, on a host
//! MockDisplay, with the pattern asserted.

use embedded_graphics::mock_display::MockDisplay;
use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::Rectangle;
use fixray_downstream::{draw_at, scene};

#[test]
fn renderer_at_an_offset() {
    let scene = scene(8, 6).unwrap();
    let mut display = MockDisplay::<Rgb565>::new();
    draw_at(&mut display, &scene, Point::new(3, 1)).unwrap();
    display.assert_pattern(&[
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
fn status_screen_mixes_the_render_with_shapes_and_text() {
    let scene = scene(8, 6).unwrap();
    let mut display = MockDisplay::<Rgb565>::new();
    fixray_downstream::status_screen(&mut display, &scene).unwrap();
    // The frame's corner, a green and a blue pixel of the render at (2, 2),
    // and the caption below it.
    assert_eq!(display.get_pixel(Point::zero()), Some(Rgb565::WHITE));
    assert_eq!(display.get_pixel(Point::new(3, 5)), Some(Rgb565::GREEN));
    assert_eq!(display.get_pixel(Point::new(7, 3)), Some(Rgb565::BLUE));
    let caption = Rectangle::new(Point::new(0, 12), Size::new(36, 10));
    assert!(
        caption
            .points()
            .any(|p| display.get_pixel(p) == Some(Rgb565::WHITE))
    );
}
