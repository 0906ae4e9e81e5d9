//! TOML documents edited key by key (scenarios and launch files).
use super::*;

/// The dotted key of every line of a TOML document (`agv.start`,
/// `obstacles[1].radius`; headers carry their table, blank lines none).
pub(super) fn line_keys(text: &str) -> Vec<(String, Option<String>)> {
    let mut table = String::new();
    let mut counts: Vec<(String, usize)> = Vec::new();
    text.lines()
        .map(|line| {
            let t = line.trim();
            if let Some(name) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
                let name = name.trim().to_owned();
                let n = match counts.iter_mut().find(|(k, _)| *k == name) {
                    Some((_, n)) => {
                        *n += 1;
                        *n
                    }
                    None => {
                        counts.push((name.clone(), 0));
                        0
                    }
                };
                table = format!("{name}[{n}]");
                (table.clone(), None)
            } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
                table = name.trim().to_owned();
                (table.clone(), None)
            } else if let Some((key, _)) = t.split_once('=').filter(|_| !t.starts_with('#')) {
                let key = key.trim();
                let full = if table.is_empty() {
                    key.to_owned()
                } else {
                    format!("{table}.{key}")
                };
                (table.clone(), Some(full))
            } else {
                (table.clone(), None)
            }
        })
        .collect()
}

/// One edit of a document.
#[derive(Clone)]
pub(super) enum Edit {
    /// `key = value` (added at the end of its table if absent).
    Set(&'static str, String),
    /// The key renamed (its last part) to the second.
    Rename(&'static str, &'static str),
    /// The key's line removed.
    Remove(&'static str),
    /// Text appended at the end.
    Append(String),
    /// The whole document replaced.
    Whole(String),
}

/// An edit, for a failure message.
pub(super) fn describe(e: &Edit) -> String {
    match e {
        Edit::Set(key, value) => format!("{key} = {}", show(std::slice::from_ref(value))),
        Edit::Rename(key, new) => format!("{key} renamed {new}"),
        Edit::Remove(key) => format!("without {key}"),
        Edit::Append(text) => format!("appended {}", show(std::slice::from_ref(text))),
        Edit::Whole(text) => format!("whole file {}", show(std::slice::from_ref(text))),
    }
}

pub(super) fn edit(base: &str, e: &Edit) -> String {
    let keys = line_keys(base);
    let mut lines: Vec<String> = base.lines().map(str::to_owned).collect();
    let find = |key: &str| keys.iter().position(|(_, k)| k.as_deref() == Some(key));
    let leaf = |key: &str| key.rsplit('.').next().unwrap_or(key).to_owned();
    match e {
        Edit::Set(key, value) => match find(key) {
            Some(i) => lines[i] = format!("{} = {value}", leaf(key)),
            None => {
                let table = key.rsplit_once('.').map_or("", |(t, _)| t);
                let at = if table.is_empty() {
                    0
                } else {
                    keys.iter()
                        .rposition(|(t, _)| t == table)
                        .unwrap_or_else(|| panic!("no table {table} for {key}"))
                        + 1
                };
                lines.insert(at, format!("{} = {value}", leaf(key)));
            }
        },
        Edit::Rename(key, new) => {
            let i = find(key).unwrap_or_else(|| panic!("no key {key}"));
            let value = lines[i]
                .split_once('=')
                .map(|(_, v)| v.to_owned())
                .unwrap_or_default();
            lines[i] = format!("{new} ={value}");
        }
        Edit::Remove(key) => {
            let i = find(key).unwrap_or_else(|| panic!("no key {key}"));
            lines.remove(i);
        }
        Edit::Append(text) => lines.push(text.clone()),
        Edit::Whole(text) => return text.clone(),
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// An edit and what the error must name.
pub(super) struct KeyCase {
    pub(super) edit: Edit,
    pub(super) names: Vec<String>,
}

/// For `key`, each of `values`, naming `key: ` (as errors do: `FILE: key:
/// reason`).
pub(super) fn key_cases(key: &'static str, values: &[String]) -> Vec<KeyCase> {
    values
        .iter()
        .map(|v| KeyCase {
            edit: Edit::Set(key, v.clone()),
            names: vec![format!("{key}: ")],
        })
        .collect()
}

pub(super) fn case(edit: Edit, names: &[&str]) -> KeyCase {
    KeyCase {
        edit,
        names: strings(names),
    }
}

/// A 10 000-digit float and integer, and the wrong types.
pub(super) fn toml_junk() -> Vec<String> {
    vec![
        format!("{}.0", "9".repeat(LONG)),
        "9".repeat(LONG),
        "\"x\"".to_owned(),
        "\"\"".to_owned(),
        "[]".to_owned(),
        "true".to_owned(),
        "{ a = 1 }".to_owned(),
    ]
}

pub(super) fn toml_values(values: &[&str]) -> Vec<String> {
    let mut out = strings(values);
    out.extend(toml_junk());
    out
}
