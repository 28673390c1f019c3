//! The report as a document: headings, paragraphs, lists, tables and figures, independent of the
//! format. [`super::content`] builds it once; [`super::markdown`] and [`super::html`] render it, so
//! `report.md` and `report.html` always say the same thing.

/// Column alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    Left,
    Right,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    /// Optional labels over runs of columns, `(label, columns spanned)`, covering every column
    /// (an empty label over columns without a group). HTML draws them as a row above the header;
    /// formats without spans prefix each column's header with its group's label.
    pub groups: Vec<(String, usize)>,
    pub align: Vec<Align>,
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
    pub caption: String,
    pub svg: String,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// Level 1 is the title.
    Heading {
        level: u8,
        text: String,
    },
    Paragraph(String),
    List(Vec<String>),
    Table(Table),
    Figure(Figure),
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Document {
    pub blocks: Vec<Block>,
}

impl Document {
    pub fn heading(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading {
            level,
            text: text.into(),
        });
    }

    pub fn paragraph(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Paragraph(text.into()));
    }

    pub fn list(&mut self, items: Vec<String>) {
        if !items.is_empty() {
            self.blocks.push(Block::List(items));
        }
    }

    pub fn table(&mut self, table: Table) {
        self.blocks.push(Block::Table(table));
    }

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
