//! Reading a URDF: links with their collision and visual elements (origin,
//! geometry) and joints, each with the byte range and line it came from, so
//! that errors name a line and the spherized URDF can be written by editing
//! the original text.

use std::ops::Range;
use std::path::{Path, PathBuf};

use super::RobotError;

/// A pose: translation and fixed-axis roll-pitch-yaw (radians).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Translation.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw about the fixed x, y, z axes.
    pub rpy: [f64; 3],
}

impl Pose {
    /// The rotation `Rz(yaw) Ry(pitch) Rx(roll)`, row-major.
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let [r, p, y] = self.rpy;
        let (sr, cr) = r.sin_cos();
        let (sp, cp) = p.sin_cos();
        let (sy, cy) = y.sin_cos();
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    }

    /// `R p + t`.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let m = self.rotation();
        let mut q = self.xyz;
        for (i, qi) in q.iter_mut().enumerate() {
            *qi += m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2];
        }
        q
    }
}

/// The geometry of a collision or visual element.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A mesh file, with its per-axis scale.
    Mesh {
        /// The `filename` attribute as written.
        filename: String,
        /// The `scale` attribute (default `1 1 1`).
        scale: [f64; 3],
    },
    /// A box centred at the origin.
    Box {
        /// Edge lengths.
        size: [f64; 3],
    },
    /// A cylinder along z, centred at the origin.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
    },
    /// A capsule along z (cylinder of `length` plus two half-balls).
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part.
        length: f64,
    },
    /// A ball centred at the origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
}

/// One `<collision>` or `<visual>` element.
#[derive(Clone, Debug)]
pub struct Element {
    /// Its origin (identity if absent).
    pub origin: Pose,
    /// Its geometry.
    pub geometry: Geometry,
    /// 1-based line of the element.
    pub line: u32,
    /// Byte range of the element in the URDF text.
    pub range: Range<usize>,
}

/// One `<link>`.
#[derive(Clone, Debug)]
pub struct Link {
    /// The link's name.
    pub name: String,
    /// 1-based line.
    pub line: u32,
    /// Byte range of the whole `<link>` element.
    pub range: Range<usize>,
    /// Its `<collision>` elements, in order.
    pub collision: Vec<Element>,
    /// Its `<visual>` elements, in order.
    pub visual: Vec<Element>,
}

/// One `<joint>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name.
    pub name: String,
    /// Its type attribute.
    pub kind: String,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// 1-based line.
    pub line: u32,
}

/// A parsed URDF, with its text.
#[derive(Clone, Debug)]
pub struct Urdf {
    /// Where it was read from.
    pub path: PathBuf,
    /// The robot's name.
    pub name: String,
    /// Links in file order.
    pub links: Vec<Link>,
    /// Joints in file order.
    pub joints: Vec<Joint>,
    /// The file's text, unchanged.
    pub text: String,
}

impl Urdf {
    /// Reads and parses a URDF file.
    pub fn read(path: &Path) -> Result<Urdf, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|error| RobotError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Urdf::parse(&text, path)
    }

    /// Parses URDF text; `path` names it in errors and resolves relative
    /// mesh paths.
    pub fn parse(text: &str, path: &Path) -> Result<Urdf, RobotError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| {
            let pos = e.pos();
            RobotError::Xml {
                path: path.to_path_buf(),
                line: pos.row,
                column: pos.col,
                message: e.to_string(),
            }
        })?;
        let root = doc.root_element();
        let ctx = Ctx { doc: &doc, path };
        if root.tag_name().name() != "robot" {
            return Err(ctx.bad(root, "the root element is not <robot>"));
        }
        let name = root.attribute("name").unwrap_or("robot").to_string();
        let mut links = Vec::new();
        let mut joints = Vec::new();
        for node in root.children().filter(|n| n.is_element()) {
            match node.tag_name().name() {
                "link" => links.push(ctx.link(node)?),
                "joint" => joints.push(ctx.joint(node)?),
                _ => {}
            }
        }
        for (i, l) in links.iter().enumerate() {
            if links[..i].iter().any(|m| m.name == l.name) {
                return Err(RobotError::Urdf {
                    path: path.to_path_buf(),
                    line: l.line,
                    message: format!("link `{}` is defined twice", l.name),
                });
            }
        }
        for j in &joints {
            for (role, link) in [("parent", &j.parent), ("child", &j.child)] {
                if !links.iter().any(|l| &l.name == link) {
                    return Err(RobotError::UnknownLink {
                        path: path.to_path_buf(),
                        line: j.line,
                        joint: j.name.clone(),
                        role,
                        link: link.clone(),
                    });
                }
            }
        }
        Ok(Urdf {
            path: path.to_path_buf(),
            name,
            links,
            joints,
            text: text.to_string(),
        })
    }
}

struct Ctx<'a, 'input> {
    doc: &'a roxmltree::Document<'input>,
    path: &'a Path,
}

impl Ctx<'_, '_> {
    fn line(&self, n: roxmltree::Node) -> u32 {
        self.doc.text_pos_at(n.range().start).row
    }

    fn bad(&self, n: roxmltree::Node, message: impl Into<String>) -> RobotError {
        RobotError::Urdf {
            path: self.path.to_path_buf(),
            line: self.line(n),
            message: message.into(),
        }
    }

    fn attr<'b>(&self, n: roxmltree::Node<'b, '_>, name: &str) -> Result<&'b str, RobotError> {
        n.attribute(name).ok_or_else(|| {
            self.bad(
                n,
                format!("<{}> has no `{name}` attribute", n.tag_name().name()),
            )
        })
    }

    fn numbers<const N: usize>(
        &self,
        n: roxmltree::Node,
        name: &str,
        value: &str,
    ) -> Result<[f64; N], RobotError> {
        let parts: Vec<&str> = value.split_whitespace().collect();
        let mut out = [0.0; N];
        let ok = parts.len() == N
            && parts
                .iter()
                .zip(out.iter_mut())
                .all(|(p, o)| match p.parse::<f64>() {
                    Ok(v) if v.is_finite() => {
                        *o = v;
                        true
                    }
                    _ => false,
                });
        if ok {
            Ok(out)
        } else {
            Err(self.bad(
                n,
                format!(
                    "<{}> attribute `{name}=\"{value}\"` is not {N} finite number{}",
                    n.tag_name().name(),
                    if N == 1 { "" } else { "s" }
                ),
            ))
        }
    }

    fn positive(&self, n: roxmltree::Node, name: &str) -> Result<f64, RobotError> {
        let [v] = self.numbers::<1>(n, name, self.attr(n, name)?)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.bad(
                n,
                format!("<{}> `{name}` must be positive", n.tag_name().name()),
            ))
        }
    }

    fn link(&self, n: roxmltree::Node) -> Result<Link, RobotError> {
        let name = self.attr(n, "name")?.to_string();
        let mut collision = Vec::new();
        let mut visual = Vec::new();
        for c in n.children().filter(|c| c.is_element()) {
            match c.tag_name().name() {
                "collision" => collision.push(self.element(c)?),
                "visual" => visual.push(self.element(c)?),
                _ => {}
            }
        }
        Ok(Link {
            name,
            line: self.line(n),
            range: n.range(),
            collision,
            visual,
        })
    }

    fn element(&self, n: roxmltree::Node) -> Result<Element, RobotError> {
        let mut origin = Pose::default();
        let mut geometry = None;
        for c in n.children().filter(|c| c.is_element()) {
            match c.tag_name().name() {
                "origin" => {
                    if let Some(v) = c.attribute("xyz") {
                        origin.xyz = self.numbers(c, "xyz", v)?;
                    }
                    if let Some(v) = c.attribute("rpy") {
                        origin.rpy = self.numbers(c, "rpy", v)?;
                    }
                }
                "geometry" => geometry = Some(self.geometry(c)?),
                _ => {}
            }
        }
        let geometry = geometry
            .ok_or_else(|| self.bad(n, format!("<{}> has no <geometry>", n.tag_name().name())))?;
        Ok(Element {
            origin,
            geometry,
            line: self.line(n),
            range: n.range(),
        })
    }

    fn geometry(&self, n: roxmltree::Node) -> Result<Geometry, RobotError> {
        let Some(g) = n.children().find(|c| c.is_element()) else {
            return Err(self.bad(n, "<geometry> is empty"));
        };
        Ok(match g.tag_name().name() {
            "mesh" => {
                let filename = self.attr(g, "filename")?.to_string();
                let scale = match g.attribute("scale") {
                    Some(v) => self.numbers(g, "scale", v)?,
                    None => [1.0; 3],
                };
                if scale.contains(&0.0) {
                    return Err(self.bad(g, "<mesh> `scale` has a zero factor"));
                }
                Geometry::Mesh { filename, scale }
            }
            "box" => {
                let size: [f64; 3] = self.numbers(g, "size", self.attr(g, "size")?)?;
                if size.iter().any(|&s| s <= 0.0) {
                    return Err(self.bad(g, "<box> `size` must be positive"));
                }
                Geometry::Box { size }
            }
            "cylinder" => Geometry::Cylinder {
                radius: self.positive(g, "radius")?,
                length: self.positive(g, "length")?,
            },
            "capsule" => Geometry::Capsule {
                radius: self.positive(g, "radius")?,
                length: self.positive(g, "length")?,
            },
            "sphere" => Geometry::Sphere {
                radius: self.positive(g, "radius")?,
            },
            other => return Err(self.bad(g, format!("unknown geometry <{other}>"))),
        })
    }

    fn joint(&self, n: roxmltree::Node) -> Result<Joint, RobotError> {
        let child_link = |tag: &str| -> Result<String, RobotError> {
            let c = n
                .children()
                .find(|c| c.is_element() && c.tag_name().name() == tag)
                .ok_or_else(|| self.bad(n, format!("<joint> has no <{tag}>")))?;
            Ok(self.attr(c, "link")?.to_string())
        };
        Ok(Joint {
            name: self.attr(n, "name")?.to_string(),
            kind: n.attribute("type").unwrap_or("").to_string(),
            parent: child_link("parent")?,
            child: child_link("child")?,
            line: self.line(n),
        })
    }
}
