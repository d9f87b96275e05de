//! The DIRSIG tag-value text format of material databases (`.mat`): `TAG = value` lines and
//! `SECTION {` … `}` blocks, nested to any depth.
//!
//! ```text
//! MATERIAL_ENTRY {
//!     ID   = 2
//!     NAME = water
//!     SURFACE_PROPERTIES {
//!         EMISSIVITY_PROP {
//!             FILENAME = emissivity/muddy_water.ems
//!         }
//!     }
//! }
//! ```
//!
//! The opening brace ends the line of its section name; the closing brace stands on a line of
//! its own. `SECTION { }` on one line is an empty section. Lines starting with `#` are comments.
//! Written by hand: the format is small, has no published grammar and no crate reads it.

use std::path::Path;

use crate::error::{Error, Result};

/// One item of a section: a tag with its value, or a nested section.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Tag(Tag),
    Section(Section),
}

/// `NAME = value` (the value trimmed, possibly empty).
#[derive(Debug, Clone, PartialEq)]
pub struct Tag {
    pub name: String,
    pub value: String,
    /// 1-based line.
    pub line: usize,
}

/// `NAME { … }`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    pub name: String,
    /// 1-based line of the opening brace.
    pub line: usize,
    pub items: Vec<Item>,
}

impl Section {
    /// The first tag called `name` (tags are matched case-insensitively, as DIRSIG does).
    pub fn tag(&self, name: &str) -> Option<&Tag> {
        self.items.iter().find_map(|i| match i {
            Item::Tag(t) if t.name.eq_ignore_ascii_case(name) => Some(t),
            _ => None,
        })
    }

    /// The first nested section called `name`.
    pub fn section(&self, name: &str) -> Option<&Section> {
        self.sections().find(|s| s.name.eq_ignore_ascii_case(name))
    }

    /// Every nested section, in file order.
    pub fn sections(&self) -> impl Iterator<Item = &Section> {
        self.items.iter().filter_map(|i| match i {
            Item::Section(s) => Some(s),
            _ => None,
        })
    }
}

/// Parse tag-value text into its top-level section (named after nothing, line 0); `path` names
/// the file in messages.
pub fn parse_tag_value(text: &str, path: &Path) -> Result<Section> {
    // The stack of open sections; the bottom one is the file itself.
    let mut stack = vec![Section::default()];
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let err = |msg: String| Error::parse(path, Some(line), msg);
        if l == "}" {
            if stack.len() == 1 {
                return Err(err("`}` closes no open section".to_string()));
            }
            let done = stack.pop().expect("checked above");
            push(&mut stack, Item::Section(done));
        } else if let Some(head) = l.strip_suffix('{').or_else(|| {
            l.strip_suffix('}')
                .and_then(|h| h.trim_end().strip_suffix('{'))
        }) {
            let name = head.trim();
            check_name(name).map_err(|m| err(format!("section `{l}`: {m}")))?;
            let section = Section {
                name: name.to_string(),
                line,
                items: Vec::new(),
            };
            if l.ends_with('}') {
                push(&mut stack, Item::Section(section));
            } else {
                stack.push(section);
            }
        } else if let Some((name, value)) = l.split_once('=') {
            let name = name.trim();
            check_name(name).map_err(|m| err(format!("`{l}`: {m}")))?;
            push(
                &mut stack,
                Item::Tag(Tag {
                    name: name.to_string(),
                    value: value.trim().to_string(),
                    line,
                }),
            );
        } else {
            return Err(err(format!(
                "`{l}`: expected `TAG = value`, `SECTION {{` or `}}`"
            )));
        }
    }
    if stack.len() > 1 {
        let open = stack.last().expect("more than one");
        return Err(Error::parse(
            path,
            Some(open.line),
            format!(
                "section `{}` is never closed: expected a `}}` line before the end of the file",
                open.name
            ),
        ));
    }
    Ok(stack.pop().expect("the file section"))
}

fn push(stack: &mut [Section], item: Item) {
    stack.last_mut().expect("never empty").items.push(item);
}

fn check_name(name: &str) -> std::result::Result<(), String> {
    if name.is_empty() {
        return Err("the name is empty".to_string());
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '.' || *c == '-'))
    {
        return Err(format!(
            "'{c}' in the name `{name}`: expected letters, digits and underscores"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(t: &str) -> Result<Section> {
        parse_tag_value(t, Path::new("m.mat"))
    }

    #[test]
    fn nested_sections_tags_and_lines() {
        let s =
            p("# c\nA {\n  ID = 2\n  B { }\n  C {\n    F = x y.ems\n  }\n}\nTOP = 1\n").unwrap();
        let a = s.section("a").unwrap();
        assert_eq!(a.line, 2);
        assert_eq!(a.tag("id").unwrap().value, "2");
        assert_eq!(a.tag("ID").unwrap().line, 3);
        assert!(a.section("B").unwrap().items.is_empty());
        let f = a.section("C").unwrap().tag("F").unwrap();
        assert_eq!((f.value.as_str(), f.line), ("x y.ems", 6));
        assert_eq!(s.tag("TOP").unwrap().value, "1");
    }

    #[test]
    fn errors_name_the_line() {
        let e = p("A {\n  ID = 2\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "m.mat:1: section `A` is never closed: expected a `}` line before the end of the file"
        );
        let e = p("A {\n}\n}\n").unwrap_err().to_string();
        assert_eq!(e, "m.mat:3: `}` closes no open section");
        let e = p("A {\n  just words\n}\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "m.mat:2: `just words`: expected `TAG = value`, `SECTION {` or `}`"
        );
        let e = p("= 3\n").unwrap_err().to_string();
        assert_eq!(e, "m.mat:1: `= 3`: the name is empty");
    }
}
