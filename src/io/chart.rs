//! Chart helpers shared by every PNG the pipeline draws (plotters, bitmap backend, DejaVu Sans
//! from Debian's fonts-dejavu-core): the font, the legend's house style, the error type.

use plotters::prelude::*;

/// A chart error.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Registers DejaVu Sans as the plots' sans-serif font.
pub fn register_font() -> Result<(), Error> {
    let bytes = std::fs::read(FONT)
        .map_err(|e| format!("plot font {FONT} missing ({e}); install fonts-dejavu-core"))?;
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
        .map_err(|_| format!("plot font {FONT} is not a usable TrueType font"))?;
    Ok(())
}

/// Any displayable error as a chart error.
pub fn e<E: std::fmt::Display>(x: E) -> Error {
    x.to_string().into()
}

/// Draws the series legend in the house style (white box, black border, 16 px).
pub fn legend<'a, DB, CT>(
    c: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), Error>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    c.configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(e)
}
