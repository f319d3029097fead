//! The report as a document: a list of [`Block`]s (headings, paragraphs, lists, tables,
//! images) written once and rendered twice, as Markdown ([`Doc::markdown`]) and as a
//! self-contained HTML page ([`Doc::html`]) that links the same image files. Text is plain; a
//! span between backquotes is code in both.

/// A table column's alignment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    Left,
    Right,
}

/// One block of the document.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// A heading of level 1–3.
    Heading(u8, String),
    Paragraph(String),
    List(Vec<String>),
    Table {
        header: Vec<String>,
        align: Vec<Align>,
        rows: Vec<Vec<String>>,
    },
    /// Images side by side, each with its file (relative to the report) and caption.
    Images(Vec<(String, String)>),
    /// A preformatted line (the command line).
    Code(String),
}

/// A document.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Doc {
    pub title: String,
    pub blocks: Vec<Block>,
}

impl Doc {
    pub fn new(title: &str) -> Doc {
        Doc {
            title: title.to_string(),
            blocks: vec![Block::Heading(1, title.to_string())],
        }
    }

    pub fn push(&mut self, b: Block) {
        self.blocks.push(b);
    }

    pub fn heading(&mut self, level: u8, text: impl Into<String>) {
        self.push(Block::Heading(level, text.into()));
    }

    pub fn para(&mut self, text: impl Into<String>) {
        self.push(Block::Paragraph(text.into()));
    }

    /// A table whose first column is left-aligned and the others right-aligned.
    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) {
        let align = (0..header.len())
            .map(|i| if i == 0 { Align::Left } else { Align::Right })
            .collect();
        self.push(Block::Table {
            header: header.iter().map(|h| h.to_string()).collect(),
            align,
            rows,
        });
    }

    /// The document as GitHub-flavoured Markdown.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => out.push_str(&format!("{} {t}\n\n", "#".repeat(*l as usize))),
                Block::Paragraph(t) => out.push_str(&format!("{t}\n\n")),
                Block::List(items) => {
                    for i in items {
                        out.push_str(&format!("- {i}\n"));
                    }
                    out.push('\n');
                }
                Block::Table { header, align, rows } => {
                    let cell = |s: &str| s.replace('|', "\\|");
                    out.push_str(&format!(
                        "| {} |\n",
                        header.iter().map(|h| cell(h)).collect::<Vec<_>>().join(" | ")
                    ));
                    let rule: Vec<&str> = align
                        .iter()
                        .map(|a| match a {
                            Align::Left => "---",
                            Align::Right => "---:",
                        })
                        .collect();
                    out.push_str(&format!("| {} |\n", rule.join(" | ")));
                    for r in rows {
                        out.push_str(&format!(
                            "| {} |\n",
                            r.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ")
                        ));
                    }
                    out.push('\n');
                }
                Block::Images(images) => {
                    // A one-row table holds the images side by side, the captions below.
                    let head: Vec<String> = images.iter().map(|(f, c)| format!("![{c}]({f})")).collect();
                    out.push_str(&format!("| {} |\n", head.join(" | ")));
                    out.push_str(&format!("|{}\n", " --- |".repeat(images.len())));
                    let caps: Vec<String> = images.iter().map(|(_, c)| c.clone()).collect();
                    out.push_str(&format!("| {} |\n\n", caps.join(" | ")));
                }
                Block::Code(t) => out.push_str(&format!("```\n{t}\n```\n\n")),
            }
        }
        out
    }

    /// The document as one HTML page.
    pub fn html(&self) -> String {
        let mut out = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n\
             <style>\nbody {{ font-family: sans-serif; max-width: 72em; margin: 2em auto; padding: 0 1em; }}\n\
             table {{ border-collapse: collapse; margin: 1em 0; }}\n\
             th, td {{ border: 1px solid #ccc; padding: 0.2em 0.6em; }}\n\
             td.r, th.r {{ text-align: right; font-variant-numeric: tabular-nums; }}\n\
             figure {{ display: inline-block; margin: 0.5em; vertical-align: top; }}\n\
             figcaption {{ font-size: 0.9em; max-width: 40em; }}\n\
             code, pre {{ background: #f4f4f4; }}\n</style>\n</head>\n<body>\n",
            escape(&self.title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => out.push_str(&format!("<h{l}>{}</h{l}>\n", inline(t))),
                Block::Paragraph(t) => out.push_str(&format!("<p>{}</p>\n", inline(t))),
                Block::List(items) => {
                    out.push_str("<ul>\n");
                    for i in items {
                        out.push_str(&format!("<li>{}</li>\n", inline(i)));
                    }
                    out.push_str("</ul>\n");
                }
                Block::Table { header, align, rows } => {
                    let class = |i: usize| match align.get(i) {
                        Some(Align::Right) => " class=\"r\"",
                        _ => "",
                    };
                    out.push_str("<table>\n<tr>");
                    for (i, h) in header.iter().enumerate() {
                        out.push_str(&format!("<th{}>{}</th>", class(i), inline(h)));
                    }
                    out.push_str("</tr>\n");
                    for r in rows {
                        out.push_str("<tr>");
                        for (i, c) in r.iter().enumerate() {
                            out.push_str(&format!("<td{}>{}</td>", class(i), inline(c)));
                        }
                        out.push_str("</tr>\n");
                    }
                    out.push_str("</table>\n");
                }
                Block::Images(images) => {
                    out.push_str("<div>\n");
                    for (f, c) in images {
                        out.push_str(&format!(
                            "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                            escape(f),
                            escape(c),
                            inline(c)
                        ));
                    }
                    out.push_str("</div>\n");
                }
                Block::Code(t) => out.push_str(&format!("<pre>{}</pre>\n", escape(t))),
            }
        }
        out.push_str("</body>\n</html>\n");
        out
    }
}

/// HTML-escapes text.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escaped text with `code` spans.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            out.push_str(&format!("<code>{}</code>", escape(part)));
        } else {
            out.push_str(&escape(part));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_renderings() {
        let mut d = Doc::new("R & D");
        d.para("run `a < b`");
        d.table(&["method", "RMSE"], vec![vec!["x|y".into(), "0.1".into()]]);
        d.push(Block::Images(vec![("p.png".into(), "a plot".into())]));
        let md = d.markdown();
        assert!(md.starts_with("# R & D\n"));
        assert!(md.contains("| method | RMSE |\n| --- | ---: |\n| x\\|y | 0.1 |"));
        assert!(md.contains("![a plot](p.png)"));
        let h = d.html();
        assert!(h.contains("<title>R &amp; D</title>"));
        assert!(h.contains("run <code>a &lt; b</code>"));
        assert!(h.contains("<td class=\"r\">0.1</td>"));
        assert!(h.contains("<img src=\"p.png\""));
    }
}
