//! Writing updated values into the case file's own text: each value's span (from the TOML
//! parser's spans) is replaced by the new number, so comments, order and layout stay as the user
//! wrote them. Paths are `--set` paths (lists numbered from 1: `segment.2.EI`).

use std::path::Path;

use crate::error::InputError;

/// A number as TOML: Rust's shortest round-trip form (`2688.0`, `1e-5`), which is a TOML float.
pub fn toml_number(x: f64) -> String {
    format!("{x:?}")
}

/// The byte span of the value at `path` in `text`. The key is matched exactly, else without
/// regard to case (the case format's aliases `EI`/`ei`).
fn span_of(text: &str, path: &str) -> Result<std::ops::Range<usize>, String> {
    let root = toml::de::DeTable::parse(text).map_err(|e| e.to_string())?;
    let parts: Vec<&str> = path.split('.').collect();
    let mut table = Some(root.get_ref());
    let mut array: Option<&toml::de::DeArray> = None;
    let mut span = None;
    for part in &parts {
        let next = if let Some(a) = array {
            let n: usize = part
                .parse()
                .map_err(|_| format!("'{part}' follows a list: an entry number from 1"))?;
            if n == 0 {
                return Err("lists are numbered from 1".into());
            }
            a.get(n - 1)
        } else if let Some(t) = table {
            t.get(*part).or_else(|| {
                t.iter()
                    .find(|(k, _)| k.get_ref().eq_ignore_ascii_case(part))
                    .map(|(_, v)| v)
            })
        } else {
            None
        };
        let Some(v) = next else {
            return Err(format!("'{part}' is not written in the file"));
        };
        span = Some(v.span());
        table = v.get_ref().as_table();
        array = v.get_ref().as_array();
    }
    let s = span.ok_or_else(|| "empty path".to_string())?;
    let value = text[s.clone()].trim().replace('_', "");
    if value.parse::<f64>().is_err() && value != "\"rigid\"" && value != "'rigid'" {
        return Err(format!("its value {value} is not a number"));
    }
    Ok(s)
}

/// `text` with the value at each path replaced by its new number. A path whose value is not
/// written in the file as a number (a default, or derived from a `section`) is an error naming
/// it.
pub fn replace_values(
    text: &str,
    edits: &[(String, f64)],
    file: Option<&Path>,
) -> Result<String, InputError> {
    let mut spans = Vec::new();
    for (path, value) in edits {
        let s = span_of(text, path).map_err(|m| {
            let mut e = InputError::new("parameter", format!("{path}: {m}"))
                .hint("an updated parameter must be a number written in the case file (not a default or a value derived from a section); give it there first");
            if let Some(f) = file {
                e = e.in_file(f);
            }
            e
        })?;
        spans.push((s, toml_number(*value)));
    }
    spans.sort_by_key(|(s, _)| std::cmp::Reverse(s.start));
    let mut out = text.to_string();
    for (s, v) in spans {
        out.replace_range(s, &v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_change_and_comments_stay() {
        let text = "title = 'w'  # name\n[[segment]]\nEI = 1_000.0   # N*m^2\n[[segment]]\nei = 5 # soft\n[support]\nk_phi = \"rigid\"\n";
        let out = replace_values(
            text,
            &[
                ("segment.2.EI".into(), 7.5),
                ("segment.1.EI".into(), 1234.5),
                ("support.k_phi".into(), 2e6),
            ],
            None,
        )
        .unwrap();
        assert_eq!(
            out,
            "title = 'w'  # name\n[[segment]]\nEI = 1234.5   # N*m^2\n[[segment]]\nei = 7.5 # soft\n[support]\nk_phi = 2000000.0\n"
        );
        let e = replace_values(text, &[("segment.1.GJ".into(), 1.0)], None).unwrap_err();
        assert!(e.message.contains("'GJ' is not written in the file"), "{e}");
        let e = replace_values(text, &[("title".into(), 1.0)], None).unwrap_err();
        assert!(e.message.contains("not a number"), "{e}");
    }
}
