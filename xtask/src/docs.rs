//! docs/MODEL.md rendered to an HTML fragment for the FMU's documentation/index.html.

use pulldown_cmark::{html, Event, Options, Parser, Tag, TagEnd};

/// The Markdown as HTML (tables on). Links to other files of docs/ do not exist inside the FMU:
/// their text is kept and the link dropped; links to anchors and to web addresses stay.
pub fn model_html(markdown: &str) -> String {
    let mut inside_dropped = Vec::new();
    let events = Parser::new_ext(markdown, Options::ENABLE_TABLES).filter_map(|e| match e {
        Event::Start(Tag::Link { ref dest_url, .. }) => {
            let keep = dest_url.starts_with('#') || dest_url.starts_with("http://") || dest_url.starts_with("https://");
            inside_dropped.push(!keep);
            keep.then_some(e)
        }
        Event::End(TagEnd::Link) => {
            let dropped = inside_dropped.pop().unwrap_or(false);
            (!dropped).then_some(e)
        }
        other => Some(other),
    });
    let mut out = String::with_capacity(markdown.len() * 2);
    html::push_html(&mut out, events);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_code_and_links() {
        let h = model_html("# T\n\n| a | b |\n|---|---|\n| `x` | 1 |\n\nsee [solvers](solvers.md) and [s2](#s2)\n");
        assert!(h.contains("<table>") && h.contains("<code>x</code>"), "{h}");
        assert!(h.contains("see solvers and <a href=\"#s2\">s2</a>"), "{h}");
    }

    #[test]
    fn the_model_specification_renders_and_stays_inside_the_repository() {
        let md = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/MODEL.md")).unwrap();
        let h = model_html(&md);
        for n in 1..=7 {
            assert!(h.contains(&format!("<h2>{n}. ")), "section {n} missing");
        }
        assert!(!h.contains("shared/") && !h.contains("../"), "points outside the FMU");
    }
}
