//! The text layer of a record file: lines, separators, quoted cells and numbers.
//!
//! ```text
//! file       UTF-8 (a byte-order mark is skipped; invalid bytes become U+FFFD)
//! line end   \n or \r\n;  comment: first non-blank character '#';  blank: only whitespace
//! separator  given, or the most frequent of tab, ';' and ',' in the header line outside
//!            quotes (ties in that order; none: one column)
//! cell       text up to the next separator, or "…" (a quoted cell, "" is a quote inside it,
//!            separators inside are text); numbers and names are trimmed of whitespace
//! number     Rust's f64 syntax (1, -0.5, 1e-3, NaN, inf); with a ';' or tab separator a
//!            decimal comma (0,125) is accepted: the first number with a '.' or a ','
//!            fixes the file's decimal mark, and a number with the other one is an error
//! ```
//!
//! The cost is linear in the size of the file: one pass, no allocation per cell unless the
//! cell is quoted or has a decimal comma longer than 64 bytes.
use std::borrow::Cow;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize, Serializer};

use super::record_format::RecordFormatError;

/// The column separator of a record file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(try_from = "String")]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `;`
    Semicolon,
    /// Tab.
    Tab,
}

impl Delimiter {
    /// The separator byte.
    pub fn byte(self) -> u8 {
        match self {
            Delimiter::Comma => b',',
            Delimiter::Semicolon => b';',
            Delimiter::Tab => b'\t',
        }
    }
}

impl Serialize for Delimiter {
    /// As the word [`FromStr`] reads back (`comma`, `semicolon`, `tab`).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(match self {
            Delimiter::Comma => "comma",
            Delimiter::Semicolon => "semicolon",
            Delimiter::Tab => "tab",
        })
    }
}

impl fmt::Display for Delimiter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Delimiter::Comma => "','",
            Delimiter::Semicolon => "';'",
            Delimiter::Tab => "tab",
        })
    }
}

impl FromStr for Delimiter {
    type Err = RecordFormatError;

    /// Parses `,` `;` a tab (or `\t`), or the words comma, semicolon, tab.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "," | "comma" => Ok(Delimiter::Comma),
            ";" | "semicolon" => Ok(Delimiter::Semicolon),
            "\t" | "\\t" | "tab" => Ok(Delimiter::Tab),
            _ => Err(RecordFormatError::Delimiter(s.to_string())),
        }
    }
}

impl TryFrom<String> for Delimiter {
    type Error = RecordFormatError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

/// The text of a file as machines and spreadsheets write it: UTF-8 (its byte-order mark
/// removed); UTF-16 with a byte-order mark, or without one when the first line has a zero
/// byte in every other place (ASCII text in UTF-16, little or big endian); otherwise, bytes
/// that are not UTF-8, Windows-1252 (the ANSI code page of Windows exports: `µ` is 0xB5),
/// each byte its character, 0x80–0x9F by the code page's table.
pub(crate) fn decode(bytes: &[u8]) -> Cow<'_, str> {
    let utf16 = |b: &[u8], little: bool| {
        let units: Vec<u16> = (b.chunks_exact(2))
            .map(|c| {
                if little {
                    u16::from_le_bytes([c[0], c[1]])
                } else {
                    u16::from_be_bytes([c[0], c[1]])
                }
            })
            .collect();
        Cow::Owned(String::from_utf16_lossy(&units))
    };
    if let Some(b) = bytes.strip_prefix(&[0xFF, 0xFE]) {
        return utf16(b, true);
    }
    if let Some(b) = bytes.strip_prefix(&[0xFE, 0xFF]) {
        return utf16(b, false);
    }
    let head = &bytes[..bytes.len().min(64) & !1];
    let zeros_at = |parity: usize| (head.iter().skip(parity).step_by(2)).filter(|&&b| b == 0).count();
    if head.len() >= 8 && 2 * zeros_at(1) >= head.len() / 2 {
        return utf16(bytes, true);
    }
    if head.len() >= 8 && 2 * zeros_at(0) >= head.len() / 2 {
        return utf16(bytes, false);
    }
    let text = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    match std::str::from_utf8(text) {
        Ok(t) => Cow::Borrowed(t),
        Err(_) => Cow::Owned(text.iter().map(|&b| windows_1252(b)).collect()),
    }
}

/// The character of byte `b` in Windows-1252 (its five undefined bytes as U+FFFD).
fn windows_1252(b: u8) -> char {
    const HIGH: [char; 32] = [
        '€', '\u{FFFD}', '‚', 'ƒ', '„', '…', '†', '‡', 'ˆ', '‰', 'Š', '‹', 'Œ', '\u{FFFD}', 'Ž', '\u{FFFD}',
        '\u{FFFD}', '‘', '’', '“', '”', '•', '–', '—', '˜', '™', 'š', '›', 'œ', '\u{FFFD}', 'ž', 'Ÿ',
    ];
    match b {
        0x80..=0x9F => HIGH[usize::from(b - 0x80)],
        _ => char::from(b),
    }
}

/// The lines of `text` with their 1-based numbers: each of `\r\n`, `\n` and `\r` alone (the
/// classic Mac's) ends a line, in any mixture (a file pieced together from two exports).
pub(crate) fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut rest = Some(text);
    std::iter::from_fn(move || {
        let t = rest?;
        match t.find(['\r', '\n']) {
            None => {
                rest = None;
                Some(t)
            }
            Some(i) => {
                let end = if t[i..].starts_with("\r\n") { 2 } else { 1 };
                rest = Some(&t[i + end..]);
                Some(&t[..i])
            }
        }
    })
    .enumerate()
    .map(|(k, l)| (k + 1, l))
}

/// True for a comment line (first non-blank character `#`).
pub(crate) fn is_comment(line: &str) -> bool {
    line.trim_start().starts_with('#')
}

/// True for a line of whitespace only.
pub(crate) fn is_blank(line: &str) -> bool {
    line.trim().is_empty()
}

/// The separator of a header line (module doc).
pub(crate) fn detect_delimiter(header: &str) -> Delimiter {
    let mut counts = [0usize; 3];
    let mut quoted = false;
    for b in header.bytes() {
        match b {
            b'"' => quoted = !quoted,
            b'\t' if !quoted => counts[0] += 1,
            b';' if !quoted => counts[1] += 1,
            b',' if !quoted => counts[2] += 1,
            _ => {}
        }
    }
    let order = [Delimiter::Tab, Delimiter::Semicolon, Delimiter::Comma];
    let most = counts.iter().copied().max().unwrap_or(0);
    let best = (0..3).find(|&k| counts[k] == most && most > 0).unwrap_or(2);
    order[best]
}

/// Splits `line` into cells at `sep` into `out` (cleared first), unquoting quoted cells.
///
/// # Errors
/// The reason, when a quoted cell is not closed or text follows its closing quote.
pub(crate) fn split_cells<'a>(line: &'a str, sep: u8, out: &mut Vec<Cow<'a, str>>) -> Result<(), String> {
    out.clear();
    if !line.contains('"') {
        out.extend(line.split(sep as char).map(Cow::Borrowed));
        return Ok(());
    }
    let bytes = line.as_bytes();
    let mut start = 0;
    loop {
        let mut k = start;
        while k < bytes.len() && bytes[k] == b' ' {
            k += 1;
        }
        if k < bytes.len() && bytes[k] == b'"' {
            let mut text = String::new();
            let mut j = k + 1;
            loop {
                let Some(q) = line[j..].find('"').map(|q| q + j) else {
                    return Err(format!(
                        "the quoted cell that starts at character {} is not closed",
                        k + 1
                    ));
                };
                text.push_str(&line[j..q]);
                if bytes.get(q + 1) == Some(&b'"') {
                    text.push('"');
                    j = q + 2;
                } else {
                    j = q + 1;
                    break;
                }
            }
            while j < bytes.len() && bytes[j] == b' ' {
                j += 1;
            }
            out.push(Cow::Owned(text));
            match bytes.get(j) {
                None => return Ok(()),
                Some(&b) if b == sep => start = j + 1,
                Some(_) => return Err(format!("text after the closing quote at character {j}")),
            }
        } else {
            match line[start..].find(sep as char) {
                Some(e) => {
                    out.push(Cow::Borrowed(&line[start..start + e]));
                    start += e + 1;
                }
                None => {
                    out.push(Cow::Borrowed(&line[start..]));
                    return Ok(());
                }
            }
        }
    }
}

/// Reads the numbers of one file, keeping track of its decimal mark (module doc).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Numbers {
    /// A decimal comma is possible (the separator is not a comma).
    comma_allowed: bool,
    /// The file's decimal mark, once a number has shown it.
    mark: Option<u8>,
}

impl Numbers {
    /// The reader for a file with separator `sep`.
    pub(crate) fn new(sep: u8) -> Self {
        Self {
            comma_allowed: sep != b',',
            mark: None,
        }
    }

    /// The value of a trimmed cell: `Ok(None)` when it is empty, NaN and infinities as
    /// written (the caller decides about them).
    ///
    /// # Errors
    /// The reason when the cell is not a number or uses the other decimal mark.
    pub(crate) fn parse(&mut self, cell: &str) -> Result<Option<f64>, &'static str> {
        if cell.is_empty() {
            return Ok(None);
        }
        let has_comma = self.comma_allowed && cell.contains(',');
        let mark = match (has_comma, cell.contains('.')) {
            (true, true) => return Err("not a number (both ',' and '.')"),
            (true, false) => Some(b','),
            (false, true) => Some(b'.'),
            (false, false) => None,
        };
        if let Some(m) = mark {
            match self.mark {
                None => self.mark = Some(m),
                Some(f) if f != m && m == b',' => {
                    return Err("a decimal comma in a file whose numbers use a decimal point")
                }
                Some(f) if f != m => return Err("a decimal point in a file whose numbers use a decimal comma"),
                Some(_) => {}
            }
        }
        let parsed = if has_comma {
            let mut buf = [0u8; 64];
            let b = cell.as_bytes();
            if b.len() > buf.len() {
                return Err("not a number");
            }
            for (o, &c) in buf.iter_mut().zip(b) {
                *o = if c == b',' { b'.' } else { c };
            }
            std::str::from_utf8(&buf[..b.len()])
                .ok()
                .and_then(|s| s.parse::<f64>().ok())
        } else {
            cell.parse::<f64>().ok()
        };
        parsed.map(Some).ok_or("not a number")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(line: &str, sep: u8) -> Result<Vec<String>, String> {
        let mut out = Vec::new();
        split_cells(line, sep, &mut out)?;
        Ok(out.into_iter().map(|c| c.into_owned()).collect())
    }

    #[test]
    fn malformed_quotes_are_errors() {
        let e = cells("1,\"abc,2", b',').unwrap_err();
        assert!(e.contains("not closed") && e.contains("character 3"), "{e}");
        let e = cells("1,\"abc\"x,2", b',').unwrap_err();
        assert!(e.contains("after the closing quote"), "{e}");
    }

    #[test]
    fn delimiters_parse_and_unknown_ones_are_refused() {
        let e = "|".parse::<Delimiter>().unwrap_err().to_string();
        assert!(e.contains("'|'") && e.contains("semicolon"), "{e}");
        for (s, d) in [
            (",", Delimiter::Comma),
            ("semicolon", Delimiter::Semicolon),
            ("\t", Delimiter::Tab),
        ] {
            assert_eq!(s.parse::<Delimiter>().unwrap(), d);
            assert!(!d.to_string().is_empty());
        }
        assert_eq!(Delimiter::Tab.byte(), b'\t');
    }

    #[test]
    fn numbers_refuse_text_and_mixed_decimal_marks() {
        let mut n = Numbers::new(b';');
        assert_eq!(n.parse("abc"), Err("not a number"));
        assert_eq!(n.parse("1,2.3"), Err("not a number (both ',' and '.')"));
        assert_eq!(n.parse("0,125"), Ok(Some(0.125)));
        assert!(n.parse("0.5").unwrap_err().contains("decimal point in a file"));
        let mut n = Numbers::new(b'\t');
        assert_eq!(n.parse("2.5"), Ok(Some(2.5)));
        assert!(n.parse("2,5").unwrap_err().contains("decimal comma in a file"));
        let long = format!("0,{}", "1".repeat(70));
        assert_eq!(Numbers::new(b';').parse(&long), Err("not a number"));
        let mut n = Numbers::new(b',');
        assert_eq!(n.parse("1,5"), Err("not a number"));
        assert_eq!(n.parse(""), Ok(None));
        assert_eq!(n.parse("-1e-3"), Ok(Some(-1e-3)));
        assert!(n.parse("NaN").unwrap().unwrap().is_nan());
        assert_eq!(n.parse("12"), Ok(Some(12.0)));
        assert_eq!(Numbers::new(b';').parse("-3,5E2"), Ok(Some(-350.0)));
    }

    #[test]
    fn cells_split_and_unquote() {
        assert_eq!(cells("a,b,,c", b',').unwrap(), ["a", "b", "", "c"]);
        assert_eq!(
            cells(" \"x, y\" ,\"say \"\"hi\"\"\",3", b',').unwrap(),
            ["x, y", "say \"hi\"", "3"]
        );
        assert_eq!(cells("\"a\";1,5", b';').unwrap(), ["a", "1,5"]);
        assert_eq!(cells("1,\"\"", b',').unwrap(), ["1", ""]);
    }

    #[test]
    fn separators_are_detected_from_the_header() {
        assert_eq!(detect_delimiter("Time,Disp,Force"), Delimiter::Comma);
        assert_eq!(detect_delimiter("Time;Disp;Force (kN, raw)"), Delimiter::Semicolon);
        assert_eq!(detect_delimiter("Time\tDisp\t\"a;b;c\""), Delimiter::Tab);
        assert_eq!(detect_delimiter("a;b,c"), Delimiter::Semicolon);
        assert_eq!(detect_delimiter("single"), Delimiter::Comma);
    }

    #[test]
    fn text_lines_lose_bom_and_crlf() {
        let text = decode(b"\xEF\xBB\xBFa,b\r\n# c\r\n\r\n1,2\n");
        let lines: Vec<(usize, &str)> = numbered_lines(&text).collect();
        assert_eq!(lines, [(1, "a,b"), (2, "# c"), (3, ""), (4, "1,2"), (5, "")]);
        assert!(is_comment(lines[1].1) && is_comment("  #x") && !is_comment("a#"));
        assert!(is_blank(lines[2].1) && is_blank(" \t") && !is_blank("a"));
    }

    #[test]
    fn utf16_windows_1252_and_cr_line_ends_are_read_as_text() {
        let text = "Disp (µm),Force\r\n1,2\r\n";
        let le: Vec<u8> = text.encode_utf16().flat_map(u16::to_le_bytes).collect();
        let be: Vec<u8> = text.encode_utf16().flat_map(u16::to_be_bytes).collect();
        assert_eq!(decode(&[&[0xFF, 0xFE][..], &le].concat()), text);
        assert_eq!(decode(&le), text, "without a byte-order mark");
        assert_eq!(decode(&[&[0xFE, 0xFF][..], &be].concat()), text);
        assert_eq!(decode(&be), text);
        // Windows-1252: µ is 0xB5, € 0x80
        assert_eq!(decode(b"Disp (\xB5m),\x80"), "Disp (µm),€");
        assert!(matches!(decode(b"plain,utf8"), Cow::Borrowed(_)));
        let lines: Vec<(usize, &str)> = numbered_lines("a,b\r1,2\r").collect();
        assert_eq!(lines, [(1, "a,b"), (2, "1,2"), (3, "")]);
        // mixed line ends: each ends one line, none is lost or joined
        let lines: Vec<(usize, &str)> = numbered_lines("a,b\r1,2\r\n3,4\n5,6").collect();
        assert_eq!(lines, [(1, "a,b"), (2, "1,2"), (3, "3,4"), (4, "5,6")]);
    }
}
