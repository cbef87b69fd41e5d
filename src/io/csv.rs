//! CSV tables, read and written through the `csv` crate (RFC 4180 quoting): `#` comment lines
//! before the header, a header row, then records. Readers give each record with its line number,
//! so errors can say where; writers quote a field only where it needs it (a comma, quote or
//! newline inside).

use crate::error::FormatError;

/// A CSV table being written: comment lines, a header, rows.
pub struct CsvWriter {
    comments: Vec<u8>,
    writer: csv::Writer<Vec<u8>>,
    columns: usize,
}

impl CsvWriter {
    /// A table with these `# ` comment lines (each written as given after `# `) and this header.
    pub fn new<S: AsRef<str>>(comments: &[S], header: &[&str]) -> Self {
        let mut text = String::new();
        for c in comments {
            for line in c.as_ref().lines() {
                text.push_str("# ");
                text.push_str(line);
                text.push('\n');
            }
        }
        let mut writer = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
        // writing into a Vec cannot fail
        let _ = writer.write_record(header);
        Self { comments: text.into_bytes(), writer, columns: header.len() }
    }

    /// Append one row; it must have as many fields as the header.
    pub fn row<I, S>(&mut self, fields: I)
    where
        I: IntoIterator<Item = S>,
        S: AsRef<[u8]>,
    {
        let record: Vec<S> = fields.into_iter().collect();
        assert_eq!(record.len(), self.columns, "a CSV row of the wrong width (a bug of its writer)");
        // writing into a Vec cannot fail
        let _ = self.writer.write_record(record);
    }

    /// The whole table as bytes.
    pub fn into_bytes(self) -> Vec<u8> {
        let mut out = self.comments;
        // flushing into a Vec cannot fail
        out.extend(self.writer.into_inner().unwrap_or_default());
        out
    }

    /// The whole table as text (every field given was UTF-8).
    pub fn into_string(self) -> String {
        String::from_utf8(self.into_bytes()).unwrap_or_default()
    }
}

/// A CSV table read from text: its `#` comment lines, its header, its records with line numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// Comment lines (without the `#`), in file order.
    pub comments: Vec<String>,
    /// The header's fields, trimmed, and its line number.
    pub header: Vec<String>,
    pub header_line: usize,
    /// Each record's trimmed fields and line number (blank lines are skipped).
    pub records: Vec<(usize, Vec<String>)>,
}

impl CsvTable {
    /// Parse `text` (from `path`, for errors). Records may have any number of fields; the caller
    /// checks the width against the header, so its message can name both counts.
    pub fn parse(text: &str, path: &str) -> Result<Self, FormatError> {
        // comment lines kept, and blanked byte for byte (so that byte offsets, hence line numbers, stay)
        let mut comments = Vec::new();
        let mut bytes = text.as_bytes().to_vec();
        let mut start = 0;
        for line in text.split_inclusive('\n') {
            let content = line.trim_end_matches(['\n', '\r']);
            if let Some(c) = content.trim_start().strip_prefix('#') {
                comments.push(c.trim().to_string());
                bytes[start..start + content.len()].fill(b' ');
            }
            start += line.len();
        }
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(bytes.as_slice());
        // an odd number of quote characters leaves a field open to the end of the file
        if bytes.iter().filter(|&&b| b == b'"').count() % 2 == 1 {
            let last = bytes.iter().rposition(|&b| b == b'"').unwrap_or(0);
            let line = 1 + bytes[..last].iter().filter(|&&b| b == b'\n').count();
            return Err(FormatError::Malformed {
                path: path.to_string(),
                line,
                message: "a quoted field is not closed (an odd number of '\"' in the file)".into(),
            });
        }
        // line numbers from byte offsets: a record's position may lie on blank lines before it, so
        // count from its first visible byte; a line ends at "\n", "\r\n" or a lone "\r"
        let raw = text.as_bytes();
        let breaks: Vec<usize> = (0..raw.len())
            .filter(|&i| raw[i] == b'\n' || (raw[i] == b'\r' && raw.get(i + 1) != Some(&b'\n')))
            .collect();
        let line_at = |p: Option<&csv::Position>| {
            p.map_or(0, |p| {
                let mut at = p.byte() as usize;
                while at < raw.len() && matches!(bytes[at], b' ' | b'\t' | b'\r' | b'\n') {
                    at += 1;
                }
                1 + breaks.partition_point(|&n| n < at)
            })
        };
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| FormatError::Malformed {
                path: path.to_string(),
                line: line_at(e.position()),
                message: e.to_string(),
            })?;
            let line = line_at(record.position());
            let fields: Vec<String> = record.iter().map(str::to_string).collect();
            if fields.len() == 1 && fields[0].is_empty() {
                continue; // a blank (or comment) line; a row of empty fields is kept, and refused by its reader
            }
            rows.push((line, fields));
        }
        let mut rows = rows.into_iter();
        let (header_line, header) = rows.next().ok_or_else(|| FormatError::Malformed {
            path: path.to_string(),
            line: 0,
            message: "empty file: no header".into(),
        })?;
        Ok(Self { comments, header, header_line, records: rows.collect() })
    }

    /// Index of the column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|c| c == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_comments_and_line_numbers_round_trip() {
        let mut w = CsvWriter::new(&["made by a test", "second line"], &["a", "b"]);
        w.row(["1.5", "plain"]);
        w.row(["2", "with, a comma and \"quotes\""]);
        let text = w.into_string();
        assert_eq!(text, "# made by a test\n# second line\na,b\n1.5,plain\n2,\"with, a comma and \"\"quotes\"\"\"\n");
        let t = CsvTable::parse(&format!("{text}\n \n3, spaced \n"), "x.csv").unwrap();
        // CRLF and lone-CR line ends, blank lines before a record
        let crlf = CsvTable::parse("a,b\r\n1,2\r\n\r\n\r\nx,y\r\n", "c.csv").unwrap();
        assert_eq!(crlf.records[1].0, 5);
        let cr = CsvTable::parse("a,b\r1,2\rx,y\r", "r.csv").unwrap();
        assert_eq!((cr.header_line, cr.records[0].0, cr.records[1].0), (1, 2, 3));
        assert_eq!(t.comments, ["made by a test", "second line"]);
        assert_eq!((t.header_line, t.header.clone()), (3, vec!["a".to_string(), "b".to_string()]));
        assert_eq!(t.records[1], (5, vec!["2".to_string(), "with, a comma and \"quotes\"".to_string()]));
        assert_eq!(t.records[2], (8, vec!["3".to_string(), "spaced".to_string()]));
        assert_eq!(t.column("b"), Some(1));
        assert!(CsvTable::parse("# only a comment\n", "y.csv").unwrap_err().to_string().contains("no header"));
        // a row of empty fields stays (its reader refuses it); an open quote is an error on its line
        let t = CsvTable::parse("a,b\n,\n1,2\n", "z.csv").unwrap();
        assert_eq!(t.records[0], (2, vec![String::new(), String::new()]));
        let e = CsvTable::parse("a,b\n1,2\n10,\"5\n", "q.csv").unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("not closed"), "{e}");
    }

    /// A malformed record after comment lines is reported on its own line.
    #[test]
    fn errors_name_the_file_line() {
        let text = "# one\n# two, with a comma\na,b\n1,2\n\"unterminated,3\n";
        match CsvTable::parse(text, "t.csv") {
            Ok(t) => assert_eq!(t.records[0].0, 4),
            Err(FormatError::Malformed { line, .. }) => assert_eq!(line, 5),
            Err(e) => panic!("{e}"),
        }
    }
}
