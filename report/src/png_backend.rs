//! PNG drawing backend: plotters' bitmap backend with its own text renderer.
//!
//! plotters 0.3.7 draws `ab_glyph` text ignoring each glyph's left side
//! bearing and snapping every glyph to whole pixels, which gives visibly
//! uneven letter spacing ("orien tation"). This wrapper delegates all shapes
//! to [`BitMapBackend`] and rasterises text itself: sub-pixel pen positions,
//! kerning, proper bearings, anti-aliased coverage, and the four rotations
//! plotters uses. The text box it reports keeps plotters' metrics (width = sum
//! of advances, height = size / 1.24) so plotters' own layout stays consistent;
//! capitals are centred vertically in that box. Wide polylines are drawn as
//! parallel anti-aliased lines instead of plotters' jagged polygons.
//!
//! The pixels are drawn into a buffer of our own and written with the `png` crate on
//! `present`: plotters' own encoder goes through the `image` crate, whose JPEG, BMP and colour
//! conversions were about 18 s of a clean release build for three PNG files.

use std::io::BufWriter;
use std::path::Path;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters::prelude::{BitMapBackend, DrawingBackend};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};
use plotters_bitmap::BitMapBackendError;

use crate::error::ReportError;
use crate::font;

type BitmapError = <BitMapBackend<'static> as DrawingBackend>::ErrorType;
type DrawResult = Result<(), DrawingErrorKind<BitmapError>>;

/// A PNG file target (written on `present`).
pub(crate) struct PngBackend<'a> {
    path: &'a Path,
    size: (u32, u32),
    /// RGB, 8 bits each, row by row: what plotters' bitmap backend draws into.
    pixels: Vec<u8>,
    font: &'static FontRef<'static>,
}

/// The error of a file that cannot be written.
fn io_error(e: impl Into<std::io::Error>) -> DrawingErrorKind<BitmapError> {
    DrawingErrorKind::DrawingError(BitMapBackendError::IOError(e.into()))
}

impl<'a> PngBackend<'a> {
    /// A `size` pixel image to be saved at `path`.
    pub(crate) fn new(path: &'a Path, size: (u32, u32)) -> Result<Self, ReportError> {
        let (w, h) = (size.0 as usize, size.1 as usize);
        Ok(Self {
            path,
            size,
            pixels: vec![0; w * h * 3],
            font: font::embedded()?,
        })
    }

    /// plotters' bitmap backend on the pixels (a borrow: it allocates nothing).
    fn bitmap(
        pixels: &mut [u8],
        size: (u32, u32),
    ) -> Result<BitMapBackend<'_>, DrawingErrorKind<BitmapError>> {
        BitMapBackend::with_buffer_and_format(pixels, size).map_err(DrawingErrorKind::DrawingError)
    }

    /// The pixels as a PNG file at the path.
    fn write_png(&self) -> DrawResult {
        let file = std::fs::File::create(self.path).map_err(io_error)?;
        let mut encoder = png::Encoder::new(BufWriter::new(file), self.size.0, self.size.1);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder
            .write_header()
            .map_err(|e| io_error(std::io::Error::other(e)))?;
        writer
            .write_image_data(&self.pixels)
            .map_err(|e| io_error(std::io::Error::other(e)))?;
        writer
            .finish()
            .map_err(|e| io_error(std::io::Error::other(e)))
    }

    /// Width and height of the text box, as plotters' ab_glyph support measures it.
    fn measure(&self, text: &str, size: f64) -> (f32, f32) {
        let font = self.font.as_scaled(PxScale::from(size as f32));
        let mut width = 0.0;
        let mut prev = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                width += font.kern(p, id);
            }
            width += font.h_advance(id);
            prev = Some(id);
        }
        (width, (size / 1.24) as f32)
    }
}

impl DrawingBackend for PngBackend<'_> {
    type ErrorType = BitmapError;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> DrawResult {
        Ok(())
    }

    fn present(&mut self) -> DrawResult {
        self.write_png()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> DrawResult {
        Self::bitmap(&mut self.pixels, self.size)?.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> DrawResult {
        Self::bitmap(&mut self.pixels, self.size)?.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> DrawResult {
        Self::bitmap(&mut self.pixels, self.size)?.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> DrawResult {
        let width = style.stroke_width();
        if width <= 1 {
            return Self::bitmap(&mut self.pixels, self.size)?.draw_path(path, style);
        }
        // plotters fills wide polylines as un-antialiased polygons, which shows
        // as staircase teeth on slanted curves; parallel anti-aliased 1 px lines,
        // offset across each segment's dominant direction, look clean.
        let color = style.color();
        let mut bitmap = Self::bitmap(&mut self.pixels, self.size)?;
        let mut prev: Option<BackendCoord> = None;
        for p in path {
            if let Some(a) = prev {
                let steep = (p.1 - a.1).abs() > (p.0 - a.0).abs();
                for k in 0..width {
                    let off = i32::try_from(k).unwrap_or(0) - i32::try_from(width / 2).unwrap_or(0);
                    let (ox, oy) = if steep { (off, 0) } else { (0, off) };
                    bitmap.draw_line((a.0 + ox, a.1 + oy), (p.0 + ox, p.1 + oy), &color)?;
                }
            }
            prev = Some(p);
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> DrawResult {
        Self::bitmap(&mut self.pixels, self.size)?.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> DrawResult {
        Self::bitmap(&mut self.pixels, self.size)?.fill_polygon(vert, style)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> DrawResult {
        Self::bitmap(&mut self.pixels, self.size)?.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let (w, h) = self.measure(text, style.size());
        Ok((w.ceil() as u32, h as u32))
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> DrawResult {
        let color = style.color();
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let size = style.size();
        let scale = PxScale::from(size as f32);
        let font = self.font.as_scaled(scale);
        let (width, height) = self.measure(text, size);
        let cap = font
            .outline_glyph(font.scaled_glyph('H'))
            .map_or(0.7 * height, |g| -g.px_bounds().min.y);
        let baseline = 0.5 * (height + cap);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * width,
            HPos::Right => -width,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -0.5 * height,
            VPos::Bottom => -height,
        };
        let transform = style.transform();

        let mut pen = 0.0;
        let mut prev = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(scale, point(pen + dx, baseline + dy));
            pen += font.h_advance(id);
            let Some(outline) = font.outline_glyph(glyph) else {
                continue;
            };
            let min = outline.px_bounds().min;
            let mut bitmap = Self::bitmap(&mut self.pixels, self.size)?;
            let mut result = Ok(());
            outline.draw(|gx, gy, coverage| {
                if result.is_err() || coverage <= 0.0 {
                    return;
                }
                let (x, y) =
                    transform.transform(min.x as i32 + gx as i32, min.y as i32 + gy as i32);
                let pixel = BackendColor {
                    alpha: color.alpha * f64::from(coverage.min(1.0)),
                    rgb: color.rgb,
                };
                result = bitmap.draw_pixel((pos.0 + x, pos.1 + y), pixel);
            });
            result?;
        }
        Ok(())
    }
}
