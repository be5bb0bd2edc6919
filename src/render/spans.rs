//! The exact span path's pixels: the rows of [`Spans`] walked into runs,
//! each run of one colour answered once.

use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::primitives::Rectangle;

use super::{Cursor, Palette, Shader, Tracer};
use crate::span::{RowRanges, RowWalk, Spans};

/// The colours of an area on the span path, in the target's colour type:
/// one row's spans at a time, and a run of one colour answered once.
///
/// A pixel inside a run costs a decrement and a copy; inside a run of a
/// sphere that a light reaches, it is shaded one by one.
pub(super) struct SpanPixels<'a, C, Sh: Shader, const N: usize> {
    spans: &'a Spans<N>,
    shader: &'a Sh,
    /// The sphere of the current lit run, its pixels still owed, and its
    /// row's shared state.
    lit: usize,
    lit_left: u32,
    lit_row: Sh::Row,
    /// The rows each sphere can cover, computed once per draw, before its
    /// first row (`ranges_filled`).
    ranges: RowRanges<N>,
    ranges_filled: bool,
    palette: Palette<C, N>,
    left: u32,
    right: u32,
    bottom: u32,
    /// The next pixel to answer, after the `repeat` pending copies.
    row: u32,
    col: u32,
    /// The current row's walk, once `row_started`.
    walk: RowWalk<N>,
    row_started: bool,
    /// Copies of `color` still owed before (`row`, `col`).
    repeat: u32,
    color: C,
}

impl<const N: usize> Tracer<N> for Spans<N> {
    type Pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a> = SpanPixels<'a, C, Sh, N>;

    fn pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a>(
        &'a self,
        palette: Palette<C, N>,
        shader: &'a Sh,
        area: &Rectangle,
    ) -> SpanPixels<'a, C, Sh, N> {
        let cursor = Cursor::new(area);
        let background = palette.background;
        SpanPixels {
            spans: self,
            shader,
            lit: 0,
            lit_left: 0,
            lit_row: Sh::Row::default(),
            // Started on the first row by `next_run`.
            walk: RowWalk::empty(),
            row_started: false,
            // Filled in place by the first row: a value built here was
            // copied twice on the draw's stack.
            ranges: RowRanges::EMPTY,
            ranges_filled: false,
            palette,
            left: cursor.left,
            right: cursor.right,
            bottom: cursor.bottom,
            row: cursor.row,
            col: cursor.col,
            repeat: 0,
            color: background,
        }
    }

    fn trace(&self, row: u32, col: u32) -> Option<usize> {
        Spans::trace(self, row, col)
    }
}

impl<C: Copy + From<Rgb888>, Sh: Shader, const N: usize> SpanPixels<'_, C, Sh, N> {
    /// The first pixel of the next run, and the run's length set up.
    // Once per run: out of line, so that the per-pixel path (a decrement
    // and a copy) stays small where it is inlined.
    #[inline(never)]
    fn next_run(&mut self) -> Option<C> {
        // A scene type without lights has no lit run (`lit_left` stays 0),
        // and then no call either: its run loop stays as it was.
        if Sh::MAY_SHADE && self.lit_left > 0 {
            return Some(self.next_lit());
        }
        if self.col >= self.right {
            self.row += 1;
            self.col = self.left;
            self.row_started = false;
        }
        if self.row >= self.bottom || self.left >= self.right {
            return None;
        }
        let (spans, row, left, right) = (self.spans, self.row, self.left, self.right);
        let walk = &mut self.walk;
        if !self.row_started {
            if !self.ranges_filled {
                spans.fill_row_ranges(&mut self.ranges);
                self.ranges_filled = true;
            }
            walk.next_row(spans, &self.ranges, row, left, right);
            self.row_started = true;
        }
        // 1 ≤ length ≤ right − col: the run ends inside the area.
        let (visible, length) = walk.visible_run(spans, self.col);
        if let Some(index) = visible.filter(|&index| self.shader.lights_sphere(index)) {
            // A lit run: each pixel its own colour, from the run's start.
            self.lit = index;
            self.lit_left = length;
            self.shader.row(row, &mut self.lit_row);
            return Some(self.next_lit());
        }
        self.color = self.palette.color(visible);
        self.col += length;
        self.repeat = length - 1;
        Some(self.color)
    }
}

impl<C: Copy + From<Rgb888>, Sh: Shader, const N: usize> SpanPixels<'_, C, Sh, N> {
    /// The next pixel of a lit run (`lit_left > 0`). Out of line, with the
    /// shading inlined into it: in `next_run`, or calling the shading out
    /// of line, the lit bench cost the Cortex-M4F 1 % more instructions
    /// (the Cortex-M0 1 % fewer).
    #[inline(never)]
    fn next_lit(&mut self) -> C {
        let col = self.col;
        self.col += 1;
        self.lit_left -= 1;
        // The run's sphere is lit (`next_run` asked): no second question.
        self.shader
            .lit_color(&self.palette, &mut self.lit_row, col, self.lit)
    }
}

impl<C: Copy + From<Rgb888>, Sh: Shader, const N: usize> Iterator for SpanPixels<'_, C, Sh, N> {
    type Item = C;

    #[inline]
    fn next(&mut self) -> Option<C> {
        if self.repeat > 0 {
            self.repeat -= 1;
            return Some(self.color);
        }
        self.next_run()
    }

    /// [`Iterator::next`] to the end, with each run's copies in a loop of
    /// their own: a target that consumes the pixels internally
    /// (`for_each`, `fold`) pays no state check per copied pixel.
    #[inline]
    fn fold<B, F: FnMut(B, C) -> B>(mut self, init: B, mut f: F) -> B {
        let mut acc = init;
        loop {
            let color = self.color;
            for _ in 0..core::mem::take(&mut self.repeat) {
                acc = f(acc, color);
            }
            match self.next_run() {
                Some(first) => acc = f(acc, first),
                None => return acc,
            }
        }
    }
}
