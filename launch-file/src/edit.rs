//! A launch file's text as keys: the line of a key and the key of a line (for error messages),
//! and setting a key by its dotted path (for replay's `--set` and a campaign's variants).

/// 1-based line of byte `offset`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The key path (`section.key`) of the line holding byte `offset`: the nearest table header
/// above it (with its index when it is an array of tables) and the key on the line.
pub fn key_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("").trim();
    if line.starts_with('[') {
        return header_key(&text[..line_start], line);
    }
    let mut start = 0;
    let mut section = None;
    for l in text[..line_start].split_inclusive('\n') {
        if l.trim().starts_with('[') {
            section = Some(header_key(&text[..start], l.trim()));
        }
        start += l.len();
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.starts_with('['));
    match (section, key) {
        (Some(s), Some(k)) => format!("{s}.{k}"),
        (None, Some(k)) => k,
        (Some(s), None) => s,
        (None, None) => String::new(),
    }
}

/// The key of table header `header` (a comment after it aside); `[[name]]` gets its index,
/// the count of the same header in `above`.
fn header_key(above: &str, header: &str) -> String {
    let header = header.split('#').next().unwrap_or("").trim();
    let name = header
        .trim_matches(|c| c == '[' || c == ']')
        .trim()
        .to_string();
    if !header.starts_with("[[") {
        return name;
    }
    let index = above
        .lines()
        .filter(|l| {
            let l = l.split('#').next().unwrap_or("").trim();
            l.starts_with("[[") && l.trim_matches(|c| c == '[' || c == ']').trim() == name
        })
        .count();
    format!("{name}[{index}]")
}

/// The line where key path `key` (`a.b[2].c`, indices and all) is written; the line of the
/// nearest enclosing key that is written when the key itself is not (a default); 1 when none is.
pub fn locate(text: &str, key: &str) -> usize {
    let Ok(doc) = text.parse::<toml_edit::ImDocument<String>>() else {
        return 1;
    };
    let mut best = 1;
    let mut item: Option<&toml_edit::Item> = Some(doc.as_item());
    for part in key.split('.') {
        let (name, indices) = match part.split_once('[') {
            Some((n, rest)) => (n, rest),
            None => (part, ""),
        };
        let Some(current) = item else { break };
        let mut next = current.get(name);
        if let Some(span) = next.and_then(item_span) {
            best = line_of(text, span);
        }
        for index in indices.split('[').filter(|s| !s.is_empty()) {
            let Ok(i) = index.trim_end_matches(']').parse::<usize>() else {
                break;
            };
            next = next.and_then(|n| n.get(i));
            if let Some(span) = next.and_then(item_span) {
                best = line_of(text, span);
            }
        }
        item = next;
    }
    best
}

fn item_span(item: &toml_edit::Item) -> Option<usize> {
    match item {
        toml_edit::Item::Value(v) => v.span().map(|s| s.start),
        toml_edit::Item::Table(t) => t.span().map(|s| s.start),
        toml_edit::Item::ArrayOfTables(a) => a.span().map(|s| s.start),
        toml_edit::Item::None => None,
    }
}

/// Whether [`set_key`] may create the tables a key path passes through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissingTables {
    /// A table on the path that the launch file lacks is created.
    Create,
    /// Every table on the path must exist already.
    Refuse,
}

/// Sets the key at `path` (dotted, `section.key`) of a launch file's TOML `table` to `value`.
/// The launch file's own validation judges the result. Errors say which part of the path is
/// wrong: an empty part, a part that is not a table, or (with [`MissingTables::Refuse`]) a
/// table that is not there.
pub fn set_key(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
    missing: MissingTables,
) -> Result<(), String> {
    let keys: Vec<&str> = path.trim().split('.').map(str::trim).collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(format!("`{path}` is not a key path"));
    }
    let Some((last, tables)) = keys.split_last() else {
        return Err("no key".to_string());
    };
    let mut at = table;
    for (i, key) in tables.iter().enumerate() {
        if !at.contains_key(*key) {
            if missing == MissingTables::Refuse {
                return Err(format!("the launch file has no `{}`", keys[..=i].join(".")));
            }
            at.insert(key.to_string(), toml::Value::Table(toml::Table::new()));
        }
        at = match at.get_mut(*key) {
            Some(toml::Value::Table(t)) => t,
            _ => return Err(format!("`{}` is not a table", keys[..=i].join("."))),
        };
    }
    at.insert(last.to_string(), value);
    Ok(())
}
