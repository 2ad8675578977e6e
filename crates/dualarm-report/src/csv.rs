//! Reading a run's `log.csv` (written by `dualarm_sim::sim::CsvLog`) back, driven by its header: every
//! column is found by name, so the reader takes any number of joints, planar and 3-D runs alike.
//!
//! The format is the writer's: one header line of unique column names, then rows of finite numbers
//! separated by commas, as many as the header has names, their `time_s` in [0, [`MAX_TIME_S`]]
//! and increasing from row to row. Any deviation is an error that names the file, the line
//! (from 1, the header being line 1) and, for a bad value, the column. [`RunLog::check_columns`]
//! adds the columns every log of `dualarm run` has (a run directory's log is read with it).

use std::fmt;
use std::path::{Path, PathBuf};

use dualarm_sim::sim::log::{error_columns, tool_columns, CRITICAL_COLUMN};

/// The latest time a log can hold (s): the longest scenario's `duration_s`
/// (`dualarm_sim::scenario::ranges::DURATION_S`), with room for rounding in `k·period_s`.
pub const MAX_TIME_S: f64 = dualarm_sim::scenario::ranges::DURATION_S.max * (1.0 + 1e-9);

/// A malformed or unreadable log: the file, the line (from 1) and what is wrong.
#[derive(Debug)]
pub struct LogError {
    /// The log file.
    pub path: PathBuf,
    /// The line, from 1; `None` for the file as a whole (missing, empty, unreadable).
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.path.display(), line, self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

impl std::error::Error for LogError {}

/// A run's log, column by column.
#[derive(Clone, Debug)]
pub struct RunLog {
    /// The file it was read from.
    pub path: PathBuf,
    /// The header's line, from 1 (blank lines before it are skipped).
    header_line: usize,
    names: Vec<String>,
    /// `columns[c][row]`.
    columns: Vec<Vec<f64>>,
}

impl RunLog {
    /// Reads and checks `path`.
    pub fn read(path: &Path) -> Result<RunLog, LogError> {
        let text = std::fs::read_to_string(path).map_err(|e| LogError {
            path: path.to_path_buf(),
            line: None,
            message: if e.kind() == std::io::ErrorKind::NotFound {
                "no such file: a run directory holds the log.csv that `dualarm run` writes".into()
            } else {
                format!("cannot read: {e}")
            },
        })?;
        RunLog::parse(&text, path)
    }

    /// Parses log text; `path` names the file in messages.
    pub fn parse(text: &str, path: &Path) -> Result<RunLog, LogError> {
        let error = |line: Option<usize>, message: String| LogError {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text.lines().enumerate();
        let header = loop {
            match lines.next() {
                None => return Err(error(None, "empty file: no header line".into())),
                Some((_, l)) if l.trim().is_empty() => continue,
                Some((i, l)) => break (i + 1, l.trim_end_matches('\r')),
            }
        };
        let names: Vec<String> = header.1.split(',').map(|s| s.trim().to_string()).collect();
        for (i, name) in names.iter().enumerate() {
            if name.is_empty() {
                return Err(error(
                    Some(header.0),
                    format!("bad header: column {} has no name", i + 1),
                ));
            }
            if name.parse::<f64>().is_ok() {
                return Err(error(
                    Some(header.0),
                    format!(
                        "bad header: column {} is the number '{name}', expected a column name \
                         (the first line must name the columns: time_s, qa1, ...)",
                        i + 1
                    ),
                ));
            }
            if names[..i].contains(name) {
                return Err(error(
                    Some(header.0),
                    format!("bad header: column name '{name}' appears twice"),
                ));
            }
        }
        if !names.iter().any(|n| n == "time_s") {
            return Err(error(
                Some(header.0),
                "bad header: no 'time_s' column".to_string(),
            ));
        }
        let time_column = names.iter().position(|n| n == "time_s").unwrap_or(0);
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (i, raw) in lines {
            let line_number = i + 1;
            let row = raw.trim_end_matches('\r');
            if row.trim().is_empty() {
                continue;
            }
            let fields = row.split(',').count();
            if fields != names.len() {
                return Err(error(
                    Some(line_number),
                    format!(
                        "row has {fields} fields, the header has {} columns",
                        names.len()
                    ),
                ));
            }
            for (c, field) in row.split(',').enumerate() {
                let value: f64 = field.trim().parse().map_err(|_| {
                    error(
                        Some(line_number),
                        format!(
                            "column '{}' (field {}): '{}' is not a number",
                            names[c],
                            c + 1,
                            field.trim()
                        ),
                    )
                })?;
                let bad = |why: String| {
                    error(
                        Some(line_number),
                        format!(
                            "column '{}' (field {}): {} {why}",
                            names[c],
                            c + 1,
                            field.trim()
                        ),
                    )
                };
                if !value.is_finite() {
                    return Err(bad("is not a finite number (a run logs none)".into()));
                }
                if c == time_column {
                    if !(0.0..=MAX_TIME_S).contains(&value) {
                        return Err(bad(format!(
                            "is not a time of a run: times lie in [0, {:e}] s",
                            dualarm_sim::scenario::ranges::DURATION_S.max
                        )));
                    }
                    if let Some(&previous) = columns[c].last() {
                        if value <= previous {
                            return Err(bad(format!(
                                "does not come after the previous row's {previous} s: times \
                                 increase from row to row"
                            )));
                        }
                    }
                }
                columns[c].push(value);
            }
        }
        if columns[0].is_empty() {
            return Err(error(None, "no data rows after the header".into()));
        }
        Ok(RunLog {
            path: path.to_path_buf(),
            header_line: header.0,
            names,
            columns,
        })
    }

    /// Checks that the header has the columns every log of `dualarm run` has (the writer's own
    /// lists: `dualarm_sim::sim::log::tool_columns`, `error_columns`, `CRITICAL_COLUMN`): for each arm (named by a `<arm>_des_x`, `_des_y` or `_des_z`
    /// column; at least two), its joint positions `q<arm>1..N` and as many commanded velocities
    /// `dq<arm>1..N` (N ≥ 1) and its desired and actual tool positions `<arm>_des_x, …, <arm>_z`;
    /// and `rel_pos_err_m`, `rel_ori_err_rad`, `path_err_m`, `<master>_ori_err_rad` (the master:
    /// the first arm) and `critical`. The error names the file, the header's line and the missing
    /// column. Other columns (limited joints, tasks, physics, hard bounds) are optional: a figure
    /// that needs one is left out with a note.
    pub fn check_columns(&self) -> Result<(), LogError> {
        let error = |message: String| LogError {
            path: self.path.clone(),
            line: Some(self.header_line),
            message: format!("bad header: {message}"),
        };
        let missing = |column: &str, why: String| error(format!("no column '{column}' ({why})"));
        let arms = self.arm_names(&["_des_x", "_des_y", "_des_z"]);
        if arms.len() < 2 {
            return Err(error(format!(
                "the tool positions of {} arm{} ('<arm>_des_x', …, '<arm>_z'): a run logs those \
                 of at least two",
                arms.len(),
                if arms.len() == 1 { "" } else { "s" }
            )));
        }
        for arm in &arms {
            for column in tool_columns(arm) {
                if !self.has(&column) {
                    return Err(missing(
                        &column,
                        format!(
                            "a run logs the desired and actual tool positions of every arm, here \
                             arm '{arm}': {}",
                            tool_columns(arm).join(", ")
                        ),
                    ));
                }
            }
            let positions = self.numbered(&format!("q{arm}"));
            let velocities = self.numbered(&format!("dq{arm}"));
            if positions == 0 {
                return Err(missing(
                    &format!("q{arm}1"),
                    format!("a run logs the joint positions of every arm, here arm '{arm}'"),
                ));
            }
            if positions != velocities {
                // The shorter list misses the column after its last.
                let (short, count, have, want) = if velocities < positions {
                    ("dq", velocities, "joint position", "commanded velocity")
                } else {
                    ("q", positions, "commanded velocity", "joint position")
                };
                return Err(missing(
                    &format!("{short}{arm}{}", count + 1),
                    format!(
                        "arm '{arm}' has {} {have} columns: a run logs a {want} for each",
                        positions.max(velocities)
                    ),
                ));
            }
        }
        for column in error_columns(arms[0])
            .iter()
            .map(String::as_str)
            .chain([CRITICAL_COLUMN])
        {
            if !self.has(column) {
                return Err(missing(column, "every run logs it".into()));
            }
        }
        Ok(())
    }

    /// The arms named by columns `<arm><suffix>`, in the header's order. An arm whose name ends
    /// in `_des` (`x_des`: its actual position is `x_des_x`) names no arm `x`.
    fn arm_names(&self, suffixes: &[&str]) -> Vec<&str> {
        let mut arms: Vec<&str> = Vec::new();
        for name in &self.names {
            for suffix in suffixes {
                if let Some(arm) = name.strip_suffix(suffix) {
                    if !arm.is_empty() && !arms.contains(&arm) {
                        arms.push(arm);
                    }
                }
            }
        }
        let named = arms.clone();
        arms.retain(|arm| !named.contains(&format!("{arm}_des").as_str()));
        arms
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// The column named `name`, or an error naming the file.
    pub fn require(&self, name: &str) -> crate::error::Result<&[f64]> {
        self.column(name).ok_or_else(|| {
            crate::error::report_error!(
                "{}: no column '{}' in the header",
                self.path.display(),
                name
            )
        })
    }

    /// Time (s).
    pub fn time(&self) -> &[f64] {
        // The parser refuses a header without `time_s`.
        self.column("time_s").unwrap_or(&[])
    }

    /// The arms of the run, master first (the order of the log's `<arm>_des_x` columns).
    pub fn arms(&self) -> Vec<String> {
        self.arm_names(&["_des_x"])
            .into_iter()
            .map(str::to_string)
            .collect()
    }

    /// The number of joints of arm `arm` (columns `q<arm>1, q<arm>2, …`).
    pub fn joints(&self, arm: &str) -> usize {
        self.numbered(&format!("q{arm}"))
    }

    /// How many columns `<prefix>1, <prefix>2, …` the log has in a row from 1.
    fn numbered(&self, prefix: &str) -> usize {
        (1..)
            .take_while(|i| self.has(&format!("{prefix}{i}")))
            .count()
    }

    /// Whether the log has the column.
    pub fn has(&self, name: &str) -> bool {
        self.column(name).is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<RunLog, LogError> {
        RunLog::parse(text, Path::new("run/log.csv"))
    }

    #[test]
    fn columns_are_found_by_name() {
        let log = parse("time_s,qa1,qa2,qb1\n0,1,2,3\n0.1,4,5,6\n").unwrap();
        assert_eq!(log.rows(), 2);
        assert_eq!(log.column("qa2"), Some(&[2.0, 5.0][..]));
        assert_eq!(log.joints("a"), 2);
        assert_eq!(log.joints("b"), 1);
        assert!(log.column("qb2").is_none());
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let e = parse("time_s,qa1\n0,1\n0.1\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.to_string().starts_with("run/log.csv:3: row has 1 fields"));
        let e = parse("time_s,qa1\n0,1\n0.1,x\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e
            .to_string()
            .contains("column 'qa1' (field 2): 'x' is not a number"));
        let e = parse("0,1\n0.1,2\n").unwrap_err();
        assert_eq!(e.line, Some(1));
        assert!(e.to_string().contains("bad header"));
        let e = parse("time_s,qa1,qa1\n").unwrap_err();
        assert!(e.to_string().contains("appears twice"));
        let e = parse("time_s,qa1\n").unwrap_err();
        assert!(e.to_string().contains("no data rows"));
        assert!(parse("").unwrap_err().to_string().contains("empty file"));
    }

    /// The header of a two-arm run's log (`dualarm_sim::sim::log::header`): 3 + 2 joints.
    fn run_header() -> String {
        let mut columns: Vec<String> = ["time_s", "qa1", "qa2", "qa3", "qb1", "qb2"]
            .iter()
            .chain(&["dqa1", "dqa2", "dqa3", "dqb1", "dqb2"])
            .map(|c| c.to_string())
            .collect();
        columns.extend(
            dualarm_sim::sim::log::TRAILING_COLUMNS
                .iter()
                .map(|c| c.to_string()),
        );
        columns.join(",")
    }

    /// A log of `run_header()` with `rows` rows, 0.01 s apart.
    fn run_log(header: &str, rows: usize) -> String {
        let width = header.split(',').count();
        let mut text = format!("{header}\n");
        for k in 0..rows {
            let mut fields = vec![format!("{}", k as f64 / 100.0)];
            fields.extend((1..width).map(|c| format!("{}", 0.1 * c as f64)));
            text.push_str(&fields.join(","));
            text.push('\n');
        }
        text
    }

    /// Replaces field `field` (from 0) of line `line` (from 1).
    fn with_field(text: &str, line: usize, field: usize, value: &str) -> String {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut fields: Vec<&str> = lines[line - 1].split(',').collect();
        fields[field] = value;
        lines[line - 1] = fields.join(",");
        lines.join("\n")
    }

    /// A regression: a NaN, an infinite value or a time that no run has was drawn without a word.
    #[test]
    fn values_a_run_never_logs_are_refused_naming_line_and_column() {
        let text = run_log(&run_header(), 6);
        assert!(parse(&text).unwrap().check_columns().is_ok());
        for (line, field, value, expected) in [
            (
                5,
                2,
                "nan",
                "column 'qa2' (field 3): nan is not a finite number",
            ),
            (
                3,
                1,
                "NaN",
                "column 'qa1' (field 2): NaN is not a finite number",
            ),
            (
                4,
                7,
                "inf",
                "column 'dqa2' (field 8): inf is not a finite number",
            ),
            (
                2,
                23,
                "-infinity",
                "column 'b_des_z' (field 24): -infinity is not a finite",
            ),
            (
                4,
                0,
                "1e300",
                "column 'time_s' (field 1): 1e300 is not a time of a run",
            ),
            (
                2,
                0,
                "-0.01",
                "column 'time_s' (field 1): -0.01 is not a time of a run",
            ),
            (
                4,
                0,
                "0",
                "column 'time_s' (field 1): 0 does not come after the previous row's 0.01 s",
            ),
            (
                6,
                0,
                "0.03",
                "column 'time_s' (field 1): 0.03 does not come after the previous row's 0.03 s",
            ),
        ] {
            let e = parse(&with_field(&text, line, field, value)).unwrap_err();
            assert_eq!(e.line, Some(line), "{e}");
            assert!(
                e.to_string()
                    .starts_with(&format!("run/log.csv:{line}: {expected}")),
                "{e}"
            );
        }
        // The last row at 1e300 s comes after the others, and is still no time of a run.
        let e = parse(&with_field(&text, 7, 0, "1e300")).unwrap_err();
        assert_eq!(e.line, Some(7), "{e}");
        // The longest run's last time is one.
        assert!(parse(&with_field(&text, 7, 0, "1e6")).is_ok());
    }

    /// A regression: a log whose `qa1` was renamed `qz1` was drawn with a note.
    #[test]
    fn a_run_s_log_without_a_column_every_run_logs_is_refused_naming_it() {
        let header = run_header();
        for (from, to, expected) in [
            (
                "qa1,",
                "qz1,",
                "no column 'qa1' (a run logs the joint positions of every arm, here arm 'a')",
            ),
            (
                "qa3,",
                "qz3,",
                "no column 'qa3' (arm 'a' has 3 commanded velocity columns",
            ),
            (
                "dqb2,",
                "dqz2,",
                "no column 'dqb2' (arm 'b' has 2 joint position columns",
            ),
            (
                "b_y,",
                "b_why,",
                "no column 'b_y' (a run logs the desired and actual tool positions",
            ),
            ("a_des_x,", "a_desx,", "no column 'a_des_x'"),
            (
                "path_err_m,",
                "path_error,",
                "no column 'path_err_m' (every run logs it)",
            ),
            (
                "a_ori_err_rad,",
                "b_ori_err_rad,",
                "no column 'a_ori_err_rad'",
            ),
            (",critical", ",critcal", "no column 'critical'"),
        ] {
            assert!(header.contains(from), "{from}");
            let text = run_log(&header.replacen(from, to, 1), 3);
            // The log itself reads: a figure that does not need the column could be drawn.
            let log = parse(&text).unwrap();
            let e = log.check_columns().unwrap_err();
            assert_eq!(e.line, Some(1), "{e}");
            assert!(
                e.to_string()
                    .starts_with(&format!("run/log.csv:1: bad header: {expected}")),
                "{from} → {to}: {e}"
            );
        }
        let one_arm = "time_s,qa1,dqa1,rel_pos_err_m,rel_ori_err_rad,path_err_m,a_ori_err_rad,\
                       a_des_x,a_des_y,a_des_z,a_x,a_y,a_z,critical";
        let e = parse(&run_log(one_arm, 2))
            .unwrap()
            .check_columns()
            .unwrap_err();
        assert!(e.to_string().contains("of 1 arm ("), "{e}");
    }

    /// An arm named `x_des` logs `x_des_x` (its actual x): that names no arm `x`.
    #[test]
    fn an_arm_whose_name_ends_in_des_is_one_arm() {
        let header = run_header().replace("b_", "b_des_");
        let log = parse(&run_log(&header, 2)).unwrap();
        assert_eq!(log.arms(), ["a", "b_des"]);
        // Its joints: qb_des1, …, dqb_des1, …
        let header = header.replace("qb", "qb_des");
        let log = parse(&run_log(&header, 2)).unwrap();
        assert!(log.check_columns().is_ok(), "{:?}", log.check_columns());
    }

    #[test]
    fn windows_line_ends_are_accepted() {
        let log = parse("time_s,qa1\r\n0,1\r\n").unwrap();
        assert_eq!(log.column("qa1"), Some(&[1.0][..]));
    }
}
