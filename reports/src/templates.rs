//! The one template engine of Swarm Arena's pages and generated files — the report
//! (`report.md`, `report.html`), the replay viewer page and the `new-plugin` scaffold — is
//! minijinja. Every template is embedded at build time (`include_str!`), so nothing is read
//! from disk at run time. [`environment`] sets it up alike for every user:
//!
//! - templates whose name ends in `.html` escape every value not marked safe with
//!   [`escape`](crate::html::escape) (`&`, `<`, `>`, `"` and `'`; unlike minijinja's own
//!   escaper it leaves `/` alone, so paths stay searchable and embedded pages stay small);
//!   trusted HTML goes in through [`Value::from_safe_string`] or the `safe` filter;
//! - other templates (Markdown, TOML, Rust) are not escaped;
//! - undefined variables are errors, not empty text;
//! - a template's final newline is kept, and a block tag alone on its line leaves no blank line
//!   (`trim_blocks`, `lstrip_blocks`);
//! - the filter `md_cell` makes text safe inside a Markdown table cell (`|` → `\|`, newlines
//!   → spaces).
//!
//! The report's templates are `reports/templates/report.md` and `report.html`; both render the
//! same [`Document`].

use minijinja::{
    AutoEscape, Environment, Error, Output, State, UndefinedBehavior, Value, context,
    syntax::SyntaxConfig, value::Serde,
};

use arena_results::files;

use crate::document::Document;

const REPORT_MD: &str = include_str!("../templates/report.md");
const REPORT_HTML: &str = include_str!("../templates/report.html");
const REPORT_CSS: &str = include_str!("../templates/report.css");
const REPORT_JS: &str = include_str!("../templates/report.js");

/// Writes values into HTML templates escaped with the project's [`crate::html::escape`].
fn formatter(out: &mut Output, state: &mut State, value: &Value) -> Result<(), Error> {
    if *state.auto_escape() == AutoEscape::Html && !value.is_safe() {
        let escaped = match value.as_str() {
            Some(s) => crate::html::escape(s),
            None => crate::html::escape(&value.to_string()),
        };
        return out.write_str(&escaped).map_err(Error::from);
    }
    minijinja::escape_formatter(out, state, value)
}

/// Text made safe inside a Markdown table cell.
fn md_cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// A fresh environment configured as the module documentation says, without templates.
pub fn environment() -> Environment<'static> {
    let mut env = Environment::new();
    env.set_syntax(
        SyntaxConfig::builder()
            .trim_blocks(true)
            .lstrip_blocks(true)
            .keep_trailing_newline(true)
            .build()
            .expect("the default delimiters are valid"),
    );
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    env.set_auto_escape_callback(|name| {
        if name.ends_with(".html") {
            AutoEscape::Html
        } else {
            AutoEscape::None
        }
    });
    env.set_formatter(formatter);
    env.add_filter("md_cell", |s: String| md_cell(&s));
    env
}

fn render(name: &'static str, source: &'static str, ctx: Value) -> Result<String, Error> {
    let mut env = environment();
    env.add_template(name, source)?;
    env.get_template(name)?.render(ctx)
}

/// `report.md` of `doc`.
pub fn markdown(doc: &Document) -> Result<String, Error> {
    render(
        "report.md",
        REPORT_MD,
        context! { doc => Serde(doc), plots_dir => files::PLOTS_DIR },
    )
}

/// `report.html` of `doc`: one self-contained page (the stylesheet and the script inline;
/// plots are shown where their [`crate::document::Plot::data_uri`] is filled in).
pub fn html(doc: &Document) -> Result<String, Error> {
    render(
        "report.html",
        REPORT_HTML,
        context! {
            doc => Serde(doc),
            plots_dir => files::PLOTS_DIR,
            css => Value::from_safe_string(REPORT_CSS.to_owned()),
            script => Value::from_safe_string(REPORT_JS.to_owned()),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::document::{Block, Cell, Column, Plot, Replay, Section, Table, Text, Tone};

    fn render_str(name: &str, source: &str, ctx: Value) -> Result<String, Error> {
        let mut env = environment();
        env.add_template_owned(name.to_owned(), source.to_owned())?;
        env.get_template(name)?.render(ctx)
    }

    #[test]
    fn html_templates_escape_values_and_keep_safe_ones() {
        let out = render_str(
            "t.html",
            "<p title=\"{{ v }}\">{{ v }}</p>{{ raw }}{{ marked|safe }}",
            context! {
                v => "<a href=\"x\">&'/",
                raw => Value::from_safe_string("<b>ok</b>".into()),
                marked => "<i>ok</i>",
            },
        )
        .expect("renders");
        assert_eq!(
            out,
            "<p title=\"&lt;a href=&quot;x&quot;&gt;&amp;&#39;/\">&lt;a href=&quot;x&quot;&gt;&amp;&#39;/</p><b>ok</b><i>ok</i>"
        );
    }

    #[test]
    fn other_templates_are_verbatim_and_keep_their_last_newline() {
        let out = render_str("x.toml", "a = \"{{ v }}\"\n", context! { v => "<&>" }).expect("ok");
        assert_eq!(out, "a = \"<&>\"\n");
    }

    #[test]
    fn an_undefined_variable_is_an_error() {
        let e = render_str("x.md", "{{ nope }}", context! {}).expect_err("strict");
        assert_eq!(e.kind(), minijinja::ErrorKind::UndefinedError);
    }

    fn sample() -> Document {
        Document {
            title: "Tournament report: a<b & \"c\"".into(),
            lead: vec![Block::toned(
                Tone::Lead,
                Text::new()
                    .plain("Format ")
                    .bold("x|y")
                    .plain("; ")
                    .code("a<b"),
            )],
            sections: vec![
                Section::new("s", "Sec <1>", "S").with(Block::Table(Table {
                    columns: vec![Column::text(""), Column::num("n|m"), Column::long("msg")],
                    rows: vec![vec![
                        Cell::header("r<ow>"),
                        Cell {
                            background: Some("#ffffff".into()),
                            tooltip: Some("1/0/0 of 1".into()),
                            ..Cell::new("0.50")
                        },
                        Cell::new("a|b\nc & <d>"),
                    ]],
                    matrix: true,
                    legend: Some("Cells coloured.".into()),
                })),
                Section::sub("vs <x>")
                    .with(Block::Plot(Plot {
                        stem: "p".into(),
                        caption: "P & q".into(),
                        data_uri: Some("data:image/png;base64,AAAA".into()),
                    }))
                    .with(Block::List {
                        tone: Tone::Note,
                        items: vec![Text::new().link("go <there>", "s")],
                    })
                    .with(Block::Replay(Replay {
                        match_id: "a|b|V3|base|1|a_blue".into(),
                        anchor: "replay-x".into(),
                        title: "T <1>".into(),
                        why: "Why & how.".into(),
                        warnings: vec!["W <w>".into()],
                        replay_file: "replays/x.jsonl".into(),
                        fragment: "<iframe class=\"arena-replay\"></iframe>".into(),
                    })),
            ],
        }
    }

    #[test]
    fn markdown_renders_every_block() {
        let md = markdown(&sample()).expect("renders");
        let expected = "# Tournament report: a<b & \"c\"\n\
            \n\
            Format **x|y**; `a<b`\n\
            \n\
            ## Sec <1>\n\
            \n\
            | | n\\|m | msg |\n\
            |---|---|---|\n\
            | **r<ow>** | 0.50 | a\\|b c & <d> |\n\
            \n\
            ### vs <x>\n\
            \n\
            ![P & q](plots/p.png) ([SVG](plots/p.svg))\n\
            \n\
            - [go <there>](#s)\n\
            \n\
            **T <1>**: Why & how. Replay file: `replays/x.jsonl`.\n\
            \n\
            > W <w>\n";
        assert_eq!(md, expected, "\n{md}");
    }

    #[test]
    fn html_renders_every_block_escaped() {
        let page = html(&sample()).expect("renders");
        for want in [
            "<title>Tournament report: a&lt;b &amp; &quot;c&quot;</title>",
            "<p class=\"lead\">Format <b>x|y</b>; <code>a&lt;b</code></p>",
            "<nav class=\"toc\"><a href=\"#s\">S</a></nav>",
            "<h2 id=\"s\">Sec &lt;1&gt;</h2>",
            "<table class=\"data matrix\"><thead><tr><th></th><th class=\"num\">n|m</th><th>msg</th></tr></thead><tbody>\n",
            "<tr><th>r&lt;ow&gt;</th><td class=\"num\" style=\"background:#ffffff\" title=\"1/0/0 of 1\">0.50</td><td class=\"msg\">a|b\nc &amp; &lt;d&gt;</td></tr>\n",
            "<p class=\"note\">Cells coloured.</p>",
            "<h3>vs &lt;x&gt;</h3>",
            "<figure><img src=\"data:image/png;base64,AAAA\" alt=\"P &amp; q\"><figcaption>P &amp; q (also <code>plots/p.svg</code>)</figcaption></figure>",
            "<ul class=\"note\">\n<li><a href=\"#s\">go &lt;there&gt;</a></li>\n</ul>",
            "<section class=\"replay\" id=\"replay-x\">\n<h3>T &lt;1&gt;</h3>\n<p class=\"why\">Why &amp; how. <span class=\"muted\">Replay file: <code>replays/x.jsonl</code>.</span></p>\n<p class=\"warn\">W &lt;w&gt;</p>\n<iframe class=\"arena-replay\"></iframe>\n</section>",
            "<output id=\"report-state\" hidden></output>",
        ] {
            assert!(page.contains(want), "missing {want:?} in\n{page}");
        }
        assert!(page.contains(REPORT_CSS) && page.contains(REPORT_JS));
        assert!(page.ends_with("</html>\n"));
    }

    #[test]
    fn a_plot_without_its_image_is_left_out_of_the_page() {
        let mut doc = sample();
        for p in doc.plots_mut() {
            p.data_uri = None;
        }
        assert!(!html(&doc).expect("renders").contains("<figure>"));
    }
}
