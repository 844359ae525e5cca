//! The TTF font plotters' `ab_glyph` backend needs, found once at run time (`RSA_FONT`, then
//! common system paths) and registered as `sans-serif`.

use std::sync::OnceLock;

/// Paths tried after `RSA_FONT`.
const CANDIDATES: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
];

static REGISTERED: OnceLock<Result<String, String>> = OnceLock::new();

/// Registers a font as `sans-serif` (once per process); returns its path or why none was found.
pub fn ensure_font() -> Result<String, String> {
    REGISTERED
        .get_or_init(|| {
            let env = std::env::var("RSA_FONT").ok();
            for path in env.iter().map(String::as_str).chain(CANDIDATES) {
                let Ok(bytes) = std::fs::read(path) else { continue };
                // The registry keeps `&'static` font data: leak one copy for the process.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
                    .is_ok()
                {
                    return Ok(path.to_string());
                }
            }
            Err(format!(
                "no usable TTF font (tried RSA_FONT and {}); install fonts-dejavu-core or set RSA_FONT=/path/to/font.ttf",
                CANDIDATES.join(", ")
            ))
        })
        .clone()
}
