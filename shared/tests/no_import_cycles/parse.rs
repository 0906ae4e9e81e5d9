//! Reading a Rust file for the module paths it names: a small lexer
//! (comments, strings and character literals dropped) and a walk over its
//! tokens that tracks inline modules and reads `use` trees and paths.

/// A module path named in a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Ref {
    /// The inline modules (`mod tests { .. }`) the path is written in.
    pub(crate) scope: Vec<String>,
    /// As written, starting with `crate`, `super`, `self` or a bare name.
    pub(crate) path: Vec<String>,
    pub(crate) line: usize,
}

/// What a file says about modules.
#[derive(Debug, Default)]
pub(crate) struct Parsed {
    pub(crate) refs: Vec<Ref>,
    /// `mod x;` and `mod x { .. }` at the top of the file.
    pub(crate) top_level_mods: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Tok {
    Ident(String),
    /// `::`
    Sep,
    Open,
    Close,
    Comma,
    Semi,
    Star,
    Other(char),
}

/// Tokens with their line, comments and literals dropped.
fn lex(text: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let is_ident = |ch: char| ch == '_' || ch.is_alphanumeric();
    // Skips a quoted literal from its opening quote at `i`; returns the
    // index after it and counts its lines.
    let skip_quoted = |mut i: usize, quote: char, line: &mut usize| {
        i += 1;
        while i < c.len() && c[i] != quote {
            if c[i] == '\\' {
                i += 1;
            }
            if i < c.len() && c[i] == '\n' {
                *line += 1;
            }
            i += 1;
        }
        i + 1
    };
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        match ch {
            '\n' => {
                line += 1;
                i += 1;
            }
            _ if ch.is_whitespace() => i += 1,
            '/' if next == Some('/') => {
                while i < c.len() && c[i] != '\n' {
                    i += 1;
                }
            }
            '/' if next == Some('*') => {
                let mut depth = 0;
                while i < c.len() {
                    if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                        depth += 1;
                        i += 2;
                    } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        if c[i] == '\n' {
                            line += 1;
                        }
                        i += 1;
                    }
                }
            }
            '"' => i = skip_quoted(i, '"', &mut line),
            '\'' => {
                if next == Some('\\') {
                    i = skip_quoted(i, '\'', &mut line);
                } else if c.get(i + 2) == Some(&'\'') {
                    i += 3;
                } else {
                    // A lifetime or a label.
                    i += 1;
                    while i < c.len() && is_ident(c[i]) {
                        i += 1;
                    }
                }
            }
            ':' if next == Some(':') => {
                out.push((Tok::Sep, line));
                i += 2;
            }
            '{' | '}' | ',' | ';' | '*' => {
                let tok = match ch {
                    '{' => Tok::Open,
                    '}' => Tok::Close,
                    ',' => Tok::Comma,
                    ';' => Tok::Semi,
                    _ => Tok::Star,
                };
                out.push((tok, line));
                i += 1;
            }
            '$' if c[i + 1..].starts_with(&['c', 'r', 'a', 't', 'e'])
                && !c.get(i + 6).copied().is_some_and(is_ident) =>
            {
                out.push((Tok::Ident("crate".into()), line));
                i += 6;
            }
            _ if is_ident(ch) => {
                let start = i;
                while i < c.len() && is_ident(c[i]) {
                    i += 1;
                }
                let word: String = c[start..i].iter().collect();
                let at = c.get(i).copied();
                let raw_prefix = matches!(word.as_str(), "r" | "br" | "cr");
                if raw_prefix && (at == Some('"') || (at == Some('#') && word != "r")) {
                    i = skip_raw(&c, i, &mut line);
                } else if word == "r" && at == Some('#') {
                    if c.get(i + 1) == Some(&'"') || c.get(i + 1) == Some(&'#') {
                        i = skip_raw(&c, i, &mut line);
                    } else {
                        // A raw identifier, `r#type`.
                        let start = i + 1;
                        i = start;
                        while i < c.len() && is_ident(c[i]) {
                            i += 1;
                        }
                        out.push((Tok::Ident(c[start..i].iter().collect()), line));
                    }
                } else if matches!(word.as_str(), "b" | "c") && at == Some('"') {
                    i = skip_quoted(i, '"', &mut line);
                } else if word == "b" && at == Some('\'') {
                    i = skip_quoted(i, '\'', &mut line);
                } else {
                    out.push((Tok::Ident(word), line));
                }
            }
            _ => {
                out.push((Tok::Other(ch), line));
                i += 1;
            }
        }
    }
    out
}

/// Skips a raw string whose `#`s or opening quote are at `i`.
fn skip_raw(c: &[char], mut i: usize, line: &mut usize) -> usize {
    let mut hashes = 0;
    while c.get(i) == Some(&'#') {
        hashes += 1;
        i += 1;
    }
    i += 1; // the opening quote
    while i < c.len() {
        if c[i] == '"' && (1..=hashes).all(|k| c.get(i + k) == Some(&'#')) {
            return i + 1 + hashes;
        }
        if c[i] == '\n' {
            *line += 1;
        }
        i += 1;
    }
    i
}

fn is_path_start(word: &str) -> bool {
    matches!(word, "crate" | "super" | "self")
}

/// Words that cannot begin a module path in code.
fn is_keyword(word: &str) -> bool {
    matches!(
        word,
        "as" | "async"
            | "await"
            | "break"
            | "const"
            | "continue"
            | "dyn"
            | "else"
            | "enum"
            | "extern"
            | "fn"
            | "for"
            | "if"
            | "impl"
            | "in"
            | "let"
            | "loop"
            | "match"
            | "mod"
            | "move"
            | "mut"
            | "pub"
            | "ref"
            | "return"
            | "static"
            | "struct"
            | "trait"
            | "type"
            | "unsafe"
            | "use"
            | "where"
            | "while"
    )
}

struct Parser {
    toks: Vec<(Tok, usize)>,
    pos: usize,
}

impl Parser {
    fn peek(&self, k: usize) -> Option<&Tok> {
        self.toks.get(self.pos + k).map(|t| &t.0)
    }

    fn line(&self) -> usize {
        self.toks.get(self.pos).map_or(0, |t| t.1)
    }

    fn ident(&self, k: usize) -> Option<&str> {
        match self.peek(k) {
            Some(Tok::Ident(s)) => Some(s),
            _ => None,
        }
    }

    /// A use tree after `use` (or after a `::` or within a group), with
    /// `prefix` before it; pushes each leaf path.
    fn use_tree(&mut self, prefix: &[String], out: &mut Vec<Vec<String>>) {
        let mut path = prefix.to_vec();
        loop {
            match self.peek(0).cloned() {
                Some(Tok::Sep) => {
                    self.pos += 1;
                    if path.is_empty() {
                        // `use ::name`: another crate.
                        path.push("::".into());
                    }
                }
                Some(Tok::Ident(word)) => {
                    self.pos += 1;
                    if word != "self" || path.is_empty() {
                        path.push(word);
                    }
                    if self.peek(0) == Some(&Tok::Sep) {
                        continue;
                    }
                    if self.ident(0) == Some("as") {
                        self.pos += 2;
                    }
                    out.push(path);
                    return;
                }
                Some(Tok::Open) => {
                    self.pos += 1;
                    while let Some(tok) = self.peek(0) {
                        match tok {
                            Tok::Close => {
                                self.pos += 1;
                                break;
                            }
                            Tok::Comma => self.pos += 1,
                            Tok::Semi => break,
                            _ => self.use_tree(&path, out),
                        }
                    }
                    return;
                }
                Some(Tok::Star) => {
                    self.pos += 1;
                    out.push(path);
                    return;
                }
                _ => {
                    if !path.is_empty() {
                        out.push(path);
                    }
                    return;
                }
            }
        }
    }

    /// `ident (:: ident)*` from here.
    fn code_path(&mut self) -> Vec<String> {
        let mut path = Vec::new();
        while let Some(word) = self.ident(0) {
            path.push(word.to_owned());
            self.pos += 1;
            if self.peek(0) == Some(&Tok::Sep) && self.ident(1).is_some() {
                self.pos += 1;
            } else {
                break;
            }
        }
        path
    }
}

/// The module paths a file names, and its top-level `mod` declarations.
pub(crate) fn parse(text: &str) -> Parsed {
    let mut p = Parser {
        toks: lex(text),
        pos: 0,
    };
    let mut parsed = Parsed::default();
    let mut depth = 0usize;
    // Inline modules open here: name and the depth inside their braces.
    let mut scope: Vec<(String, usize)> = Vec::new();
    let names = |scope: &[(String, usize)]| scope.iter().map(|s| s.0.clone()).collect::<Vec<_>>();
    while let Some(tok) = p.peek(0).cloned() {
        match tok {
            Tok::Open => {
                depth += 1;
                p.pos += 1;
            }
            Tok::Close => {
                if scope.last().is_some_and(|s| s.1 == depth) {
                    scope.pop();
                }
                depth = depth.saturating_sub(1);
                p.pos += 1;
            }
            Tok::Ident(word) if word == "mod" => {
                let name = p.ident(1).map(str::to_owned);
                match (name, p.peek(2)) {
                    (Some(name), Some(Tok::Open)) => {
                        if depth == 0 {
                            parsed.top_level_mods.push(name.clone());
                        }
                        scope.push((name, depth + 1));
                        p.pos += 2;
                    }
                    (Some(name), Some(Tok::Semi)) => {
                        if depth == 0 {
                            parsed.top_level_mods.push(name);
                        }
                        p.pos += 3;
                    }
                    _ => p.pos += 1,
                }
            }
            Tok::Ident(word) if word == "use" => {
                let line = p.line();
                p.pos += 1;
                // `impl Trait + use<'a>` captures, no import.
                if matches!(p.peek(0), Some(Tok::Ident(_) | Tok::Sep | Tok::Open)) {
                    let mut paths = Vec::new();
                    p.use_tree(&[], &mut paths);
                    for path in paths {
                        if path.first().is_some_and(|s| s != "::") {
                            parsed.refs.push(Ref {
                                scope: names(&scope),
                                path,
                                line,
                            });
                        }
                    }
                }
            }
            Tok::Ident(word) => {
                let line = p.line();
                let after_sep = p.pos > 0 && p.toks[p.pos - 1].0 == Tok::Sep;
                // `pub(in crate::a)` restricts visibility; it imports nothing.
                let visibility = p.pos >= 3
                    && p.toks[p.pos - 1].0 == Tok::Ident("in".into())
                    && p.toks[p.pos - 2].0 == Tok::Other('(')
                    && p.toks[p.pos - 3].0 == Tok::Ident("pub".into());
                let starts_path = p.peek(1) == Some(&Tok::Sep) && p.ident(2).is_some();
                if !after_sep && !visibility && starts_path && !is_keyword(&word) {
                    let path = p.code_path();
                    if is_path_start(&path[0]) || path[0].starts_with(char::is_lowercase) {
                        parsed.refs.push(Ref {
                            scope: names(&scope),
                            path,
                            line,
                        });
                    }
                } else {
                    p.pos += 1;
                }
            }
            _ => p.pos += 1,
        }
    }
    parsed
}
