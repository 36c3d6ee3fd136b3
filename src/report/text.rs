//! The report as text: the terminal summary, `report.md` and `report.json`. Every number is
//! formatted by the functions here, which the page uses too, so the three outputs and the
//! page show the same digits.

use super::Group;
use super::measure::{Metrics, Report, Row, SoftNumbers, Status};
use std::fmt::Write as _;

/// A percentage as every output prints it: three decimals.
#[must_use]
pub fn percent(x: f64) -> String {
    format!("{x:.3}%")
}

/// An edge-band percentage: two decimals.
#[must_use]
pub fn band(x: f64) -> String {
    format!("{x:.2}%")
}

/// Milliseconds: one decimal.
#[must_use]
pub fn ms(x: f64) -> String {
    format!("{x:.1}")
}

/// A frame-time ratio: two decimals and a `×`.
#[must_use]
pub fn ratio(x: f64) -> String {
    format!("×{x:.2}")
}

/// The metrics of a row in words.
#[must_use]
pub fn metrics_words(m: &Metrics) -> String {
    let mut s = format!(
        "{} mismatched, {} in the edge band, {} away from edges (acne {}, leaks {} px)",
        percent(m.mismatch_percent),
        band(m.band_percent),
        percent(m.away_percent),
        m.acne_px,
        m.leaks_px
    );
    if let Some(p) = &m.plane {
        let _ = write!(
            s,
            "; on the receiver plane {} ({} px), {} reference shadow px on other surfaces it cannot show",
            percent(p.mismatch_percent),
            p.pixels,
            p.missing_elsewhere
        );
    }
    s
}

/// The soft metrics of a row in words.
#[must_use]
pub fn soft_words(m: &SoftNumbers) -> String {
    format!(
        "MAE {}, RMSE {}, p99 {}, false lit {}",
        soft(m.mae),
        soft(m.rmse),
        soft(m.p99),
        band(m.false_lit_percent)
    )
}

/// A soft-shadow error (MAE, RMSE, p99): four decimals.
#[must_use]
pub fn soft(x: f64) -> String {
    format!("{x:.4}")
}

/// One terminal line for a row.
#[must_use]
pub fn summary_line(row: &Row) -> String {
    let name = &row.name;
    let words = row
        .metrics
        .as_ref()
        .map(metrics_words)
        .or_else(|| row.soft.as_ref().map(soft_words));
    match (row.status, words, &row.cost) {
        (Status::Measured, Some(words), Some(c)) => {
            let mut s = format!(
                "{name:>30}: {words}; frame {} ms, {} none",
                ms(c.frame_ms),
                ratio(c.ratio_to_none)
            );
            if let Some(n) = &row.notes {
                let _ = write!(s, "; {n}");
            }
            s
        }
        (Status::Failed, ..) => format!(
            "{name:>30}: FAILED, {}",
            row.reason.as_deref().unwrap_or("no reason given")
        ),
        _ => format!(
            "{name:>30}: skipped, {}",
            row.reason.as_deref().unwrap_or("no reason given")
        ),
    }
}

/// The terminal summary: the adapter, one line per row, the groups' missing techniques.
#[must_use]
pub fn summary(report: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "  adapter: {}", report.adapter);
    for note in &report.notes {
        let _ = writeln!(s, "  note: {note}");
    }
    if let Some(c) = &report.capabilities {
        let _ = writeln!(s, "  capabilities: {c}");
    }
    for group in Group::ALL {
        let rows: Vec<&Row> = report.rows.iter().filter(|r| r.group == group).collect();
        if rows.is_empty() && group.not_yet().is_empty() {
            continue;
        }
        let _ = writeln!(s, "  {}:", group.title());
        for row in rows {
            let _ = writeln!(s, "  {}", summary_line(row));
        }
        if !group.not_yet().is_empty() {
            let _ = writeln!(
                s,
                "  {:>30}  not yet on the GPU: {}",
                "",
                group.not_yet().join(", ")
            );
        }
    }
    if let Some(m) = &report.motion_setting {
        let _ = writeln!(
            s,
            "  In motion ({} frames at {}x{}, soft and AO references at {} spp):",
            m.frames, m.size.0, m.size.1, m.spp
        );
        for row in &report.motion {
            let short = super::motion::set(&row.set).map_or(row.set.as_str(), |s| s.1);
            let name = format!("{short}: {}", row.name);
            match (&row.motion, &row.reason) {
                (Some(m), None) => {
                    let _ = writeln!(s, "  {}", m.line(&name));
                }
                (_, reason) => {
                    let _ = writeln!(
                        s,
                        "  {name:>28}: {}, {}",
                        if row.failed { "FAILED" } else { "skipped" },
                        reason.as_deref().unwrap_or("no reason given")
                    );
                }
            }
        }
    }
    s
}

/// `report.md`: the header, every row's numbers, the frame-time table with each pass,
/// and the references.
#[must_use]
pub fn markdown(report: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# gnomon report\n");
    let _ = writeln!(
        s,
        "{}, {}. Machine: {}. Adapter: {}. Scene: {}; pictures {}×{}; frames timed at {}×{}, median of {}.\n",
        report.generator,
        report.date,
        report.machine,
        report.adapter,
        report.scene,
        report.size.0,
        report.size.1,
        report.timing_size.0,
        report.timing_size.1,
        report.frames
    );
    if let Some(c) = &report.capabilities {
        let _ = writeln!(s, "Capabilities: {c}\n");
    }
    let _ = writeln!(
        s,
        "## Error against the CPU reference (k = 2)\n\n| group | technique | mismatched | edge band | away from edges | acne px | leaks px | on the receiver plane | notes |\n|---|---|---|---|---|---|---|---|---|"
    );
    for row in report.rows.iter().filter(|r| r.soft.is_none()) {
        match &row.metrics {
            Some(m) => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    row.group.title(),
                    row.name,
                    percent(m.mismatch_percent),
                    band(m.band_percent),
                    percent(m.away_percent),
                    m.acne_px,
                    m.leaks_px,
                    m.plane
                        .as_ref()
                        .map_or(String::new(), |p| percent(p.mismatch_percent)),
                    row.notes.as_deref().unwrap_or("")
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:?}: {} | | | | | | |",
                    row.group.title(),
                    row.name,
                    row.status,
                    row.reason.as_deref().unwrap_or("")
                );
            }
        }
    }
    for (group, heading) in [
        (
            Group::SoftShadows,
            "Soft shadows against the area light's reference",
        ),
        (
            Group::AmbientOcclusion,
            "Ambient occlusion against the ray-traced AO (the sky's visibility, 1 − AO); SSDO and its baseline against the ray-traced sky light with one bounce",
        ),
    ] {
        let _ = writeln!(
            s,
            "\n## {heading}\n\n| technique | MAE | RMSE | p99 | false lit (≥ 0.1 too light) | receiver pixels |\n|---|---|---|---|---|---|"
        );
        for row in report
            .rows
            .iter()
            .filter(|r| r.group == group && (r.soft.is_some() || r.metrics.is_none()))
        {
            match &row.soft {
                Some(m) => {
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} | {} | {} |",
                        row.name,
                        soft(m.mae),
                        soft(m.rmse),
                        soft(m.p99),
                        band(m.false_lit_percent),
                        m.receiver_pixels
                    );
                }
                None => {
                    let _ = writeln!(
                        s,
                        "| {} | {:?}: {} | | | | |",
                        row.name,
                        row.status,
                        row.reason.as_deref().unwrap_or("")
                    );
                }
            }
        }
    }
    let _ = writeln!(
        s,
        "\n## Frame cost ({}×{}, shaded)\n\n| technique | passes: median ms wall-clock (timestamps) | frame (ms) | × none |\n|---|---|---|---|",
        report.timing_size.0, report.timing_size.1
    );
    for row in &report.rows {
        if let Some(c) = &row.cost {
            let passes: Vec<String> = c
                .passes
                .iter()
                .map(|p| match p.gpu_ms {
                    Some(g) => format!("{} {} ({})", p.name, ms(p.ms), ms(g)),
                    None => format!("{} {}", p.name, ms(p.ms)),
                })
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                row.name,
                passes.join(", "),
                ms(c.frame_ms),
                ratio(c.ratio_to_none)
            );
        }
    }
    let _ = writeln!(
        s,
        "\n## CPU references\n\n| reference | spp | seconds | mean standard error |\n|---|---|---|---|"
    );
    for r in &report.references {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {:.4} |",
            r.name, r.spp, r.seconds, r.mean_std_error
        );
    }
    if let Some(m) = &report.motion_setting {
        let _ = writeln!(
            s,
            "\n## In motion\n\n{} frames of the built-in animation at {}×{}, each against its own reference (soft and AO at {} spp).\n",
            m.frames, m.size.0, m.size.1, m.spp
        );
        for panel in report.panels.iter().filter(|p| p.group == Group::InMotion) {
            let _ = writeln!(
                s,
                "### {}\n\n{}\n",
                panel.title,
                panel.text.as_deref().unwrap_or("")
            );
        }
    }
    for note in &report.notes {
        let _ = writeln!(s, "\nNote: {note}");
    }
    let missing: Vec<String> = Group::ALL
        .iter()
        .filter(|g| !g.not_yet().is_empty())
        .map(|g| format!("- {}: {}", g.title(), g.not_yet().join(", ")))
        .collect();
    let _ = writeln!(s, "\n## Not yet on the GPU\n\n{}", missing.join("\n"));
    s
}

/// `report.json`.
///
/// # Errors
/// Serialisation errors, as messages (none are expected: every field is plain data).
pub fn json(report: &Report) -> Result<String, String> {
    serde_json::to_string_pretty(report).map_err(|e| format!("report.json: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::measure::{Cost, PlaneMetrics};

    fn row(status: Status) -> Row {
        Row {
            group: Group::FlatAndProjected,
            name: "planar".into(),
            technique: "planar".into(),
            caption: String::new(),
            light: "sun".into(),
            view: "grazing".into(),
            status,
            reason: (status != Status::Measured).then(|| "needs compute".into()),
            metrics: (status == Status::Measured).then_some(Metrics {
                receiver_pixels: 100,
                mismatch_percent: 1.23456,
                band_percent: 2.5,
                away_percent: 0.0,
                acne_px: 3,
                leaks_px: 4,
                plane: Some(PlaneMetrics {
                    pixels: 50,
                    mismatch_percent: 0.5,
                    missing_elsewhere: 7,
                }),
            }),
            cost: (status == Status::Measured).then_some(Cost {
                frame_ms: 12.34,
                ratio_to_none: 2.345,
                passes: Vec::new(),
            }),
            soft: None,
            notes: None,
            images: None,
        }
    }

    #[test]
    fn summary_lines_carry_every_number_once_formatted() {
        let line = summary_line(&row(Status::Measured));
        for want in [
            "planar: 1.235% mismatched",
            "2.50% in the edge band",
            "0.000% away",
            "acne 3, leaks 4 px",
            "on the receiver plane 0.500% (50 px), 7 reference",
            "frame 12.3 ms, ×2.35 none",
        ] {
            assert!(line.contains(want), "{want:?} in {line}");
        }
        assert!(summary_line(&row(Status::Skipped)).ends_with("skipped, needs compute"));
        assert!(summary_line(&row(Status::Failed)).ends_with("FAILED, needs compute"));
    }
}
