//! Lexical analysis: words (lower-cased), numbers, commas and question marks, with their byte
//! spans in the input.

use crate::LangError;

/// A token.
#[derive(Debug, Clone, PartialEq)]
pub enum Token {
    /// A word, lower-cased.
    Word(String),
    /// A number.
    Number(f64),
    /// `,` (or `;`).
    Comma,
    /// `?`.
    Question,
}

/// A token and its byte range.
#[derive(Debug, Clone, PartialEq)]
pub struct Spanned {
    /// The token.
    pub token: Token,
    /// Byte range in the input.
    pub span: (usize, usize),
}

/// Splits `text` into tokens; `.` and `!` end nothing and are skipped, other symbols are errors.
pub fn tokenize(text: &str) -> Result<Vec<Spanned>, LangError> {
    let mut out = vec![];
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let mut i = 0;
    while i < chars.len() {
        let (start, c) = chars[i];
        if c.is_whitespace() || c == '.' && !chars.get(i + 1).is_some_and(|(_, d)| d.is_ascii_digit()) || c == '!' {
            i += 1;
            continue;
        }
        if c == ',' || c == ';' {
            out.push(Spanned { token: Token::Comma, span: (start, start + 1) });
            i += 1;
            continue;
        }
        if c == '°' {
            out.push(Spanned { token: Token::Word("degrees".into()), span: (start, start + c.len_utf8()) });
            i += 1;
            continue;
        }
        if c == '?' {
            out.push(Spanned { token: Token::Question, span: (start, start + 1) });
            i += 1;
            continue;
        }
        let numeric_start = c.is_ascii_digit() || ((c == '-' || c == '+' || c == '.') && chars.get(i + 1).is_some_and(|(_, d)| d.is_ascii_digit() || *d == '.'));
        if numeric_start {
            let mut j = i + 1;
            while j < chars.len() && (chars[j].1.is_ascii_digit() || chars[j].1 == '.' || chars[j].1 == 'e' || ((chars[j].1 == '-' || chars[j].1 == '+') && chars[j - 1].1 == 'e')) {
                j += 1;
            }
            let end = chars.get(j).map_or(text.len(), |(b, _)| *b);
            let s = &text[start..end];
            let value: f64 = s.parse().map_err(|_| LangError::at(text, (start, end), format!("'{s}' is not a number")))?;
            out.push(Spanned { token: Token::Number(value), span: (start, end) });
            i = j;
            continue;
        }
        if c.is_alphabetic() {
            let mut j = i + 1;
            while j < chars.len() && (chars[j].1.is_alphanumeric() || chars[j].1 == '_' || chars[j].1 == '\'' || chars[j].1 == '-') {
                j += 1;
            }
            let end = chars.get(j).map_or(text.len(), |(b, _)| *b);
            out.push(Spanned { token: Token::Word(text[start..end].to_lowercase()), span: (start, end) });
            i = j;
            continue;
        }
        return Err(LangError::at(text, (start, start + c.len_utf8()), format!("unexpected character '{c}'")));
    }
    Ok(out)
}
