//! The page, embedded in the binary so the viewer works offline and needs nothing installed:
//! plain HTML, CSS and JavaScript drawing the images on canvases and the spectra as SVG (no
//! plotting library, no CDN).

pub const INDEX_HTML: &str = include_str!("assets/index.html");
pub const VIEW_JS: &str = include_str!("assets/view.js");
pub const VIEW_CSS: &str = include_str!("assets/view.css");
