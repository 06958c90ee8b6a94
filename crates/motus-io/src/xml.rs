//! XML documents as OpenSim writes them, parsed with `roxmltree`.
//!
//! OpenSim serialises nested C++ classes with their scope in the element name
//! (`<HuntCrossleyForce::ContactParameters>`), which is not a well-formed XML name (a colon
//! introduces a namespace prefix). Such names are read as if the `::` were `..`, a
//! sequence OpenSim never writes; [`display_name`] gives them back for messages.

use crate::error::IoError;
use roxmltree::Document;
use std::borrow::Cow;
use std::path::Path;

/// `text` with every `::` inside an element name replaced by `..` (same length, so lines and
/// columns in errors are unchanged).
pub fn scoped_names(text: &str) -> Cow<'_, str> {
    if !text.contains("::") {
        return Cow::Borrowed(text);
    }
    let bytes = text.as_bytes();
    let mut out = bytes.to_vec();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'<' {
            let mut j = i + 1;
            if bytes.get(j) == Some(&b'/') {
                j += 1;
            }
            while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || matches!(bytes[j], b'_' | b'-' | b'.' | b':')) {
                if bytes[j] == b':' && bytes.get(j + 1) == Some(&b':') {
                    out[j] = b'.';
                    out[j + 1] = b'.';
                    j += 1;
                }
                j += 1;
            }
            i = j;
        } else {
            i += 1;
        }
    }
    Cow::Owned(String::from_utf8(out).unwrap_or_else(|_| text.to_string()))
}

/// An element name as it was written in the file.
pub fn display_name(name: &str) -> Cow<'_, str> {
    if name.contains("..") {
        Cow::Owned(name.replace("..", "::"))
    } else {
        Cow::Borrowed(name)
    }
}

/// Parses text already passed through [`scoped_names`]; `path` names the file in errors.
pub fn parse<'a>(path: &Path, text: &'a str) -> Result<Document<'a>, IoError> {
    Document::parse(text).map_err(|e| IoError::Parse { path: path.to_path_buf(), line: Some(e.pos().row as usize), message: format!("malformed XML: {e}") })
}
