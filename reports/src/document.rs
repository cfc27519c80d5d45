//! The report as data: a title, a lead and sections of paragraphs, tables, plots, lists and
//! replay viewers. [`crate::sections`] builds one [`Document`] from the tournament data;
//! [`crate::templates`] renders it as Markdown (`report.md`) and as HTML (`report.html`), so the
//! two files cannot drift apart.
//!
//! Everything here is plain text and numbers already formatted; the templates decide markup
//! and escaping. The one exception is [`Replay::fragment`], trusted HTML made by the viewer.

use serde::Serialize;

/// How a run of text looks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Style {
    /// Ordinary text.
    Plain,
    /// Strong emphasis.
    Bold,
    /// Code, a file name or a command.
    Code,
    /// A link to a section of the same document ([`Span::target`]).
    Link,
}

/// A run of text in one style.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Span {
    /// How it looks.
    pub style: Style,
    /// The text (plain; the templates escape it).
    pub text: String,
    /// For [`Style::Link`]: the id of the section it points to.
    pub target: Option<String>,
}

/// Text with a little inline markup: spans in order.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Text(pub Vec<Span>);

impl Text {
    /// Empty text.
    pub fn new() -> Self {
        Self::default()
    }

    fn push(mut self, style: Style, text: impl Into<String>, target: Option<String>) -> Self {
        let text = text.into();
        if !text.is_empty() {
            self.0.push(Span {
                style,
                text,
                target,
            });
        }
        self
    }

    /// Appends plain text.
    pub fn plain(self, text: impl Into<String>) -> Self {
        self.push(Style::Plain, text, None)
    }

    /// Appends bold text.
    pub fn bold(self, text: impl Into<String>) -> Self {
        self.push(Style::Bold, text, None)
    }

    /// Appends code.
    pub fn code(self, text: impl Into<String>) -> Self {
        self.push(Style::Code, text, None)
    }

    /// Appends a link to the section with id `target`.
    pub fn link(self, text: impl Into<String>, target: impl Into<String>) -> Self {
        self.push(Style::Link, text, Some(target.into()))
    }

    /// The text without its markup.
    pub fn to_plain(&self) -> String {
        self.0.iter().map(|s| s.text.as_str()).collect()
    }
}

impl From<&str> for Text {
    fn from(text: &str) -> Self {
        Text::new().plain(text)
    }
}

impl From<String> for Text {
    fn from(text: String) -> Self {
        Text::new().plain(text)
    }
}

/// What a paragraph or a list is for; the HTML page styles each differently.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Tone {
    /// Body text.
    #[default]
    Normal,
    /// The summary under the title.
    Lead,
    /// A side remark (smaller, muted).
    Note,
    /// Something the reader must not miss.
    Warning,
}

/// A table column.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Column {
    /// The header (plain text).
    pub label: String,
    /// Numbers: right-aligned in HTML.
    pub numeric: bool,
    /// Long free text (messages): allowed to wrap anywhere in HTML.
    pub long_text: bool,
}

impl Column {
    /// A text column.
    pub fn text(label: &str) -> Self {
        Self {
            label: label.to_owned(),
            numeric: false,
            long_text: false,
        }
    }

    /// A numeric column.
    pub fn num(label: &str) -> Self {
        Self {
            numeric: true,
            ..Self::text(label)
        }
    }

    /// A column of long free text.
    pub fn long(label: &str) -> Self {
        Self {
            long_text: true,
            ..Self::text(label)
        }
    }
}

/// A table cell.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Cell {
    /// Its content.
    pub text: Text,
    /// A row header (bold in Markdown, `<th>` in HTML).
    pub header: bool,
    /// A background colour (`#rrggbb`), where colour carries meaning (HTML only; the
    /// table's [`Table::legend`] explains it).
    pub background: Option<String>,
    /// A tooltip (plain text; HTML only).
    pub tooltip: Option<String>,
}

impl Cell {
    /// A cell of plain text.
    pub fn new(text: impl Into<Text>) -> Self {
        Self {
            text: text.into(),
            ..Self::default()
        }
    }

    /// A row header cell.
    pub fn header(text: impl Into<Text>) -> Self {
        Self {
            header: true,
            ..Self::new(text)
        }
    }
}

/// A table.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Table {
    /// The columns.
    pub columns: Vec<Column>,
    /// The rows, one cell per column.
    pub rows: Vec<Vec<Cell>>,
    /// A matrix (row entrant × column entrant): centred cells in HTML.
    pub matrix: bool,
    /// What the cell colours mean, shown where they are (HTML).
    pub legend: Option<String>,
}

/// A plot written under `plots/` as `STEM.png` and `STEM.svg`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plot {
    /// The file stem.
    pub stem: String,
    /// Its caption (plain text), also the image's alternative text.
    pub caption: String,
    /// The PNG as a `data:` URI, filled in for the self-contained HTML page.
    pub data_uri: Option<String>,
}

/// An embedded replay viewer of one match.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Replay {
    /// The match key (as in `matches.csv`).
    pub match_id: String,
    /// Its section id (letters, digits, `-` and `_`), for links.
    pub anchor: String,
    /// Heading (plain text).
    pub title: String,
    /// Why this match is shown, and its result (plain text).
    pub why: String,
    /// Warnings (plain text).
    pub warnings: Vec<String>,
    /// Where its replay file is, relative to the report (plain text).
    pub replay_file: String,
    /// The viewer: trusted HTML (an `<iframe srcdoc>`), placed as it is.
    pub fragment: String,
}

/// A piece of a section.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Block {
    /// A paragraph.
    Paragraph {
        /// What it is for.
        tone: Tone,
        /// Its text.
        text: Text,
    },
    /// A bulleted list.
    List {
        /// What it is for.
        tone: Tone,
        /// Its items.
        items: Vec<Text>,
    },
    /// A table.
    Table(Table),
    /// A plot.
    Plot(Plot),
    /// A replay viewer.
    Replay(Replay),
}

impl Block {
    /// A body paragraph.
    pub fn paragraph(text: impl Into<Text>) -> Self {
        Self::Paragraph {
            tone: Tone::Normal,
            text: text.into(),
        }
    }

    /// A paragraph of the given tone.
    pub fn toned(tone: Tone, text: impl Into<Text>) -> Self {
        Self::Paragraph {
            tone,
            text: text.into(),
        }
    }
}

/// A section: a heading and its blocks. Subsections follow their section in
/// [`Document::sections`] with a greater [`Section::level`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Section {
    /// Heading level: 2 for a section, 3 for a subsection.
    pub level: u8,
    /// The heading (plain text).
    pub title: String,
    /// Its id (letters, digits, `-`), for links; `None` for none.
    pub id: Option<String>,
    /// Its entry in the HTML page's table of contents, if any.
    pub toc: Option<String>,
    /// Its content.
    pub blocks: Vec<Block>,
}

impl Section {
    /// A level-2 section with an id and a table-of-contents entry.
    pub fn new(id: &str, title: &str, toc: &str) -> Self {
        Self {
            level: 2,
            title: title.to_owned(),
            id: Some(id.to_owned()),
            toc: Some(toc.to_owned()),
            blocks: Vec::new(),
        }
    }

    /// A subsection, without an id.
    pub fn sub(title: impl Into<String>) -> Self {
        Self {
            level: 3,
            title: title.into(),
            id: None,
            toc: None,
            blocks: Vec::new(),
        }
    }

    /// Appends a block.
    pub fn with(mut self, block: Block) -> Self {
        self.blocks.push(block);
        self
    }

    /// Appends blocks (e.g. an `Option<Block>`).
    pub fn with_all(mut self, blocks: impl IntoIterator<Item = Block>) -> Self {
        self.blocks.extend(blocks);
        self
    }
}

/// The whole report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Document {
    /// The title (plain text).
    pub title: String,
    /// The blocks between the title and the first section.
    pub lead: Vec<Block>,
    /// The sections, in order.
    pub sections: Vec<Section>,
}

impl Document {
    /// The plots of the document, for filling in their [`Plot::data_uri`].
    pub fn plots_mut(&mut self) -> impl Iterator<Item = &mut Plot> {
        self.sections
            .iter_mut()
            .flat_map(|s| s.blocks.iter_mut())
            .chain(self.lead.iter_mut())
            .filter_map(|b| match b {
                Block::Plot(p) => Some(p),
                _ => None,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_keeps_its_spans_in_order_and_drops_empty_ones() {
        let t = Text::new()
            .plain("run ")
            .code("arena")
            .plain("")
            .bold("now")
            .link(" (x)", "x");
        assert_eq!(t.0.len(), 4);
        assert_eq!(t.to_plain(), "run arenanow (x)");
        assert_eq!(t.0[3].target.as_deref(), Some("x"));
    }

    #[test]
    fn blocks_serialise_with_their_kind() {
        let v = serde_json::to_value(Block::paragraph("hi")).expect("json");
        assert_eq!(v["kind"], "paragraph");
        assert_eq!(v["tone"], "normal");
        assert_eq!(v["text"][0]["style"], "plain");
        let v = serde_json::to_value(Block::Table(Table::default())).expect("json");
        assert_eq!(v["kind"], "table");
        assert!(v["rows"].as_array().is_some_and(Vec::is_empty));
    }
}
