//! Reading files into closed schemas: a bounded read of a regular file ([`read_text_file`]), and
//! TOML deserialized with errors that name the full key path and the key's own line
//! ([`from_toml_str`], [`from_toml_str_tagged`]).

use std::collections::HashMap;
use std::io::Read;
use std::ops::Range;
use std::path::Path;

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// The largest model file (DH table or URDF) the loaders read: 4 MiB. A complete robot
/// description with inertias and collision geometry is a few hundred kilobytes; meshes live in
/// their own files, which the loaders never open.
pub const MAX_MODEL_FILE_BYTES: u64 = 4 << 20;

/// The largest scenario file: 1 MiB (the shipped ones are a few kilobytes).
pub const MAX_SCENARIO_FILE_BYTES: u64 = 1 << 20;

/// Reads a regular file of at most `max_bytes` bytes as UTF-8 text.
///
/// Directories, devices, FIFOs and sockets are refused before anything is read (`/dev/zero`
/// would never end), and so is a file whose size is above `max_bytes`; the read itself stops
/// after `max_bytes + 1` bytes, so that a file that grows meanwhile (or reports no size, as some
/// of `/proc` does) cannot exhaust memory either. The errors are [`std::io::Error`]s whose
/// message says which limit was hit.
pub fn read_text_file(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind};
    let metadata = std::fs::metadata(path)?;
    if !metadata.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a directory, device, FIFO or socket)",
        ));
    }
    let too_large = |size: String| {
        Error::new(
            ErrorKind::InvalidData,
            format!("the file has {size} bytes, above the limit of {max_bytes} bytes"),
        )
    };
    if metadata.len() > max_bytes {
        return Err(too_large(metadata.len().to_string()));
    }
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    std::fs::File::open(path)?
        .take(max_bytes + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(format!("more than {max_bytes}")));
    }
    String::from_utf8(bytes)
        .map_err(|_| Error::new(ErrorKind::InvalidData, "the file is not UTF-8 text"))
}

/// A TOML document that does not fit its schema.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TomlError {
    /// The full key path of the offending value, e.g. `joints[2].alpha` or
    /// `task.segments[1].duration_s`; `(document)` when the document does not parse and no key
    /// can be named.
    pub key: String,
    /// What is wrong, with the line number where known.
    pub message: String,
}

impl std::fmt::Display for TomlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

/// A table of a schema that is tagged by one of its own keys, as serde's internally tagged enums
/// are: `[[task.segments]]` with `type = "line"`, say.
///
/// serde reads an internally tagged enum by buffering the whole table before it looks at the tag,
/// and the buffer has neither the key path nor the source positions: an error inside such a table
/// names only the table and the line of its header. [`from_toml_str_tagged`] therefore reads such
/// tables in two steps. It first reads the tag from the parsed document, then rewrites the table
/// `{ type = "line", duration_s = 1 }` into the externally tagged form
/// `{ line = { duration_s = 1 } }`, which serde deserializes without a buffer (the variant's
/// fields stream from the document with their paths and spans). The schema's enum is therefore
/// declared externally tagged (`#[serde(rename_all = ..., deny_unknown_fields)]`, no `tag`),
/// and its file format is the tagged one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaggedTable {
    /// Where the tables are: keys separated by dots, `[]` after the key of an array of tables
    /// (`task.segments[]`, `expect[]`, `robot`, `controller.inverse`).
    pub path: &'static str,
    /// The key that holds the variant's name (`type`).
    pub tag: &'static str,
}

/// Deserializes TOML text into `T`, reporting the full key path and the line of the first error.
///
/// The schemas of this crate deny unknown fields, so a misspelled key is an error naming it and
/// the valid choices. A duplicate key names its key path and the line of its second definition.
pub fn from_toml_str<T: DeserializeOwned>(text: &str) -> Result<T, TomlError> {
    from_toml_str_tagged(text, &[])
}

/// [`from_toml_str`] for a schema with tables tagged by one of their keys (see [`TaggedTable`]).
pub fn from_toml_str_tagged<T: DeserializeOwned>(
    text: &str,
    tagged: &[TaggedTable],
) -> Result<T, TomlError> {
    parse_toml(text, tagged).map(|(value, _)| value)
}

/// The line of every key of a TOML document (1-based), for the errors a loader finds after
/// deserializing: a value out of its range, a relation between two keys.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct KeyLines {
    lines: HashMap<String, usize>,
}

impl KeyLines {
    /// The line of `key` (`task.segments[1].duration_s`, `arms.a.base.xyz[2]`), or else of the
    /// nearest enclosing key that the document has (`arms.a` for `arms.a.initial_joints` when
    /// the key is absent).
    pub fn line(&self, key: &str) -> Option<usize> {
        let mut key = key;
        loop {
            if let Some(line) = self.lines.get(key) {
                return Some(*line);
            }
            key = &key[..key.rfind(['.', '[', ' '])?];
        }
    }

    /// `message` with ` (line N)` of `key` appended, unless it names a line already.
    pub fn annotate(&self, key: &str, message: &str) -> String {
        match self.line(key) {
            Some(line) if !message.contains("(line ") => format!("{message} (line {line})"),
            _ => message.to_string(),
        }
    }

    fn record(&mut self, table: &DeTable<'_>, prefix: &str, line_of: &dyn Fn(usize) -> usize) {
        for (key, value) in table.iter() {
            let path = if prefix.is_empty() {
                key.get_ref().to_string()
            } else {
                format!("{prefix}.{}", key.get_ref())
            };
            self.lines.insert(path.clone(), line_of(key.span().start));
            self.record_value(value, &path, line_of);
        }
    }

    fn record_value(
        &mut self,
        value: &Spanned<DeValue<'_>>,
        path: &str,
        line_of: &dyn Fn(usize) -> usize,
    ) {
        match value.get_ref() {
            DeValue::Table(t) => self.record(t, path, line_of),
            DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    let item_path = format!("{path}[{i}]");
                    self.lines
                        .insert(item_path.clone(), line_of(item.span().start));
                    self.record_value(item, &item_path, line_of);
                }
            }
            _ => {}
        }
    }
}

/// [`from_toml_str_tagged`], also returning where each key is ([`KeyLines`]).
pub fn parse_toml<T: DeserializeOwned>(
    text: &str,
    tagged: &[TaggedTable],
) -> Result<(T, KeyLines), TomlError> {
    let line_starts: Vec<usize> = std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect();
    let line_at = |offset: usize| line_starts.partition_point(|&s| s <= offset);
    let line_of = |span: Option<Range<usize>>| span.map(|s| line_at(s.start));
    let mut root = DeTable::parse(text).map_err(|e| TomlError {
        key: e
            .span()
            .and_then(|s| key_path_at(text, s))
            .unwrap_or_else(|| "(document)".into()),
        message: with_line(e.message(), line_of(e.span())),
    })?;
    let mut lines = KeyLines::default();
    lines.record(root.get_ref(), "", &line_at);
    let mut rewritten = Vec::new();
    for table in tagged {
        let segments: Vec<&str> = table.path.split('.').collect();
        untag(
            root.get_mut(),
            &segments,
            table.tag,
            String::new(),
            &mut rewritten,
        )
        .map_err(|(key, message, span)| TomlError {
            key,
            message: with_line(&message, line_of(Some(span))),
        })?;
    }
    let deserializer = toml::de::Deserializer::from(root);
    let value = serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let mut path = String::new();
        for segment in e.path().iter() {
            use serde_path_to_error::Segment;
            match segment {
                Segment::Seq { index } => path.push_str(&format!("[{index}]")),
                Segment::Map { key } => {
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(key);
                }
                // The variant of a rewritten tagged table: not a key of the file.
                Segment::Enum { .. } => {}
                Segment::Unknown => path.push_str(".?"),
            }
        }
        let inner = e.into_inner();
        let mut message = inner.message().to_string();
        // An unknown variant of a tagged table is a bad value of its tag key.
        if message.contains("unknown variant") {
            if let Some((_, tag)) = rewritten.iter().find(|(p, _)| *p == path) {
                path = format!("{path}.{tag}");
            }
        }
        // toml checks the keys of an enum's struct variant itself, naming the table; name the
        // key, in serde's words.
        if let Some((unknown, expected)) = unexpected_keys(&message) {
            path = if path.is_empty() {
                unknown.clone()
            } else {
                format!("{path}.{unknown}")
            };
            message = if expected.is_empty() {
                format!("unknown field `{unknown}`, there are no fields")
            } else {
                format!("unknown field `{unknown}`, expected one of {expected}")
            };
        }
        TomlError {
            key: if path.is_empty() {
                "(document)".into()
            } else {
                path
            },
            message: with_line(&message, line_of(inner.span())),
        }
    })?;
    Ok((value, lines))
}

/// The first unexpected key and the expected ones (quoted, comma-separated) of toml's message
/// `unexpected keys in table: k1, k2, available keys: f1, f2`.
fn unexpected_keys(message: &str) -> Option<(String, String)> {
    let rest = message.strip_prefix("unexpected keys in table: ")?;
    let (keys, available) = rest.split_once(", available keys: ")?;
    let first = keys.split(", ").next()?.to_string();
    let expected = available
        .split(", ")
        .filter(|f| !f.is_empty())
        .map(|f| format!("`{f}`"))
        .collect::<Vec<_>>()
        .join(", ");
    Some((first, expected))
}

/// A key path, a message and the span it refers to.
type UntagError = (String, String, Range<usize>);

/// Rewrites every table at `path` (below `table`, whose own key path is `prefix`) from the
/// tagged form into the externally tagged one, recording the rewritten tables' key paths.
fn untag(
    table: &mut DeTable<'_>,
    path: &[&str],
    tag: &'static str,
    prefix: String,
    rewritten: &mut Vec<(String, &'static str)>,
) -> Result<(), UntagError> {
    let Some((first, rest)) = path.split_first() else {
        return Ok(());
    };
    let (key, array) = match first.strip_suffix("[]") {
        Some(k) => (k, true),
        None => (*first, false),
    };
    let key_path = if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    };
    let Some(value) = table.get_mut(key) else {
        return Ok(());
    };
    let span = value.span();
    // Anything that is not a table (or an array of them) here is left to the schema's own
    // error, which names the key and the expected type.
    match (value.get_mut(), array) {
        (DeValue::Array(items), true) => {
            for (i, item) in items.iter_mut().enumerate() {
                let span = item.span();
                if let DeValue::Table(t) = item.get_mut() {
                    visit(t, rest, tag, format!("{key_path}[{i}]"), span, rewritten)?;
                }
            }
        }
        (DeValue::Table(t), false) => visit(t, rest, tag, key_path, span, rewritten)?,
        _ => {}
    }
    Ok(())
}

/// Either descends further, or (at the end of the path) rewrites `table` itself.
fn visit(
    table: &mut DeTable<'_>,
    rest: &[&str],
    tag: &'static str,
    key_path: String,
    span: Range<usize>,
    rewritten: &mut Vec<(String, &'static str)>,
) -> Result<(), UntagError> {
    if !rest.is_empty() {
        return untag(table, rest, tag, key_path, rewritten);
    }
    let Some((tag_key, tag_value)) = table.remove_entry(tag) else {
        return Err((key_path, format!("missing field `{tag}`"), span));
    };
    let variant = match tag_value.get_ref() {
        DeValue::String(s) => s.clone(),
        other => {
            return Err((
                format!("{key_path}.{tag}"),
                format!(
                    "invalid type: {}, expected the name of a variant (a string)",
                    other.type_str()
                ),
                tag_value.span(),
            ))
        }
    };
    let body = std::mem::take(table);
    // The variant's key carries the tag's position: an unknown variant points at `tag = ...`.
    drop(tag_key);
    table.insert(
        Spanned::new(tag_value.span(), variant),
        Spanned::new(span, DeValue::Table(body)),
    );
    rewritten.push((key_path, tag));
    Ok(())
}

fn with_line(message: &str, line: Option<usize>) -> String {
    let message = message.trim();
    match line {
        Some(l) => format!("{message} (line {l})"),
        None => message.to_string(),
    }
}

/// The key path of the key at byte `span` of a TOML document, from the text alone: used for
/// errors of the parser (a duplicate key), which come before there is a tree to name it by.
///
/// The path is the last table header above (with the index of an array of tables), the inline
/// tables opened on the same line before the key, and the key itself; `None` when the span is
/// not on a key.
fn key_path_at(text: &str, span: Range<usize>) -> Option<String> {
    let start = span.start.min(text.len());
    let end = span.end.clamp(start, text.len());
    // `get` is None off a character boundary: no slicing below can panic.
    let key = clean_key(text.get(start..end)?);
    if key.is_empty() {
        return None;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = &text[line_start..line_end];
    if let Some((name, _)) = header_of(line) {
        // The span is a key of a header: the whole header is the path.
        return Some(with_index(text, line_start, &name));
    }
    // The header in force: the last header line above.
    let mut path = String::new();
    let mut offset = line_start;
    while offset > 0 {
        let previous_start = text[..offset - 1].rfind('\n').map_or(0, |i| i + 1);
        if let Some((name, _)) = header_of(&text[previous_start..offset - 1]) {
            path = with_index(text, previous_start, &name);
            break;
        }
        offset = previous_start;
    }
    // Inline tables opened on this line before the key: `base = { xyz = [..], xyz = [..] }`.
    let mut open: Vec<String> = Vec::new();
    let before = &text[line_start..start];
    let mut last_key = String::new();
    let mut chars = before.char_indices().peekable();
    let mut token_start = 0;
    while let Some((i, c)) = chars.next() {
        match c {
            '=' => last_key = clean_key(&before[token_start..i]),
            '{' => {
                open.push(std::mem::take(&mut last_key));
                token_start = i + 1;
            }
            '}' => {
                open.pop();
                token_start = i + 1;
            }
            ',' => token_start = i + 1,
            '"' | '\'' => {
                // Skip a quoted string (keys and values); escapes are rare enough in keys.
                for (_, d) in chars.by_ref() {
                    if d == c {
                        break;
                    }
                }
            }
            _ => {}
        }
    }
    for k in open.iter().chain(std::iter::once(&key)) {
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(k);
    }
    Some(path)
}

/// `name` of a header line `[name]` or `[[name]]`, and whether it is an array of tables.
fn header_of(line: &str) -> Option<(String, bool)> {
    let line = line.split('#').next()?.trim();
    if let Some(inner) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
        return Some((clean_key(inner), true));
    }
    let inner = line.strip_prefix('[')?.strip_suffix(']')?;
    Some((clean_key(inner), false))
}

/// The header's path with the index of its array of tables (`arms.a.joint_limits[1]`), counting
/// the same `[[...]]` headers up to the one at `line_start`.
fn with_index(text: &str, line_start: usize, name: &str) -> String {
    let mut count = 0;
    let mut is_array = false;
    for (offset, line) in line_offsets(text) {
        if offset > line_start {
            break;
        }
        if let Some((n, array)) = header_of(line) {
            if n == name && array {
                count += 1;
                is_array = true;
            } else if offset == line_start {
                is_array = false;
            }
        }
    }
    if is_array {
        format!("{name}[{}]", count - 1)
    } else {
        name.to_string()
    }
}

fn line_offsets(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut offset = 0;
    text.split('\n').map(move |line| {
        let here = offset;
        offset += line.len() + 1;
        (here, line)
    })
}

/// A key as written (`a . "b"`) in its path form (`a.b`).
fn clean_key(raw: &str) -> String {
    raw.split('.')
        .map(|part| part.trim().trim_matches('"').trim_matches('\''))
        .collect::<Vec<_>>()
        .join(".")
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        alpha: f64,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        joints: Vec<Inner>,
    }

    #[test]
    fn misspelled_key_names_its_path() {
        let e = from_toml_str::<Outer>("[[joints]]\nalpha = 1.0\n[[joints]]\nalpah = 2.0\n")
            .unwrap_err();
        assert!(e.key.starts_with("joints[1]"), "{e:?}");
        assert!(e.message.contains("alpah"), "{e:?}");
    }

    #[test]
    fn wrong_type_names_its_path_and_line() {
        let e = from_toml_str::<Outer>("[[joints]]\nalpha = \"x\"\n").unwrap_err();
        assert_eq!(e.key, "joints[0].alpha", "{e:?}");
        assert!(e.message.contains("line 2"), "{e:?}");
    }

    #[test]
    fn syntax_error_gives_a_line() {
        let e = from_toml_str::<Outer>("[[joints]\nalpha = 1.0\n").unwrap_err();
        assert!(e.message.contains("line 1"), "{e:?}");
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(rename_all = "lowercase", deny_unknown_fields)]
    enum Shape {
        Line { length: f64 },
        Dot {},
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Drawing {
        shapes: Vec<Shape>,
        main: Option<Shape>,
    }

    const TAGGED: &[TaggedTable] = &[
        TaggedTable {
            path: "shapes[]",
            tag: "kind",
        },
        TaggedTable {
            path: "main",
            tag: "kind",
        },
    ];

    fn drawing(text: &str) -> Result<Drawing, TomlError> {
        from_toml_str_tagged(text, TAGGED)
    }

    #[test]
    fn tagged_tables_read_in_any_key_order() {
        let d = drawing(
            "main = { kind = \"dot\" }\n[[shapes]]\nkind = \"line\"\nlength = 2\n\
             [[shapes]]\nlength = 3\nkind = \"line\"\n",
        )
        .unwrap();
        assert_eq!(
            d,
            Drawing {
                shapes: vec![Shape::Line { length: 2.0 }, Shape::Line { length: 3.0 }],
                main: Some(Shape::Dot {}),
            }
        );
    }

    #[test]
    fn error_inside_a_tagged_table_names_the_key_and_its_line() {
        let text = "[[shapes]]\nkind = \"line\"\nlength = 1\n[[shapes]]\nkind = \"line\"\n\
                    length = \"20 s\"\n";
        let e = drawing(text).unwrap_err();
        assert_eq!(e.key, "shapes[1].length", "{e:?}");
        assert!(e.message.contains("line 6"), "{e:?}");
        let e = drawing("[[shapes]]\nkind = \"dot\"\nlength = 1\n").unwrap_err();
        assert_eq!(e.key, "shapes[0].length", "{e:?}");
        assert!(e.message.contains("unknown field") && e.message.contains("line 3"));
        let e = drawing("[[shapes]]\nkind = \"line\"\nlength = 1\nwidth = 2\n").unwrap_err();
        assert_eq!(e.key, "shapes[0].width", "{e:?}");
        assert!(e.message.contains("`length`") && e.message.contains("line 4"));
        let e = drawing("[main]\nkind = \"circle\"\n").unwrap_err();
        assert_eq!(e.key, "main.kind", "{e:?}");
        assert!(
            e.message.contains("`line` or `dot`") && e.message.contains("line 2"),
            "{e:?}"
        );
        let e = drawing("shapes = []\n[main]\nlength = 1\n").unwrap_err();
        assert_eq!(e.key, "main", "{e:?}");
        assert!(e.message.contains("missing field `kind`"), "{e:?}");
        let e = drawing("shapes = []\n[main]\nkind = 3\n").unwrap_err();
        assert_eq!(e.key, "main.kind", "{e:?}");
        assert!(e.message.contains("line 3"), "{e:?}");
    }

    #[test]
    fn duplicate_key_names_its_path_and_line() {
        let e = from_toml_str::<Outer>(
            "[[joints]]\nalpha = 1.0\n[[joints]]\nalpha = 2.0\nalpha = 3.0\n",
        )
        .unwrap_err();
        assert_eq!(e.key, "joints[1].alpha", "{e:?}");
        assert!(e.message.contains("duplicate key") && e.message.contains("line 5"));
        let e = drawing("[main]\nkind = \"dot\"\n[main]\nkind = \"dot\"\n").unwrap_err();
        assert_eq!(e.key, "main", "{e:?}");
        assert!(e.message.contains("line 3"), "{e:?}");
        let e = drawing("main = { kind = \"dot\", kind = \"line\" }\n").unwrap_err();
        assert_eq!(e.key, "main.kind", "{e:?}");
        let e = drawing("shapes = []\nshapes = []\n").unwrap_err();
        assert_eq!(e.key, "shapes", "{e:?}");
        assert!(e.message.contains("line 2"), "{e:?}");
    }

    #[test]
    fn key_lines_name_each_key_or_its_table() {
        let text = "[[joints]]\nalpha = 1.0\n[[joints]]\n\nalpha = [\n 1,\n 2]\n";
        let (_, lines) = parse_toml::<toml::Table>(text, &[]).unwrap();
        assert_eq!(lines.line("joints[1].alpha"), Some(5));
        assert_eq!(lines.line("joints[1].alpha[1]"), Some(7));
        // An absent key: the line of its table.
        assert_eq!(lines.line("joints[0].beta"), Some(1));
        assert_eq!(lines.line("nothing"), None);
        assert_eq!(
            lines.annotate("joints[1].alpha", "must be small"),
            "must be small (line 5)"
        );
    }

    #[test]
    fn regular_files_only_and_bounded() {
        let dir = std::env::temp_dir().join(format!("dualarm-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_text_file(&dir, 1 << 20).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        let file = dir.join("big.toml");
        std::fs::write(&file, vec![b'#'; 2000]).unwrap();
        let e = read_text_file(&file, 1000).unwrap_err();
        assert!(e.to_string().contains("2000 bytes"), "{e}");
        assert_eq!(read_text_file(&file, 2000).unwrap().len(), 2000);
        std::fs::remove_dir_all(&dir).unwrap();
        if Path::new("/dev/zero").exists() {
            let e = read_text_file(Path::new("/dev/zero"), 1000).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
    }
}
