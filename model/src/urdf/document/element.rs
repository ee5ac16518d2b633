//! Reading the elements and attributes inside one named `<link>` or `<joint>`, each error a
//! [`ModelError::BadValue`] naming the file, that link or joint, the element, the attribute and
//! the line: ``joint `j3`: <origin xyz="1 2">: needs 3 numbers, got 2 (line 12)``.

use crate::ModelError;
use roxmltree::Node;
use std::fmt::Display;
use std::path::Path;

/// The named link or joint whose elements are being read, for errors.
pub(super) struct Owner<'a> {
    path: &'a Path,
    element: &'static str,
    pub name: &'a str,
}

/// The line (from 1) where `node` starts.
pub(super) fn line(node: Node) -> u32 {
    node.document().text_pos_at(node.range().start).row
}

impl<'a> Owner<'a> {
    pub fn new(path: &'a Path, element: &'static str, name: &'a str) -> Self {
        Self {
            path,
            element,
            name,
        }
    }

    /// `what` is wrong with `node` (an element of this link or joint).
    pub fn error(&self, node: Node, what: impl Display) -> ModelError {
        ModelError::BadValue {
            path: self.path.to_path_buf(),
            element: self.element,
            name: self.name.to_string(),
            what: format!("{what} (line {})", line(node)),
        }
    }

    /// The one child element of `parent` named `tag`, if any; two are an error.
    pub fn child<'i>(
        &self,
        parent: Node<'i, 'i>,
        tag: &str,
    ) -> Result<Option<Node<'i, 'i>>, ModelError> {
        let mut found = parent
            .children()
            .filter(|n| n.is_element() && n.tag_name().name() == tag);
        let first = found.next();
        match found.next() {
            Some(second) => Err(self.error(second, format!("more than one <{tag}>"))),
            None => Ok(first),
        }
    }

    /// The one child element of `parent` named `tag`.
    pub fn required_child<'i>(
        &self,
        parent: Node<'i, 'i>,
        tag: &str,
    ) -> Result<Node<'i, 'i>, ModelError> {
        self.child(parent, tag)?.ok_or_else(|| {
            self.error(
                parent,
                format!("<{}> needs a <{tag}> element", parent.tag_name().name()),
            )
        })
    }

    /// The attribute `name` of `node`, which must have it.
    pub fn attribute<'i>(&self, node: Node<'i, 'i>, name: &str) -> Result<&'i str, ModelError> {
        node.attribute(name).ok_or_else(|| self.missing(node, name))
    }

    fn missing(&self, node: Node, name: &str) -> ModelError {
        self.error(
            node,
            format!("<{}> needs a `{name}` attribute", node.tag_name().name()),
        )
    }

    /// The number in attribute `name` of `node`, if it has the attribute.
    pub fn number(&self, node: Node, name: &str) -> Result<Option<f64>, ModelError> {
        let Some(text) = node.attribute(name) else {
            return Ok(None);
        };
        text.trim()
            .parse::<f64>()
            .map(Some)
            .map_err(|_| self.error(node, format!("{}: not a number", quote(node, name, text))))
    }

    /// The number in attribute `name` of `node`, which must have it.
    pub fn required_number(&self, node: Node, name: &str) -> Result<f64, ModelError> {
        self.number(node, name)?
            .ok_or_else(|| self.missing(node, name))
    }

    /// The three numbers in attribute `name` of `node`, if it has the attribute.
    pub fn vec3(&self, node: Node, name: &str) -> Result<Option<[f64; 3]>, ModelError> {
        let Some(text) = node.attribute(name) else {
            return Ok(None);
        };
        let mut v = [0.0; 3];
        let mut n = 0;
        for word in text.split_whitespace() {
            let x = word.parse::<f64>().map_err(|_| {
                self.error(
                    node,
                    format!("{}: `{word}` is not a number", quote(node, name, text)),
                )
            })?;
            if let Some(slot) = v.get_mut(n) {
                *slot = x;
            }
            n += 1;
        }
        if n != 3 {
            return Err(self.error(
                node,
                format!("{}: needs 3 numbers, got {n}", quote(node, name, text)),
            ));
        }
        Ok(Some(v))
    }

    /// The three numbers in attribute `name` of `node`, which must have it.
    pub fn required_vec3(&self, node: Node, name: &str) -> Result<[f64; 3], ModelError> {
        self.vec3(node, name)?
            .ok_or_else(|| self.missing(node, name))
    }
}

/// `<tag name="text">`, the attribute at fault as the file has it.
fn quote(node: Node, name: &str, text: &str) -> String {
    format!("<{} {name}=\"{text}\">", node.tag_name().name())
}
