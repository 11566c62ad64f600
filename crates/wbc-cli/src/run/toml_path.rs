//! Which field a TOML error is about: the key path at a byte offset of the
//! document, worked out from the text around the offset.
//!
//! `toml` reports a deserialisation error with a span and a message; the
//! message names the field for a missing or unknown field, but not for a
//! value of the wrong type, where the span covers the value. This module
//! reads the table header above the span and the key (and inline-table keys)
//! before it on its statement, which is enough for the documents people write
//! by hand: one statement per line, values spanning several lines allowed.

/// The key path at `offset`: the tables that contain it, and the key whose
/// value (or key token) is at the offset, if any.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct KeyPath {
    pub containers: Vec<String>,
    pub key: Option<String>,
    /// Whether the offset is on a table header line.
    pub on_header: bool,
    /// Whether the offset is on the `{` of an inline table.
    pub on_inline_table: bool,
}

impl KeyPath {
    /// The dotted path of the value at the offset.
    pub fn value_path(&self) -> String {
        let mut parts = self.containers.clone();
        parts.extend(self.key.clone());
        parts.join(".")
    }
}

/// Splits a (possibly dotted, possibly quoted) key into its parts.
fn split_key(key: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut current = String::new();
    let mut quote: Option<char> = None;
    for c in key.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => current.push(c),
            (None, '"' | '\'') => quote = Some(c),
            (None, '.') => parts.push(std::mem::take(&mut current)),
            (None, c) if c.is_whitespace() => {}
            (None, c) => current.push(c),
        }
    }
    parts.push(current);
    parts
}

/// The key of a `key = value` statement at the start of `line`, and the byte
/// index just after its `=`.
fn statement_key(line: &str) -> Option<(String, usize)> {
    let trimmed = line.trim_start();
    let first = trimmed.chars().next()?;
    if !(first.is_ascii_alphanumeric() || matches!(first, '_' | '-' | '"' | '\'')) {
        return None;
    }
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '=') => return Some((line[..i].trim().to_string(), i + 1)),
            (None, '#' | '[' | '{') => return None,
            _ => {}
        }
    }
    None
}

/// The path of a table header line (`[a.b]` or `[[a.b]]`).
fn header_path(line: &str) -> Option<Vec<String>> {
    let t = line.trim();
    if !t.starts_with('[') {
        return None;
    }
    let end = t.find(']')?;
    let inner = t[..end].trim_start_matches('[');
    Some(split_key(inner))
}

/// The key path at byte `offset` of `text`.
pub fn key_path_at(text: &str, offset: usize) -> KeyPath {
    let offset = offset.min(text.len());
    let mut lines: Vec<(usize, &str)> = Vec::new();
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        lines.push((start, line));
        start += line.len();
    }
    let at = lines
        .iter()
        .rposition(|&(s, _)| s <= offset)
        .unwrap_or_default();

    let mut path = KeyPath::default();
    if lines.is_empty() {
        // An empty document: nothing is around the offset.
        return path;
    }
    if let Some(&(_, line)) = lines.get(at) {
        if let Some(h) = header_path(line) {
            path.containers = h;
            path.on_header = true;
            return path;
        }
    }
    // The table the offset is in.
    let mut base = Vec::new();
    for &(_, line) in lines[..at.min(lines.len())].iter().rev() {
        if let Some(h) = header_path(line) {
            base = h;
            break;
        }
    }
    // The statement the offset is in: the nearest line above (or at) it that
    // starts with `key =`, with no header in between.
    let mut statement = None;
    for i in (0..=at.min(lines.len().saturating_sub(1))).rev() {
        let (s, line) = lines[i];
        if header_path(line).is_some() {
            break;
        }
        if let Some((key, eq)) = statement_key(line) {
            statement = Some((s, key, s + eq));
            break;
        }
    }
    path.containers = base;
    let Some((line_start, key, value_start)) = statement else {
        return path;
    };
    if offset < value_start {
        // On the key itself (an unknown field is reported there).
        let key_start =
            line_start + (text[line_start..].len() - text[line_start..].trim_start().len());
        if offset <= key_start {
            return path;
        }
    }
    let mut parts = split_key(&key);
    let last = parts.pop();
    path.containers.extend(parts);
    path.key = last;
    if offset < value_start {
        return path;
    }

    // Walk the value up to the offset: inline tables open containers, and
    // `k =` inside them sets the key at that depth.
    let value = &text[value_start..offset];
    // One entry per open bracket: for `{`, the container key pushed.
    let mut open: Vec<Option<usize>> = Vec::new();
    let mut quote: Option<char> = None;
    let mut token = String::new();
    for c in value.chars() {
        if let Some(q) = quote {
            if c == q {
                quote = None;
            } else {
                token.push(c);
            }
            continue;
        }
        match c {
            '"' | '\'' => {
                quote = Some(c);
                token.clear();
            }
            '{' => {
                let pushed = path.key.take().map(|k| {
                    path.containers.push(k);
                    path.containers.len() - 1
                });
                open.push(pushed);
                token.clear();
            }
            '}' => {
                if let Some(Some(i)) = open.pop() {
                    path.key = path.containers.get(i).cloned();
                    path.containers.truncate(i);
                }
                token.clear();
            }
            '[' => {
                open.push(None);
                token.clear();
            }
            ']' => {
                open.pop();
                token.clear();
            }
            '=' => {
                if matches!(open.last(), Some(Some(_))) {
                    let mut parts = split_key(token.trim());
                    path.key = parts.pop();
                    path.containers.extend(parts);
                }
                token.clear();
            }
            ',' => token.clear(),
            c => token.push(c),
        }
    }
    // Inside an inline table, right after `{` or `,`: on the next key.
    let tail = value.trim_end();
    if matches!(open.last(), Some(Some(_))) && (tail.ends_with(',') || tail.ends_with('{')) {
        path.key = None;
    }
    path.on_inline_table = text[offset..].starts_with('{');
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(text: &str, needle: &str) -> KeyPath {
        let offset = text.find(needle).unwrap_or(usize::MAX);
        assert!(offset != usize::MAX, "{needle} not in text");
        key_path_at(text, offset)
    }

    #[test]
    fn an_empty_document_has_an_empty_path() {
        assert_eq!(key_path_at("", 0), KeyPath::default());
        assert_eq!(key_path_at("", 5), KeyPath::default());
    }

    #[test]
    fn top_level_and_tables() {
        let text =
            "name = \"a\"\nduration = \"x\"\n[reference]\nkind = \"sine\"\namplitude = \"big\"\n";
        assert_eq!(path(text, "\"x\"").value_path(), "duration");
        assert_eq!(path(text, "\"big\"").value_path(), "reference.amplitude");
        assert_eq!(path(text, "\"sine\"").value_path(), "reference.kind");
        let header = path(text, "[reference]");
        assert!(header.on_header);
        assert_eq!(header.value_path(), "reference");
    }

    #[test]
    fn key_tokens() {
        let text = "name = \"a\"\ndurtion = 2\n[disturbances]\n  bogus = 1\n";
        let p = path(text, "durtion");
        assert_eq!((p.containers.len(), p.key.as_deref()), (0, None));
        let p = path(text, "bogus");
        assert_eq!(p.value_path(), "disturbances");
    }

    #[test]
    fn inline_tables_and_arrays() {
        let text = "[disturbances]\ncom_offset = [1.0,\n  \"x\"]\npayload = { mass = \"heavy\", position = [0, 0, 0], x = 1 }\n";
        assert_eq!(path(text, "\"x\"").value_path(), "disturbances.com_offset");
        assert_eq!(
            path(text, "\"heavy\"").value_path(),
            "disturbances.payload.mass"
        );
        assert_eq!(
            path(text, "[0, 0, 0]").value_path(),
            "disturbances.payload.position"
        );
        let p = path(text, "x = 1");
        assert_eq!(p.containers, ["disturbances", "payload"]);
        assert_eq!(p.key, None);
        let p = path(text, "{ mass");
        assert!(p.on_inline_table);
        assert_eq!(p.value_path(), "disturbances.payload");
    }

    #[test]
    fn dotted_and_quoted_keys() {
        let text = "[disturbances.payload]\nmass = true\n\"odd key\".x = 3\n";
        assert_eq!(path(text, "true").value_path(), "disturbances.payload.mass");
        assert_eq!(
            path(text, "3").value_path(),
            "disturbances.payload.odd key.x"
        );
    }
}
