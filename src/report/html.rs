//! `report.html`: the document as one self-contained HTML page (styles inline, plots inlined as
//! SVG, no external resource), readable offline and printable.

use super::doc::{Align, Block, Document, Table};

const STYLE: &str = "
body { font-family: 'DejaVu Sans', 'Segoe UI', Helvetica, Arial, sans-serif; color: #1a1a1a;
       max-width: 1250px; margin: 2em auto; padding: 0 1em; line-height: 1.45; font-size: 15px; }
h1 { font-size: 1.7em; border-bottom: 2px solid #1f4e79; padding-bottom: .2em; }
h2 { font-size: 1.35em; margin-top: 2em; border-bottom: 1px solid #ccc; padding-bottom: .15em; }
h3 { font-size: 1.12em; margin-top: 1.5em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .88em; }
th, td { border: 1px solid #c8c8c8; padding: .25em .55em; vertical-align: top; }
th { background: #eef2f7; text-align: center; }
th.g { background: #dde5ef; }
div.t { overflow-x: auto; }
td.r { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr:nth-child(even) td { background: #fafafa; }
figure { margin: 1em 0 1.6em; }
figure svg { max-width: 100%; height: auto; border: 1px solid #e2e2e2; }
figcaption { font-size: .9em; color: #444; margin-top: .3em; }
ul { padding-left: 1.4em; }
";

/// The document as one self-contained HTML page titled `title` (style and plots inline).
pub fn render(title: &str, doc: &Document) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!("<title>{}</title>\n", escape(title)));
    out.push_str(&format!("<style>{STYLE}</style>\n</head>\n<body>\n"));
    for block in &doc.blocks {
        match block {
            Block::Heading { level, text } => {
                let level = (*level).clamp(1, 6);
                out.push_str(&format!("<h{level}>{}</h{level}>\n", escape(text)));
            }
            Block::Paragraph(text) => out.push_str(&format!("<p>{}</p>\n", escape(text))),
            Block::List(items) => {
                out.push_str("<ul>\n");
                for item in items {
                    out.push_str(&format!("<li>{}</li>\n", escape(item)));
                }
                out.push_str("</ul>\n");
            }
            Block::Table(table) => render_table(table, &mut out),
            Block::Figure(f) => {
                out.push_str("<figure>\n");
                out.push_str(svg_body(&f.svg));
                out.push_str(&format!(
                    "\n<figcaption>{}</figcaption>\n</figure>\n",
                    escape(&f.caption)
                ));
            }
        }
    }
    out.push_str("</body>\n</html>\n");
    out
}

fn render_table(table: &Table, out: &mut String) {
    out.push_str("<div class=\"t\"><table>\n<thead>");
    if !table.groups.is_empty() {
        out.push_str("<tr>");
        for (label, span) in &table.groups {
            out.push_str(&format!(
                "<th colspan=\"{span}\" class=\"g\">{}</th>",
                escape(label)
            ));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("<tr>");
    for cell in &table.header {
        out.push_str(&format!("<th>{}</th>", escape(cell)));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in &table.rows {
        out.push_str("<tr>");
        for (i, cell) in row.iter().enumerate() {
            match table.align.get(i) {
                Some(Align::Right) => {
                    out.push_str(&format!("<td class=\"r\">{}</td>", escape(cell)))
                }
                _ => out.push_str(&format!("<td>{}</td>", escape(cell))),
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table></div>\n");
}

/// The `<svg>` element of an SVG file, without the XML declaration that may precede it.
fn svg_body(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |i| &svg[i..]).trim_end()
}

/// `text` with `&`, `<`, `>` and `"` escaped, for HTML text and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::doc::Figure;

    #[test]
    fn text_is_escaped_and_svg_is_inlined_without_its_declaration() {
        let mut doc = Document::default();
        doc.paragraph("a < b & c");
        doc.figure(Figure {
            file: "x.svg".into(),
            caption: "\"x\"".into(),
            svg: "<?xml version=\"1.0\"?>\n<svg width=\"1\"></svg>\n".into(),
        });
        let html = render("t", &doc);
        assert!(html.contains("<p>a &lt; b &amp; c</p>"));
        assert!(html.contains("<figure>\n<svg width=\"1\"></svg>\n<figcaption>&quot;x&quot;"));
        assert!(!html.contains("<?xml"));
    }
}
