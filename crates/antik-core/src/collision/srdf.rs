//! MoveIt's SRDF, for the link pairs not checked for self-collision: its
//! `<disable_collisions link1="…" link2="…" reason="…"/>` elements.

use crate::error::{Error, Result};

/// The link pairs an SRDF disables, by name, in the file's order. An error (naming
/// the file and the element's line) when the text is not XML, the root is not
/// `<robot>`, or an element lacks `link1` or `link2`.
pub fn disabled_pairs(text: &str, source: &str) -> Result<Vec<(String, String)>> {
    let err = |line: u32, message: String| Error::Robot {
        source_name: source.to_string(),
        message: if line > 0 {
            format!("line {line}: {message}")
        } else {
            message
        },
    };
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| err(e.pos().row, format!("not an SRDF (XML): {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(err(
            doc.text_pos_at(root.range().start).row,
            format!(
                "the root element is <{}>, not <robot>",
                crate::text::clip(root.tag_name().name(), 40)
            ),
        ));
    }
    let mut out = Vec::new();
    for e in root
        .children()
        .filter(|n| n.has_tag_name("disable_collisions"))
    {
        let line = doc.text_pos_at(e.range().start).row;
        let link = |a: &str| {
            e.attribute(a)
                .filter(|v| !v.is_empty())
                .map(str::to_string)
                .ok_or_else(|| err(line, format!("<disable_collisions> without `{a}`")))
        };
        out.push((link("link1")?, link("link2")?));
    }
    Ok(out)
}

/// The pairs of `pairs` as indices of `links`, those naming a link not in `links`
/// left out; an error names the first link that is neither in `links` nor in
/// `known` (the URDF's links).
pub fn resolve(
    pairs: &[(String, String)],
    links: &[String],
    known: &[String],
    source: &str,
) -> Result<Vec<(usize, usize)>> {
    let mut out = Vec::new();
    for (a, b) in pairs {
        for l in [a, b] {
            if !links.contains(l) && !known.contains(l) {
                return Err(Error::Robot {
                    source_name: source.to_string(),
                    message: format!(
                        "<disable_collisions> names link `{}`, which {} lacks",
                        crate::text::clip(l, 80),
                        if known.is_empty() {
                            "the robot"
                        } else {
                            "the URDF"
                        }
                    ),
                });
            }
        }
        let at = |l: &String| links.iter().position(|x| x == l);
        if let (Some(i), Some(j)) = (at(a), at(b)) {
            out.push((i, j));
        }
    }
    Ok(out)
}

/// The link names of the URDF file at `path` (none when it is not one: a robot
/// from text, a DH table).
pub fn urdf_links(path: &str) -> Vec<String> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() && m.len() <= 64 << 20 => urdf_rs::read_file(path)
            .map(|u| u.links.into_iter().map(|l| l.name).collect())
            .unwrap_or_default(),
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disabled_pairs_are_read_and_bad_ones_named() {
        let text = r#"<?xml version="1.0"?>
<robot name="r">
  <group name="arm"><joint name="j1"/></group>
  <disable_collisions link1="a" link2="b" reason="Adjacent"/>
  <disable_collisions link1="b" link2="tool" reason="Never"/>
</robot>"#;
        let p = disabled_pairs(text, "r.srdf").unwrap();
        assert_eq!(p, [("a".into(), "b".into()), ("b".into(), "tool".into())]);
        let links: Vec<String> = ["a", "b"].map(String::from).to_vec();
        let known: Vec<String> = ["a", "b", "tool"].map(String::from).to_vec();
        // `tool` is the URDF's but not on the model: left out.
        assert_eq!(resolve(&p, &links, &known, "r.srdf").unwrap(), [(0, 1)]);
        let e = resolve(&p, &links, &links, "r.srdf")
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.srdf") && e.contains("`tool`"), "{e}");
        let e = disabled_pairs(
            "<robot>\n<disable_collisions link1=\"a\"/></robot>",
            "x.srdf",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("x.srdf") && e.contains("line 2") && e.contains("link2"),
            "{e}"
        );
        assert!(disabled_pairs("<robot><oops></robot>", "y.srdf").is_err());
        assert!(
            disabled_pairs("<model/>", "z.srdf")
                .unwrap_err()
                .to_string()
                .contains("<model>")
        );
    }
}
