//! The page's markup helpers that its parts share: HTML escaping and the element ids of
//! groups and rows (the page, the charts and the motion panels link to them).

use super::Group;
use super::model::Row;

/// Escapes text for HTML content and attribute values.
#[must_use]
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The element id of a group's section.
#[must_use]
pub fn group_id(group: Group) -> String {
    format!(
        "group-{}",
        crate::image_io::file_stem(&format!("{group:?}"))
    )
}

/// The element id of a row.
#[must_use]
pub fn row_id(row: &Row) -> String {
    format!("row-{}", crate::image_io::file_stem(&row.name))
}
