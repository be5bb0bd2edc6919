//! Image files for the host tools: atomic PNG/PPM writing, a band of rows
//! at a time ([`write_bands`], so that `render` holds one band, never the
//! frame), and an RGB frame buffer for the `textbook` baseline, which draws
//! whole frames. Both tools share it so that both do the same I/O.

use std::convert::Infallible;
use std::ffi::OsString;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use embedded_graphics::pixelcolor::{Rgb888, RgbColor};
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::Rectangle;

/// Writes `frame` to `path` in the encoding its name asks for, atomically
/// (see [`write_atomically`]).
pub fn write_image(path: &Path, frame: &RgbBuffer) -> Result<(), String> {
    let stride = 3 * frame.size.width as usize;
    write_bands(path, frame.size, |band, bytes| {
        let start = band.top as usize * stride;
        bytes.copy_from_slice(&frame.rgb[start..start + bytes.len()]);
    })
}

/// The most bytes of rows a band holds (at least one row, of at most
/// 49 152 B at 16384 wide): a 2048-wide frame is 13 bands, so that
/// `render`'s per-draw work (each sphere's row range) is paid 13 times,
/// not 2048, for 1 MiB more memory at most.
const BAND_BYTES: usize = 1 << 20;

/// Rows `top..top + rows` of an image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Band {
    pub top: u32,
    pub rows: u32,
}

/// Writes an image of `size` to `path` in the encoding its name asks for,
/// atomically, one band of rows at a time: `band(rows, bytes)` fills the
/// band's RGB bytes (3 per pixel, row-major), top to bottom. Memory is one
/// band of at most [`BAND_BYTES`] (or one row) and the encoder's state,
/// whatever the height.
pub fn write_bands(
    path: &Path,
    size: Size,
    band: impl FnMut(Band, &mut [u8]),
) -> Result<(), String> {
    write_atomically(path, |file| encode(file, path, size, band))
}

/// The image encodings `render` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageKind {
    /// PNG, 8-bit RGB.
    Png,
    /// Binary PPM (P6, maxval 255).
    Ppm,
}

pub fn image_kind(path: &Path) -> Option<ImageKind> {
    let extension = path.extension()?.to_str()?.to_ascii_lowercase();
    let has_stem = path.file_stem().is_some_and(|s| !s.is_empty());
    match extension.as_str() {
        "png" if has_stem => Some(ImageKind::Png),
        "ppm" if has_stem => Some(ImageKind::Ppm),
        _ => None,
    }
}

/// A DrawTarget that stores Rgb888 pixels in an RGB byte buffer, for the
/// encoders (the library itself streams and needs no frame buffer).
pub struct RgbBuffer {
    /// Columns × rows.
    pub size: Size,
    /// RGB, 3 bytes per pixel, row-major.
    pub rgb: Vec<u8>,
}

impl RgbBuffer {
    /// A black buffer; refuses (rather than aborts on) a size the machine
    /// cannot allocate.
    pub fn new(size: Size) -> Result<Self, String> {
        let bytes = 3 * usize::try_from(u64::from(size.width) * u64::from(size.height))
            .map_err(|e| e.to_string())?;
        let mut rgb = Vec::new();
        rgb.try_reserve_exact(bytes)
            .map_err(|e| format!("{}x{} image: {e}", size.width, size.height))?;
        rgb.resize(bytes, 0);
        Ok(Self { size, rgb })
    }
}

impl OriginDimensions for RgbBuffer {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for RgbBuffer {
    type Color = Rgb888;
    type Error = Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb888>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Infallible> {
        for Pixel(point, color) in pixels {
            // Points outside the buffer are dropped, as a display would.
            let (Ok(x), Ok(y)) = (u32::try_from(point.x), u32::try_from(point.y)) else {
                continue;
            };
            if x >= self.size.width || y >= self.size.height {
                continue;
            }
            let at = 3 * (y as usize * self.size.width as usize + x as usize);
            if let Some(slot) = self.rgb.get_mut(at..at + 3) {
                slot.copy_from_slice(&[color.r(), color.g(), color.b()]);
            }
        }
        Ok(())
    }

    /// A row-major stream into an area inside the buffer is copied straight
    /// into it (the renderers draw whole frames this way); anything else
    /// goes pixel by pixel.
    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Infallible>
    where
        I: IntoIterator<Item = Rgb888>,
    {
        if area.intersection(&self.bounding_box()) != *area || area.is_zero_sized() {
            return self.draw_iter(area.points().zip(colors).map(|(p, c)| Pixel(p, c)));
        }
        // Inside the buffer: non-negative and within its size.
        let (left, top) = (area.top_left.x as usize, area.top_left.y as usize);
        let (width, height) = (area.size.width as usize, area.size.height as usize);
        let stride = self.size.width as usize;
        let mut colors = colors.into_iter();
        for row in top..top + height {
            let start = 3 * (row * stride + left);
            let line = &mut self.rgb[start..start + 3 * width];
            for (slot, color) in line.chunks_exact_mut(3).zip(colors.by_ref()) {
                slot.copy_from_slice(&[color.r(), color.g(), color.b()]);
            }
        }
        Ok(())
    }
}

/// Encodes the bands as the output file's kind asks.
fn encode(
    file: &mut BufWriter<File>,
    path: &Path,
    size: Size,
    band: impl FnMut(Band, &mut [u8]),
) -> Result<(), String> {
    match image_kind(path) {
        Some(ImageKind::Ppm) => {
            // Binary P6, maxval 255: a header, then RGB bytes row-major.
            write!(file, "P6\n{} {}\n255\n", size.width, size.height).map_err(|e| e.to_string())?;
            write_all_bands(file, size, band).map_err(|e| e.to_string())
        }
        Some(ImageKind::Png) => {
            let mut encoder = png::Encoder::new(file, size.width, size.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
            // The stream writer filters and compresses each row as it
            // arrives, whatever the bands: it holds the previous row, not
            // the image.
            let mut stream = writer.stream_writer().map_err(|e| e.to_string())?;
            write_all_bands(&mut stream, size, band).map_err(|e| e.to_string())?;
            stream.finish().map_err(|e| e.to_string())?;
            writer.finish().map_err(|e| e.to_string())
        }
        None => Err(format!(
            "{}: the file name must end in .png or .ppm",
            path.display()
        )),
    }
}

/// Fills every band of an image of `size`, top to bottom, and writes each
/// to `out`: as many rows a band as fit [`BAND_BYTES`], at least one.
fn write_all_bands(
    out: &mut impl Write,
    size: Size,
    mut band: impl FnMut(Band, &mut [u8]),
) -> std::io::Result<()> {
    let stride = 3 * size.width as usize;
    // A row is at most 49 152 B (16384 wide), so a band is 1..=16384 rows.
    let band_rows = (BAND_BYTES / stride.max(1)).clamp(1, size.height.max(1) as usize);
    let mut buffer = vec![0; stride * band_rows];
    for top in (0..size.height).step_by(band_rows) {
        // band_rows ≤ 16384: the cast keeps it.
        let rows = (band_rows as u32).min(size.height - top);
        let bytes = &mut buffer[..stride * rows as usize];
        band(Band { top, rows }, bytes);
        out.write_all(bytes)?;
    }
    Ok(())
}

/// The output buffer: 1 MiB, so that a 2048² PPM (12.6 MB) takes a dozen
/// `write` calls; with the default 8 KiB each 6 KiB row was one.
const WRITE_BUFFER: usize = 1 << 20;

/// Writes `path` through a temporary file in the same directory, renamed
/// over it only once complete: a failure leaves no file, and any existing
/// `path` untouched.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
) -> Result<(), String> {
    let name = path
        .file_name()
        .ok_or_else(|| format!("--out {}: not a file name", path.display()))?;
    let mut temp_name = OsString::from(".");
    temp_name.push(name);
    temp_name.push(format!(".{}.tmp", std::process::id()));
    let temp = path.with_file_name(temp_name);
    let fail = |e: String| {
        // Best effort: the temporary file may not exist yet.
        let _ = std::fs::remove_file(&temp);
        format!("{}: cannot write the image: {e}", path.display())
    };
    // `create_new`: never truncate a file this run did not create (and so
    // never remove one either: the error returns before `fail` can).
    let file = File::create_new(&temp)
        .map_err(|e| format!("{}: cannot write the image: {e}", path.display()))?;
    let mut out = BufWriter::with_capacity(WRITE_BUFFER, file);
    write(&mut out).map_err(&fail)?;
    let file = out.into_inner().map_err(|e| fail(e.error().to_string()))?;
    file.sync_all().map_err(|e| fail(e.to_string()))?;
    std::fs::rename(&temp, path).map_err(|e| fail(e.to_string()))
}
