//! `index.html`: one self-contained page (its style and script inline, no network), with
//! the pictures beside it. Rows are grouped as the lecture is; a click on a picture shows it
//! at full size, and a slider compares each technique with the reference in place.

use super::Group;
use super::measure::{Panel, Report, Row, Status};
use super::text::{band, ms, percent, ratio, soft};
use std::fmt::Write as _;

pub use super::markup::{escape, group_id, row_id};

const STYLE: &str = r#"
:root { color-scheme: dark; --bg: #15171c; --card: #1e2128; --fg: #e6e6e6; --dim: #9aa0aa; --accent: #f0b429; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.45 system-ui, sans-serif; background: var(--bg); color: var(--fg); }
header, section { max-width: 1400px; margin: 0 auto; padding: 0 24px; }
header { padding-top: 20px; }
h1 { font-size: 26px; margin: 0 0 6px; }
h2 { font-size: 21px; margin: 34px 0 4px; border-bottom: 1px solid #333; padding-bottom: 4px; }
h3 { font-size: 17px; margin: 0 0 2px; }
.meta, .summary, .caption, figcaption, .dim { color: var(--dim); }
nav a { color: var(--accent); margin-right: 14px; text-decoration: none; }
.row { background: var(--card); border-radius: 8px; padding: 14px 16px; margin: 14px 0; }
.row.skipped, .row.failed { opacity: 0.85; }
.row.failed h3 { color: #ff6b6b; }
.pictures { display: grid; grid-template-columns: repeat(auto-fill, minmax(230px, 1fr)); gap: 12px; margin: 10px 0; }
.charts { display: grid; grid-template-columns: repeat(auto-fill, minmax(560px, 1fr)); gap: 12px; margin: 10px 0; }
figure.chart svg { width: 100%; height: auto; border-radius: 4px; }
#summary th { cursor: pointer; }
#summary td { padding-right: 16px; }
.pictures.animations { grid-template-columns: repeat(auto-fill, minmax(480px, 1fr)); }
figure { margin: 0; }
figure img { width: 100%; image-rendering: pixelated; display: block; cursor: zoom-in; border-radius: 3px; }
.compare .stack { position: relative; }
.compare .stack img.over { position: absolute; left: 0; top: 0; clip-path: inset(0 50% 0 0); }
.compare input { width: 100%; margin: 6px 0 0; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
td, th { padding: 2px 10px 2px 0; text-align: left; vertical-align: top; }
th { color: var(--dim); font-weight: normal; }
.panel { background: var(--card); border-radius: 8px; padding: 12px 16px; margin: 14px 0; overflow-x: auto; }
.panel img { max-width: 640px; width: 100%; image-rendering: pixelated; cursor: zoom-in; }
.legend span { display: inline-block; width: 11px; height: 11px; margin: 0 4px 0 10px; vertical-align: -1px; }
#lightbox { position: fixed; inset: 0; background: rgba(0,0,0,0.88); display: flex; align-items: center; justify-content: center; cursor: zoom-out; }
#lightbox[hidden] { display: none; }
#lightbox img { max-width: 96vw; max-height: 92vh; image-rendering: pixelated; min-width: 60vw; object-fit: contain; }
#lightbox p { position: absolute; bottom: 8px; width: 100%; text-align: center; color: var(--dim); }
footer { max-width: 1400px; margin: 40px auto; padding: 0 24px; color: var(--dim); }
"#;

const SCRIPT: &str = r#"
(function () {
  var box = document.getElementById('lightbox');
  var big = box.querySelector('img');
  var label = box.querySelector('p');
  document.querySelectorAll('img.zoom').forEach(function (img) {
    img.addEventListener('click', function () {
      big.src = img.getAttribute('src');
      label.textContent = img.getAttribute('alt');
      box.hidden = false;
    });
  });
  box.addEventListener('click', function () { box.hidden = true; });
  document.addEventListener('keydown', function (e) { if (e.key === 'Escape') { box.hidden = true; } });
  // A picture that did not load is an error of the report: say so on the console, which
  // the end-to-end test reads.
  window.addEventListener('load', function () {
    document.querySelectorAll('img[src]').forEach(function (img) {
      if (!img.complete || img.naturalWidth === 0) {
        console.error('gnomon: picture did not load: ' + img.getAttribute('src'));
      }
    });
  });
  document.querySelectorAll('.compare').forEach(function (fig) {
    var over = fig.querySelector('img.over');
    var slider = fig.querySelector('input');
    var set = function () { over.style.clipPath = 'inset(0 ' + (100 - slider.value) + '% 0 0)'; };
    slider.addEventListener('input', set);
    set();
  });
})();
"#;

fn figure(out: &mut String, src: &str, alt: &str, caption: &str) {
    let _ = write!(
        out,
        "<figure><img class=\"zoom\" src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
        escape(src),
        escape(alt),
        caption
    );
}

fn row_html(out: &mut String, row: &Row) {
    let class = match row.status {
        Status::Measured => "row",
        Status::Skipped => "row skipped",
        Status::Failed => "row failed",
    };
    let _ = write!(
        out,
        "<article class=\"{class}\" id=\"{}\"><h3>{}</h3><p class=\"caption\">{}</p>",
        row_id(row),
        escape(&row.name),
        escape(&row.caption)
    );
    let _ = write!(
        out,
        "<p class=\"dim\">technique <code>{}</code>, light {}, view {}</p>",
        escape(&row.technique),
        escape(&row.light),
        escape(&row.view)
    );
    if row.status != Status::Measured {
        let what = if row.status == Status::Failed {
            "Failed"
        } else {
            "Not run"
        };
        let _ = write!(
            out,
            "<p><strong>{what}:</strong> {}</p></article>",
            escape(row.reason.as_deref().unwrap_or(""))
        );
        return;
    }
    if let Some(images) = &row.images {
        out.push_str("<div class=\"pictures\">");
        figure(
            out,
            &images.shaded,
            &format!("{}: shaded frame", row.name),
            "shaded frame",
        );
        figure(
            out,
            &images.visibility,
            &format!("{}: visibility", row.name),
            "visibility of the main light",
        );
        let legend = if row.soft.is_some() {
            "absolute error: <span class=\"legend\"><span style=\"background:#000\"></span>0<span style=\"background:#ff0000\"></span>0.17<span style=\"background:#ffff00\"></span>0.33<span style=\"background:#fff\"></span>≥ 0.5</span>"
        } else {
            "error: <span class=\"legend\"><span style=\"background:#ff2828\"></span>false shadow (acne)<span style=\"background:#28e6ff\"></span>false light (leak)</span>"
        };
        figure(
            out,
            &images.error,
            &format!("{}: error against the reference", row.name),
            legend,
        );
        let _ = write!(
            out,
            "<figure class=\"compare\"><div class=\"stack\"><img class=\"zoom\" src=\"{}\" alt=\"{}: reference\"><img class=\"over zoom\" src=\"{}\" alt=\"{}: technique\"></div><input type=\"range\" min=\"0\" max=\"100\" value=\"50\" aria-label=\"compare with the reference\"><figcaption>left: technique, right: CPU reference (drag)</figcaption></figure>",
            escape(&images.reference),
            escape(&row.name),
            escape(&images.visibility),
            escape(&row.name)
        );
        out.push_str("</div>");
    }
    out.push_str("<table>");
    if let Some(m) = &row.metrics {
        let _ = write!(
            out,
            "<tr><th>mismatched</th><td class=\"mismatch\">{}</td><th>edge band</th><td>{}</td><th>away from edges</th><td class=\"away\">{}</td><th>acne</th><td>{} px</td><th>leaks</th><td>{} px</td></tr>",
            percent(m.mismatch_percent),
            band(m.band_percent),
            percent(m.away_percent),
            m.acne_px,
            m.leaks_px
        );
        if let Some(p) = &m.plane {
            let _ = write!(
                out,
                "<tr><th>receiver plane</th><td>{}</td><td colspan=\"8\">of {} px; {} reference shadow px on other surfaces it cannot show</td></tr>",
                percent(p.mismatch_percent),
                p.pixels,
                p.missing_elsewhere
            );
        }
    }
    if let Some(m) = &row.soft {
        let _ = write!(
            out,
            "<tr><th>MAE</th><td class=\"mae\">{}</td><th>RMSE</th><td>{}</td><th>p99</th><td>{}</td><th>false lit</th><td class=\"false-lit\">{}</td><th>pixels</th><td>{}</td></tr>",
            soft(m.mae),
            soft(m.rmse),
            soft(m.p99),
            band(m.false_lit_percent),
            m.receiver_pixels
        );
    }
    if let Some(c) = &row.cost {
        let passes: Vec<String> = c
            .passes
            .iter()
            .map(|p| format!("{} {}", escape(&p.name), ms(p.ms)))
            .collect();
        let _ = write!(
            out,
            "<tr><th>frame</th><td>{} ms</td><th>× none</th><td class=\"ratio\">{}</td><th>passes (ms)</th><td colspan=\"5\">{}</td></tr>",
            ms(c.frame_ms),
            ratio(c.ratio_to_none),
            passes.join(", ")
        );
    }
    if let Some(n) = &row.notes {
        let _ = write!(
            out,
            "<tr><th>drawn</th><td colspan=\"9\">{}</td></tr>",
            escape(n)
        );
    }
    out.push_str("</table></article>");
}

/// A Markdown pipe table (and plain lines) as HTML.
fn markdown_html(text: &str) -> String {
    let mut out = String::new();
    let mut in_table = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('|') {
            if t.contains("---") {
                continue;
            }
            if !in_table {
                out.push_str("<table>");
                in_table = true;
            }
            out.push_str("<tr>");
            for cell in t.trim_matches('|').split('|') {
                let _ = write!(out, "<td>{}</td>", escape(cell.trim()));
            }
            out.push_str("</tr>");
        } else {
            if in_table {
                out.push_str("</table>");
                in_table = false;
            }
            if !t.is_empty() {
                let _ = write!(out, "<p>{}</p>", escape(t));
            }
        }
    }
    if in_table {
        out.push_str("</table>");
    }
    out
}

fn panel_html(out: &mut String, panel: &Panel) {
    let _ = write!(
        out,
        "<div class=\"panel\"><h3>{}</h3>",
        escape(&panel.title)
    );
    if let Some(img) = &panel.image {
        let _ = write!(
            out,
            "<img class=\"zoom\" src=\"{}\" alt=\"{}\">",
            escape(img),
            escape(&panel.title)
        );
    }
    if let Some(t) = &panel.text {
        out.push_str(&markdown_html(t));
    }
    if !panel.animations.is_empty() {
        out.push_str("<div class=\"pictures animations\">");
        for (name, file) in &panel.animations {
            let _ = write!(
                out,
                "<figure><img class=\"zoom\" src=\"{}\" alt=\"{} in motion\"><figcaption>{}: the technique, the reference, the error</figcaption></figure>",
                escape(file),
                escape(name),
                escape(name)
            );
        }
        out.push_str("</div>");
    }
    out.push_str("</div>");
}

/// The page's first section: error against cost for every measured row, one chart per
/// quantity (the SVG inline, and as files beside the page), and the sortable summary.
fn glance_html(out: &mut String, report: &Report) {
    use super::charts::{Quantity, points, summary_table, svg};
    out.push_str("<section id=\"at-a-glance\"><h2>At a glance: error against cost</h2><p class=\"summary\">Every measured row as a marker: its error against the reference (up) and its shaded frame's time as a multiple of the frame without shadows (right), both on log scales; the dashed line joins the rows no other row beats on both. Click a marker to go to its row, a column of the table to sort by it.</p><div class=\"charts\">");
    for q in Quantity::ALL {
        let p = points(report, q);
        if !p.is_empty() {
            let _ = write!(
                out,
                "<figure class=\"chart\" id=\"{}\">{}</figure>",
                q.file().trim_end_matches(".svg"),
                svg(q, &p)
            );
        }
    }
    out.push_str("</div>");
    out.push_str(&summary_table(report));
    out.push_str("</section>\n");
}

/// The page.
#[must_use]
pub fn html(report: &Report) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width\"><title>gnomon report</title><link rel=\"icon\" href=\"data:,\"><style>{STYLE}</style></head><body>\n<header><h1>gnomon: real-time shadows against ray-traced ground truth</h1>"
    );
    let _ = write!(
        out,
        "<p class=\"meta\" id=\"meta\">{} · {} · {} · adapter <strong id=\"adapter\">{}</strong> · scene {} · pictures {}×{} · frames timed at {}×{}, median of {}</p>",
        escape(&report.generator),
        escape(&report.date),
        escape(&report.machine),
        escape(&report.adapter),
        escape(&report.scene),
        report.size.0,
        report.size.1,
        report.timing_size.0,
        report.timing_size.1,
        report.frames
    );
    if let Some(c) = &report.capabilities {
        let _ = write!(out, "<p class=\"meta\">capabilities: {}</p>", escape(c));
    }
    out.push_str("<p>Each row is one technique of the lecture, rendered on the GPU and compared pixel by pixel with a CPU ray-traced reference of the same view: the share of receiver pixels whose lit or shadowed state differs, the same within 2 pixels of a true shadow edge and further away, the acne and leak pixels away from edges, and the shaded frame's time as a multiple of the frame without shadows. Click a picture to enlarge it; drag a slider to compare a technique with the reference.</p><nav><a href=\"#at-a-glance\">At a glance</a>");
    for group in Group::ALL {
        let _ = write!(
            out,
            "<a href=\"#{}\">{}</a>",
            group_id(group),
            escape(group.title())
        );
    }
    out.push_str("</nav>");
    let not_run: Vec<&Row> = report
        .rows
        .iter()
        .filter(|r| r.status != Status::Measured)
        .collect();
    if !not_run.is_empty() {
        out.push_str("<h2>Rows not run</h2><ul id=\"not-run\">");
        for r in not_run {
            let _ = write!(
                out,
                "<li><a href=\"#{}\">{}</a>: {}</li>",
                row_id(r),
                escape(&r.name),
                escape(r.reason.as_deref().unwrap_or(""))
            );
        }
        out.push_str("</ul>");
    }
    for note in &report.notes {
        let _ = write!(out, "<p class=\"dim note\">{}</p>", escape(note));
    }
    out.push_str("</header>\n");
    glance_html(&mut out, report);
    for group in Group::ALL {
        let _ = write!(
            out,
            "<section id=\"{}\"><h2>{}</h2><p class=\"summary\">{}</p>",
            group_id(group),
            escape(group.title()),
            escape(group.summary())
        );
        for row in report.rows.iter().filter(|r| r.group == group) {
            row_html(&mut out, row);
            out.push('\n');
        }
        for panel in report.panels.iter().filter(|p| p.group == group) {
            panel_html(&mut out, panel);
        }
        let cpu_only = match group {
            Group::AmbientOcclusion => Some("ao"),
            _ => None,
        };
        if let Some(r) = cpu_only.and_then(|n| report.references.iter().find(|r| r.name == n)) {
            let _ = write!(
                out,
                "<div class=\"panel\"><h3>CPU reference: {}</h3><img class=\"zoom\" src=\"{}\" alt=\"reference {}\"><p class=\"dim\">{} spp, {:.2} s, mean standard error {:.4}</p></div>",
                escape(&r.name),
                escape(&r.image),
                escape(&r.name),
                r.spp,
                r.seconds,
                r.mean_std_error
            );
        }
        if !group.not_yet().is_empty() {
            let _ = write!(
                out,
                "<p class=\"dim not-yet\">Not yet on the GPU: {}.</p>",
                escape(&group.not_yet().join(", "))
            );
        }
        out.push_str("</section>\n");
    }
    if !report.meshes.is_empty() {
        out.push_str("<section><h2>The scene's meshes</h2><table><tr><th>mesh</th><th>triangles</th><th>closed</th><th>oriented</th><th>genus</th></tr>");
        for m in &report.meshes {
            let _ = write!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape(&m.name),
                m.triangles,
                m.closed,
                m.oriented,
                m.genus.map_or("–".to_string(), |g| g.to_string())
            );
        }
        out.push_str("</table></section>");
    }
    out.push_str("<section><h2>CPU references</h2><table><tr><th>reference</th><th>spp</th><th>seconds</th><th>mean standard error</th></tr>");
    for r in &report.references {
        let _ = write!(
            out,
            "<tr><td><a href=\"{}\">{}</a></td><td>{}</td><td>{:.2}</td><td>{:.4}</td></tr>",
            escape(&r.image),
            escape(&r.name),
            r.spp,
            r.seconds,
            r.mean_std_error
        );
    }
    out.push_str("</table></section>");
    let _ = writeln!(
        out,
        "<footer>The same numbers are in report.json and report.md beside this page.</footer><div id=\"lightbox\" hidden><img alt=\"\"><p></p></div><script>{SCRIPT}{}</script></body></html>",
        super::charts::SORT_SCRIPT
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;"
        );
    }

    #[test]
    fn markdown_tables_become_html_tables() {
        let h = markdown_html("Intro line.\n\n| a | b |\n|---|---|\n| 1 | <2> |\nafter");
        assert_eq!(
            h,
            "<p>Intro line.</p><table><tr><td>a</td><td>b</td></tr><tr><td>1</td><td>&lt;2&gt;</td></tr></table><p>after</p>"
        );
    }
}
