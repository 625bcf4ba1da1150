//! Every reference goal of the oracle: the solver is never slower than the best
//! known time, and its trajectory, integrated here by independent code, reaches
//! the goal.

use crate::common::{integrate_independent, oracle_rows};
use omnisynth::{solve, Pose};

#[test]
fn oracle_vectors_are_matched_or_beaten() {
    let rows = oracle_rows();
    assert!(rows.len() >= 60, "oracle file has {} rows", rows.len());
    let mut failures = Vec::new();
    for r in &rows {
        let goal = Pose::new(r.gx, r.gy, r.gth);
        let t = match solve(&Pose::IDENTITY, &goal) {
            Ok(t) => t,
            Err(e) => {
                failures.push(format!("id {}: error {e}", r.id));
                continue;
            }
        };
        let end = integrate_independent(t.segments());
        let pos_err = ((end.0 - r.gx).powi(2) + (end.1 - r.gy).powi(2)).sqrt();
        let th_err = crate::common::angle_diff(end.2, r.gth).abs();
        if pos_err > 1e-7 || th_err > 1e-7 {
            failures.push(format!("id {}: endpoint off by {pos_err:e} / {th_err:e}", r.id));
        }
        let time = t.time();
        if time > r.t_best * (1.0 + 1e-6) + 1e-9 {
            failures.push(format!(
                "id {}: time {time:.9} > T_best {:.9} ({} vs oracle {})",
                r.id,
                r.t_best,
                t.structure(),
                r.structure
            ));
        } else if time < r.t_best * (1.0 - 1e-6) {
            println!(
                "finding: id {} time {time:.9} beats T_best {:.9} by {:.3e} ({} {})",
                r.id,
                r.t_best,
                r.t_best - time,
                t.family(),
                t.structure()
            );
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} oracle goals failed:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
}
