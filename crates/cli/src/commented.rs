//! Prints a configuration as TOML with every key commented (unit, the paper's symbol, meaning).

use anyhow::Result;
use serde::Serialize;

/// Serialises `value` to TOML and appends to each `key = value` line the comment found in `docs`
/// for its dotted path (table path + key). Keys without a doc entry get none; `missing` collects
/// them so tests can insist that every key is documented.
pub fn commented_toml<T: Serialize>(
    value: &T,
    docs: &[(&str, &str)],
    missing: &mut Vec<String>,
) -> Result<String> {
    let text = toml::to_string_pretty(value)?;
    let mut out = String::new();
    let mut table = String::new();
    let mut printed: Vec<String> = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("[[") {
            table = t.trim_matches(|c| c == '[' || c == ']').to_string();
            out.push_str(line);
            out.push('\n');
            continue;
        }
        if t.starts_with('[') {
            table = t.trim_matches(|c| c == '[' || c == ']').to_string();
            printed.push(table.clone());
            if let Some(doc) = lookup(docs, &table) {
                out.push_str(&format!("\n# {doc}\n"));
            } else {
                out.push('\n');
            }
            out.push_str(line);
            out.push('\n');
            continue;
        }
        match t.split_once(" = ") {
            Some((key, _)) if !t.starts_with('#') => {
                let path = if table.is_empty() {
                    key.to_string()
                } else {
                    format!("{table}.{key}")
                };
                printed.push(path.clone());
                match lookup(docs, &path) {
                    Some(doc) => out.push_str(&format!("{line:<40} # {doc}\n")),
                    None => {
                        missing.push(path);
                        out.push_str(line);
                        out.push('\n');
                    }
                }
            }
            _ => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    // Keys that are unset by default (optional values) do not appear above: list them.
    let unset: Vec<&(&str, &str)> = docs
        .iter()
        .filter(|(k, _)| {
            !printed
                .iter()
                .any(|p| p == k || p.starts_with(&format!("{k}.")))
        })
        .collect();
    if !unset.is_empty() {
        out.push_str("\n# Optional keys, unset by default:\n");
        for (k, d) in unset {
            out.push_str(&format!("#   {k}: {d}\n"));
        }
    }
    Ok(out)
}

fn lookup<'a>(docs: &[(&str, &'a str)], path: &str) -> Option<&'a str> {
    docs.iter().find(|(k, _)| *k == path).map(|(_, d)| *d)
}
