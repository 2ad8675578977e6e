//! The per-step CSV log (`log.csv`): one header line, then one row per logged step.
//!
//! Columns, in order (arms in the rig's order, joints numbered from 1 as in the paper; with the
//! paper's two arms, master `a` and held `b`, the columns are exactly those of the two-arm format):
//! * `time_s`;
//! * `q<arm><j>` for every arm and joint (`qa1..qaN`, `qb1..qbM`, …): true joint positions (rad);
//! * `dq<arm><j>`: commanded joint velocities (rad/s), the controller's output;
//! * for each limited joint, e.g. q_A2: `w_a2` (activation weight of eq. 15) and `dqplus_a2`
//!   (repulsive velocity q̇⁺ of eq. 13-14, before projection, rad/s);
//! * `rel_pos_err_m`, `rel_ori_err_rad`: the largest relative pose errors over the held arms;
//! * `path_err_m`, `<master>_ori_err_rad`: the master's path error and orientation error over its
//!   task's rows;
//! * `<master>_des_x, _y, _z`, `<master>_x, _y, _z`: the master's desired and actual tool positions
//!   (m, world), then the same for each held arm (its desired position: the master's desired pose
//!   composed with its desired relative pose);
//! * with more than one held arm, `rel_pos_err_<arm>_m`, `rel_ori_err_<arm>_rad` per held arm;
//! * per task below level 2, `task_<name>_pos_err_m`, `task_<name>_ori_err_rad` (pose tasks) or
//!   `task_<name>_err_rad` (posture);
//! * `critical`: 1 when some limited joint is past its threshold, else 0;
//! * physics runs only (`[robot] model = "mujoco"`), [`INTERNAL_COLUMNS`]: the internal wrench on
//!   the held object at the step ([`crate::sim::wrench`]): `int_force_n`, `int_axial_n` (> 0
//!   stretch), `int_shear_n`, `int_torque_nm`, `int_twist_nm`, `int_bending_nm` (the largest over
//!   the grasps); with more than two arms, then each arm's grasp's own six, `int_force_<arm>_n`,
//!   `int_axial_<arm>_n`, `int_shear_<arm>_n`, `int_torque_<arm>_nm`, `int_twist_<arm>_nm`,
//!   `int_bending_<arm>_nm` (two grasps have the same six);
//! * with hard joint bounds only (`controller.hard_bounds`), last: `bounds_active` (1 when the
//!   command without bounds left the box, so that saturation in the null space ran), `at_edge` (the
//!   number of joints at an edge of the box in the command sent) and `level<i>_scale` for every
//!   level i of the stack, numbered as the file numbers it (from 1; from 2 with
//!   `coordination = "independent"`, which has no level 1) (its scale factor: 1 when the level is
//!   met inside the box, less when it was scaled; 0 in a failed step, whose command is zero). The
//!   paper's cases run without hard
//!   bounds: their logs are unchanged.
//!
//! Numbers are written in the shortest form that reads back to the same `f64`. A row is built in a
//! reused buffer and written with one call: no allocation per row once the buffer has grown.

use std::io::{self, Write};

use crate::scenario::{ExtraTaskKind, Scenario};
use crate::sim::wrench::InternalWrench;
use crate::sim::Simulation;
use dualarm::controller::StepOutcome;

/// The columns after the per-joint ones for the paper's two arms (master `a`, held `b`), in order
/// (see the module docs).
pub const TRAILING_COLUMNS: [&str; 17] = [
    "rel_pos_err_m",
    "rel_ori_err_rad",
    "path_err_m",
    "a_ori_err_rad",
    "a_des_x",
    "a_des_y",
    "a_des_z",
    "a_x",
    "a_y",
    "a_z",
    "b_des_x",
    "b_des_y",
    "b_des_z",
    "b_x",
    "b_y",
    "b_z",
    "critical",
];

/// The columns after `critical` in the logs of physics runs (see the module docs).
pub const INTERNAL_COLUMNS: [&str; 6] = [
    "int_force_n",
    "int_axial_n",
    "int_shear_n",
    "int_torque_nm",
    "int_twist_nm",
    "int_bending_nm",
];

/// A CSV log writer over any [`Write`] (wrap files in a `BufWriter`).
pub struct CsvLog<W: Write> {
    out: W,
    row: Vec<u8>,
    number: zmij::Buffer,
}

impl<W: Write> CsvLog<W> {
    /// Writes the header for `scenario`'s columns.
    pub fn new(mut out: W, scenario: &Scenario) -> io::Result<CsvLog<W>> {
        out.write_all(header(scenario).as_bytes())?;
        Ok(CsvLog {
            out,
            row: Vec::with_capacity(4096),
            number: zmij::Buffer::new(),
        })
    }

    fn push(&mut self, v: f64) {
        self.row.extend_from_slice(self.number.format(v).as_bytes());
        self.row.push(b',');
    }

    /// Writes the row of the simulation's last step.
    pub fn write_row(&mut self, sim: &Simulation) -> io::Result<()> {
        self.row.clear();
        let record = sim.record();
        self.push(record.time_s);
        for &q in sim.joint_positions() {
            self.push(q);
        }
        for &u in sim.command() {
            self.push(u);
        }
        let weights = sim.controller().activation_weights();
        let repulsive = sim.controller().repulsive_velocity();
        for joint in sim.limited_joints() {
            self.push(weights[joint.index]);
            self.push(repulsive[joint.index]);
        }
        let e = &record.errors;
        for v in [
            e.relative_position_m,
            e.relative_orientation_rad,
            e.path_m,
            e.arm_a_orientation_rad,
        ] {
            self.push(v);
        }
        let scenario = sim.scenario();
        for arm in std::iter::once(scenario.master).chain(scenario.held_arms()) {
            for p in [
                &record.desired_positions[arm],
                &record.actual_positions[arm],
            ] {
                self.push(p.x);
                self.push(p.y);
                self.push(p.z);
            }
        }
        if scenario.has_per_arm_figures() {
            for arm in scenario.held_arms() {
                self.push(record.relative_errors[arm][0]);
                self.push(record.relative_errors[arm][1]);
            }
        }
        for (task, errors) in scenario.tasks.iter().zip(&record.task_errors) {
            match task.kind {
                ExtraTaskKind::ToolPose { .. } => {
                    self.push(errors[0]);
                    self.push(errors[1]);
                }
                ExtraTaskKind::Posture { .. } => self.push(errors[2]),
            }
        }
        self.row.push(if record.critical { b'1' } else { b'0' });
        if let Some(w) = &record.internal {
            self.row.push(b',');
            let per_arm: &[InternalWrench] = if scenario.has_per_arm_figures() {
                w.grasps()
            } else {
                &[]
            };
            for w in std::iter::once(w.object()).chain(per_arm) {
                for v in w.values() {
                    self.push(v);
                }
            }
            // `push` ends each number with a comma: drop the last.
            self.row.pop();
        }
        if scenario.controller.bounds.is_some() {
            let status = &record.status;
            self.row.push(b',');
            self.push(if status.bounds.active { 1.0 } else { 0.0 });
            self.push(status.bounds.at_edge as f64);
            // Every level has its column; a failed step (zero command) did nothing of any.
            let failed = status.outcome != StepOutcome::Ok;
            for i in 0..scenario.levels().count() {
                let scale = status.levels().get(i).map_or(0.0, |l| l.scale);
                self.push(if failed { 0.0 } else { scale });
            }
            self.row.pop();
        }
        self.row.push(b'\n');
        self.out.write_all(&self.row)
    }

    /// Flushes the writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// The writer.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// The errors every run logs after its joints' columns, the master named `master`:
/// `rel_pos_err_m`, `rel_ori_err_rad`, `path_err_m`, `<master>_ori_err_rad`.
pub fn error_columns(master: &str) -> [String; 4] {
    [
        "rel_pos_err_m".to_string(),
        "rel_ori_err_rad".to_string(),
        "path_err_m".to_string(),
        format!("{master}_ori_err_rad"),
    ]
}

/// The desired and actual tool positions every run logs of arm `arm`: `<arm>_des_x`, `_des_y`,
/// `_des_z`, `<arm>_x`, `_y`, `_z`.
pub fn tool_columns(arm: &str) -> [String; 6] {
    let (desired, actual) = (format!("{arm}_des"), arm);
    [
        format!("{desired}_x"),
        format!("{desired}_y"),
        format!("{desired}_z"),
        format!("{actual}_x"),
        format!("{actual}_y"),
        format!("{actual}_z"),
    ]
}

/// The column every run logs after its errors and tasks: whether a joint is critical.
pub const CRITICAL_COLUMN: &str = "critical";

/// The header line of `scenario`'s log, with its newline.
pub fn header(scenario: &Scenario) -> String {
    let rig = &scenario.rig;
    let names = rig.names();
    let mut cols: Vec<String> = vec!["time_s".into()];
    for (i, name) in names.iter().enumerate() {
        cols.extend((1..=rig.joints(i).len()).map(|j| format!("q{name}{j}")));
    }
    for (i, name) in names.iter().enumerate() {
        cols.extend((1..=rig.joints(i).len()).map(|j| format!("dq{name}{j}")));
    }
    for j in scenario.limited_joints() {
        cols.push(format!("w_{}{}", j.arm_name, j.joint));
        cols.push(format!("dqplus_{}{}", j.arm_name, j.joint));
    }
    cols.extend(error_columns(&names[scenario.master]));
    for arm in std::iter::once(scenario.master).chain(scenario.held_arms()) {
        cols.extend(tool_columns(&names[arm]));
    }
    if scenario.has_per_arm_figures() {
        for arm in scenario.held_arms() {
            cols.push(format!("rel_pos_err_{}_m", names[arm]));
            cols.push(format!("rel_ori_err_{}_rad", names[arm]));
        }
    }
    for task in &scenario.tasks {
        match task.kind {
            ExtraTaskKind::ToolPose { .. } => {
                cols.push(format!("task_{}_pos_err_m", task.name));
                cols.push(format!("task_{}_ori_err_rad", task.name));
            }
            ExtraTaskKind::Posture { .. } => cols.push(format!("task_{}_err_rad", task.name)),
        }
    }
    cols.push(CRITICAL_COLUMN.into());
    if let crate::scenario::RobotResponse::Mujoco(_) = scenario.response {
        cols.extend(INTERNAL_COLUMNS.iter().map(|c| c.to_string()));
        if scenario.has_per_arm_figures() {
            for name in names {
                // `int_force_n` → `int_force_<arm>_n`.
                cols.extend(INTERNAL_COLUMNS.iter().map(|c| match c.rsplit_once('_') {
                    Some((head, unit)) => format!("{head}_{name}_{unit}"),
                    None => format!("{c}_{name}"),
                }));
            }
        }
    }
    if scenario.controller.bounds.is_some() {
        cols.extend(["bounds_active".to_string(), "at_edge".to_string()]);
        cols.extend(scenario.levels().map(|i| format!("level{i}_scale")));
    }
    let mut line = cols.join(",");
    line.push('\n');
    line
}
