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

/// Splits `a.b[2].c` into steps. Brackets that do not hold a number are kept as part of the key.
pub(crate) fn parse_path(path: &str) -> Vec<Step> {
    let mut steps = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, mut rest) = match part.find('[') {
            Some(i) => part.split_at(i),
            None => (part, ""),
        };
        let mut indices = Vec::new();
        let mut whole = true;
        while let Some(r) = rest.strip_prefix('[') {
            match r
                .split_once(']')
                .and_then(|(n, tail)| n.parse().ok().map(|n| (n, tail)))
            {
                Some((n, tail)) => {
                    indices.push(n);
                    rest = tail;
                }
                None => {
                    whole = false;
                    break;
                }
            }
        }
        if !whole || !rest.is_empty() {
            steps.push(Step::Key(part.to_string()));
            continue;
        }
        if !key.is_empty() {
            steps.push(Step::Key(key.to_string()));
        }
        steps.extend(indices.into_iter().map(Step::Index));
    }
    steps
}

/// Renders steps back as a path: `sensors[2].range_mm`.
pub(crate) fn render_path(steps: &[Step]) -> String {
    let mut out = String::new();
    for step in steps {
        match step {
            Step::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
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
