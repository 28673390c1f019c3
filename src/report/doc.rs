//! The report as a document: headings, paragraphs, lists, tables and figures, independent of the
//! format. [`super::content`] builds it once; [`super::markdown`] and [`super::html`] render it, so
//! `report.md` and `report.html` always say the same thing.

/// Column alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Text aligned left (names, labels).
    Left,
    /// Text aligned right (numbers).
    Right,
}

/// A table: a header row, optional column groups, one alignment per column, the rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The column headers.
    pub header: Vec<String>,
    /// Optional labels over runs of columns, `(label, columns spanned)`, covering every column
    /// (an empty label over columns without a group). HTML draws them as a row above the header;
    /// formats without spans prefix each column's header with its group's label.
    pub groups: Vec<(String, usize)>,
    /// One alignment per column.
    pub align: Vec<Align>,
    /// The body rows, each with one cell per column, as display text.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table whose first column is left-aligned and the others right-aligned (numbers).
    pub fn numeric(header: Vec<String>) -> Self {
        let align = (0..header.len())
            .map(|i| if i == 0 { Align::Left } else { Align::Right })
            .collect();
        Self {
            header,
            groups: Vec::new(),
            align,
            rows: Vec::new(),
        }
    }

    /// A table of text, every column left-aligned.
    pub fn text(header: Vec<String>) -> Self {
        let align = vec![Align::Left; header.len()];
        Self {
            header,
            groups: Vec::new(),
            align,
            rows: Vec::new(),
        }
    }

    /// Each column's header with its group's label in front (`original: best run`), for formats
    /// that cannot span a label over columns.
    pub fn flat_header(&self) -> Vec<String> {
        let mut labels = Vec::with_capacity(self.header.len());
        for (label, span) in &self.groups {
            labels.extend(std::iter::repeat_n(label.as_str(), *span));
        }
        self.header
            .iter()
            .enumerate()
            .map(|(i, h)| match labels.get(i) {
                Some(g) if !g.is_empty() => format!("{g}: {h}"),
                _ => h.clone(),
            })
            .collect()
    }
}

/// An SVG plot, written to `plots/<file>` and inlined in the HTML.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name under `plots/`.
    pub file: String,
    /// The caption under the plot.
    pub caption: String,
    /// The SVG file's text.
    pub svg: String,
}

/// One block of the document, in reading order.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// Level 1 is the title.
    Heading {
        /// Heading level: 1 is the title (HTML clamps it to 1..=6).
        level: u8,
        /// The heading's text.
        text: String,
    },
    /// A paragraph of text.
    Paragraph(String),
    /// A bullet list, one item per entry.
    List(Vec<String>),
    /// A table.
    Table(Table),
    /// A plot.
    Figure(Figure),
}

/// The report as format-free blocks, rendered by `markdown`, `html` and `text` alike.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Document {
    /// The blocks, in reading order.
    pub blocks: Vec<Block>,
}

impl Document {
    /// Adds a heading of `level` (1 is the title).
    pub fn heading(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading {
            level,
            text: text.into(),
        });
    }

    /// Adds a paragraph.
    pub fn paragraph(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Paragraph(text.into()));
    }

    /// Adds a bullet list; an empty list adds nothing.
    pub fn list(&mut self, items: Vec<String>) {
        if !items.is_empty() {
            self.blocks.push(Block::List(items));
        }
    }

    /// Adds a table.
    pub fn table(&mut self, table: Table) {
        self.blocks.push(Block::Table(table));
    }

    /// Adds a plot.
    pub fn figure(&mut self, figure: Figure) {
        self.blocks.push(Block::Figure(figure));
    }

    /// Every figure, in document order.
    pub fn figures(&self) -> impl Iterator<Item = &Figure> {
        self.blocks.iter().filter_map(|b| match b {
            Block::Figure(f) => Some(f),
            _ => None,
        })
    }
}
