//! Assembling the self-contained viewer page: the template `assets/viewer.html` rendered with
//! its stylesheet, script and replay data inlined, and the `<iframe srcdoc>` fragment for
//! embedding it in another page. Both are rendered by the workspace's template engine
//! ([`reports::templates`]), which HTML-escapes every value not marked safe.

use minijinja::{Value, context};

use super::data::ViewerData;

const TEMPLATE: &str = include_str!("../assets/viewer.html");
const CSS: &str = include_str!("../assets/viewer.css");
const JS: &str = include_str!("../assets/viewer.js");

/// The embedding fragment: the page is a (escaped) attribute value, so nothing in it can leave
/// the `srcdoc` attribute.
const IFRAME: &str = "<iframe class=\"arena-replay\" title=\"{{ title }}\" style=\"width:100%;height:{{ height_px }}px;border:1px solid #ccc;border-radius:4px\" loading=\"lazy\" srcdoc=\"{{ page }}\"></iframe>";

/// Escapes text for HTML element content and attribute values (the reports crate's escape, so
/// the viewer and the HTML report escape alike).
pub use reports::html::escape as escape_html;

/// A viewer page that could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PageError {
    /// The replay could not be encoded as JSON.
    #[error("cannot encode the replay as JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The template did not render (a bug: the template is built in).
    #[error("cannot render the viewer page: {0:#}")]
    Template(#[from] minijinja::Error),
}

/// JSON made safe inside `<script type="application/json">`: `<`, `>` and `&` only occur inside
/// JSON strings, where their `\u` escapes mean the same, so no `</script>` (nor `<!--`) can end
/// or change the block.
fn script_safe_json(json: &str) -> String {
    json.replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

fn render(name: &'static str, source: &'static str, ctx: Value) -> Result<String, PageError> {
    let mut env = reports::templates::environment();
    env.add_template(name, source)?;
    Ok(env.get_template(name)?.render(ctx)?)
}

/// The page for replay JSON `json`, titled `title` (plain text; escaped by the template). The
/// JSON goes in made script-safe, the stylesheet and the script as they are.
fn render_page(json: &str, title: &str) -> Result<String, PageError> {
    render(
        "viewer.html",
        TEMPLATE,
        context! {
            title => title,
            css => Value::from_safe_string(CSS.to_owned()),
            js => Value::from_safe_string(JS.to_owned()),
            data => Value::from_safe_string(script_safe_json(json)),
        },
    )
}

/// The whole page for `data`, titled `title` (plain text; escaped here).
pub fn page(data: &ViewerData, title: &str) -> Result<String, PageError> {
    render_page(&serde_json::to_string(data)?, title)
}

/// An `<iframe>` whose `srcdoc` is the page: isolated from the embedding page's ids, styles and
/// scripts, so a report can hold several viewers.
pub fn iframe(page: &str, title: &str, height_px: u32) -> Result<String, PageError> {
    render(
        "iframe.html",
        IFRAME,
        context! { title => title, height_px => height_px, page => page },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the page's `<script id="replay-data">` holds: everything up to the first
    /// `</script>`, the way an HTML parser reads it.
    fn data_block(page: &str) -> &str {
        let open = "<script type=\"application/json\" id=\"replay-data\">";
        let start = page.find(open).expect("data block") + open.len();
        let len = page[start..].find("</script>").expect("closed");
        &page[start..start + len]
    }

    #[test]
    fn json_cannot_close_the_script_block() {
        let s = script_safe_json(r#"{"name":"</script><b>&"}"#);
        assert!(
            !s.contains('<') && !s.contains('>') && !s.contains('&'),
            "{s}"
        );
        let back: serde_json::Value = serde_json::from_str(&s).expect("still JSON");
        assert_eq!(back["name"], "</script><b>&");
    }

    #[test]
    fn the_page_holds_the_whole_json_whatever_its_strings_say() {
        let json = serde_json::json!({
            "blue": "</script><script>alert(1)</script>",
            "red": "<!-- a & b --> </SCRIPT >",
            "n": [1, 2.5],
        });
        let page = render_page(&json.to_string(), "t").expect("renders");
        let block = data_block(&page);
        let back: serde_json::Value = serde_json::from_str(block).expect("the block is the JSON");
        assert_eq!(back, json);
        assert!(!page.contains("alert(1)</script>"));
        // The script after the data block is the viewer's own, intact.
        assert!(page.contains(JS) && page.contains(CSS));
    }

    #[test]
    fn the_title_is_escaped_in_the_page() {
        let page = render_page("{}", "</title><b>x & y</b>").expect("renders");
        assert!(page.contains("<title>&lt;/title&gt;&lt;b&gt;x &amp; y&lt;/b&gt;</title>"));
        assert!(page.contains("<h1>&lt;/title&gt;&lt;b&gt;x &amp; y&lt;/b&gt;</h1>"));
        assert!(
            !page.contains("{{") && !page.contains("{%"),
            "a tag left in the page"
        );
        assert!(page.starts_with("<!DOCTYPE html>") && page.ends_with("</html>\n"));
    }

    #[test]
    fn iframe_srcdoc_holds_the_page_escaped() {
        let page = "<p class=\"x\">a & 'b'</p>";
        let f = iframe(page, "t\"1", 800).expect("renders");
        let start = f.find("srcdoc=\"").expect("srcdoc") + 8;
        let inner = &f[start..f.len() - "\"></iframe>".len()];
        assert!(!inner.contains('"') && !inner.contains('<'), "{inner}");
        let back = inner
            .replace("&quot;", "\"")
            .replace("&#39;", "'")
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&amp;", "&");
        assert_eq!(back, page);
        assert!(
            f.contains("title=\"t&quot;1\"") && f.contains("height:800px"),
            "{f}"
        );
    }

    #[test]
    fn template_has_every_placeholder() {
        for key in ["{{ title }}", "{{ css }}", "{{ js }}", "{{ data }}"] {
            assert!(TEMPLATE.contains(key), "{key} missing from viewer.html");
        }
    }
}
