//! `report.md`: the document as GitHub-flavoured Markdown, the plots linked from `plots/`.

use super::doc::{Align, Block, Document, Table};
use super::folder::PLOTS_DIR;

/// The document as GitHub-flavoured Markdown, plots linked from `plots/`.
pub fn render(doc: &Document) -> String {
    let mut out = String::new();
    for block in &doc.blocks {
        match block {
            Block::Heading { level, text } => {
                out.push_str(&"#".repeat(*level as usize));
                out.push(' ');
                out.push_str(&inline(text));
                out.push('\n');
            }
            Block::Paragraph(text) => {
                out.push_str(&inline(text));
                out.push('\n');
            }
            Block::List(items) => {
                for item in items {
                    out.push_str("- ");
                    out.push_str(&inline(item));
                    out.push('\n');
                }
            }
            Block::Table(table) => render_table(table, &mut out),
            Block::Figure(f) => {
                out.push_str(&format!(
                    "![{}]({PLOTS_DIR}/{})\n\n*{}*\n",
                    inline(&f.caption),
                    f.file,
                    inline(&f.caption)
                ));
            }
        }
        out.push('\n');
    }
    out
}

fn render_table(table: &Table, out: &mut String) {
    let row = |cells: &[String], out: &mut String| {
        out.push('|');
        for cell in cells {
            out.push(' ');
            out.push_str(&cell_text(cell));
            out.push_str(" |");
        }
        out.push('\n');
    };
    row(&table.flat_header(), out);
    out.push('|');
    for align in &table.align {
        out.push_str(match align {
            Align::Left => " --- |",
            Align::Right => " ---: |",
        });
    }
    out.push('\n');
    for cells in &table.rows {
        row(cells, out);
    }
}

/// Markdown's special characters in running text, escaped.
fn inline(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        // Brackets stay: without a following `(` they are not a link.
        if matches!(c, '*' | '_' | '`' | '<' | '>' | '\\') {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// A table cell: also `|` escaped and no line breaks.
fn cell_text(text: &str) -> String {
    inline(text).replace('|', "\\|").replace('\n', " ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_escape_pipes_and_align_numbers_right() {
        let mut doc = Document::default();
        let mut t = Table::numeric(vec!["metric".into(), "value".into()]);
        t.groups = vec![(String::new(), 1), ("run 1".into(), 1)];
        t.rows.push(vec!["a | b_c".into(), "1.0".into()]);
        doc.table(t);
        assert_eq!(
            render(&doc),
            "| metric | run 1: value |\n| --- | ---: |\n| a \\| b\\_c | 1.0 |\n\n"
        );
    }
}
