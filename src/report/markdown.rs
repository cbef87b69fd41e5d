//! The report's Markdown page: the same findings and tables as the HTML page, the pictures linked
//! as the PNG files beside it.

use super::html::{file_name, findings, text_tables, TextTable};
use super::plots::Picture;
use super::tables::Tables;
use super::ReportOptions;

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn table_md(t: &TextTable) -> String {
    let mut m = format!("## {}\n\n{}\n\n", t.title, t.description);
    if t.rows.is_empty() {
        m.push_str("_none_\n\n");
        return m;
    }
    let headers: Vec<String> = t.headers.iter().map(|h| if h.is_empty() { " ".into() } else { md_cell(h) }).collect();
    m.push_str(&format!("| {} |\n", headers.join(" | ")));
    m.push_str(&format!("|{}\n", "---|".repeat(headers.len())));
    for r in &t.rows {
        let cells: Vec<String> = r.iter().map(|c| md_cell(c)).collect();
        m.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    m.push('\n');
    m
}

/// The Markdown summary (pictures linked as the PNG files beside it).
pub fn markdown(t: &Tables, pictures: &[Picture], opts: &ReportOptions) -> String {
    let mut m = format!(
        "# fitfactor report: {}\n\n{} injections ({}) against {} templates · PSD {} · f_lower = {} Hz · templates {} · \
         FF colour map {} · report by fitfactor {}\n\n## Summary\n\n",
        t.metadata.run,
        t.metadata.n_injections,
        t.metadata.injection_family.as_deref().unwrap_or("family not recorded"),
        t.metadata.n_templates,
        t.metadata.psd,
        t.metadata.f_lower_hz,
        t.metadata.template_approximant,
        opts.colormap,
        t.metadata.report_code_version
    );
    for f in findings(t) {
        m.push_str(&format!("- {f}\n"));
    }
    m.push('\n');
    let tables = text_tables(t);
    let (first, rest) = tables.split_at(3.min(tables.len()));
    for tt in first {
        m.push_str(&table_md(tt));
    }
    m.push_str("## Pictures\n\n");
    for p in pictures {
        m.push_str(&format!(
            "### {}\n\n![{}]({})\n\n{} ([SVG]({}))\n\n",
            p.title,
            p.title,
            file_name(&p.png),
            p.caption,
            file_name(&p.svg)
        ));
    }
    for tt in rest {
        m.push_str(&table_md(tt));
    }
    m.push_str("## Notes\n\n");
    for n in &t.notes {
        m.push_str(&format!("- {n}\n"));
    }
    m.push_str("\nEvery number here is in `tables.json`.\n");
    m
}
