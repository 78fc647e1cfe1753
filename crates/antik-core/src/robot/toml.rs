//! Robot files in TOML (SPEC §2), parsed field by field so that every error names
//! the file, the joint and the field.

use crate::error::{Error, Result};
use crate::math::Iso;
use crate::robot::{Chain, Convention, DhJoint, DhRobot, JointKind};
use ::toml::{Table, Value};

struct Ctx<'a> {
    source: &'a str,
}

impl Ctx<'_> {
    fn err(&self, joint: Option<usize>, field: &str, message: impl Into<String>) -> Error {
        Error::RobotField {
            source_name: self.source.to_string(),
            location: joint.map(|j| format!("joint {j}: ")).unwrap_or_default(),
            field: field.to_string(),
            message: message.into(),
        }
    }

    fn number(&self, joint: Option<usize>, field: &str, v: &Value) -> Result<f64> {
        let x = match v {
            Value::Float(f) => *f,
            Value::Integer(i) => *i as f64,
            other => {
                return Err(self.err(
                    joint,
                    field,
                    format!("expected a number, got {}", other.type_str()),
                ));
            }
        };
        if !x.is_finite() {
            return Err(self.err(joint, field, format!("must be finite, got {x}")));
        }
        Ok(x)
    }

    fn pair(&self, joint: Option<usize>, field: &str, v: &Value) -> Result<[f64; 2]> {
        let arr = v
            .as_array()
            .ok_or_else(|| self.err(joint, field, "expected [lower, upper]"))?;
        if arr.len() != 2 {
            return Err(self.err(
                joint,
                field,
                format!("expected [lower, upper], got {} values", arr.len()),
            ));
        }
        Ok([
            self.number(joint, field, &arr[0])?,
            self.number(joint, field, &arr[1])?,
        ])
    }

    fn matrix(&self, field: &str, v: &Value) -> Result<Iso> {
        let rows = v
            .as_array()
            .ok_or_else(|| self.err(None, field, "expected a 4×4 array of rows"))?;
        if rows.len() != 4 {
            return Err(self.err(None, field, format!("expected 4 rows, got {}", rows.len())));
        }
        let mut m = [[0.0; 4]; 4];
        for (i, row) in rows.iter().enumerate() {
            let row = row
                .as_array()
                .ok_or_else(|| self.err(None, field, format!("row {} is not an array", i + 1)))?;
            if row.len() != 4 {
                return Err(self.err(
                    None,
                    field,
                    format!("row {} has {} values, expected 4", i + 1, row.len()),
                ));
            }
            for (j, x) in row.iter().enumerate() {
                m[i][j] = self.number(None, field, x)?;
            }
        }
        let last = m[3];
        if last != [0.0, 0.0, 0.0, 1.0] {
            return Err(self.err(
                None,
                field,
                format!("last row must be [0, 0, 0, 1], got {last:?}"),
            ));
        }
        Ok(Iso::from_rows(&[m[0], m[1], m[2]]))
    }
}

/// Parses a robot file's text. `source` names it in error messages.
pub fn parse_robot_toml(text: &str, source: &str) -> Result<Chain> {
    parse_robot_dh(text, source)?.to_chain(source)
}

/// Parses a robot file's text into its DH table (not yet checked for rigidity or limits).
pub fn parse_robot_dh(text: &str, source: &str) -> Result<DhRobot> {
    let cx = Ctx { source };
    let table: Table = text.parse().map_err(|e: ::toml::de::Error| Error::Robot {
        source_name: source.into(),
        message: format!("not valid TOML: {}", e.message()),
    })?;
    const TOP: &[&str] = &["name", "convention", "unit", "base", "tool", "joint"];
    for key in table.keys() {
        if !TOP.contains(&key.as_str()) {
            return Err(cx.err(
                None,
                key,
                format!("unknown field (expected one of {})", TOP.join(", ")),
            ));
        }
    }
    let name = match table.get("name") {
        Some(Value::String(s)) if !s.trim().is_empty() => s.clone(),
        Some(_) => return Err(cx.err(None, "name", "expected a non-empty string")),
        None => return Err(cx.err(None, "name", "missing")),
    };
    let convention = match table.get("convention") {
        Some(Value::String(s)) if s == "standard" => Convention::Standard,
        Some(Value::String(s)) if s == "modified" => Convention::Modified,
        Some(Value::String(s)) => {
            return Err(cx.err(
                None,
                "convention",
                format!("unknown convention `{s}` (expected \"standard\" or \"modified\")"),
            ));
        }
        Some(_) => return Err(cx.err(None, "convention", "expected a string")),
        None => return Err(cx.err(None, "convention", "missing (\"standard\" or \"modified\")")),
    };
    let unit = match table.get("unit") {
        Some(Value::String(s)) => Some(s.clone()),
        Some(_) => return Err(cx.err(None, "unit", "expected a string")),
        None => None,
    };
    let base = table
        .get("base")
        .map(|v| cx.matrix("base", v))
        .transpose()?
        .unwrap_or(Iso::IDENTITY);
    let tool = table
        .get("tool")
        .map(|v| cx.matrix("tool", v))
        .transpose()?
        .unwrap_or(Iso::IDENTITY);
    let joints_v = match table.get("joint") {
        Some(Value::Array(a)) => a,
        Some(_) => return Err(cx.err(None, "joint", "expected [[joint]] tables")),
        None => {
            return Err(Error::Robot {
                source_name: source.into(),
                message: "the robot has no joints (no [[joint]] table)".into(),
            });
        }
    };
    if joints_v.is_empty() {
        return Err(Error::Robot {
            source_name: source.into(),
            message: "the robot has no joints".into(),
        });
    }
    let joints = joints_v
        .iter()
        .enumerate()
        .map(|(i, jv)| cx.joint(i, jv))
        .collect::<Result<Vec<_>>>()?;
    Ok(DhRobot {
        name,
        convention,
        unit,
        base,
        tool,
        joints,
    })
}

impl Ctx<'_> {
    /// Joint `i` (0-based) of the `[[joint]]` array.
    fn joint(&self, i: usize, jv: &Value) -> Result<DhJoint> {
        let cx = self;
        let jn = Some(i + 1);
        let jt = jv
            .as_table()
            .ok_or_else(|| cx.err(jn, "joint", "expected a table"))?;
        let kind = match jt.get("type") {
            None => JointKind::Revolute,
            Some(Value::String(s)) if s == "revolute" => JointKind::Revolute,
            Some(Value::String(s)) if s == "prismatic" => JointKind::Prismatic,
            Some(Value::String(s)) => {
                return Err(cx.err(
                    jn,
                    "type",
                    format!("unknown joint type `{s}` (expected \"revolute\" or \"prismatic\")"),
                ));
            }
            Some(_) => return Err(cx.err(jn, "type", "expected a string")),
        };
        let (allowed, constant): (&[&str], &str) = match kind {
            JointKind::Revolute => (&["type", "d", "a", "alpha", "offset", "limits"], "d"),
            JointKind::Prismatic => (
                &["type", "theta", "a", "alpha", "offset", "limits"],
                "theta",
            ),
        };
        for key in jt.keys() {
            if !allowed.contains(&key.as_str()) {
                let why = match (kind, key.as_str()) {
                    (JointKind::Revolute, "theta") => {
                        "does not belong on a revolute joint (θ = q + offset; give `offset`)"
                            .to_string()
                    }
                    (JointKind::Prismatic, "d") => {
                        "does not belong on a prismatic joint (d = q + offset; give `offset`)"
                            .to_string()
                    }
                    _ => format!("unknown field (expected one of {})", allowed.join(", ")),
                };
                return Err(cx.err(jn, key, why));
            }
        }
        let get = |field: &str| -> Result<f64> {
            match jt.get(field) {
                Some(v) => cx.number(jn, field, v),
                None => Err(cx.err(jn, field, "missing")),
            }
        };
        let constant_v = get(constant)?;
        let a = get("a")?;
        let alpha = get("alpha")?;
        let offset = match jt.get("offset") {
            Some(v) => cx.number(jn, "offset", v)?,
            None => 0.0,
        };
        let limits = match (jt.get("limits"), kind) {
            (Some(v), _) => cx.pair(jn, "limits", v)?,
            (None, JointKind::Revolute) => [-std::f64::consts::PI, std::f64::consts::PI],
            (None, JointKind::Prismatic) => {
                return Err(cx.err(jn, "limits", "missing (required for a prismatic joint)"));
            }
        };
        if limits[0] > limits[1] {
            return Err(cx.err(
                jn,
                "limits",
                format!("lower {} > upper {}", limits[0], limits[1]),
            ));
        }
        let mut j = match kind {
            JointKind::Revolute => DhJoint::revolute(constant_v, a, alpha, limits),
            JointKind::Prismatic => DhJoint::prismatic(constant_v, a, alpha, limits),
        };
        j.offset = offset;
        Ok(j)
    }
}
