//! Which request gets what: the page and its assets, the API ([`super::api`]) and the files of
//! the folder — and nothing else.
//!
//! Security rules (each tested in `tests/it/view/server.rs`):
//! - only `GET` and `HEAD` are answered (405 otherwise): no request writes anything;
//! - `/files/REL` serves REL only when, once percent-decoded, it is a relative path of plain
//!   names (no `..`, `.`, root, backslash or NUL) that resolves, symlinks followed, to a regular
//!   file inside the folder; anything else is 404, whether it exists or not;
//! - the `Host` header must name the loopback address the server listens on, so a web page that
//!   points a DNS name at 127.0.0.1 (DNS rebinding) cannot read the folder through the browser.

use std::fs::File;
use std::path::{Component, Path, PathBuf};

use super::api::{self, ApiError, Query};
use super::assets;
use super::folder::{SceneFolder, inside};

/// What an answer carries.
pub enum Body {
    Bytes(Vec<u8>),
    /// A file streamed from disk (a cube can be gigabytes).
    File(File),
}

/// An HTTP answer before it is written.
pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Body,
    /// Extra headers (name, value).
    pub headers: Vec<(&'static str, String)>,
}

impl Reply {
    fn bytes(content_type: &'static str, body: impl Into<Vec<u8>>) -> Reply {
        Reply {
            status: 200,
            content_type,
            body: Body::Bytes(body.into()),
            headers: Vec::new(),
        }
    }
    fn json(v: &serde_json::Value) -> Reply {
        Reply::bytes("application/json", v.to_string())
    }
    /// An error as `{"error": message}` with its status.
    pub fn error(status: u16, message: &str) -> Reply {
        Reply {
            status,
            ..Reply::json(&serde_json::json!({ "error": message }))
        }
    }
}

impl From<ApiError> for Reply {
    fn from(e: ApiError) -> Reply {
        Reply::error(e.status, &e.message)
    }
}

/// Answer one request. `method` is the HTTP method, `url` the request target as sent (path and
/// query, not decoded), `host` the `Host` header, `port` the port the server listens on.
pub fn route(
    folder: &SceneFolder,
    method: &str,
    url: &str,
    host: Option<&str>,
    port: u16,
) -> Reply {
    if !host.is_some_and(|h| allowed_host(h, port)) {
        return Reply::error(
            403,
            &format!("the Host header must be 127.0.0.1:{port} or localhost:{port}"),
        );
    }
    if method != "GET" && method != "HEAD" {
        return Reply::error(405, "only GET and HEAD: the viewer never changes anything");
    }
    let (path, query) = url.split_once('?').unwrap_or((url, ""));
    let not_found = || Reply::error(404, &format!("not found: {path}"));
    let Some(decoded) = percent_decode(path) else {
        return not_found();
    };
    let answer = |r: Result<Reply, ApiError>| r.unwrap_or_else(Reply::from);
    match decoded.as_str() {
        "/" | "/index.html" => Reply::bytes("text/html; charset=utf-8", assets::INDEX_HTML),
        "/view.js" => Reply::bytes("text/javascript; charset=utf-8", assets::VIEW_JS),
        "/view.css" => Reply::bytes("text/css; charset=utf-8", assets::VIEW_CSS),
        "/api/info" => Reply::json(&api::info(folder)),
        "/api/pixel" => answer(
            Query::parse(query)
                .and_then(|q| api::pixel(folder, &q))
                .map(|v| Reply::json(&v)),
        ),
        p => {
            if let Some(k) = p
                .strip_prefix("/api/band/")
                .and_then(|k| k.strip_suffix(".png"))
            {
                return answer(Query::parse(query).and_then(|q| {
                    let band = api::band(folder, k, &q)?;
                    let mut reply = Reply::bytes("image/png", band.png);
                    if let Some((lo, hi)) = band.limits {
                        reply
                            .headers
                            .push(("X-Stretch-Limits", format!("{lo},{hi}")));
                    }
                    Ok(reply)
                }));
            }
            match p
                .strip_prefix("/files/")
                .and_then(|rel| file_inside(folder.root(), rel))
            {
                Some(file) => match File::open(&file) {
                    Ok(f) => Reply {
                        status: 200,
                        content_type: content_type(&file),
                        body: Body::File(f),
                        headers: Vec::new(),
                    },
                    Err(_) => not_found(),
                },
                None => not_found(),
            }
        }
    }
}

/// Whether `host` (a `Host` header) names this server on loopback.
fn allowed_host(host: &str, port: u16) -> bool {
    let host = host.trim();
    ["127.0.0.1", "localhost", "[::1]"]
        .iter()
        .any(|h| host == format!("{h}:{port}"))
}

/// The file `rel` (decoded) names inside `root` (canonical), if it is one there.
pub fn file_inside(root: &Path, rel: &str) -> Option<PathBuf> {
    if rel.is_empty() || rel.contains(['\\', '\0']) {
        return None;
    }
    let rel = Path::new(rel);
    if !rel.components().all(|c| matches!(c, Component::Normal(_))) {
        return None;
    }
    let path = root.join(rel);
    (path.is_file() && inside(root, &path)).then_some(path)
}

/// Decode `%XX` escapes; `None` for a malformed escape or a result that is not UTF-8.
pub fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            if !hex.iter().all(u8::is_ascii_hexdigit) {
                return None;
            }
            out.push(u8::from_str_radix(std::str::from_utf8(hex).ok()?, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn content_type(path: &Path) -> &'static str {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("png") => "image/png",
        Some("json") => "application/json",
        Some("csv") => "text/csv; charset=utf-8",
        Some("hdr" | "toml" | "txt" | "md" | "obj") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}
