//! Plain-text tables for a terminal: what `rigd report` (and the campaign runner) print.

use super::content::comparison_table;
use super::doc::{Align, Table};
use super::model::Report;
use super::present::KEY_METRICS;

/// Per excitation, the comparison table of the key metrics.
pub fn comparison_tables(report: &Report) -> String {
    let mut out = String::new();
    for excitation in &report.excitations {
        if report.groups_of(excitation).next().is_none() {
            continue;
        }
        let kind = report.excitation_kind(excitation).unwrap_or("unknown");
        out.push_str(&format!("{excitation} ({kind})\n"));
        out.push_str(&render(&comparison_table(report, excitation, &KEY_METRICS)));
        out.push('\n');
    }
    out
}

/// A table with aligned columns, a rule under the header.
pub fn render(table: &Table) -> String {
    let width = |s: &str| s.chars().count();
    let header = table.flat_header();
    let mut widths: Vec<usize> = header.iter().map(|h| width(h)).collect();
    for row in &table.rows {
        for (i, cell) in row.iter().enumerate() {
            if i < widths.len() {
                widths[i] = widths[i].max(width(cell));
            }
        }
    }
    let line = |cells: &[String]| -> String {
        let parts: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let pad = " ".repeat(widths.get(i).copied().unwrap_or(0).saturating_sub(width(c)));
                match table.align.get(i) {
                    Some(Align::Right) => format!("{pad}{c}"),
                    _ => format!("{c}{pad}"),
                }
            })
            .collect();
        parts.join("  ").trim_end().to_string() + "\n"
    };
    let mut out = line(&header);
    let rule: Vec<String> = widths.iter().map(|&w| "-".repeat(w)).collect();
    out.push_str(&line(&rule));
    for row in &table.rows {
        out.push_str(&line(row));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_line_up() {
        let mut t = Table::numeric(vec!["Metric".into(), "mean".into()]);
        t.rows.push(vec!["RMS a (m/s²)".into(), "0.8100".into()]);
        t.rows.push(vec!["x".into(), "12.00".into()]);
        assert_eq!(
            render(&t),
            "Metric          mean\n------------  ------\nRMS a (m/s²)  0.8100\nx              12.00\n"
        );
    }
}
