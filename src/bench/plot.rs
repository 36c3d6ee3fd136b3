//! The benchmark's outputs: its Markdown table and its SVG plots.

use super::Row;
use std::fmt::Write;

/// The rows as a Markdown table per light kind: ns per triangle of linear, and the ratios.
#[must_use]
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Every exact extractor (naive, linear, parallel, hierarchical, incremental) gave the \
         same edges for every light before anything was timed.\n"
    );
    let _ = writeln!(
        out,
        "| mesh | triangles | light | path | linear ns/tri | engine ÷ linear | naive ÷ linear | linear ÷ probe | linear ÷ compute | parallel | hierarchical | incremental | extrude ÷ linear | edges | loops | engine wrong edges |"
    );
    let _ = writeln!(
        out,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let lin = r.ns("linear").unwrap_or(f64::NAN);
        let ratio = |m: &str| {
            r.ns(m)
                .map_or_else(|| "–".to_string(), |v| format!("{:.2}", v / lin))
        };
        let speedup = |m: &str| {
            r.ns(m)
                .map_or_else(|| "–".to_string(), |v| format!("{:.1}×", lin / v))
        };
        let inverse = |m: &str| {
            r.ns(m)
                .map_or_else(|| "–".to_string(), |v| format!("{:.2}", lin / v))
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {lin:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} | {:.1} | {} |",
            r.mesh,
            r.triangles,
            r.light,
            r.path,
            ratio("engine"),
            ratio("naive"),
            inverse("probe"),
            inverse("compute"),
            speedup("parallel"),
            speedup("hierarchical"),
            speedup("incremental"),
            ratio("extrude"),
            r.edges,
            r.loops,
            r.engine_disagreements,
        );
    }
    out
}

/// A log-log SVG plot of ns per triangle against triangle count, one polyline per method,
/// for the rows of one light kind and path (the rows' order by size).
#[must_use]
pub fn svg_plot(rows: &[Row], title: &str, methods: &[&str], ratio_to: Option<&str>) -> String {
    let (w, h, left, bottom, top, right) = (720.0, 440.0, 70.0, 50.0, 40.0, 150.0);
    let mut rows: Vec<&Row> = rows.iter().collect();
    rows.sort_by_key(|r| r.triangles);
    let value = |r: &Row, m: &str| {
        let v = r.ns(m)?;
        match ratio_to {
            Some(base) => r.ns(base).map(|b| v / b),
            None => Some(v),
        }
    };
    let xs: Vec<f64> = rows.iter().map(|r| (r.triangles as f64).log10()).collect();
    let ys: Vec<f64> = rows
        .iter()
        .flat_map(|r| methods.iter().filter_map(|m| value(r, m)))
        .filter(|v| *v > 0.0)
        .map(f64::log10)
        .collect();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">"
    );
    let _ = writeln!(out, "<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>");
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>",
        w / 2.0,
        escape(title)
    );
    if xs.is_empty() || ys.is_empty() {
        out.push_str("</svg>\n");
        return out;
    }
    let (x0, x1) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min).floor(),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let (y0, y1) = (
        ys.iter().copied().fold(f64::INFINITY, f64::min).floor(),
        ys.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let (x1, y1) = (x1.max(x0 + 1.0), y1.max(y0 + 1.0));
    let px = |x: f64| left + (x - x0) / (x1 - x0) * (w - left - right);
    let py = |y: f64| h - bottom - (y - y0) / (y1 - y0) * (h - bottom - top);
    // Axes and decades.
    let _ = writeln!(
        out,
        "<path d=\"M{left} {top} V{} H{}\" stroke=\"black\" fill=\"none\"/>",
        h - bottom,
        w - right
    );
    for d in (x0 as i32)..=(x1 as i32) {
        let x = px(f64::from(d));
        let _ = writeln!(
            out,
            "<line x1=\"{x}\" y1=\"{top}\" x2=\"{x}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{x}\" y=\"{}\" text-anchor=\"middle\">1e{d}</text>",
            h - bottom,
            h - bottom + 16.0
        );
    }
    for d in (y0 as i32)..=(y1 as i32) {
        let y = py(f64::from(d));
        let _ = writeln!(
            out,
            "<line x1=\"{left}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{}\" text-anchor=\"end\">1e{d}</text>",
            w - right,
            left - 6.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">triangles</text>",
        (left + w - right) / 2.0,
        h - 12.0
    );
    let ylabel = ratio_to.map_or("ns per triangle".to_string(), |b| format!("time ÷ {b}"));
    let _ = writeln!(
        out,
        "<text x=\"16\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">{}</text>",
        h / 2.0,
        h / 2.0,
        escape(&ylabel)
    );
    const COLOURS: [&str; 9] = [
        "#d62728", "#7f7f7f", "#1f77b4", "#17becf", "#2ca02c", "#9467bd", "#8c564b", "#000000",
        "#ff7f0e",
    ];
    // One line per method and mesh family (the procedural suite's `knot-…` and `ico-…`;
    // every other mesh, a user's, in one family), dashed from the second family on.
    let family = |r: &Row| match r.mesh.split_once('-') {
        Some((f @ ("knot" | "ico"), _)) => f.to_string(),
        _ => "meshes".to_string(),
    };
    let mut families: Vec<String> = rows.iter().map(|r| family(r)).collect();
    families.dedup();
    families.sort();
    families.dedup();
    let multi: Vec<&String> = families
        .iter()
        .filter(|f| rows.iter().filter(|r| &family(r) == *f).count() > 1)
        .collect();
    for (i, m) in methods.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let point = |r: &Row| {
            let v = value(r, m)?;
            (v > 0.0).then(|| (px((r.triangles as f64).log10()), py(v.log10())))
        };
        for (k, f) in multi.iter().enumerate() {
            let points: Vec<String> = rows
                .iter()
                .filter(|r| &family(r) == *f)
                .filter_map(|r| point(r))
                .map(|(x, y)| format!("{x:.1},{y:.1}"))
                .collect();
            if points.len() > 1 {
                let dash = if k == 0 {
                    ""
                } else {
                    " stroke-dasharray=\"6 4\""
                };
                let _ = writeln!(
                    out,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"{dash}/>",
                    points.join(" ")
                );
            }
        }
        for (x, y) in rows.iter().filter_map(|r| point(r)) {
            let _ = writeln!(
                out,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"{colour}\"/>"
            );
        }
        let ly = top + 18.0 * i as f64 + 10.0;
        let _ = writeln!(
            out,
            "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{colour}\" stroke-width=\"2\"/><text x=\"{}\" y=\"{}\">{}</text>",
            w - right + 12.0,
            w - right + 36.0,
            w - right + 42.0,
            ly + 4.0,
            escape(m)
        );
    }
    if multi.len() > 1 {
        let ly = top + 18.0 * methods.len() as f64 + 24.0;
        let names: Vec<&str> = multi.iter().map(|f| f.as_str()).collect();
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{ly}\">solid: {}</text><text x=\"{}\" y=\"{}\">dashed: {}</text>",
            w - right + 12.0,
            escape(names[0]),
            w - right + 12.0,
            ly + 16.0,
            escape(&names[1..].join(", "))
        );
    }
    out.push_str("</svg>\n");
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
