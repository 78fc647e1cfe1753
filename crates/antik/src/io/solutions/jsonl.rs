//! JSON-lines solution rows: written, and read back by a resume.

use super::rows::{RowKey, check_q, check_status, is_label};
use super::{Layout, SolutionRow};
use std::io::Write;

/// JSON-lines rows (a non-finite number is `null`).
pub(super) fn write_jsonl(
    w: &mut Box<dyn Write>,
    rows: &[SolutionRow<'_>],
    layout: Layout,
) -> std::io::Result<()> {
    let num = crate::io::json_number;
    for r in rows {
        let mut o = serde_json::json!({
            "id": r.id, "converged": r.converged,
            "pos_err": num(r.pos_err), "rot_err": num(r.rot_err),
            "iterations": r.iterations, "status": r.status.to_string(), "q": r.q,
        });
        if layout.multi {
            o["solution"] = serde_json::json!(r.solution);
        }
        if layout.steps {
            o["max_step"] = r.step.map_or(serde_json::Value::Null, num);
        }
        if layout.clearance {
            o["clearance"] = r
                .clearance
                .map_or(serde_json::Value::Null, |c| num(c.distance));
            o["closest"] = r.clearance.map_or(serde_json::Value::Null, |c| {
                serde_json::json!([c.link, c.other])
            });
        }
        if layout.branches {
            o["branch"] = r
                .branch
                .map_or(serde_json::Value::Null, |b| b.label.text().into());
            o["sigma_min"] = r
                .branch
                .map_or(serde_json::Value::Null, |b| num(b.sigma_min));
        }
        writeln!(w, "{o}")?;
    }
    w.flush()
}

pub(super) fn jsonl_row(
    layout: Layout,
    text: &str,
    limits: &[[f64; 2]],
) -> std::result::Result<RowKey, String> {
    let v: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(text).map_err(|_| "not a JSON object".to_string())?;
    let mut keys = vec![
        "id",
        "converged",
        "pos_err",
        "rot_err",
        "iterations",
        "status",
        "q",
    ];
    if layout.multi {
        keys.push("solution");
    }
    if layout.steps {
        keys.push("max_step");
    }
    if layout.clearance {
        keys.extend(["clearance", "closest"]);
    }
    if layout.branches {
        keys.extend(["branch", "sigma_min"]);
    }
    if v.len() != keys.len() || keys.iter().any(|k| !v.contains_key(*k)) {
        let mut have: Vec<&str> = v.keys().map(String::as_str).collect();
        have.sort_unstable();
        return Err(format!(
            "keys {} are not this run's ({})",
            crate::text::clip(&have.join(", "), 80),
            keys.join(", ")
        ));
    }
    let id = v["id"].as_str().ok_or("id is not a string")?.to_string();
    let solution = if layout.multi {
        v["solution"].as_u64().ok_or("solution is not an index")? as usize
    } else {
        0
    };
    let converged = v["converged"]
        .as_bool()
        .ok_or("converged is not a boolean")?;
    for k in ["pos_err", "rot_err"]
        .iter()
        .chain(layout.steps.then_some(&"max_step"))
    {
        if !(v[*k].is_null() || v[*k].as_f64().is_some_and(|x| x >= 0.0)) {
            return Err(format!("{k} is not a number"));
        }
    }
    v["iterations"]
        .as_u64()
        .ok_or("iterations is not a count")?;
    let status = v["status"].as_str().ok_or("status is not a string")?;
    if layout.branches {
        if !(v["branch"].is_null() || v["branch"].as_str().is_some_and(is_label)) {
            return Err("branch is not a label".into());
        }
        if !(v["sigma_min"].is_null() || v["sigma_min"].as_f64().is_some_and(|x| x >= 0.0)) {
            return Err("sigma_min is not a number".into());
        }
    }
    let q: Vec<f64> = v["q"]
        .as_array()
        .ok_or("q is not an array")?
        .iter()
        .map(|x| x.as_f64().ok_or("q holds a value that is not a number"))
        .collect::<std::result::Result<_, _>>()?;
    check_status(status, converged, !q.is_empty())?;
    if !q.is_empty() {
        check_q(&q, limits)?;
    }
    Ok(RowKey {
        id: Some(id),
        solution,
    })
}
