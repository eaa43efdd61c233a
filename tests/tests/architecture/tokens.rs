//! Rust source text as a flat list of tokens, enough to read the names a file uses: identifiers
//! (keywords among them, `$crate` as one), `::`, `->`, `=>`, single punctuation, string literals
//! with their raw text (an attribute's `path = "..."` needs it), lifetimes and one `'` token per
//! character literal. Comments (doc comments too) are left out, and so is what strings and
//! character literals hold, so a name written there names nothing.

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Kind {
    Ident,
    Str,
    Lifetime,
    Char,
    Number,
    Punct,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Token {
    pub kind: Kind,
    pub text: String,
    /// The line it begins on, from 1.
    pub line: usize,
}

impl Token {
    pub fn is(&self, text: &str) -> bool {
        self.kind != Kind::Str && self.text == text
    }

    pub fn ident(&self) -> Option<&str> {
        (self.kind == Kind::Ident).then_some(self.text.as_str())
    }
}

fn ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The tokens of `text`.
pub fn tokens(text: &str) -> Vec<Token> {
    let s: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    // Advances over s[from..to], counting lines.
    let lines_in = |from: usize, to: usize| {
        s[from..to.min(s.len())]
            .iter()
            .filter(|c| **c == '\n')
            .count()
    };
    while i < s.len() {
        let c = s[i];
        let start = i;
        let at = line;
        let next = s.get(i + 1).copied();
        let push = |out: &mut Vec<Token>, kind: Kind, text: String| {
            out.push(Token {
                kind,
                text,
                line: at,
            })
        };
        if c.is_whitespace() {
            i += 1;
        } else if c == '/' && next == Some('/') {
            while i < s.len() && s[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            // Block comments nest.
            let mut depth = 0;
            while i < s.len() {
                if s[i] == '/' && s.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if s[i] == '*' && s.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == '"' {
            i = string_end(&s, i + 1, None);
            push(&mut out, Kind::Str, s[start + 1..i - 1].iter().collect());
        } else if c == '\'' {
            // A character literal ('x', '\n', '\u{7f}') or a lifetime ('a, 'static).
            if next == Some('\\') {
                i += 2;
                while i < s.len() && s[i] != '\'' {
                    i += 1;
                }
                i += 1;
                push(&mut out, Kind::Char, "'".into());
            } else if s.get(i + 2) == Some(&'\'') {
                i += 3;
                push(&mut out, Kind::Char, "'".into());
            } else {
                i += 1;
                while i < s.len() && ident_char(s[i]) {
                    i += 1;
                }
                push(&mut out, Kind::Lifetime, s[start..i].iter().collect());
            }
        } else if c.is_ascii_digit() {
            while i < s.len()
                && (ident_char(s[i])
                    || (s[i] == '.' && s.get(i + 1).is_some_and(char::is_ascii_digit)))
            {
                i += 1;
            }
            push(&mut out, Kind::Number, s[start..i].iter().collect());
        } else if ident_char(c) || (c == '$' && next.is_some_and(ident_char)) {
            i += 1;
            while i < s.len() && ident_char(s[i]) {
                i += 1;
            }
            let word: String = s[start..i].iter().collect();
            let after = s.get(i).copied();
            match (word.as_str(), after) {
                // Raw strings: r"..", r#".."#, br"..", cr"..".
                ("r" | "br" | "cr", Some('"' | '#'))
                    if s[i..].iter().find(|c| **c != '#') == Some(&'"') =>
                {
                    let hashes = s[i..].iter().take_while(|c| **c == '#').count();
                    let open = i + hashes + 1;
                    i = string_end(&s, open, Some(hashes));
                    push(
                        &mut out,
                        Kind::Str,
                        s[open..i - 1 - hashes].iter().collect(),
                    );
                }
                // Raw identifiers: r#type.
                ("r", Some('#')) => {
                    let from = i + 1;
                    i = from;
                    while i < s.len() && ident_char(s[i]) {
                        i += 1;
                    }
                    push(&mut out, Kind::Ident, s[from..i].iter().collect());
                }
                ("b" | "c", Some('"')) => {
                    let open = i + 1;
                    i = string_end(&s, open, None);
                    push(&mut out, Kind::Str, s[open..i - 1].iter().collect());
                }
                ("b", Some('\'')) => {
                    i += 1;
                    if s.get(i) == Some(&'\\') {
                        i += 1;
                    }
                    i += 1;
                    while i < s.len() && s[i] != '\'' {
                        i += 1;
                    }
                    i += 1;
                    push(&mut out, Kind::Char, "'".into());
                }
                _ => push(&mut out, Kind::Ident, word),
            }
        } else {
            let pair: String = s[i..(i + 2).min(s.len())].iter().collect();
            if pair == "::" || pair == "->" || pair == "=>" {
                i += 2;
                push(&mut out, Kind::Punct, pair);
            } else {
                i += 1;
                push(&mut out, Kind::Punct, c.to_string());
            }
        }
        line += lines_in(start, i);
    }
    out
}

/// Where the string that begins at `from` (after its opening quote) ends: just past its closing
/// quote and, for a raw string, its `hashes` hashes. An ordinary string skips what a backslash
/// escapes; a raw one knows no escapes.
fn string_end(s: &[char], from: usize, raw: Option<usize>) -> usize {
    let hashes = raw.unwrap_or(0);
    let mut i = from;
    while i < s.len() {
        if s[i] == '\\' && raw.is_none() {
            i += 2;
        } else if s[i] == '"'
            && s[i + 1..]
                .iter()
                .take(hashes)
                .filter(|c| **c == '#')
                .count()
                == hashes
        {
            return i + 1 + hashes;
        } else {
            i += 1;
        }
    }
    s.len()
}
