//! `--layout SPEC`: the wheel layout a command solves for
//! (`kiwi|xdrive|mecanum:A,B|omni:DEG,DEG,…|rows:FILE`, docs/MATH.md §11).

use anyhow::{bail, Context, Result};
use omnisynth::Layout;

/// Parse a layout spec.
pub fn parse(spec: &str) -> Result<Layout> {
    let nums = |s: &str| -> Result<Vec<f64>> {
        s.split(',')
            .map(|t| t.trim().parse::<f64>().with_context(|| format!("`{t}` is not a number")))
            .collect()
    };
    let layout = match spec.split_once(':') {
        None if spec == "kiwi" => Ok(Layout::kiwi()),
        None if spec == "xdrive" => Ok(Layout::xdrive()),
        Some(("mecanum", ab)) => {
            let v = nums(ab)?;
            if v.len() != 2 {
                bail!("--layout mecanum:A,B takes two numbers, got {}", v.len());
            }
            Layout::mecanum(v[0], v[1])
        }
        Some(("omni", d)) => Layout::omni(&nums(d)?),
        Some(("rows", path)) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("reading {path}"))?;
            let mut rows = Vec::new();
            for (i, line) in text.lines().enumerate() {
                let line = line.trim();
                if line.is_empty() || line.starts_with('#') {
                    continue;
                }
                let v = nums(line).with_context(|| format!("{path} line {}", i + 1))?;
                if v.len() != 3 {
                    bail!(
                        "{path} line {}: a row is three numbers mx,my,mw, got {}",
                        i + 1,
                        v.len()
                    );
                }
                rows.push([v[0], v[1], v[2]]);
            }
            Layout::rows(&rows)
        }
        _ => bail!(
            "unknown layout `{spec}` (kiwi, xdrive, mecanum:A,B, omni:DEG,DEG,..., rows:FILE)"
        ),
    };
    layout.with_context(|| format!("--layout {spec}"))
}
