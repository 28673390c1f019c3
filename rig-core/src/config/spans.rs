//! Field paths (`sensors[2].range_mm.min`) and places in a TOML text, both ways: where a path's
//! key is written, and which path a byte offset falls in. Works on toml's span-preserving
//! document (`toml::de::DeTable`), so every position is the one in the file as written.

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One step of a field path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Step {
    Key(String),
    Index(usize),
}

/// Splits `a.b[2].c` into steps. A key that is not bare is quoted as in TOML
/// (`excitations."step-0.05m".height_m`): dots inside the quotes belong to the key. Brackets
/// that do not hold a number are kept as part of the key.
pub(crate) fn parse_path(path: &str) -> Vec<Step> {
    let mut steps = Vec::new();
    let mut rest = path;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('.') {
            rest = r;
            continue;
        }
        if let Some(quoted) = rest.strip_prefix('"') {
            let end = quoted.find('"').unwrap_or(quoted.len());
            steps.push(Step::Key(quoted[..end].to_string()));
            rest = quoted.get(end + 1..).unwrap_or("");
            while let Some((n, tail)) = leading_index(rest) {
                steps.push(Step::Index(n));
                rest = tail;
            }
            continue;
        }
        let end = rest.find('.').unwrap_or(rest.len());
        push_bare_part(&rest[..end], &mut steps);
        rest = &rest[end..];
    }
    steps
}

/// `[3]tail` -> `(3, "tail")`.
fn leading_index(text: &str) -> Option<(usize, &str)> {
    let (n, tail) = text.strip_prefix('[')?.split_once(']')?;
    Some((n.parse().ok()?, tail))
}

/// `key[1][2]` -> the key and its indices; a part whose brackets do not all hold numbers is one key.
fn push_bare_part(part: &str, steps: &mut Vec<Step>) {
    let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
    let mut indices = Vec::new();
    while let Some((n, tail)) = leading_index(rest) {
        indices.push(n);
        rest = tail;
    }
    if !rest.is_empty() {
        steps.push(Step::Key(part.to_string()));
        return;
    }
    if !key.is_empty() {
        steps.push(Step::Key(key.to_string()));
    }
    steps.extend(indices.into_iter().map(Step::Index));
}

/// A key as a path writes it: bare when TOML allows (`A-Za-z0-9_-`), quoted otherwise.
pub fn path_key(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        key.to_string()
    } else {
        format!("\"{key}\"")
    }
}

/// Renders steps back as a path: `sensors[2].range_mm`, `excitations."step-0.05m"`.
pub(crate) fn render_path(steps: &[Step]) -> String {
    let mut out = String::new();
    for step in steps {
        match step {
            Step::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(&path_key(k));
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

fn table_entry<'a, 'i>(
    table: &'a DeTable<'i>,
    key: &str,
) -> Option<(
    &'a Spanned<std::borrow::Cow<'i, str>>,
    &'a Spanned<DeValue<'i>>,
)> {
    table.iter().find(|(k, _)| k.get_ref().as_ref() == key)
}

/// Byte offset where the field at `path` is written: the start of its key (of its element, for an
/// array index). Where the path leaves the document (a key that is absent), the offset of the
/// deepest part that exists: the parent table's key, or 0 for the root.
pub(crate) fn offset_of(root: &DeTable<'_>, path: &str) -> usize {
    let mut offset = 0;
    let mut table: Option<&DeTable<'_>> = Some(root);
    let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
    for step in parse_path(path) {
        let value = match (&step, table, array) {
            (Step::Key(k), Some(t), _) => match table_entry(t, k) {
                Some((key, value)) => {
                    offset = key.span().start;
                    value
                }
                None => break,
            },
            (Step::Index(i), _, Some(a)) => match a.get(*i) {
                Some(value) => {
                    offset = value.span().start;
                    value
                }
                None => break,
            },
            _ => break,
        };
        table = value.get_ref().as_table();
        array = value.get_ref().as_array().map(|a| &a[..]);
    }
    offset
}

/// The field path that the byte `offset` falls in: the deepest key or array element whose key or
/// value span contains it. Empty when it is in no field (a syntax error between entries).
///
/// The whole tree is searched, not just the branch containing the offset: a `[table]` or
/// `[[array]]` value's span covers only its header line, not the entries below it.
pub(crate) fn path_at(root: &DeTable<'_>, offset: usize) -> String {
    struct Search {
        offset: usize,
        steps: Vec<Step>,
        best: Vec<Step>,
    }
    impl Search {
        fn enter(&mut self, step: Step, hit: bool, child: &DeValue<'_>) {
            self.steps.push(step);
            if hit && self.steps.len() > self.best.len() {
                self.best = self.steps.clone();
            }
            match child {
                DeValue::Table(t) => self.table(t),
                DeValue::Array(a) => {
                    for (i, v) in a.iter().enumerate() {
                        self.enter(Step::Index(i), v.span().contains(&self.offset), v.get_ref());
                    }
                }
                _ => {}
            }
            self.steps.pop();
        }
        fn table(&mut self, t: &DeTable<'_>) {
            for (k, v) in t.iter() {
                let hit = k.span().contains(&self.offset) || v.span().contains(&self.offset);
                self.enter(Step::Key(k.get_ref().to_string()), hit, v.get_ref());
            }
        }
    }
    let mut search = Search {
        offset,
        steps: Vec::new(),
        best: Vec::new(),
    };
    search.table(root);
    render_path(&search.best)
}

/// 1-based line and column (in characters) of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_and_render() {
        let steps = parse_path("sensors[2].range_mm.min");
        assert_eq!(
            steps,
            vec![
                Step::Key("sensors".into()),
                Step::Index(2),
                Step::Key("range_mm".into()),
                Step::Key("min".into())
            ]
        );
        assert_eq!(render_path(&steps), "sensors[2].range_mm.min");
        assert_eq!(parse_path(""), vec![]);
        assert_eq!(parse_path("a[x]"), vec![Step::Key("a[x]".into())]);
        assert_eq!(parse_path("a[1]x"), vec![Step::Key("a[1]x".into())]);
        assert_eq!(
            parse_path("a[1][2]"),
            vec![Step::Key("a".into()), Step::Index(1), Step::Index(2)]
        );
        // A quoted key keeps its dots; it renders quoted again, a bare one bare.
        let steps = parse_path("excitations.\"step-0.05m\".height_m");
        assert_eq!(
            steps,
            vec![
                Step::Key("excitations".into()),
                Step::Key("step-0.05m".into()),
                Step::Key("height_m".into())
            ]
        );
        assert_eq!(render_path(&steps), "excitations.\"step-0.05m\".height_m");
        assert_eq!(
            parse_path("\"a.b\"[0].c"),
            vec![
                Step::Key("a.b".into()),
                Step::Index(0),
                Step::Key("c".into())
            ]
        );
        assert_eq!(render_path(&parse_path("road-class-d.x")), "road-class-d.x");
    }

    #[test]
    fn a_quoted_key_with_dots_is_found_in_the_document() {
        let text = "[excitations.\"step-0.05m\"]\nkind = \"step\"\nheight_m = 0.05\n";
        let doc = DeTable::parse(text).unwrap();
        let at = |p: &str| line_column(text, offset_of(doc.get_ref(), p));
        assert_eq!(at("excitations.\"step-0.05m\".height_m"), (3, 1));
        let off = text.find("0.05\n").unwrap();
        assert_eq!(
            path_at(doc.get_ref(), off),
            "excitations.\"step-0.05m\".height_m"
        );
    }

    const DOC: &str = "name = \"x\"\n\n[actuator]\nstroke_mm = 600.0\n\n[[sensors]]\nname = \"a\"\n\n[[sensors]]\nname = \"b\"\nrange = { min = 5.0, max = -5.0 }\n";

    #[test]
    fn offsets_point_at_keys_and_fall_back_to_the_parent() {
        let doc = DeTable::parse(DOC).unwrap();
        let root = doc.get_ref();
        let at = |p: &str| line_column(DOC, offset_of(root, p));
        assert_eq!(at("name"), (1, 1));
        assert_eq!(at("actuator.stroke_mm"), (4, 1));
        assert_eq!(at("actuator.missing_mm"), (3, 2));
        assert_eq!(at("sensors[1].range.min"), (11, 11));
        assert_eq!(at("sensors[1].range"), (11, 1));
        assert_eq!(at("sensors[1].name"), (10, 1));
        assert_eq!(at("nothing.here"), (1, 1));
    }

    #[test]
    fn offsets_map_back_to_paths() {
        let doc = DeTable::parse(DOC).unwrap();
        let root = doc.get_ref();
        let off = DOC.find("-5.0").unwrap();
        assert_eq!(path_at(root, off), "sensors[1].range.max");
        let off = DOC.find("600").unwrap();
        assert_eq!(path_at(root, off), "actuator.stroke_mm");
    }

    #[test]
    fn columns_count_characters() {
        assert_eq!(line_column("a\nµµx", 6), (2, 3));
        assert_eq!(line_column("ab", 99), (1, 3));
    }
}
