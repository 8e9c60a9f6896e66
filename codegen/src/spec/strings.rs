//! From offsets in a TOML string's value to offsets in the TOML text: the four kinds of
//! string literal (basic `"…"`, literal `'…'`, and their multi-line forms), escapes included.

use toml::de::DeValue;

use super::Loc;
use super::lang::Span;

/// The decoded contents of a string literal, with the source range (relative to the literal)
/// of each decoded byte.
struct Decoded {
    text: String,
    /// `ranges[i]`: the bytes of the literal that produced decoded byte `i`.
    ranges: Vec<(usize, usize)>,
    /// Where the contents start and end in the literal.
    content: (usize, usize),
}

/// The contents of the TOML string literal `raw` (delimiters included), or `None` if `raw` is
/// not one this function understands.
fn decode(raw: &str) -> Option<Decoded> {
    let (delim, basic) = if raw.starts_with("\"\"\"") {
        (3, true)
    } else if raw.starts_with("'''") {
        (3, false)
    } else if raw.starts_with('"') {
        (1, true)
    } else if raw.starts_with('\'') {
        (1, false)
    } else {
        return None;
    };
    let multiline = delim == 3;
    if raw.len() < 2 * delim || !raw.is_char_boundary(raw.len() - delim) {
        return None;
    }
    if !raw[raw.len() - delim..]
        .bytes()
        .all(|b| b == raw.as_bytes()[0])
    {
        return None;
    }
    let end = raw.len() - delim;
    let bytes = raw.as_bytes();
    let mut start = delim;
    if multiline {
        if raw[start..end].starts_with('\n') {
            start += 1;
        } else if raw[start..end].starts_with("\r\n") {
            start += 2;
        }
    }
    let mut out = Decoded {
        text: String::new(),
        ranges: Vec::new(),
        content: (start, end),
    };
    let mut i = start;
    while i < end {
        let c = raw[i..end].chars().next()?;
        if !basic || c != '\\' {
            out.text.push(c);
            for _ in 0..c.len_utf8() {
                out.ranges.push((i, i + c.len_utf8()));
            }
            i += c.len_utf8();
            continue;
        }
        let esc = *bytes.get(i + 1)?;
        let simple = match esc {
            b'b' => Some('\u{8}'),
            b't' => Some('\t'),
            b'n' => Some('\n'),
            b'f' => Some('\u{c}'),
            b'r' => Some('\r'),
            b'e' => Some('\u{1b}'),
            b'"' => Some('"'),
            b'\\' => Some('\\'),
            _ => None,
        };
        let (decoded, len) = if let Some(d) = simple {
            (Some(d), 2)
        } else if let Some(digits) = match esc {
            b'x' => Some(2),
            b'u' => Some(4),
            b'U' => Some(8),
            _ => None,
        } {
            let hex = raw.get(i + 2..i + 2 + digits)?;
            let code = u32::from_str_radix(hex, 16).ok()?;
            (Some(char::from_u32(code)?), 2 + digits)
        } else if multiline {
            // A line-ending backslash: it, the rest of the line and the whitespace and
            // newlines that follow decode to nothing.
            let rest = &raw[i + 1..end];
            let skipped = rest.len() - rest.trim_start_matches([' ', '\t', '\r', '\n']).len();
            if !rest[..skipped].contains('\n') {
                return None;
            }
            (None, 1 + skipped)
        } else {
            return None;
        };
        if let Some(d) = decoded {
            out.text.push(d);
            for _ in 0..d.len_utf8() {
                out.ranges.push((i, i + len));
            }
        }
        i += len;
    }
    Some(out)
}

/// The location in `source` of the bytes `inner` of the value of the TOML string literal at
/// `string` (the literal's location, delimiters included).
///
/// Exact for every kind of string literal, escapes included: the literal is decoded again and
/// checked against what the TOML parser makes of it. Should the two ever disagree (or
/// `string` not be a string literal of `source`), the result is approximate: the start of the
/// contents plus the offsets, clamped to the literal.
pub fn inner_loc(source: &str, string: Loc, inner: Span) -> Loc {
    let Some(raw) = source.get(string.start..string.end) else {
        return string;
    };
    let decoded = decode(raw);
    let agrees = decoded.as_ref().is_some_and(|d| {
        matches!(DeValue::parse(raw).map(|v| v.into_inner()), Ok(DeValue::String(s)) if s == d.text)
    });
    match decoded {
        Some(d) if agrees => {
            let n = d.ranges.len();
            let at = |k: usize| {
                if k < n { d.ranges[k].0 } else { d.content.1 }
            };
            let s = inner.start.min(n);
            let e = inner.end.clamp(s, n);
            let (start, end) = if e > s {
                (d.ranges[s].0, d.ranges[e - 1].1)
            } else {
                (at(s), at(s))
            };
            Loc {
                start: string.start + start,
                end: string.start + end,
            }
        }
        other => {
            let (cs, ce) = other.map_or_else(
                || {
                    let delim = if raw.starts_with("\"\"\"") || raw.starts_with("'''") {
                        3
                    } else {
                        1
                    };
                    (delim.min(raw.len()), raw.len().saturating_sub(delim))
                },
                |d| d.content,
            );
            let ce = ce.max(cs);
            let clamp = |k: usize| (cs + k).min(ce);
            Loc {
                start: string.start + clamp(inner.start),
                end: string.start + clamp(inner.end.max(inner.start)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The source text at the location of the decoded bytes `a..b` of the string value of
    /// `toml_line` (`k = <literal>`).
    fn at(toml_line: &str, a: usize, b: usize) -> &str {
        let start = toml_line.find('=').unwrap() + 2;
        let string = Loc {
            start,
            end: toml_line.len(),
        };
        let loc = inner_loc(toml_line, string, Span::new(a, b));
        &toml_line[loc.start..loc.end]
    }

    #[test]
    fn plain_and_literal_strings_are_offset_by_their_delimiter() {
        assert_eq!(at(r#"k = "a + b""#, 4, 5), "b");
        assert_eq!(at("k = 'a + b'", 4, 5), "b");
        assert_eq!(at("k = '''\na + b'''", 4, 5), "b");
        assert_eq!(at("k = \"\"\"\r\na + b\"\"\"", 0, 1), "a");
    }

    #[test]
    fn escapes_map_to_their_source() {
        // value: θ + x
        assert_eq!(at(r#"k = "\u03b8 + x""#, 0, 2), r"\u03b8");
        assert_eq!(at(r#"k = "\u03b8 + x""#, 5, 6), "x");
        assert_eq!(at(r#"k = "a\tb""#, 2, 3), "b");
        // a line-ending backslash
        assert_eq!(at("k = \"\"\"a + \\\n   b\"\"\"", 4, 5), "b");
        // an empty span at the end
        let line = r#"k = "a\t""#;
        assert_eq!(at(line, 2, 2), "");
    }

    #[test]
    fn never_panics_on_garbage() {
        for raw in ["", "\"", "'", "\"\"\"", "x", "\"\\u12", "\"\\q\"", "\"é\""] {
            let src = format!("k = {raw}");
            let string = Loc {
                start: 4,
                end: src.len(),
            };
            for a in 0..6 {
                for b in 0..6 {
                    let l = inner_loc(&src, string, Span::new(a, b));
                    assert!(l.start <= l.end && l.end <= src.len(), "{raw} {a} {b}");
                }
            }
        }
    }
}
