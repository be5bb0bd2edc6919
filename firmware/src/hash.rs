//! A `DrawTarget` that hashes the frame and stores none of it.

use embedded_graphics_core::Pixel;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Point, Size};
use embedded_graphics_core::pixelcolor::Rgb565;
use embedded_graphics_core::primitives::{PointsIter, Rectangle};
use fixray::FrameChecksum;

/// A pixel arrived out of row-major order: the hash would not be the
/// frame's row-major checksum, so the target refuses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutOfOrder {
    /// Where the pixel was drawn.
    pub at: Point,
    /// Where the next pixel was expected.
    pub expected: Point,
}

/// Hashes a `width × height` Rgb565 frame: 32-bit FNV-1a over each pixel's
/// raw `u16` as two little-endian bytes, row-major, the same checksum as
/// the host's `render --checksum`.
///
/// It holds one cursor and the hash, whatever the resolution. Every pixel
/// must arrive exactly once, in row-major order (as `fill_contiguous` over
/// the whole frame delivers them); anything else is an [`OutOfOrder`]
/// error, so a checksum is never silently computed over another order.
#[derive(Debug, Clone)]
pub struct HashTarget {
    size: Size,
    next: Point,
    sum: FrameChecksum,
}

impl HashTarget {
    /// A target for a frame of `size`.
    pub const fn new(size: Size) -> Self {
        Self {
            size,
            next: Point::zero(),
            sum: FrameChecksum::new(),
        }
    }

    /// The FNV-1a hash of the pixels drawn so far.
    pub const fn checksum(&self) -> u32 {
        self.sum.value()
    }

    /// The number of pixels drawn so far.
    pub const fn pixels(&self) -> u32 {
        // At most width × height ≤ 16384², which fits u32 (see `push`).
        self.sum.pixels() as u32
    }

    fn push(&mut self, at: Point, color: Rgb565) -> Result<(), OutOfOrder> {
        let frame = self.size.width.saturating_mul(self.size.height);
        if at != self.next || self.sum.pixels() >= u64::from(frame) {
            return Err(OutOfOrder {
                at,
                expected: self.next,
            });
        }
        self.sum.push(color);
        // The cursor walks the frame row-major; width ≤ 16384 keeps it in i32.
        self.next.x += 1;
        if self.next.x >= self.size.width as i32 {
            self.next = Point::new(0, self.next.y + 1);
        }
        Ok(())
    }
}

impl OriginDimensions for HashTarget {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for HashTarget {
    type Color = Rgb565;
    type Error = OutOfOrder;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Self::Color>>,
    {
        pixels
            .into_iter()
            .try_for_each(|Pixel(at, color)| self.push(at, color))
    }

    /// A stream over the rest of the frame from the cursor on (as a
    /// whole-frame render delivers it) is hashed colour by colour, without
    /// a point per pixel; anything else goes through `draw_iter`'s checks.
    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Self::Color>,
    {
        let whole = Rectangle::new(Point::zero(), self.size);
        if *area != whole || self.sum.pixels() != 0 {
            return self.draw_iter(area.points().zip(colors).map(|(p, c)| Pixel(p, c)));
        }
        let frame = u64::from(self.size.width.saturating_mul(self.size.height));
        // `for_each`, not a `for` loop: the span path's `fold` copies each
        // run's pixels in a loop of its own, and the baselines' iterator
        // chains iterate internally too (fewer instructions a pixel for
        // every build, fixray's and the baselines' alike).
        let sum = &mut self.sum;
        colors.into_iter().for_each(|color| {
            if sum.pixels() < frame {
                sum.push(color);
            }
        });
        self.next = Point::new(0, self.size.height as i32);
        Ok(())
    }
}
