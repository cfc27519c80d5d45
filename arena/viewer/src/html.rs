//! Assembling the self-contained viewer page: the HTML template with its stylesheet, script and
//! replay data inlined, and the `<iframe srcdoc>` fragment for embedding it in another page.

use super::data::ViewerData;

const TEMPLATE: &str = include_str!("../assets/viewer.html");
const CSS: &str = include_str!("../assets/viewer.css");
const JS: &str = include_str!("../assets/viewer.js");

/// Escapes text for HTML element content and attribute values (the reports crate's escape, so
/// the viewer and the HTML report escape alike).
pub use reports::html::escape as escape_html;

/// JSON made safe inside `<script type="application/json">`: `<`, `>` and `&` only occur inside
/// JSON strings, where their `\u` escapes mean the same, so no `</script>` can end the block.
fn script_safe_json(json: &str) -> String {
    json.replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

/// Fills `{{KEY}}` placeholders of the template in one pass, so that text substituted for one
/// placeholder is never scanned for another.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        let Some(len) = rest[start + 2..].find("}}") else {
            break;
        };
        let key = &rest[start + 2..start + 2 + len];
        match values.iter().find(|(k, _)| *k == key) {
            Some((_, v)) => {
                out.push_str(&rest[..start]);
                out.push_str(v);
            }
            None => out.push_str(&rest[..start + 4 + len]),
        }
        rest = &rest[start + 4 + len..];
    }
    out.push_str(rest);
    out
}

/// The whole page for `data`, titled `title` (plain text; escaped here).
pub fn page(data: &ViewerData, title: &str) -> Result<String, serde_json::Error> {
    let json = script_safe_json(&serde_json::to_string(data)?);
    let title = escape_html(title);
    Ok(fill(
        TEMPLATE,
        &[("TITLE", &title), ("CSS", CSS), ("JS", JS), ("DATA", &json)],
    ))
}

/// An `<iframe>` whose `srcdoc` is the page: isolated from the embedding page's ids, styles and
/// scripts, so a report can hold several viewers.
pub fn iframe(page: &str, title: &str, height_px: u32) -> String {
    format!(
        "<iframe class=\"arena-replay\" title=\"{}\" style=\"width:100%;height:{height_px}px;border:1px solid #ccc;border-radius:4px\" loading=\"lazy\" srcdoc=\"{}\"></iframe>",
        escape_html(title),
        escape_html(page)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_replaces_known_keys_once_and_keeps_unknown_ones() {
        let t = "a {{X}} b {{Y}} c {{Z}}";
        assert_eq!(
            fill(t, &[("X", "{{Y}}"), ("Y", "2")]),
            "a {{Y}} b 2 c {{Z}}"
        );
        assert_eq!(fill("no keys", &[("X", "1")]), "no keys");
        assert_eq!(fill("open {{X", &[("X", "1")]), "open {{X");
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
    fn iframe_srcdoc_holds_the_page_escaped() {
        let page = "<p class=\"x\">a & 'b'</p>";
        let f = iframe(page, "t\"1", 800);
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
        for key in ["{{TITLE}}", "{{CSS}}", "{{JS}}", "{{DATA}}"] {
            assert!(TEMPLATE.contains(key), "{key} missing from viewer.html");
        }
        assert!(!JS.contains("{{") && !CSS.contains("{{"));
    }
}
