//! The tags of an XML document, read without a full XML parser: start and end tags with their
//! attributes (raw values), comments, CDATA, processing instructions and declarations skipped.
//! The pre-scan reads the document through it before anything else does.

/// A start tag (`<name a="v" ...>` or `<name .../>`) or an end tag (`</name>`).
pub(super) enum Token<'a> {
    Start {
        name: &'a str,
        attrs: Vec<(&'a str, &'a str)>,
        empty: bool,
    },
    End(&'a str),
}

/// Yields the tags of a document, skipping comments, CDATA, processing instructions and
/// declarations; ends at the first thing it does not understand.
pub(super) struct Tags<'a> {
    src: &'a str,
    pos: usize,
    /// Where the last token started.
    pub(super) start: usize,
    /// Where the scan stopped on markup it does not understand (not at the end).
    pub(super) stuck: Option<usize>,
}

impl<'a> Tags<'a> {
    pub(super) fn new(src: &'a str) -> Self {
        Tags {
            src,
            pos: 0,
            start: 0,
            stuck: None,
        }
    }

    /// Where the last token ended (one past its `>`).
    pub(super) fn end(&self) -> usize {
        self.pos
    }
}

/// Line and column (1-based, columns in characters) of byte `at` of `src`.
pub(super) fn line_col(src: &str, at: usize) -> (usize, usize) {
    let before = src.get(..at).unwrap_or(src);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// XML white space.
pub(super) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n')
}

impl<'a> Iterator for Tags<'a> {
    type Item = Token<'a>;

    fn next(&mut self) -> Option<Token<'a>> {
        let token = self.scan();
        if token.is_none()
            && self.stuck.is_none()
            && let Some(k) = self.src.get(self.pos..).and_then(|rest| rest.find('<'))
        {
            self.stuck = Some(self.pos + k);
        }
        token
    }
}

impl<'a> Tags<'a> {
    fn scan(&mut self) -> Option<Token<'a>> {
        'outer: loop {
            let start = self.pos + self.src.get(self.pos..)?.find('<')?;
            self.start = start;
            let rest = self.src.get(start..)?;
            for (open, close) in [
                ("<!--", "-->"),
                ("<![CDATA[", "]]>"),
                ("<?", "?>"),
                ("<!", ">"),
            ] {
                if let Some(body) = rest.strip_prefix(open) {
                    self.pos = start + open.len() + body.find(close)? + close.len();
                    continue 'outer;
                }
            }
            if let Some(body) = rest.strip_prefix("</") {
                let end = body.find('>')?;
                self.pos = start + 2 + end + 1;
                return Some(Token::End(body.get(..end)?.trim()));
            }
            let b = rest.as_bytes();
            let at = |i: usize| b.get(i).copied();
            let mut i = 1;
            while at(i).is_some_and(|c| !is_space(c) && c != b'/' && c != b'>') {
                i += 1;
            }
            let name = rest.get(1..i)?;
            if name.is_empty() {
                return None;
            }
            let mut attrs = Vec::new();
            loop {
                while at(i).is_some_and(is_space) {
                    i += 1;
                }
                match at(i)? {
                    b'>' => {
                        self.pos = start + i + 1;
                        return Some(Token::Start {
                            name,
                            attrs,
                            empty: false,
                        });
                    }
                    b'/' if at(i + 1) == Some(b'>') => {
                        self.pos = start + i + 2;
                        return Some(Token::Start {
                            name,
                            attrs,
                            empty: true,
                        });
                    }
                    _ => {}
                }
                let a = i;
                while at(i).is_some_and(|c| !is_space(c) && !matches!(c, b'=' | b'/' | b'>')) {
                    i += 1;
                }
                let attr = rest.get(a..i)?;
                while at(i).is_some_and(is_space) {
                    i += 1;
                }
                if attr.is_empty() || at(i)? != b'=' {
                    return None;
                }
                i += 1;
                while at(i).is_some_and(is_space) {
                    i += 1;
                }
                let quote = at(i)?;
                if quote != b'"' && quote != b'\'' {
                    return None;
                }
                let v = i + 1;
                let len = rest.get(v..)?.find(char::from(quote))?;
                attrs.push((attr, rest.get(v..v + len)?));
                i = v + len + 1;
            }
        }
    }
}
