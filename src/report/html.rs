//! The report page (`index.html`, self-contained: the PNGs are embedded as base64 data URIs, the
//! style sheet is inline), and the findings and text tables it shares with the Markdown summary
//! ([`super::markdown`]).

use super::plots::Picture;
use super::tables::{fmt_e0, ComparisonRow, SystemKind, SystemRow, Tables, COMPARISON_GAIN_THRESHOLD};
use super::{ReportError, ReportOptions};

/// A table as text cells.
#[derive(Debug, Clone, PartialEq)]
pub struct TextTable {
    pub title: String,
    pub description: String,
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

fn opt(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "—".to_string(), |v| format!("{v:.decimals$}"))
}

/// A mass for text: at most two decimals, no trailing zeros.
pub fn mass(x: f64) -> String {
    let s = format!("{x:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A total-mass bin for text: `[lo, hi) M☉`, or `≥ lo M☉` for the open last bin.
fn mass_bin_label(lo: f64, hi: Option<f64>) -> String {
    match hi {
        Some(h) => format!("[{}, {}) M☉", mass(lo), mass(h)),
        None => format!("≥ {} M☉", mass(lo)),
    }
}

fn pct(x: Option<f64>) -> String {
    x.map_or_else(|| "—".to_string(), |v| format!("{:.0} %", v * 100.0))
}

fn e0s(x: Option<f64>) -> String {
    x.map_or_else(|| "none".to_string(), fmt_e0)
}

/// The statements Huerta et al. 2017 makes in words, for this run.
pub fn findings(t: &Tables) -> Vec<String> {
    let mut out = Vec::new();
    let present: Vec<String> = t.per_e0.iter().map(|g| g.e0_label.clone()).collect();
    out.push(format!(
        "{} injections ({} recovered, {} skipped) in {} e0 group(s): {}. Overall effective FF {} (signal recovery \
         fraction {}).",
        t.overall.n_injections,
        t.overall.n_recovered,
        t.overall.n_skipped,
        t.per_e0.len(),
        present.join("; "),
        opt(t.overall.effective_ff, 4),
        opt(t.overall.signal_recovery_fraction, 4),
    ));
    for s in t.systems.iter().filter(|s| s.kind == SystemKind::Event) {
        if s.rows.is_empty() {
            out.push(format!("{}: no injection at any e0 of 0, 0.05, 0.1, 0.15, 0.2, 0.3.", s.name));
            continue;
        }
        let mut used: Vec<String> = Vec::new();
        for r in &s.rows {
            let u = format!(
                "({} + {}) M☉, {} M☉ away{}",
                mass(r.injection_mass1),
                mass(r.injection_mass2),
                mass(r.distance_msun),
                if r.near { "" } else { " — not near" }
            );
            if !used.contains(&u) {
                used.push(u);
            }
        }
        let ff: Vec<String> = s
            .rows
            .iter()
            .map(|r| match r.fitting_factor {
                Some(f) => format!("{f:.3} at e0 = {}", fmt_e0(r.e0)),
                None => format!("skipped at e0 = {}", fmt_e0(r.e0)),
            })
            .collect();
        let largest: Vec<String> = s
            .largest_e0_with_ff_at_least
            .iter()
            .map(|l| match l.e0 {
                Some(e) => format!("FF ≥ {} up to e0 = {}", l.threshold, fmt_e0(e)),
                None => format!("FF ≥ {} at no e0 present", l.threshold),
            })
            .collect();
        out.push(format!(
            "{} ({} + {} M☉; nearest injection{} {}): FF {}. {}.",
            s.name,
            mass(s.target_mass1),
            mass(s.target_mass2),
            if used.len() > 1 { "s" } else { "" },
            used.join("; "),
            ff.join(", "),
            largest.join("; "),
        ));
    }
    for c in &t.paper_comparison {
        out.push(match (&c.row, c.row.as_ref().and_then(|r| r.fitting_factor)) {
            (Some(r), Some(f)) => format!(
                "{} at e0 = {}: FF = {f:.3} here (injection ({} + {}) M☉{}), seed {:.2} (Δ = {:+.3}).",
                c.system,
                fmt_e0(c.e0),
                mass(r.injection_mass1),
                mass(r.injection_mass2),
                if r.near { "" } else { ", not near" },
                c.paper_ff,
                f - c.paper_ff
            ),
            (Some(_), None) => {
                format!(
                    "{} at e0 = {}: the nearest injection was skipped; seed {:.2}.",
                    c.system,
                    fmt_e0(c.e0),
                    c.paper_ff
                )
            }
            (None, _) => {
                format!("{} at e0 = {}: no injection at this e0; seed {:.2}.", c.system, fmt_e0(c.e0), c.paper_ff)
            }
        });
    }
    if let Some(c) = &t.comparison {
        // "value at e0 = …" for each row that has the value, comma-separated.
        let per_e0 = |value: &dyn Fn(&ComparisonRow) -> Option<String>| -> String {
            c.rows
                .iter()
                .filter_map(|r| value(r).map(|v| format!("{v} at {}", r.e0_label)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let clause = |label: &str, list: String| if list.is_empty() { list } else { format!("; {label}: {list}") };
        let gains = per_e0(&|r| r.gain_mean.map(|g| format!("{g:+.4}")));
        out.push(format!(
            "Against {} ({} templates): mean FF gain {}{}{}.",
            c.other_run,
            c.other_n_templates,
            if gains.is_empty() { "— no injection recovered in both runs".to_string() } else { gains },
            clause(
                "beyond each system's gain at e0 = 0",
                per_e0(&|r| r.gain_beyond_e0_zero_mean.filter(|_| r.e0 != 0.0).map(|g| format!("{g:+.4}")))
            ),
            clause(
                "share of the other run's mean FF loss recovered",
                per_e0(&|r| r.mismatch_recovered.map(|x| format!("{:.0} %", 100.0 * x)))
            )
        ));
    }
    out.push(
        "Seed (spin-aligned SEOBNRv2 bank): GW150914 recovered with FF ≥ 0.95 if e0 ≤ 0.15 and GW151226 with FF ≥ \
         0.94 if e0 ≤ 0.1; both with FF ≥ 0.97 if e0 ≤ 0.05."
            .into(),
    );
    out
}

/// The injection family's name in a table, or that it was not recorded.
fn family(name: Option<&str>) -> String {
    name.map_or_else(|| "injections of an unrecorded family".into(), str::to_string)
}

/// FF(e0) − FF(0) of a system row, or a dash.
fn loss(r: &SystemRow) -> String {
    r.loss_from_eccentricity.map_or_else(|| "—".into(), |d| format!("{d:+.4}"))
}

/// Every table of the page, as text.
pub fn text_tables(t: &Tables) -> Vec<TextTable> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut out = Vec::new();

    let mut rows = Vec::new();
    for sys in &t.systems {
        for r in &sys.rows {
            rows.push(vec![
                sys.name.clone(),
                fmt_e0(r.e0),
                format!(
                    "#{}: {} + {} M☉, e0 = {}",
                    r.injection_index,
                    mass(r.injection_mass1),
                    mass(r.injection_mass2),
                    r.injection_e0
                ),
                format!(
                    "{} ({:.1} %){}",
                    mass(r.distance_msun),
                    r.relative_distance * 100.0,
                    if r.near { "" } else { " not near" }
                ),
                match r.fitting_factor {
                    Some(f) => format!("{f:.4}"),
                    None => format!("skipped: {}", r.skip_reason.clone().unwrap_or_default()),
                },
                loss(r),
            ]);
        }
    }
    out.push(TextTable {
        title: "FF against e0 for the systems the seed discusses".into(),
        description: format!(
            "The injection nearest in (m₁, m₂) to each system at each e0 of {{0, 0.05, 0.1, 0.15, 0.2, 0.3}} present, \
             and how near it is (distance in M☉, and as a fraction of the system's total mass). FF − FF(0) is the \
             loss that eccentricity alone causes: FF at e0 = 0 below 1 is the injections' own quasi-circular \
             mismatch with the templates ({}).",
            family(t.metadata.injection_family.as_deref())
        ),
        headers: s(&["system", "e0", "nearest injection", "distance [M☉]", "FF", "FF − FF(0)"]),
        rows,
    });
    if let Some(c) = t.comparison.as_ref().filter(|c| !c.other_systems.is_empty()) {
        let (here, there) = match (t.metadata.injection_family.as_deref(), c.other_injection_family.as_deref()) {
            (Some(a), Some(b)) if a != b => (a.to_string(), b.to_string()),
            (a, b) => (
                format!("this run, {}", a.unwrap_or("family not recorded")),
                format!("compared run, {}", b.unwrap_or("family not recorded")),
            ),
        };
        let mut rows = Vec::new();
        for sys in &t.systems {
            let other = c.other_systems.iter().find(|o| o.name == sys.name);
            for r in &sys.rows {
                // the other run's row only where it is of the same injection masses
                let o = other.into_iter().flat_map(|o| &o.rows).find(|o| {
                    (o.e0 - r.e0).abs() < 1e-12
                        && (o.injection_mass1 - r.injection_mass1).abs() < 1e-9
                        && (o.injection_mass2 - r.injection_mass2).abs() < 1e-9
                });
                rows.push(vec![
                    sys.name.clone(),
                    fmt_e0(r.e0),
                    opt(r.fitting_factor, 4),
                    loss(r),
                    opt(o.and_then(|o| o.fitting_factor), 4),
                    o.map_or_else(|| "—".into(), loss),
                ]);
            }
        }
        out.push(TextTable {
            title: format!("Both runs per system: {here} and {there}"),
            description: format!(
                "FF and the loss that eccentricity alone causes, FF(e0) − FF(0) of the same run, for this run's \
                 injections ({here}) and the compared run's ({there}), at the injection nearest to each system; a \
                 dash where the compared run has no injection of the same masses."
            ),
            headers: vec![
                "system".into(),
                "e0".into(),
                format!("FF ({here})"),
                format!("FF − FF(0) ({here})"),
                format!("FF ({there})"),
                format!("FF − FF(0) ({there})"),
            ],
            rows,
        });
    }

    out.push(TextTable {
        title: "Largest e0 with FF above a threshold".into(),
        description: "The largest listed e0 up to which the nearest injection has FF ≥ the threshold at every listed \
                      e0 present."
            .into(),
        headers: s(&["system", "largest e0 with FF ≥ 0.97", "largest e0 with FF ≥ 0.95"]),
        rows: t
            .systems
            .iter()
            .map(|sys| {
                let get = |thr: f64| {
                    sys.largest_e0_with_ff_at_least
                        .iter()
                        .find(|l| (l.threshold - thr).abs() < 1e-12)
                        .and_then(|l| l.e0)
                };
                vec![sys.name.clone(), e0s(get(0.97)), e0s(get(0.95))]
            })
            .collect(),
    });

    out.push(TextTable {
        title: "This run against the FFs the seed quotes".into(),
        description: "Huerta et al. 2017 quote FF = 0.90 / 0.81 (equal-mass BBH) and 0.86 / 0.73 (10 M☉ NSBH, q = 8) \
                      at e0 = 0.1 / 0.2, from SEOBNRv2 banks."
            .into(),
        headers: s(&["system", "e0", "seed FF", "this run FF", "Δ (run − seed)", "injection used"]),
        rows: t
            .paper_comparison
            .iter()
            .map(|c| {
                vec![
                    format!("{} ({} + {} M☉)", c.system, mass(c.target_mass1), mass(c.target_mass2)),
                    fmt_e0(c.e0),
                    format!("{:.2}", c.paper_ff),
                    opt(c.row.as_ref().and_then(|r| r.fitting_factor), 4),
                    c.difference.map_or_else(|| "—".into(), |d| format!("{d:+.4}")),
                    c.row.as_ref().map_or_else(
                        || "none at this e0".into(),
                        |r| {
                            format!(
                                "#{}: {} + {} M☉ ({} M☉ away{})",
                                r.injection_index,
                                mass(r.injection_mass1),
                                mass(r.injection_mass2),
                                mass(r.distance_msun),
                                if r.near { "" } else { ", not near" }
                            )
                        },
                    ),
                ]
            })
            .collect(),
    });

    let group_row = |g: &super::tables::GroupStats| {
        let frac = |thr: f64| {
            pct(g.fraction_ff_at_least.iter().find(|f| (f.threshold - thr).abs() < 1e-12).and_then(|f| f.fraction))
        };
        vec![
            g.e0_label.clone(),
            g.n_injections.to_string(),
            g.n_recovered.to_string(),
            g.n_skipped.to_string(),
            opt(g.ff_min, 4),
            opt(g.ff_p10, 4),
            opt(g.ff_median, 4),
            opt(g.ff_p90, 4),
            opt(g.ff_max, 4),
            opt(g.ff_mean, 4),
            opt(g.signal_recovery_fraction, 4),
            opt(g.effective_ff, 4),
            frac(0.97),
            frac(0.95),
            frac(0.90),
        ]
    };
    let mut rows: Vec<Vec<String>> = t.per_e0.iter().map(group_row).collect();
    rows.push(group_row(&t.overall));
    out.push(TextTable {
        title: "Per e0: FF distribution, signal recovery fraction and effective FF".into(),
        description: "Percentiles by nearest rank; signal recovery fraction Σ(FF σ)³/Σσ³ and effective FF (its cube \
                      root) over the recovered injections; the last columns are the fractions with FF ≥ 0.97, 0.95, 0.90."
            .into(),
        headers: s(&[
            "e0", "injections", "recovered", "skipped", "FF min", "FF 10 %", "FF median", "FF 90 %", "FF max", "FF mean",
            "signal recovery fraction", "effective FF", "≥ 0.97", "≥ 0.95", "≥ 0.90",
        ]),
        rows,
    });

    out.push(TextTable {
        title: "Per e0 and total-mass bin".into(),
        description: format!(
            "Total-mass bins with edges {} M☉ (the last open); empty bins left out.",
            t.mass_bin_edges.iter().map(|e| mass(*e)).collect::<Vec<_>>().join(", ")
        ),
        headers: s(&[
            "e0",
            "total mass M",
            "injections",
            "recovered",
            "skipped",
            "FF min",
            "FF mean",
            "signal recovery fraction",
            "effective FF",
            "mean |χ_eff| (seed Eq. chi_eff)",
        ]),
        rows: t
            .per_mass_bin
            .iter()
            .map(|m| {
                vec![
                    m.e0_label.clone(),
                    mass_bin_label(m.mtotal_min, m.mtotal_max),
                    m.n_injections.to_string(),
                    m.n_recovered.to_string(),
                    m.n_skipped.to_string(),
                    opt(m.ff_min, 4),
                    opt(m.ff_mean, 4),
                    opt(m.signal_recovery_fraction, 4),
                    opt(m.effective_ff, 4),
                    opt(m.chi_pn_abs_mean, 3),
                ]
            })
            .collect(),
    });

    if let Some(c) = &t.comparison {
        out.push(TextTable {
            title: "Against another run of the same injections".into(),
            description: format!(
                "This run ({} {} templates) against {} ({} {} templates{}), injection by injection; gain = FF here \
                 − FF there. 'Share of the loss there recovered' is (F̄ here − F̄ there)/(1 − F̄ there) of the mean \
                 FFs: the same gain is most of the loss at high FF and little of it at low FF. 'Gain beyond e0 = 0' \
                 subtracts each system's gain at e0 = 0 (same m₁, m₂, l₀): the part \
                 of the gain that comes with eccentricity rather than with the signal model's quasi-circular limit.{}",
                t.metadata.n_templates,
                t.metadata.template_approximant,
                c.other_run,
                c.other_n_templates,
                c.other_template_approximant,
                if c.same_injections {
                    ", same injection set: matched by injection index"
                } else {
                    ", a different injection set: matched by (m₁, m₂, e0, l₀); parameters that occur more than once \
                     are ambiguous and left out"
                },
                if c.n_unmatched > 0 {
                    format!(
                        " {} recovered injections have no unambiguous recovered match there and are left out.",
                        c.n_unmatched
                    )
                } else {
                    String::new()
                }
            ),
            headers: s(&[
                "e0",
                "pairs",
                "FF mean here",
                "FF mean there",
                "share of the loss there recovered",
                "mean gain",
                "max gain",
                &format!("gain > {COMPARISON_GAIN_THRESHOLD}"),
                "mean gain beyond e0 = 0",
            ]),
            rows: c
                .rows
                .iter()
                .map(|r| {
                    vec![
                        r.e0_label.clone(),
                        r.n_pairs.to_string(),
                        opt(r.ff_mean, 4),
                        opt(r.other_ff_mean, 4),
                        pct(r.mismatch_recovered),
                        opt(r.gain_mean, 4),
                        opt(r.gain_max, 4),
                        pct(r.fraction_gained),
                        match r.gain_beyond_e0_zero_mean {
                            Some(g) => format!("{g:+.4} ({} systems)", r.n_with_e0_zero),
                            None => "—".into(),
                        },
                    ]
                })
                .collect(),
        });
        // The same gain beyond e0 = 0 per total-mass bin: bins with systems in some row.
        let bins: Vec<usize> = (0..t.mass_bin_edges.len())
            .filter(|&k| c.rows.iter().any(|r| r.gain_beyond_e0_zero_by_mass.get(k).is_some_and(|b| b.n_systems > 0)))
            .collect();
        if !bins.is_empty() {
            let edges = &t.mass_bin_edges;
            let mut headers = vec!["e0".to_string()];
            headers.extend(bins.iter().map(|&k| mass_bin_label(edges[k], edges.get(k + 1).copied())));
            out.push(TextTable {
                title: "Gain beyond e0 = 0 per total-mass bin".into(),
                description:
                    "The mean gain beyond each system's own gain at e0 = 0 (as above) over the systems of each \
                              total-mass bin, with their number: where it stays near zero the other bank's templates \
                              gain nothing from eccentricity, only from the signal model's quasi-circular limit (the \
                              seed: aligned spins help eccentric signals only at low total mass)."
                        .into(),
                headers,
                rows: c
                    .rows
                    .iter()
                    .map(|r| {
                        let mut row = vec![r.e0_label.clone()];
                        row.extend(bins.iter().map(|&k| {
                            let b = &r.gain_beyond_e0_zero_by_mass[k];
                            match b.mean {
                                Some(g) => format!("{g:+.4} ({})", b.n_systems),
                                None => "—".into(),
                            }
                        }));
                        row
                    })
                    .collect(),
            });
        }
    }

    if !t.skip_causes.is_empty() {
        out.push(TextTable {
            title: "Skipped injections by cause".into(),
            description: "How many injections each cause of skipping took (the limit a model refused, or the step \
                          that failed)."
                .into(),
            headers: s(&["cause", "injections"]),
            rows: t.skip_causes.iter().map(|c| vec![c.cause.clone(), c.count.to_string()]).collect(),
        });
    }
    out.push(TextTable {
        title: format!("Skipped injections ({})", t.skipped.len()),
        description: "Injections whose signal could not be generated, with the reason recorded by the scan; they \
                      enter no FF statistic."
            .into(),
        headers: s(&["injection", "m₁ [M☉]", "m₂ [M☉]", "e0", "mean anomaly [rad]", "reason"]),
        rows: t
            .skipped
            .iter()
            .map(|k| {
                vec![
                    format!("#{}", k.injection_index),
                    mass(k.mass1),
                    mass(k.mass2),
                    format!("{}", k.eccentricity),
                    format!("{:.3}", k.mean_per_ano),
                    k.reason.clone(),
                ]
            })
            .collect(),
    });

    let m = &t.metadata;
    let kv = |k: &str, v: String| vec![k.to_string(), v];
    out.push(TextTable {
        title: "Run metadata".into(),
        description: "From the run's identity (results.ffr) and summary.json.".into(),
        headers: s(&["", ""]),
        rows: vec![
            kv("run directory", m.run.clone()),
            kv("bank hash (FNV-1a 64)", m.bank_hash.clone()),
            kv("injections hash (FNV-1a 64)", m.injections_hash.clone()),
            kv("templates", m.n_templates.to_string()),
            kv("injections", m.n_injections.to_string()),
            kv("shard", m.shard.clone()),
            kv("PSD", m.psd.clone()),
            kv("f_lower", format!("{} Hz", m.f_lower_hz)),
            kv("f_upper", m.f_upper_hz.map_or_else(|| "Nyquist".into(), |f| format!("{f} Hz"))),
            kv("sample rate", format!("{} Hz", m.sample_rate_hz)),
            kv("template approximant", m.template_approximant.clone()),
            kv("injection family", family(m.injection_family.as_deref())),
            kv(
                "pre-filter",
                if m.exhaustive {
                    "none (exhaustive)".into()
                } else {
                    format!("|Mc_t/Mc_s − 1| ≤ {}", m.mchirp_window)
                },
            ),
            kv("exact re-evaluations", m.exact_top.to_string()),
            kv("continuous refinement", m.refine.to_string()),
            kv("code version (scan)", m.code_version.clone()),
            kv("code version (report)", m.report_code_version.clone()),
            kv("wall time", m.wall_time_s.map_or_else(|| "not recorded".into(), |w| format!("{w:.1} s"))),
            kv("pairs/s", m.pairs_per_s.map_or_else(|| "not recorded".into(), |p| format!("{p:.0}"))),
            kv("overlaps computed", m.n_overlaps.to_string()),
        ],
    });
    out
}

/// Escape text for HTML.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// Standard base64 with padding (RFC 4648).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut o = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                o.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                o.push('=');
            }
        }
    }
    o
}

const CSS: &str = "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;margin:24px auto;max-width:1700px;\
padding:0 16px;color:#111;line-height:1.45}h1{font-size:26px;margin-bottom:4px}h2{font-size:20px;margin-top:32px;\
border-bottom:1px solid #ccc;padding-bottom:4px}table{border-collapse:collapse;margin:8px 0 4px;font-size:14px}\
th,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}th{background:#f0f0f0}\
tr:nth-child(even) td{background:#fafafa}td.num{text-align:right;font-variant-numeric:tabular-nums}\
figure{margin:16px 0 28px}figure img{max-width:100%;height:auto;border:1px solid #ddd}\
figcaption{font-size:14px;color:#333;max-width:1100px}.desc{font-size:14px;color:#444;max-width:1100px}\
ul.findings li{margin-bottom:6px}.meta{color:#555;font-size:14px}";

fn looks_numeric(s: &str) -> bool {
    let t = s.trim_end_matches(" %");
    !t.is_empty() && t.parse::<f64>().is_ok()
}

fn table_html(t: &TextTable) -> String {
    let mut h = format!("<h2>{}</h2>\n<p class=\"desc\">{}</p>\n", escape(&t.title), escape(&t.description));
    if t.rows.is_empty() {
        h.push_str("<p class=\"desc\"><em>none</em></p>\n");
        return h;
    }
    h.push_str("<table>\n");
    if t.headers.iter().any(|x| !x.is_empty()) {
        h.push_str("<tr>");
        for c in &t.headers {
            h.push_str(&format!("<th>{}</th>", escape(c)));
        }
        h.push_str("</tr>\n");
    }
    for r in &t.rows {
        h.push_str("<tr>");
        for c in r {
            if looks_numeric(c) {
                h.push_str(&format!("<td class=\"num\">{}</td>", escape(c)));
            } else {
                h.push_str(&format!("<td>{}</td>", escape(c)));
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    h
}

pub(super) fn file_name(p: &std::path::Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// The self-contained HTML page.
pub fn page(t: &Tables, pictures: &[Picture], opts: &ReportOptions) -> Result<String, ReportError> {
    let title = format!("fitfactor report — {}", t.metadata.run);
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{CSS}</style>\n\
         </head>\n<body>\n<h1>Fitting factors of eccentric signals against a quasi-circular bank</h1>\n\
         <p class=\"meta\">Run <code>{}</code> · {} injections against {} templates · PSD {} · f_lower = {} Hz · \
         templates {} · FF colour map {} · report by fitfactor {}</p>\n",
        escape(&title),
        escape(&t.metadata.run),
        t.metadata.n_injections,
        t.metadata.n_templates,
        escape(&t.metadata.psd),
        t.metadata.f_lower_hz,
        escape(&t.metadata.template_approximant),
        escape(&opts.colormap.to_string()),
        escape(&t.metadata.report_code_version),
    );
    h.push_str("<h2>Summary</h2>\n<ul class=\"findings\">\n");
    for f in findings(t) {
        h.push_str(&format!("<li>{}</li>\n", escape(&f)));
    }
    h.push_str("</ul>\n");
    let tables = text_tables(t);
    let (first, rest) = tables.split_at(3.min(tables.len()));
    for tt in first {
        h.push_str(&table_html(tt));
    }
    h.push_str("<h2>Pictures</h2>\n");
    for p in pictures {
        let bytes =
            std::fs::read(&p.png).map_err(|source| ReportError::Io { path: p.png.display().to_string(), source })?;
        h.push_str(&format!(
            "<figure id=\"{name}\">\n<img alt=\"{alt}\" width=\"{w}\" height=\"{hh}\" src=\"data:image/png;base64,{b64}\">\n\
             <figcaption><strong>{alt}.</strong> {cap} Files: <code>{png}</code>, <code>{svg}</code>.</figcaption>\n</figure>\n",
            name = escape(&p.name),
            alt = escape(&p.title),
            w = p.width,
            hh = p.height,
            b64 = base64(&bytes),
            cap = escape(&p.caption),
            png = escape(&file_name(&p.png)),
            svg = escape(&file_name(&p.svg)),
        ));
    }
    for tt in rest {
        h.push_str(&table_html(tt));
    }
    h.push_str("<h2>Notes</h2>\n<ul>\n");
    for n in &t.notes {
        h.push_str(&format!("<li>{}</li>\n", escape(n)));
    }
    h.push_str(
        "</ul>\n<p class=\"meta\">Every number on this page is in <code>tables.json</code>.</p>\n</body>\n</html>\n",
    );
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(escape("<a&\"b\">"), "&lt;a&amp;&quot;b&quot;&gt;");
    }
}
