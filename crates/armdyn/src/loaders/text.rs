//! Text helpers shared by the loaders: line numbers from one pass, and the XML nesting check.
//!
//! Both are linear in the size of the text, so that loading stays linear in the file size
//! (a line number per element by rescanning the text would make loading quadratic).

use std::ops::Range;

/// The deepest element nesting a URDF may have (a real URDF nests about 5 deep).
///
/// roxmltree parses elements recursively: without a bound, a few thousand nested elements overflow
/// the stack and kill the process. Deeper documents are refused before parsing.
pub const MAX_XML_DEPTH: usize = 256;

/// The byte offset at which every line starts, found in one pass; line lookups by binary search.
#[derive(Debug, Clone)]
pub(crate) struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    /// Indexes the line starts of `text` (O(len)).
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(k, _)| k + 1));
        Self { starts }
    }

    /// The 1-based line of byte `offset` (O(log lines)).
    pub fn line(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset)
    }

    /// The 1-based line at which `span` starts.
    pub fn line_of(&self, span: Range<usize>) -> usize {
        self.line(span.start)
    }
}

/// The markup that holds no element, by how it opens and closes, in the order it is tried
/// (`<!--` before `<!`): comments, CDATA sections, processing instructions, declarations.
const UNNESTED: [(&[u8], &[u8]); 4] =
    [(b"<!--", b"-->"), (b"<![CDATA[", b"]]>"), (b"<?", b"?>"), (b"<!", b">")];

/// Checks that no element of the XML `text` nests deeper than [`MAX_XML_DEPTH`], in one linear
/// pass over the tags; returns the 1-based line of the first element past the limit.
///
/// Comments, CDATA sections, processing instructions and declarations (`<!DOCTYPE ..>`) are
/// skipped, attribute values are skipped whole (they may hold `>`), and self-closing tags do
/// not nest. Malformed markup is left to the parser, which reports it with its line.
pub(crate) fn check_xml_depth(text: &str) -> Result<(), usize> {
    let b = text.as_bytes();
    let n = b.len();
    let mut k = 0;
    let mut line = 1;
    let mut depth = 0usize;
    // Advances k to just past `end`, counting lines; to the end of the text if `end` is absent.
    let skip_past = |k: &mut usize, line: &mut usize, end: &[u8]| {
        while *k < n {
            if b[*k..].starts_with(end) {
                *k += end.len();
                return;
            }
            if b[*k] == b'\n' {
                *line += 1;
            }
            *k += 1;
        }
    };
    while k < n {
        match b[k] {
            b'\n' => {
                line += 1;
                k += 1;
            }
            b'<' => {
                let rest = &b[k..];
                if let Some((open, close)) = UNNESTED.iter().find(|(open, _)| rest.starts_with(open)) {
                    k += open.len();
                    skip_past(&mut k, &mut line, close);
                } else if rest.starts_with(b"</") {
                    k += 2;
                    depth = depth.saturating_sub(1);
                    skip_past(&mut k, &mut line, b">");
                } else {
                    let tag_line = line;
                    k += 1;
                    // The tag's end, skipping quoted attribute values.
                    let mut self_closing = false;
                    while k < n {
                        match b[k] {
                            q @ (b'"' | b'\'') => {
                                k += 1;
                                skip_past(&mut k, &mut line, &[q]);
                                continue;
                            }
                            b'>' => {
                                self_closing = k > 0 && b[k - 1] == b'/';
                                k += 1;
                                break;
                            }
                            b'\n' => line += 1,
                            _ => {}
                        }
                        k += 1;
                    }
                    if !self_closing {
                        depth += 1;
                        if depth > MAX_XML_DEPTH {
                            return Err(tag_line);
                        }
                    }
                }
            }
            _ => k += 1,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_from_one_pass() {
        let idx = LineIndex::new("a\nbc\n\nd");
        assert_eq!([0, 1, 2, 4, 5, 6].map(|k| idx.line(k)), [1, 1, 2, 2, 3, 4]);
    }

    #[test]
    fn depth_counts_elements_only() {
        let deep = |n: usize| "<a>".repeat(n) + &"</a>".repeat(n);
        assert!(check_xml_depth(&deep(MAX_XML_DEPTH)).is_ok());
        assert_eq!(check_xml_depth(&deep(MAX_XML_DEPTH + 1)), Err(1));
        // Self-closing tags, comments, CDATA, processing instructions and quoted '>' do not nest.
        let flat = "<?xml version=\"1.0\"?><!-- <a> <b> --><r>".to_string()
            + &"<x v=\"a>b\" w='<c>'/><![CDATA[<a><a>]]><?pi <a> ?>".repeat(1000)
            + "</r>";
        assert!(check_xml_depth(&flat).is_ok());
        let late = "\n".repeat(3) + &deep(MAX_XML_DEPTH + 1);
        assert_eq!(check_xml_depth(&late), Err(4));
    }
}
