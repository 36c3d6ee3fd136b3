//! The report at a glance: error against frame cost for every measured row, one chart per
//! quantity (hard visibility away from edges and in the edge band, soft visibility's MAE
//! and 99th percentile, AO's MAE), on log scales, one marker per row coloured by its group
//! and linked to the row, with the Pareto front (the rows no other row beats on both
//! error and cost); and the summary table of every row, sortable by any column.
//!
//! The charts are plain SVG, readable without JavaScript; the table sorts with a few lines
//! of script, on a click or from the page's address (`#sort=cost`).

use super::Group;
use super::markup::{escape, row_id};
use super::model::{Report, Row, Status};
use std::fmt::Write as _;

/// What a chart plots of a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Hard visibility: mismatch further than 2 px from an edge, percent.
    HardAway,
    /// Hard visibility: mismatch within 2 px of an edge, percent.
    HardBand,
    /// Soft visibility: mean absolute error.
    SoftMae,
    /// Soft visibility: the 99th percentile of the absolute error.
    SoftP99,
    /// Ambient occlusion and sky light: mean absolute error.
    AoMae,
}

impl Quantity {
    /// Every chart, in the page's order.
    pub const ALL: [Self; 5] = [
        Self::HardAway,
        Self::HardBand,
        Self::SoftMae,
        Self::SoftP99,
        Self::AoMae,
    ];

    /// The chart's title.
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Self::HardAway => "Hard shadows: mismatch away from edges against cost",
            Self::HardBand => "Hard shadows: mismatch in the edge band against cost",
            Self::SoftMae => "Soft shadows: mean absolute error against cost",
            Self::SoftP99 => "Soft shadows: 99th-percentile error against cost",
            Self::AoMae => "Ambient occlusion and sky light: mean absolute error against cost",
        }
    }

    /// The chart's file beside the page.
    #[must_use]
    pub fn file(self) -> &'static str {
        match self {
            Self::HardAway => "chart-hard-away.svg",
            Self::HardBand => "chart-hard-band.svg",
            Self::SoftMae => "chart-soft-mae.svg",
            Self::SoftP99 => "chart-soft-p99.svg",
            Self::AoMae => "chart-ao-mae.svg",
        }
    }

    /// The y axis's words.
    fn unit(self) -> &'static str {
        match self {
            Self::HardAway => "% mismatched away from edges",
            Self::HardBand => "% mismatched in the edge band",
            Self::SoftMae | Self::AoMae => "MAE",
            Self::SoftP99 => "p99 error",
        }
    }

    /// The row's value of this quantity, where it has one.
    #[must_use]
    pub fn of(self, row: &Row) -> Option<f64> {
        if row.status != Status::Measured {
            return None;
        }
        match self {
            Self::HardAway => row.metrics.as_ref().map(|m| m.away_percent),
            Self::HardBand => row.metrics.as_ref().map(|m| m.band_percent),
            Self::SoftMae | Self::SoftP99 if row.group == Group::SoftShadows => row
                .soft
                .as_ref()
                .map(|s| if self == Self::SoftMae { s.mae } else { s.p99 }),
            Self::AoMae if row.group != Group::SoftShadows => row.soft.as_ref().map(|s| s.mae),
            _ => None,
        }
    }
}

/// One marker: the row, its cost (× the frame without shadows) and its error.
#[derive(Debug, Clone)]
pub struct Point<'a> {
    /// The row.
    pub row: &'a Row,
    /// Its frame over the frame without shadows.
    pub cost: f64,
    /// Its error in the chart's quantity.
    pub error: f64,
}

/// The rows a chart plots: measured, timed, with the quantity.
#[must_use]
pub fn points(report: &Report, quantity: Quantity) -> Vec<Point<'_>> {
    report
        .rows
        .iter()
        .filter_map(|row| {
            let cost = row.cost.as_ref()?.ratio_to_none;
            let error = quantity.of(row)?;
            (cost.is_finite() && cost > 0.0 && error.is_finite()).then_some(Point {
                row,
                cost,
                error,
            })
        })
        .collect()
}

/// The indices of the points on the Pareto front (no other point is at most as costly and
/// at most as wrong, and better in one), by increasing cost.
#[must_use]
pub fn pareto(points: &[Point<'_>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        points[a]
            .cost
            .total_cmp(&points[b].cost)
            .then(points[a].error.total_cmp(&points[b].error))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in order {
        if points[i].error < best {
            best = points[i].error;
            front.push(i);
        }
    }
    front
}

/// The group's marker colour.
fn colour(group: Group) -> &'static str {
    match group {
        Group::Baseline => "#9aa0aa",
        Group::FlatAndProjected => "#a78bfa",
        Group::ShadowMaps => "#f0b429",
        Group::AliasingFixes => "#fb923c",
        Group::Volumes => "#4dabf7",
        Group::SoftShadows => "#63e6be",
        Group::AmbientOcclusion => "#ff6b6b",
        Group::InMotion => "#e6e6e6",
    }
}

/// A chart as SVG: log-log, one linked, labelled marker per point, the Pareto front as a
/// line, a legend of the groups present. Zero errors sit on the bottom edge (the axis
/// starts a decade below the smallest non-zero error) and say so in their label.
#[must_use]
pub fn svg(quantity: Quantity, points: &[Point<'_>]) -> String {
    let (w, h, left, right, top, bottom) = (860.0f64, 480.0, 70.0, 250.0, 40.0, 50.0);
    let mut out = String::new();
    let _ = write!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\" aria-label=\"{}\"><rect width=\"{w}\" height=\"{h}\" fill=\"white\"/><text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">{}</text>",
        escape(quantity.title()),
        (left + w - right) / 2.0,
        escape(quantity.title())
    );
    if points.is_empty() {
        out.push_str("<text x=\"70\" y=\"80\">no measured rows</text></svg>");
        return out;
    }
    let positive = points.iter().map(|p| p.error).filter(|&e| e > 0.0);
    let smallest = positive.clone().fold(f64::INFINITY, f64::min);
    let largest = positive.fold(0.0f64, f64::max);
    let (y0, y1) = if smallest.is_finite() {
        (
            (smallest.log10() - 1.0).floor(),
            largest.log10().ceil().max(smallest.log10().floor() + 1.0),
        )
    } else {
        (-3.0, 0.0)
    };
    let floor = 10f64.powf(y0);
    let costs = points.iter().map(|p| p.cost.log10());
    let x0 = costs.clone().fold(f64::INFINITY, f64::min).floor().min(0.0);
    let x1 = costs.fold(f64::NEG_INFINITY, f64::max).ceil().max(x0 + 1.0);
    let px = |c: f64| left + (c.log10() - x0) / (x1 - x0) * (w - left - right);
    let py = |e: f64| {
        let e = e.max(floor);
        h - bottom - (e.log10() - y0) / (y1 - y0) * (h - top - bottom)
    };
    let _ = write!(
        out,
        "<path d=\"M{left} {top} V{} H{}\" stroke=\"black\" fill=\"none\"/>",
        h - bottom,
        w - right
    );
    for d in (x0 as i32)..=(x1 as i32) {
        let x = px(10f64.powi(d));
        let _ = write!(
            out,
            "<line x1=\"{x:.1}\" y1=\"{top}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{}×</text>",
            h - bottom,
            h - bottom + 16.0,
            10f64.powi(d)
        );
    }
    for d in (y0 as i32)..=(y1 as i32) {
        let y = py(10f64.powi(d));
        let _ = write!(
            out,
            "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">1e{d}</text>",
            w - right,
            left - 6.0,
            y + 4.0
        );
    }
    let _ = write!(
        out,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">frame cost, × the frame without shadows</text><text x=\"{left}\" y=\"{}\">{}</text>",
        (left + w - right) / 2.0,
        h - 14.0,
        top - 8.0,
        escape(quantity.unit())
    );
    let front = pareto(points);
    let line: Vec<String> = front
        .iter()
        .map(|&i| format!("{:.1},{:.1}", px(points[i].cost), py(points[i].error)))
        .collect();
    let _ = write!(
        out,
        "<polyline class=\"pareto\" points=\"{}\" fill=\"none\" stroke=\"#333\" stroke-dasharray=\"4 3\"/>",
        line.join(" ")
    );
    // Labels where they fit: the front's first, then the others from the largest error
    // down, each kept only where it overlaps no label placed before it (every marker keeps
    // its name as a tooltip and its link).
    let mut order: Vec<usize> = front.clone();
    let mut rest: Vec<usize> = (0..points.len()).filter(|i| !front.contains(i)).collect();
    rest.sort_by(|&a, &b| points[b].error.total_cmp(&points[a].error));
    order.extend(rest);
    let mut placed: Vec<[f64; 4]> = Vec::new();
    let mut labelled = vec![false; points.len()];
    for &i in &order {
        let p = &points[i];
        let (x, y) = (px(p.cost) + 6.0, py(p.error) + 3.0);
        let width = 6.0 * (p.row.name.chars().count() as f64 + 4.0);
        let b = [x, y - 10.0, x + width, y + 2.0];
        let free = b[2] <= w - right + 60.0
            && placed
                .iter()
                .all(|q| b[2] < q[0] || q[2] < b[0] || b[3] < q[1] || q[3] < b[1]);
        if free {
            placed.push(b);
            labelled[i] = true;
        }
    }
    for (i, p) in points.iter().enumerate() {
        let (x, y) = (px(p.cost), py(p.error));
        let zero = if p.error > 0.0 { "" } else { " (0)" };
        let label = if labelled[i] {
            format!(
                "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#222\">{}{zero}</text>",
                x + 6.0,
                y + 3.0,
                escape(&p.row.name)
            )
        } else {
            String::new()
        };
        let _ = write!(
            out,
            "<a class=\"marker\" href=\"#{}\" data-row=\"{}\" data-cost=\"{}\" data-error=\"{}\"><title>{}: error {}, cost {:.2}×</title><circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{}\" fill=\"{}\" stroke=\"#222\"/>{label}</a>",
            row_id(p.row),
            escape(&p.row.name),
            p.cost,
            p.error,
            escape(&p.row.name),
            p.error,
            p.cost,
            if front.contains(&i) { 5 } else { 4 },
            colour(p.row.group),
        );
    }
    let mut groups: Vec<Group> = Vec::new();
    for p in points {
        if !groups.contains(&p.row.group) {
            groups.push(p.row.group);
        }
    }
    for (k, g) in groups.iter().enumerate() {
        let ly = top + 12.0 + 18.0 * k as f64;
        let _ = write!(
            out,
            "<circle cx=\"{}\" cy=\"{ly}\" r=\"4\" fill=\"{}\" stroke=\"#222\"/><text x=\"{}\" y=\"{}\">{}</text>",
            w - right + 16.0,
            colour(*g),
            w - right + 26.0,
            ly + 4.0,
            escape(g.title())
        );
    }
    let ly = top + 12.0 + 18.0 * groups.len() as f64;
    let _ = write!(
        out,
        "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"#333\" stroke-dasharray=\"4 3\"/><text x=\"{}\" y=\"{}\">Pareto front</text></svg>",
        w - right + 10.0,
        w - right + 22.0,
        w - right + 26.0,
        ly + 4.0
    );
    out
}

/// The summary table: every row with its group, key error, second figure and cost, each
/// cell holding its number in `data-value` for the sort; measured rows only.
#[must_use]
pub fn summary_table(report: &Report) -> String {
    let mut out = String::from(
        "<table id=\"summary\" class=\"sortable\"><thead><tr><th data-key=\"text\">technique</th><th data-key=\"text\">group</th><th data-key=\"number\">error</th><th data-key=\"text\">measure</th><th data-key=\"number\">second figure</th><th data-key=\"number\">cost</th></tr></thead><tbody>",
    );
    for row in report.rows.iter().filter(|r| r.status == Status::Measured) {
        let (error, measure, second) = match (&row.metrics, &row.soft) {
            (Some(m), _) => (m.mismatch_percent, "% mismatched; band %", m.band_percent),
            (None, Some(s)) => (s.mae, "MAE; p99", s.p99),
            (None, None) => continue,
        };
        let cost = row.cost.as_ref().map_or(f64::NAN, |c| c.ratio_to_none);
        let _ = write!(
            out,
            "<tr data-row=\"{}\"><td data-value=\"{}\"><a href=\"#{}\">{}</a></td><td data-value=\"{}\">{}</td><td data-value=\"{error}\">{}</td><td data-value=\"{measure}\">{measure}</td><td data-value=\"{second}\">{}</td><td data-value=\"{cost}\">{:.2}×</td></tr>",
            escape(&row.name),
            escape(&row.name),
            row_id(row),
            escape(&row.name),
            escape(row.group.title()),
            escape(row.group.title()),
            trim(error),
            trim(second),
            cost
        );
    }
    out.push_str("</tbody></table>");
    out
}

/// A figure in at most four significant digits.
fn trim(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 0.1 {
        format!("{x:.3}")
    } else {
        format!("{x:.4}")
    }
}

/// The table's sort: a click on a column header sorts by it (again: the other way); the
/// page's address `#sort=COLUMN` (`error`, `cost`, ...) sorts at load.
pub const SORT_SCRIPT: &str = r#"
(function () {
  var table = document.getElementById('summary');
  if (!table) { return; }
  var heads = table.querySelectorAll('th');
  function sortBy(col, down) {
    var body = table.tBodies[0];
    var rows = Array.prototype.slice.call(body.rows);
    var numeric = heads[col].getAttribute('data-key') === 'number';
    rows.sort(function (a, b) {
      var x = a.cells[col].getAttribute('data-value');
      var y = b.cells[col].getAttribute('data-value');
      var c = numeric ? (parseFloat(x) - parseFloat(y)) : x.localeCompare(y);
      if (isNaN(c)) { c = 0; }
      return down ? -c : c;
    });
    rows.forEach(function (r) { body.appendChild(r); });
    table.setAttribute('data-sorted', heads[col].textContent + (down ? ' down' : ' up'));
  }
  heads.forEach(function (th, col) {
    th.style.cursor = 'pointer';
    th.addEventListener('click', function () {
      var was = table.getAttribute('data-sorted') === th.textContent + ' up';
      sortBy(col, was);
    });
  });
  var m = /sort=([a-z ]+)/.exec(decodeURIComponent(location.hash));
  if (m) {
    heads.forEach(function (th, col) { if (th.textContent === m[1]) { sortBy(col, false); } });
  }
})();
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pareto_front_keeps_the_rows_nothing_beats() {
        let row = |name: &str| Row {
            group: Group::ShadowMaps,
            name: name.into(),
            technique: String::new(),
            caption: String::new(),
            light: String::new(),
            view: String::new(),
            status: Status::Measured,
            reason: None,
            metrics: None,
            soft: None,
            cost: None,
            notes: None,
            images: None,
        };
        let rows: Vec<Row> = ["a", "b", "c", "d"].iter().map(|n| row(n)).collect();
        let p = |i: usize, cost, error| Point {
            row: &rows[i],
            cost,
            error,
        };
        // a: cheap and wrong; b: dearer and better; c: dearer and worse than b (off the
        // front); d: dearest and best.
        let points = [
            p(0, 1.0, 1.0),
            p(1, 2.0, 0.5),
            p(2, 3.0, 0.8),
            p(3, 4.0, 0.1),
        ];
        assert_eq!(pareto(&points), vec![0, 1, 3]);
        let chart = svg(Quantity::HardAway, &points);
        assert_eq!(chart.matches("class=\"marker\"").count(), 4);
        assert!(chart.contains("href=\"#row-c\"") && chart.contains("class=\"pareto\""));
        // A zero error sits on the axis floor, labelled where its label fits.
        let zero = [p(0, 1.0, 0.0), p(1, 2.0, 0.5)];
        assert!(svg(Quantity::HardAway, &zero).contains("a (0)"));
        // Labels that would overlap are left to the tooltip: two markers at one place.
        let crowd = [p(0, 2.0, 0.5), p(1, 2.0, 0.5)];
        let chart = svg(Quantity::HardAway, &crowd);
        assert_eq!(chart.matches("fill=\"#222\">").count(), 1, "{chart}");
        assert_eq!(chart.matches("class=\"marker\"").count(), 2);
    }
}
