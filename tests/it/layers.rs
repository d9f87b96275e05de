//! The library's layers only point down (`src/lib.rs` lists them): no module under `src/` may name
//! a module listed after its own, in a `use` line, a `use crate::{a::.., b::..}` group or a full
//! path in code (`crate::render::MAX_CURVES`), nor through `super::super::…` up to the crate
//! root. Comments and string literals are ignored.
//!
//! The checker reads the sources as text (no build of the crate's module graph), so it also runs
//! on code that does not compile yet; its own tests below plant upward imports and expect them
//! found.

use std::path::{Path, PathBuf};

/// The layers, lowest first. `cli` (the binary, `src/main.rs` and `src/cli/`) is on top.
const ORDER: &[&str] = &[
    "error", "spectral", "io", "stats", "select", "geometry", "trace", "project", "maps", "scene",
    "import", "render", "plot", "view", "cli",
];

fn rank(layer: &str) -> Option<usize> {
    ORDER.iter().position(|&l| l == layer)
}

/// One import that points upward.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Violation {
    file: String,
    line: usize,
    from: String,
    to: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}: {} -> {}",
            self.file, self.line, self.from, self.to
        )
    }
}

/// The module path of a file under `src/` (`src/scene/load.rs` → `["scene", "load"]`,
/// `src/io/envi/mod.rs` → `["io", "envi"]`, `src/main.rs` → `["cli"]`); `None` for `lib.rs`.
fn module_path(rel: &Path) -> Option<Vec<String>> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?;
    let stem = last.strip_suffix(".rs")?;
    match (parts.is_empty(), stem) {
        (true, "lib") => return None,
        (true, "main") => return Some(vec!["cli".to_string()]),
        (_, "mod") => {}
        _ => parts.push(stem.to_string()),
    }
    Some(parts)
}

/// `text` with every comment and the contents of every string and char literal replaced by
/// spaces (newlines kept, so line numbers stay).
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            // Block comments nest in Rust.
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (next == Some('"') || next == Some('#'))
            && (i == 0
                || !is_ident(c[i - 1])
                || (c[i - 1] == 'b' && (i == 1 || !is_ident(c[i - 2]))))
        {
            // Raw string r"…", r#"…"#: ends at the quote followed by as many hashes.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            out.extend(std::iter::repeat_n(' ', j + 1 - i));
            i = j + 1;
            while i < c.len() {
                if c[i] == '"' && (0..hashes).all(|k| c.get(i + 1 + k) == Some(&'#')) {
                    out.extend(std::iter::repeat_n(' ', 1 + hashes));
                    i += 1 + hashes;
                    break;
                }
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '"' {
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    blank(&mut out, c[i]);
                    i += 1;
                }
                if i < c.len() {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c[i] == '\'' && (next == Some('\\') || c.get(i + 2) == Some(&'\'')) {
            // A char literal ('x', '\n', '\\', '\u{..}'); otherwise a lifetime, kept.
            let end = if next == Some('\\') && c.get(i + 2) == Some(&'u') {
                (i + 3..c.len())
                    .find(|&k| c[k] == '}')
                    .map_or(c.len(), |k| k + 1)
            } else if next == Some('\\') {
                i + 3
            } else {
                i + 2
            };
            let end = end.min(c.len() - 1);
            out.extend(std::iter::repeat_n(' ', end + 1 - i));
            i = end + 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn is_ident(ch: char) -> bool {
    ch.is_ascii_alphanumeric() || ch == '_'
}

/// The first identifier at `s[i..]` after blanks, and the index after it.
fn ident_at(s: &[char], mut i: usize) -> (String, usize) {
    while i < s.len() && s[i].is_whitespace() {
        i += 1;
    }
    let start = i;
    while i < s.len() && is_ident(s[i]) {
        i += 1;
    }
    (s[start..i].iter().collect(), i)
}

/// The top-level modules (of the crate root) that `code` names, each with its 1-based line:
/// `crate::a…`, the first segment of every item of `crate::{a::.., b, ..}` (groups nested in
/// the items are inside those modules), and `super::…` chains that climb from `module` to the
/// crate root.
fn crate_paths(code: &str, module: &[String]) -> Vec<(usize, String)> {
    let s: Vec<char> = code.chars().collect();
    let line_of = |i: usize| 1 + s[..i].iter().filter(|&&ch| ch == '\n').count();
    let mut found = Vec::new();
    let mut i = 0;
    while i < s.len() {
        if !is_ident(s[i]) || (i > 0 && (is_ident(s[i - 1]) || s[i - 1] == '$')) {
            i += 1;
            continue;
        }
        let (word, end) = ident_at(&s, i);
        // After `crate` (or enough `super`s), the segment that names a top-level module.
        let mut at_root = None;
        if word == "crate" && s[end..].starts_with(&[':', ':']) {
            at_root = Some(end + 2);
        } else if word == "super" {
            let mut j = i;
            let mut ups = 0;
            loop {
                let (w, e) = ident_at(&s, j);
                if w != "super" || !s[e..].starts_with(&[':', ':']) {
                    break;
                }
                ups += 1;
                j = e + 2;
            }
            // A file's module is `module`; `super` from it is its parent. From a file of depth
            // d, d `super`s reach the crate root.
            if ups >= module.len() && ups > 0 {
                at_root = Some(j);
            }
            if at_root.is_none() {
                i = j.max(end);
                continue;
            }
        }
        let Some(mut j) = at_root else {
            i = end;
            continue;
        };
        while j < s.len() && s[j].is_whitespace() {
            j += 1;
        }
        if s.get(j) == Some(&'{') {
            // A group: split its items at depth 1.
            let mut depth = 0;
            let mut item_start = true;
            while j < s.len() {
                match s[j] {
                    '{' => {
                        depth += 1;
                        if depth == 1 {
                            item_start = true;
                        }
                    }
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => item_start = true,
                    ch if depth == 1 && item_start && is_ident(ch) => {
                        let (name, e) = ident_at(&s, j);
                        found.push((line_of(j), name));
                        item_start = false;
                        j = e;
                        continue;
                    }
                    _ => {}
                }
                j += 1;
            }
            i = j;
        } else {
            let (name, e) = ident_at(&s, j);
            if !name.is_empty() {
                found.push((line_of(j), name));
            }
            i = e;
        }
    }
    found
}

/// Every upward import in one source file (`rel`: its path under `src/`).
fn check_source(rel: &Path, text: &str) -> Vec<Violation> {
    let Some(module) = module_path(rel) else {
        return Vec::new();
    };
    let from = &module[0];
    let Some(own) = rank(from) else {
        return Vec::new();
    };
    crate_paths(&code_only(text), &module)
        .into_iter()
        .filter(|(_, to)| rank(to).is_some_and(|r| r > own))
        .map(|(line, to)| Violation {
            file: format!("src/{}", rel.display()),
            line,
            from: from.clone(),
            to,
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn no_module_imports_from_a_layer_above_it() {
    let src = src();
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(
        files.len() > 50,
        "{} files under {}",
        files.len(),
        src.display()
    );
    let mut violations = Vec::new();
    for path in &files {
        let rel = path.strip_prefix(&src).unwrap();
        let text = std::fs::read_to_string(path).unwrap();
        violations.extend(check_source(rel, &text));
    }
    let list: Vec<String> = violations.iter().map(|v| v.to_string()).collect();
    assert!(
        violations.is_empty(),
        "{} upward import(s) (layers, lowest first: {}):\n{}",
        violations.len(),
        ORDER.join(" → "),
        list.join("\n")
    );
}

#[test]
fn every_top_level_module_has_a_layer() {
    for entry in std::fs::read_dir(src()).unwrap() {
        let path = entry.unwrap().path();
        let rel = path.strip_prefix(src()).unwrap();
        let name = rel.to_string_lossy();
        let module = if path.is_dir() {
            name.to_string()
        } else {
            match name.strip_suffix(".rs") {
                Some("lib") | None => continue,
                Some("main") => "cli".to_string(),
                Some(stem) => stem.to_string(),
            }
        };
        assert!(
            rank(&module).is_some(),
            "src/{name}: module '{module}' has no place in the layer order of tests/it/layers.rs \
             (and src/lib.rs): add it"
        );
    }
}

/// `src/lib.rs` documents the same order: its numbered module list names the layers below
/// `cli` in this order.
#[test]
fn lib_rs_lists_the_layers_in_order() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    let listed: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("//! "))
        .filter(|l| {
            l.split_once(". [`")
                .is_some_and(|(n, _)| n.parse::<u32>().is_ok())
        })
        .filter_map(|l| l.split('`').nth(1))
        .collect();
    assert_eq!(listed, ORDER[..ORDER.len() - 1]);
}

#[cfg(test)]
mod checker {
    use super::*;

    fn check(file: &str, text: &str) -> Vec<String> {
        check_source(Path::new(file), text)
            .iter()
            .map(|v| v.to_string())
            .collect()
    }

    #[test]
    fn a_planted_use_line_is_found_with_its_file_and_line() {
        let text = "use crate::error::Result;\nuse crate::render::MAX_CURVES;\n";
        assert_eq!(
            check("scene/load.rs", text),
            ["src/scene/load.rs:2: scene -> render"]
        );
        // The same import one layer lower is fine.
        assert!(check("view/api.rs", text).is_empty());
    }

    #[test]
    fn groups_are_split_into_their_items() {
        let text =
            "use crate::{\n    error::Result,\n    maps::{MapSet, MaterialId},\n    scene,\n};\n";
        assert_eq!(
            check("trace/hit.rs", text),
            [
                "src/trace/hit.rs:3: trace -> maps",
                "src/trace/hit.rs:4: trace -> scene"
            ]
        );
        // Names inside a nested group are items of that module, not top-level modules.
        let nested = "use crate::io::{envi::Header, render::X};\n";
        assert!(check("stats/x.rs", nested).is_empty());
    }

    #[test]
    fn full_paths_in_code_count() {
        let text = "fn f() -> usize {\n    let n = crate::render::MAX_CURVES;\n    n\n}\n";
        assert_eq!(
            check("project/frame.rs", text),
            ["src/project/frame.rs:2: project -> render"]
        );
        let generic = "fn f(h: &crate::trace::Hit) -> Vec<crate::maps::Evaluation> { todo!() }";
        assert_eq!(check("geometry/mesh.rs", generic).len(), 2);
    }

    #[test]
    fn comments_and_strings_are_ignored() {
        let text = r##"
// use crate::render::X;
/// [`X`](crate::render::X)
/* use crate::view::Y; /* nested */ crate::cli::Z */
const S: &str = "crate::render::X";
const R: &str = r#"crate::render::"X""#;
const C: char = '"';
const B: [char; 3] = ['\\', '\'', '\u{22}'];
const RB: &[u8] = br#"crate::render"#;
fn f<'a>(x: &'a str) -> &'a str { x }
use crate::error::Error;
"##;
        assert!(
            check("io/text.rs", text).is_empty(),
            "{:?}",
            check("io/text.rs", text)
        );
        // …but code after a char literal holding a quote is still read.
        let after = "const C: char = '\"'; use crate::render::X;\n";
        assert_eq!(
            check("io/text.rs", after),
            ["src/io/text.rs:1: io -> render"]
        );
    }

    #[test]
    fn super_chains_that_reach_the_crate_root_count() {
        let text = "use super::super::render::X;\nuse super::sibling::Y;\n";
        assert_eq!(
            check("scene/load.rs", text),
            ["src/scene/load.rs:1: scene -> render"]
        );
        // From a nested file, two `super`s stay inside the top-level module.
        assert!(check("io/envi/header.rs", "use super::super::curves::X;").is_empty());
        assert_eq!(
            check("io/envi/header.rs", "use super::super::super::maps::X;"),
            ["src/io/envi/header.rs:1: io -> maps"]
        );
    }

    #[test]
    fn module_paths_of_files() {
        let p = |s: &str| module_path(Path::new(s));
        assert_eq!(p("scene/load.rs").unwrap(), ["scene", "load"]);
        assert_eq!(p("io/envi/mod.rs").unwrap(), ["io", "envi"]);
        assert_eq!(p("error.rs").unwrap(), ["error"]);
        assert_eq!(p("main.rs").unwrap(), ["cli"]);
        assert_eq!(p("lib.rs"), None);
    }
}
