//! Embedded font.
//!
//! No system font libraries (fontconfig/freetype) are wanted, so the Noto Sans
//! Regular bytes shipped by the `ttf-noto-sans` crate (Apache-2.0) are used in
//! two ways: registered once with plotters' `ab_glyph` text support under
//! `sans-serif` (what plotters uses to *measure* legend and multi-line text),
//! and parsed here for [`crate::png_backend`], which *draws* all text.

use std::sync::OnceLock;

use ab_glyph::FontRef;
use plotters::style::FontStyle;

use crate::error::ReportError;

/// Family name every chart in this crate uses for its text.
pub(crate) const FAMILY: &str = "sans-serif";

static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();

/// The parsed embedded font, registered with plotters on first use (thread-safe).
pub(crate) fn embedded() -> Result<&'static FontRef<'static>, ReportError> {
    FONT.get_or_init(|| {
        let bytes: &'static [u8] = ttf_noto_sans::REGULAR;
        let font = FontRef::try_from_slice(bytes).ok()?;
        plotters::style::register_font(FAMILY, FontStyle::Normal, bytes).ok()?;
        Some(font)
    })
    .as_ref()
    .ok_or(ReportError::Font)
}
