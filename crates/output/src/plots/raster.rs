//! A figure's PNG, rasterised from its SVG (resvg), so that the two are
//! the same drawing: anti-aliased lines of one width at any slope, and
//! text set from the embedded DejaVu Sans (no system font is looked up).

use std::path::Path;
use std::sync::{Arc, OnceLock};

use super::PlotError;
use super::draw::FONT_BYTES;

/// The embedded face, as the only font usvg knows (any family falls back
/// to it).
fn options() -> &'static resvg::usvg::Options<'static> {
    static OPTIONS: OnceLock<resvg::usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(FONT_BYTES.to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        resvg::usvg::Options {
            fontdb: Arc::new(db),
            font_family: "DejaVu Sans".to_string(),
            ..resvg::usvg::Options::default()
        }
    })
}

/// The RGB pixels of `svg` (`width` x `height` user units) on white.
/// `path` is the PNG the pixels are for (for the error).
pub fn rasterise(svg: &str, width: u32, height: u32, path: &Path) -> Result<Vec<u8>, PlotError> {
    let error = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let tree = resvg::usvg::Tree::from_str(svg, options()).map_err(|e| error(e.to_string()))?;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(width, height)
        .ok_or_else(|| error(format!("cannot make a {width}x{height} image")))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    // Opaque on white: the premultiplied RGBA is plain RGBA.
    Ok(pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect())
}
