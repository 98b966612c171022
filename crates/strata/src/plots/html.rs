//! One self-contained HTML page (`--html FILE`): the report's tables and every figure inline
//! (no script, no external file, no network), for a browser or a headless screenshot.

use serde_json::Value;

use super::svg::escape;
use super::Figure;

/// A JSON value as table-cell text: numbers to 6 significant digits, strings bare.
fn cell(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => {
                if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e7) {
                    format!("{x:.4e}")
                } else {
                    let s = format!("{x:.6}");
                    s.trim_end_matches('0').trim_end_matches('.').to_string()
                }
            }
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Null => "–".into(),
        Value::Bool(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// Nested objects with more members than this (a CAD export's hundred patches) take one row.
const MAX_NESTED_ROWS: usize = 12;

/// One row for a long object of objects: its size, and for members with a `kind` (the
/// report's patches) the members and the sum of their `triangles` per kind.
fn summary(inner: &serde_json::Map<String, Value>) -> String {
    let mut kinds: std::collections::BTreeMap<&str, (usize, u64)> = Default::default();
    for y in inner.values() {
        if let Some(kind) = y["kind"].as_str() {
            let e = kinds.entry(kind).or_default();
            e.0 += 1;
            e.1 += y["triangles"].as_u64().unwrap_or(0);
        }
    }
    let by_kind: Vec<String> = kinds.iter().map(|(k, (n, t))| format!("{k}: {n} with {t} triangles")).collect();
    if by_kind.is_empty() {
        format!("{} entries", inner.len())
    } else {
        format!("{} ({})", inner.len(), by_kind.join("; "))
    }
}

/// A two-column table of an object's scalar members, nested objects flattened one level
/// (`a.b`), arrays of scalars joined; longer arrays and deeper objects are summarised.
fn object_table(title: &str, v: &Value) -> String {
    let Some(map) = v.as_object() else { return String::new() };
    let mut rows = String::new();
    let mut row = |k: &str, val: String| {
        rows.push_str(&format!("<tr><th>{}</th><td>{}</td></tr>\n", escape(k), escape(&val)));
    };
    for (k, x) in map {
        match x {
            Value::Object(inner) if inner.len() > MAX_NESTED_ROWS && inner.values().all(Value::is_object) => {
                row(k, summary(inner))
            }
            Value::Object(inner) => {
                for (k2, y) in inner {
                    match y {
                        Value::Object(o) => row(&format!("{k}.{k2}"), format!("{{{} entries}}", o.len())),
                        Value::Array(a) => row(&format!("{k}.{k2}"), format!("[{} entries]", a.len())),
                        _ => row(&format!("{k}.{k2}"), cell(y)),
                    }
                }
            }
            Value::Array(a) if a.len() <= 8 && a.iter().all(|y| !y.is_object() && !y.is_array()) => {
                row(k, a.iter().map(cell).collect::<Vec<_>>().join(", "))
            }
            Value::Array(a) => row(k, format!("[{} entries]", a.len())),
            _ => row(k, cell(x)),
        }
    }
    format!("<section><h2>{}</h2>\n<table>\n{rows}</table></section>\n", escape(title))
}

/// The `layers.by_feature` table: one row per feature class.
fn feature_table(v: &Value) -> String {
    let Some(map) = v.as_object().filter(|m| !m.is_empty()) else { return String::new() };
    let mut rows = String::new();
    for (k, c) in map {
        rows.push_str(&format!(
            "<tr><th>{}</th><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(k),
            cell(&c["nodes"]),
            c["full_layer_fraction"].as_f64().map_or("–".into(), |f| format!("{:.2} %", 100.0 * f)),
            cell(&c["min_layers"]),
            c["mean_layers"].as_f64().map_or("–".into(), |f| format!("{f:.2}")),
        ));
    }
    format!(
        "<section><h2>layers by feature</h2>\n<table>\n<tr><th>class</th><th>nodes</th><th>at full layers</th>\
         <th>min</th><th>mean</th></tr>\n{rows}</table></section>\n"
    )
}

/// The page: a title naming `input`, the report's tables (status, params, cells, layers, layers
/// by feature, quality, tet, timings, warnings) and the figures.
pub fn report_page(input: &str, report: &Value, figures: &[Figure]) -> String {
    let mut body = String::new();
    let status = report["status"].as_str().unwrap_or("?");
    body.push_str(&format!("<h1>strata: {}</h1>\n<p class=\"status\">status: {}</p>\n", escape(input), escape(status)));
    let mut layers = report["layers"].clone();
    let by_feature = layers.as_object_mut().and_then(|m| m.remove("by_feature")).unwrap_or(Value::Null);
    if let Some(m) = layers.as_object_mut() {
        m.remove("seeds");
    }
    for (title, v) in [
        ("input", &report["input"]),
        ("parameters", &report["params"]),
        ("cells", &report["cells"]),
        ("layers", &layers),
    ] {
        body.push_str(&object_table(title, v));
    }
    body.push_str(&feature_table(&by_feature));
    for (title, v) in
        [("quality", &report["quality"]), ("tetrahedra", &report["tet"]), ("timings (s)", &report["timings_s"])]
    {
        body.push_str(&object_table(title, v));
    }
    if let Some(w) = report["warnings"].as_array().filter(|w| !w.is_empty()) {
        body.push_str("<section><h2>warnings</h2><ul>\n");
        for x in w {
            body.push_str(&format!("<li>{}</li>\n", escape(&cell(x))));
        }
        body.push_str("</ul></section>\n");
    }
    body.push_str("<section><h2>figures</h2>\n");
    for f in figures {
        body.push_str(&format!(
            "<figure id=\"fig-{}\">\n{}<figcaption>{}</figcaption>\n</figure>\n",
            f.name,
            f.svg.trim_end(),
            escape(&f.caption)
        ));
    }
    body.push_str("</section>\n");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>strata report: {}</title>\n\
         <style>\nbody {{ font-family: sans-serif; margin: 1.5em; color: #222; }}\n\
         section {{ display: inline-block; vertical-align: top; margin: 0 1.5em 1.5em 0; }}\n\
         table {{ border-collapse: collapse; font-size: 13px; }}\n\
         th, td {{ border: 1px solid #ccc; padding: 2px 8px; text-align: left; }}\n\
         th {{ background: #f2f2f2; font-weight: normal; }}\nfigure {{ display: inline-block; margin: 0 1em 1em 0; }}\n\
         figcaption {{ font-size: 13px; }}\n</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        escape(input)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_page_holds_the_tables_and_figures() {
        let r = json!({
            "status": "ok",
            "input": {"triangles": 12, "patches": ["a<b"]},
            "params": {"first_height": 1e-5, "growth": 1.2},
            "cells": {"prism": 10, "tet": 5},
            "layers": {"full_layer_fraction": 0.995, "by_feature": {"ridge": {"nodes": 4, "full_layer_fraction": 1.0,
                "min_layers": 20, "mean_layers": 20.0}}, "seeds": {"count": 0, "nodes": []}},
            "quality": {"inverted": 0},
            "timings_s": {"total": 0.5},
            "warnings": ["w & x"],
        });
        let figs = [Figure { name: "cut", caption: "cut y=0".into(), svg: "<svg id=\"cut\"></svg>\n".into() }];
        let page = report_page("in.stl", &r, &figs);
        assert!(page.starts_with("<!DOCTYPE html>") && page.ends_with("</html>\n"));
        assert!(page.contains("<figure id=\"fig-cut\">") && page.contains("<svg id=\"cut\">"));
        assert!(page.contains("a&lt;b") && page.contains("w &amp; x"));
        assert!(page.contains("<th>first_height</th><td>1.0000e-5</td>"), "{page}");
        assert!(page.contains("<th>ridge</th><td>4</td><td>100.00 %</td>"));
        assert!(!page.contains("http://") || page.matches("http://").count() == page.matches("xmlns").count());
    }

    #[test]
    fn many_patches_take_one_row_counted_by_kind() {
        let mut patches = serde_json::Map::new();
        for k in 0..20 {
            let kind = if k < 15 { "wall" } else { "farfield" };
            patches.insert(format!("face{k}"), json!({"kind": kind, "triangles": 10}));
        }
        let r = json!({"status": "ok", "input": {"patches": patches, "triangles": 200}});
        let page = report_page("in.msh", &r, &[]);
        assert!(
            page.contains("<th>patches</th><td>20 (farfield: 5 with 50 triangles; wall: 15 with 150 triangles)</td>"),
            "{page}"
        );
        assert!(!page.contains("face3"));
    }
}
