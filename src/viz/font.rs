//! The TTF font plotters' `ab_glyph` text needs: `RSA_FONT`, else DejaVu Sans from the usual
//! system paths, registered once per process as `sans-serif`.
//!
//! A shared helper (`src/plot/font.rs`) is arriving from another branch; this small loader keeps
//! `rsa viz` and `rsa plot` self-contained until then.

use std::sync::OnceLock;

use super::VizError;

/// Paths tried after `RSA_FONT` (Debian `fonts-dejavu-core` first).
const CANDIDATES: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

static FONT: OnceLock<Result<String, String>> = OnceLock::new();

/// Registers the font as `sans-serif` (once); returns the path it came from.
pub fn ensure_font() -> Result<String, VizError> {
    FONT.get_or_init(|| {
        let env = std::env::var("RSA_FONT").ok();
        for path in env.iter().map(String::as_str).chain(CANDIDATES) {
            let Ok(bytes) = std::fs::read(path) else { continue };
            // plotters keeps `&'static` font data: one copy lives for the process.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes).is_ok() {
                return Ok(path.to_string());
            }
        }
        Err(format!(
            "no usable TTF font (tried RSA_FONT, {}); install fonts-dejavu-core or set RSA_FONT=/path/to/font.ttf",
            CANDIDATES.join(", ")
        ))
    })
    .clone()
    .map_err(VizError::Font)
}
