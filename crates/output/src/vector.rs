//! Vector pictures as files: an SVG as it is, or turned into a one-page
//! PDF by `usvg` (which reads it with the embedded DejaVu Sans as its
//! only font, never a system one) and `svg2pdf` (which embeds the font's
//! subset, so the PDF's text stays text). The page is the SVG's printed
//! size: its `width` and `height` in mm become the MediaBox in points.
//! Both are written atomically, as every file.

use std::io::Write;
use std::path::Path;

use super::{AtomicFile, OutputError};

/// Write `svg` to `path`. Returns the bytes written.
pub fn write_svg(path: &Path, svg: &str) -> Result<u64, OutputError> {
    write_bytes(path, svg.as_bytes())
}

/// Write `svg` as a one-page PDF to `path`. Returns the bytes written.
pub fn write_pdf(path: &Path, svg: &str) -> Result<u64, OutputError> {
    let pdf = svg_to_pdf(svg).map_err(|e| OutputError::new(path, std::io::Error::other(e)))?;
    write_bytes(path, &pdf)
}

/// Why an SVG could not be turned into a PDF.
#[derive(Debug, thiserror::Error)]
pub enum PdfError {
    /// The SVG does not parse.
    #[error("the SVG does not parse: {0}")]
    Svg(#[from] usvg::Error),
    /// The conversion failed.
    #[error("the SVG cannot be converted to PDF: {0}")]
    Convert(String),
}

/// `svg` as the bytes of a one-page PDF, its page the SVG's printed size.
pub fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, PdfError> {
    let options = svg_options();
    let tree = usvg::Tree::from_str(svg, &options)?;
    // usvg turns mm into pixels at its dpi; the page turns them back to
    // points at the same dpi.
    let page = svg2pdf::PageOptions { dpi: options.dpi };
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
        .map_err(|e| PdfError::Convert(e.to_string()))
}

/// How an SVG is read: the embedded font as the only one, so that text
/// is drawn the same on every machine.
pub fn svg_options() -> usvg::Options<'static> {
    let mut options = usvg::Options::default();
    let fonts = options.fontdb_mut();
    fonts.load_font_data(crate::assets::FONT_TTF.to_vec());
    fonts.set_sans_serif_family("DejaVu Sans");
    options.font_family = "DejaVu Sans".to_string();
    options
}

fn write_bytes(path: &Path, bytes: &[u8]) -> Result<u64, OutputError> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes)
        .map_err(|e| OutputError::new(path, e))?;
    let written = file.bytes_written();
    file.commit()?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pdf_page_is_the_svgs_printed_size_in_points() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="85mm" height="42.5mm" viewBox="0 0 200 100"><text x="10" y="50" font-family="DejaVu Sans" font-size="20">Hi</text></svg>"#;
        let pdf = svg_to_pdf(svg).unwrap();
        let text = String::from_utf8_lossy(&pdf);
        assert!(text.starts_with("%PDF-"));
        // 85 mm = 240.94 pt, 42.5 mm = 120.47 pt.
        let media = text.find("/MediaBox").expect("a MediaBox");
        let tail = &text[media..media + 60];
        assert!(tail.contains("240.9"), "{tail}");
        assert!(tail.contains("120.4"), "{tail}");
        assert!(text.contains("DejaVu"), "the font is embedded");
    }

    #[test]
    fn a_broken_svg_is_an_error_not_a_panic() {
        assert!(matches!(svg_to_pdf("<svg"), Err(PdfError::Svg(_))));
    }
}
