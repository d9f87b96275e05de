//! The `<maplist>` of a DIRSIG scene file (XML): its `<materialmap>` and `<texturemap>` entries
//! with their projectors, LUTs, bandpasses and image paths, each with the line it stands on.
//! Elements mottle cannot carry are collected as notes (`docs/dirsig.md` lists them all).
//!
//! ```xml
//! <scene>
//!   <mapdirectory>$SCENE_DIR/maps</mapdirectory>
//!   <maplist>
//!     <materialmap name="landcover" enabled="true" mixing="false">
//!       <matidlist><matid>1</matid></matidlist>
//!       <projector origin="cartesian" flipx="false" flipy="false" extendx="mirror" extendy="mirror">
//!         <uvprojector/>
//!       </projector>
//!       <dcmatlut><entry><dc>28</dc><matid>11</matid></entry></dcmatlut>
//!       <image><filename>material_map.pgm</filename></image>
//!     </materialmap>
//!   </maplist>
//! </scene>
//! ```

use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

use super::projector::{ProjectorKind, ProjectorOptions, boolean, numbers, projector_config};
use crate::error::{Error, Result};
use crate::project::ProjectorConfig;

/// What the DIRSIG map does, by kind.
#[derive(Debug, Clone, PartialEq)]
pub enum MapKind {
    /// `<materialmap>`: exact DC → material ID pairs of `<dcmatlut>`, and its `mixing` flag.
    Material {
        mixing: bool,
        /// (DC, material ID, line) in file order.
        lut: Vec<(i64, i64, usize)>,
        image: PathBuf,
    },
    /// `<texturemap>`: one image per `<band>` with its bandpass in µm.
    Texture { bands: Vec<TextureBand> },
}

/// One `<band>` of a texture map.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureBand {
    pub min_um: f64,
    pub max_um: f64,
    pub image: PathBuf,
}

/// One map of the `<maplist>`.
#[derive(Debug, Clone, PartialEq)]
pub struct DirsigMap {
    /// The `name` attribute, if any.
    pub name: Option<String>,
    pub line: usize,
    /// `enabled` (default true).
    pub enabled: bool,
    /// `<matidlist>`: the material IDs the map applies to, with their lines.
    pub matids: Vec<(i64, usize)>,
    pub projector: ProjectorConfig,
    pub kind: MapKind,
}

/// The maps of a scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneMaps {
    pub path: PathBuf,
    pub maps: Vec<DirsigMap>,
    /// The `<mapdirectory>` as resolved (image paths are relative to it).
    pub map_directory: PathBuf,
    pub not_carried: Vec<String>,
}

impl SceneMaps {
    pub fn read(path: &Path) -> Result<SceneMaps> {
        let text = crate::io::text::read_text(path)?;
        SceneMaps::parse(&text, path)
    }

    /// Parse scene-file text; `path` names it in messages and gives `$SCENE_DIR`.
    pub fn parse(text: &str, path: &Path) -> Result<SceneMaps> {
        let doc = Document::parse(text).map_err(|e| {
            Error::parse(
                path,
                Some(e.pos().row as usize),
                format!("not well-formed XML: {e}"),
            )
        })?;
        let p = Parser { doc: &doc, path };
        let scene_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let map_directory = match p.descendant(doc.root(), "mapdirectory") {
            None => scene_dir.clone(),
            Some(n) => {
                let t = p.text(n)?;
                scene_dir.join(expand_scene_dir(t, &scene_dir))
            }
        };
        let mut out = SceneMaps {
            path: path.to_path_buf(),
            maps: Vec::new(),
            map_directory,
            not_carried: Vec::new(),
        };
        let Some(list) = p.descendant(doc.root(), "maplist") else {
            return Err(Error::parse(
                path,
                None,
                "no <maplist> element: expected a DIRSIG scene file with a map list",
            ));
        };
        for node in list.children().filter(Node::is_element) {
            match node.tag_name().name() {
                "materialmap" | "texturemap" => {
                    let map = p.map(node, &out.map_directory, &mut out.not_carried)?;
                    out.maps.push(map);
                }
                other => out.not_carried.push(format!(
                    "{}:{}: <{other}> (mottle converts material and texture maps only)",
                    path.display(),
                    p.line(node)
                )),
            }
        }
        // Everything of the scene file outside the map list is geometry, sensors or
        // radiometry: said once, so that nothing is dropped silently.
        for node in doc.root_element().children().filter(Node::is_element) {
            let name = node.tag_name().name();
            if !["maplist", "mapdirectory"].contains(&name) {
                out.not_carried.push(format!(
                    "{}:{}: <{name}> (only the map list and the map directory are read; geometry lists, GDB files and bundles are not converted)",
                    path.display(),
                    p.line(node)
                ));
            }
        }
        Ok(out)
    }
}

/// `$SCENE_DIR` replaced by the scene file's folder.
fn expand_scene_dir(text: &str, scene_dir: &Path) -> PathBuf {
    let dir = if scene_dir.as_os_str().is_empty() {
        ".".to_string()
    } else {
        scene_dir.display().to_string()
    };
    PathBuf::from(
        text.replace("$SCENE_DIR", &dir)
            .replace("${SCENE_DIR}", &dir),
    )
}

struct Parser<'a, 'input> {
    doc: &'a Document<'input>,
    path: &'a Path,
}

impl<'a, 'input> Parser<'a, 'input> {
    fn line(&self, n: Node) -> usize {
        self.doc.text_pos_at(n.range().start).row as usize
    }

    fn err(&self, n: Node, msg: String) -> Error {
        Error::parse(self.path, Some(self.line(n)), msg)
    }

    fn descendant(&self, n: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
        n.descendants()
            .find(|c| c.is_element() && c.tag_name().name() == name)
    }

    fn child(&self, n: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
        n.children()
            .find(|c| c.is_element() && c.tag_name().name() == name)
    }

    fn required(&self, n: Node<'a, 'input>, name: &str) -> Result<Node<'a, 'input>> {
        self.child(n, name)
            .ok_or_else(|| self.err(n, format!("<{}> has no <{name}>", n.tag_name().name())))
    }

    fn text(&self, n: Node<'a, 'input>) -> Result<&'a str> {
        match n.text().map(str::trim) {
            Some(t) if !t.is_empty() => Ok(t),
            _ => Err(self.err(n, format!("<{}> is empty", n.tag_name().name()))),
        }
    }

    fn integer(&self, n: Node) -> Result<i64> {
        let t = self.text(n)?;
        t.parse().map_err(|_| {
            self.err(
                n,
                format!(
                    "<{}>{t}</{}>: expected an integer",
                    n.tag_name().name(),
                    n.tag_name().name()
                ),
            )
        })
    }

    fn number(&self, n: Node) -> Result<f64> {
        let t = self.text(n)?;
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                self.err(
                    n,
                    format!(
                        "<{}>{t}</{}>: expected a number",
                        n.tag_name().name(),
                        n.tag_name().name()
                    ),
                )
            })
    }

    /// `<image><filename>…</filename></image>` below `n`, resolved against the map directory.
    fn image(&self, n: Node<'a, 'input>, map_dir: &Path) -> Result<PathBuf> {
        let image = self.required(n, "image")?;
        let f = self.required(image, "filename")?;
        let scene_dir = self.path.parent().unwrap_or(Path::new(""));
        Ok(map_dir.join(expand_scene_dir(self.text(f)?, scene_dir)))
    }

    fn map(
        &self,
        node: Node<'a, 'input>,
        map_dir: &Path,
        not_carried: &mut Vec<String>,
    ) -> Result<DirsigMap> {
        let tag = node.tag_name().name();
        let enabled = boolean("enabled", node.attribute("enabled"))
            .map(|b| b || node.attribute("enabled").is_none())
            .map_err(|m| self.err(node, format!("<{tag}>: {m}")))?;
        let matids = self
            .required(node, "matidlist")?
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "matid")
            .map(|m| Ok((self.integer(m)?, self.line(m))))
            .collect::<Result<Vec<_>>>()?;
        if matids.is_empty() {
            return Err(self.err(
                node,
                format!("<{tag}>: <matidlist> lists no <matid>: the map would apply to nothing"),
            ));
        }
        let projector = self.projector(self.required(node, "projector")?)?;
        let known: &[&str] = match tag {
            "materialmap" => &["matidlist", "projector", "dcmatlut", "image"],
            _ => &["matidlist", "projector", "bandlist"],
        };
        for c in node.children().filter(Node::is_element) {
            if !known.contains(&c.tag_name().name()) {
                not_carried.push(format!(
                    "{}:{}: <{}> inside <{tag}>",
                    self.path.display(),
                    self.line(c),
                    c.tag_name().name()
                ));
            }
        }
        let kind = if tag == "materialmap" {
            let mixing = boolean("mixing", node.attribute("mixing"))
                .map_err(|m| self.err(node, format!("<{tag}>: {m}")))?;
            let lut_node = self.required(node, "dcmatlut")?;
            let mut lut = Vec::new();
            for e in lut_node
                .children()
                .filter(|c| c.is_element() && c.tag_name().name() == "entry")
            {
                let dc = self.integer(self.required(e, "dc")?)?;
                let id = self.integer(self.required(e, "matid")?)?;
                if let Some(&(_, _, prev)) = lut.iter().find(|(d, _, _)| *d == dc) {
                    return Err(self.err(
                        e,
                        format!("<dcmatlut>: DC {dc} is listed twice (first at line {prev})"),
                    ));
                }
                lut.push((dc, id, self.line(e)));
            }
            if lut.is_empty() {
                return Err(self.err(lut_node, "<dcmatlut> has no <entry>".to_string()));
            }
            MapKind::Material {
                mixing,
                lut,
                image: self.image(node, map_dir)?,
            }
        } else {
            let list = self.required(node, "bandlist")?;
            let mut bands = Vec::new();
            for b in list
                .children()
                .filter(|c| c.is_element() && c.tag_name().name() == "band")
            {
                let bp = self.required(b, "bandpass")?;
                let min_um = self.number(self.required(bp, "min")?)?;
                let max_um = self.number(self.required(bp, "max")?)?;
                if !(min_um > 0.0 && max_um > min_um) {
                    return Err(self.err(
                        bp,
                        format!("<bandpass> {min_um}–{max_um} µm: expected 0 < min < max"),
                    ));
                }
                bands.push(TextureBand {
                    min_um,
                    max_um,
                    image: self.image(b, map_dir)?,
                });
            }
            if bands.is_empty() {
                return Err(self.err(list, "<bandlist> has no <band>".to_string()));
            }
            MapKind::Texture { bands }
        };
        Ok(DirsigMap {
            name: node.attribute("name").map(str::to_string),
            line: self.line(node),
            enabled,
            matids,
            projector,
            kind,
        })
    }

    /// `<projector origin flipx flipy extendx extendy>` around `<uvprojector/>` or
    /// `<drapeprojector>` (`<insertpoint>` and `<gsd>`).
    fn projector(&self, n: Node<'a, 'input>) -> Result<ProjectorConfig> {
        let inner = n.children().find(Node::is_element).ok_or_else(|| {
            self.err(
                n,
                "<projector> is empty: expected <uvprojector/> or <drapeprojector>".to_string(),
            )
        })?;
        let kind = match inner.tag_name().name() {
            "uvprojector" => ProjectorKind::Uv,
            "drapeprojector" | "tileprojector" => {
                let ip = self.required(inner, "insertpoint")?;
                let insert = match self.child(ip, "point") {
                    Some(pt) => self.xyz(pt)?,
                    None if self.child(ip, "x").is_some() => self.xyz(ip)?,
                    None => numbers(self.text(ip)?)
                        .map_err(|m| self.err(ip, format!("<insertpoint>: {m}")))?,
                };
                let g = self.required(inner, "gsd")?;
                let gsd = if self.child(g, "x").is_some() {
                    vec![
                        self.number(self.required(g, "x")?)?,
                        self.number(self.required(g, "y")?)?,
                    ]
                } else {
                    numbers(self.text(g)?).map_err(|m| self.err(g, format!("<gsd>: {m}")))?
                };
                ProjectorKind::Drape { insert, gsd }
            }
            other => {
                return Err(self.err(
                    inner,
                    format!(
                        "<projector> holds <{other}>: expected <uvprojector/> or <drapeprojector>"
                    ),
                ));
            }
        };
        let options = ProjectorOptions {
            origin: n.attribute("origin"),
            flip_x: n.attribute("flipx"),
            flip_y: n.attribute("flipy"),
            extend_x: n.attribute("extendx"),
            extend_y: n.attribute("extendy"),
        };
        projector_config(kind, &options).map_err(|m| self.err(n, format!("<projector>: {m}")))
    }

    /// `<x>`, `<y>` and optional `<z>` children.
    fn xyz(&self, n: Node<'a, 'input>) -> Result<Vec<f64>> {
        let mut v = vec![
            self.number(self.required(n, "x")?)?,
            self.number(self.required(n, "y")?)?,
        ];
        if let Some(z) = self.child(n, "z") {
            v.push(self.number(z)?);
        }
        Ok(v)
    }
}
