//! The MJCF text as an owned element tree, with every `<include>` replaced by the children of the
//! included file's `<mujoco>` element (MuJoCo's rule; paths relative to the main file's folder),
//! each element remembering its file and line.

use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

use super::super::text::{check_xml_depth, LineIndex, MAX_XML_DEPTH};
use crate::error::{Error, Format, MjcfElement, MjcfProblem, ParseCause, Result};

/// The most elements a model may have, counting included files (bounds memory and time).
pub(crate) const MAX_ELEMENTS: usize = 1_000_000;

/// One element: tag, attributes in document order, children, and where it was written.
#[derive(Clone, Debug)]
pub(crate) struct El {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<El>,
    /// Index of its file in [`Tree::files`].
    pub file: usize,
    /// 1-based line.
    pub line: usize,
}

impl El {
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }
    /// The child elements with tag `tag`.
    pub fn each<'a>(&'a self, tag: &'a str) -> impl Iterator<Item = &'a El> + 'a {
        self.children.iter().filter(move |c| c.tag == tag)
    }
}

/// How included files are read: from the file system relative to a folder, or from memory (for
/// tests and the fuzzer).
pub enum Includes<'a> {
    /// Relative to this folder (the main file's).
    Folder(PathBuf),
    /// No file system: every `<include>` is an error.
    None,
    /// In-memory files by name.
    Memory(&'a [(&'a str, &'a str)]),
}

/// The whole model: the root `<mujoco>` element and the names of the files it was read from.
pub(crate) struct Tree {
    pub root: El,
    pub files: Vec<String>,
}

struct Reader<'a> {
    includes: &'a Includes<'a>,
    files: Vec<String>,
    /// The files being read, outermost first (for cycles).
    stack: Vec<String>,
    /// Every file included so far, by the path it was read from.
    seen: Vec<String>,
    elements: usize,
}

/// Parses `text` (named `source`) and every file it includes.
pub(crate) fn read(text: &str, source: &str, includes: &Includes) -> Result<Tree> {
    let mut r = Reader { includes, files: Vec::new(), stack: Vec::new(), seen: Vec::new(), elements: 0 };
    let root = r.document(text, source, 0)?;
    if root.tag != "mujoco" {
        let element = MjcfElement { tag: root.tag.clone(), name: None, body: None };
        let problem = MjcfProblem::RootElement { found: root.tag.clone() };
        return Err(Error::parse(source, Some(root.line), ParseCause::Mjcf { element, problem }));
    }
    Ok(Tree { root, files: r.files })
}

impl Reader<'_> {
    /// Parses one file into its root element (includes expanded), at nesting `depth`.
    fn document(&mut self, text: &str, source: &str, depth: usize) -> Result<El> {
        check_xml_depth(text).map_err(|line| {
            Error::parse(source, Some(line), ParseCause::XmlTooDeep { limit: MAX_XML_DEPTH })
        })?;
        let doc = Document::parse(text).map_err(|e| {
            let cause = ParseCause::Syntax { format: Format::Xml, detail: e.to_string() };
            Error::parse(source, Some(e.pos().row as usize), cause)
        })?;
        let file = self.files.len();
        self.files.push(source.to_string());
        self.stack.push(source.to_string());
        let index = LineIndex::new(text);
        let root = self.element(doc.root_element(), file, &index, depth)?;
        self.stack.pop();
        Ok(root)
    }

    fn element(&mut self, node: Node, file: usize, index: &LineIndex, depth: usize) -> Result<El> {
        let line = index.line(node.range().start);
        let tag = node.tag_name().name().to_string();
        self.count(file, line, &tag, depth)?;
        let attrs = node.attributes().map(|a| (a.name().to_string(), a.value().to_string())).collect();
        let mut el = El { tag, attrs, children: Vec::new(), file, line };
        for c in node.children().filter(Node::is_element) {
            if c.tag_name().name() == "include" {
                let inc = self.element(c, file, index, depth + 1)?;
                let root = self.include(&inc, depth + 1)?;
                el.children.extend(root.children);
            } else {
                el.children.push(self.element(c, file, index, depth + 1)?);
            }
        }
        Ok(el)
    }

    fn count(&mut self, file: usize, line: usize, tag: &str, depth: usize) -> Result<()> {
        self.elements += 1;
        let (what, limit) = if depth > MAX_XML_DEPTH {
            ("levels of nesting", MAX_XML_DEPTH)
        } else if self.elements > MAX_ELEMENTS {
            ("elements", MAX_ELEMENTS)
        } else {
            return Ok(());
        };
        let element = MjcfElement { tag: tag.into(), name: None, body: None };
        let problem = MjcfProblem::TooLarge { what, limit };
        Err(Error::parse(&self.files[file], Some(line), ParseCause::Mjcf { element, problem }))
    }

    /// Reads the file an `<include>` names and returns its root element.
    fn include(&mut self, inc: &El, depth: usize) -> Result<El> {
        let here = self.files[inc.file].clone();
        let bad = |problem| {
            let element =
                MjcfElement { tag: "include".into(), name: inc.attr("file").map(Into::into), body: None };
            Error::parse(&here, Some(inc.line), ParseCause::Mjcf { element, problem })
        };
        let Some(name) = inc.attr("file") else { return Err(bad(MjcfProblem::IncludeWithoutFile)) };
        let (path, text) = match self.includes {
            Includes::None => return Err(bad(MjcfProblem::IncludeWithoutFolder { file: name.into() })),
            Includes::Folder(dir) => {
                let path = dir.join(name);
                let shown = path.display().to_string();
                (shown, None)
            }
            Includes::Memory(files) => match files.iter().find(|(n, _)| *n == name) {
                Some((n, t)) => (n.to_string(), Some(t.to_string())),
                None => {
                    return Err(bad(MjcfProblem::IncludeUnreadable {
                        path: name.into(),
                        message: "no such file".into(),
                    }))
                }
            },
        };
        let key = canonical(&path);
        if let Some(k) = self.stack.iter().position(|f| canonical(f) == key) {
            let mut chain: Vec<String> = self.stack[k..].to_vec();
            chain.push(path.clone());
            return Err(bad(MjcfProblem::IncludeCycle { chain }));
        }
        if self.seen.contains(&key) {
            return Err(bad(MjcfProblem::IncludedTwice { file: path }));
        }
        self.seen.push(key);
        let text = match text {
            Some(t) => t,
            None => std::fs::read_to_string(&path).map_err(|e| {
                bad(MjcfProblem::IncludeUnreadable { path: path.clone(), message: e.to_string() })
            })?,
        };
        let root = self.document(&text, &path, depth)?;
        if root.tag != "mujoco" {
            let element = MjcfElement { tag: root.tag.clone(), name: None, body: None };
            let problem = MjcfProblem::RootElement { found: root.tag.clone() };
            return Err(Error::parse(&path, Some(root.line), ParseCause::Mjcf { element, problem }));
        }
        Ok(root)
    }
}

/// A path as one key per file: canonical where the file exists, else as written.
fn canonical(path: &str) -> String {
    std::fs::canonicalize(Path::new(path)).map(|p| p.display().to_string()).unwrap_or_else(|_| path.into())
}
