//! The scenario file as written: a closed serde schema (`deny_unknown_fields` on every struct and on
//! every variant of the tagged enums), read by [`dualarm::files::from_toml_str_tagged`] and turned
//! into typed objects by the private `build` module. Nothing here is checked beyond its type; every
//! value is validated in `build`, with the key path in the message. `docs/scenarios.md` documents
//! every key.
//!
//! The tables tagged by one of their keys (`[[task.segments]]` by `type`, `[robot]` by `model`,
//! `[controller.inverse]` by `method`, `[[expect]]` by `check`, `[[tasks]]` by `type`) are listed in
//! [`TAGGED_TABLES`]:
//! the reader rewrites each into serde's externally tagged form before deserializing, so that an
//! error inside one names its key and line (see [`dualarm::files::TaggedTable`]). Their enums are
//! therefore declared without `tag`; the file format is the tagged one.

use std::collections::BTreeMap;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;

use dualarm::files::TaggedTable;
use dualarm::model::dh::XyzRpy;

/// The tables of the file tagged by one of their keys, for [`dualarm::files::from_toml_str_tagged`].
pub const TAGGED_TABLES: &[TaggedTable] = &[
    TaggedTable {
        path: "task.segments[]",
        tag: "type",
    },
    TaggedTable {
        path: "robot",
        tag: "model",
    },
    TaggedTable {
        path: "controller.inverse",
        tag: "method",
    },
    TaggedTable {
        path: "expect[]",
        tag: "check",
    },
    TaggedTable {
        path: "tasks[]",
        tag: "type",
    },
];

/// The whole file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name in logs and reports; default: the file stem.
    pub name: Option<String>,
    /// Free text: what the scenario shows and why its numbers are what they are.
    pub description: Option<String>,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Control period (s): one controller step, one log row.
    pub period_s: f64,
    /// The arms, `[arms.NAME]`, taken in the alphabetical order of their names (their order in
    /// the stacked joint vector, the logs and the summaries).
    pub arms: BTreeMap<String, ArmFile>,
    /// Level 1: the relative task of every arm but the master.
    #[serde(default)]
    pub relative: RelativeFile,
    /// Level 2: the master arm's world task and its trajectory.
    #[serde(default)]
    pub task: TaskFile,
    /// Tasks below level 2 (`[[tasks]]`).
    #[serde(default)]
    pub tasks: Vec<ExtraTaskFile>,
    /// Controller options.
    #[serde(default)]
    pub controller: ControllerFile,
    /// How the simulated robots respond to the commanded joint velocities.
    #[serde(default)]
    pub robot: RobotFile,
    /// Log options.
    #[serde(default)]
    pub log: LogFile,
    /// The paper's claims checked on this run.
    #[serde(default)]
    pub expect: Vec<ExpectFile>,
}

/// One arm.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmFile {
    /// Model file (DH `.toml` or `.urdf`), relative to the scenario file.
    pub model: String,
    /// URDF only: the chain's base link.
    pub base_link: Option<String>,
    /// URDF only: the chain's tip link.
    pub tip_link: Option<String>,
    /// `world ← base`; default identity.
    pub base: Option<XyzRpy>,
    /// Initial joint positions (rad or m), one per joint.
    pub initial_joints: Option<Vec<f64>>,
    /// Initial tool pose `world ← tool`, solved by inverse kinematics.
    pub initial_tool: Option<XyzRpy>,
    /// Start of the inverse-kinematics iteration (chooses the branch: elbow up or down).
    pub ik_seed: Option<Vec<f64>>,
    /// Held arms only: the rows of the arm's world Jacobian that define its own-task projector in
    /// the paper form (`P_B` of eq. 16; default: `task.components`).
    pub projector_components: Option<Vec<String>>,
    /// Held arms only: the desired pose of this arm's tool in the master's tool frame; default:
    /// `relative.pose` with one held arm, else the initial relative pose, held.
    pub relative_pose: Option<XyzRpy>,
    /// Joint limits with their repulsion (eq. 13-15).
    #[serde(default)]
    pub joint_limits: Vec<JointLimitFile>,
    /// With hard bounds: the acceleration bound (rad/s² or m/s²) of this arm's joints whose
    /// `joint_limits` entry gives none.
    pub max_joint_acceleration: Option<f64>,
}

/// `[[arms.X.joint_limits]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimitFile {
    /// Joint number, from 1 (`joint = 2` under `arms.a` is q_A2).
    pub joint: i64,
    /// `q_Lmin` (rad or m).
    pub lower: f64,
    /// `q_Lmax`.
    pub upper: f64,
    /// β: the same band on both sides (`q_T = q_L ± β`); or give both thresholds.
    pub band: Option<f64>,
    /// `q_Tmin`.
    pub lower_threshold: Option<f64>,
    /// `q_Tmax`.
    pub upper_threshold: Option<f64>,
    /// h: repulsion gain (1/s).
    pub gain: f64,
    /// With `controller.hard_bounds`: the joint's speed bound (rad/s or m/s).
    pub max_velocity: Option<f64>,
    /// With `controller.hard_bounds`: the joint's acceleration bound (rad/s² or m/s²).
    pub max_acceleration: Option<f64>,
}

/// `[relative]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelativeFile {
    /// Components of the relative task, in A's tool frame; default all six.
    pub components: Option<Vec<String>>,
    /// K_R: one number or six (1/s); default 10.
    pub gain: Option<Gain>,
    /// Desired `A_e ← B_e`; default: the initial relative pose, held.
    pub pose: Option<XyzRpy>,
}

/// `[task]`: the master arm's world task.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskFile {
    /// The master arm (its tool follows the trajectory); default `a` if there is such an arm, else
    /// the first arm.
    pub arm: Option<String>,
    /// Components of A's world task; default all six.
    pub components: Option<Vec<String>>,
    /// K: one number or six (1/s); default 10.
    pub gain: Option<Gain>,
    /// The trajectory of A's tool position, one segment after the other; then hold.
    #[serde(default)]
    pub segments: Vec<SegmentFile>,
}

/// `[[tasks]]`: a task below level 2, tagged by `type`.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ExtraTaskFile {
    /// An arm's tool pose in the world.
    ToolPose {
        /// Unique among the tasks; logs and claims use it.
        name: String,
        /// The priority level, from 1 (1 is the relative task, 2 the master's); 3 or more.
        level: i64,
        /// The arm.
        arm: String,
        /// The components controlled, world frame; default all six.
        components: Option<Vec<String>>,
        /// K: one number or six (1/s); default 10.
        gain: Option<Gain>,
        /// The target `world ← tool`; default the initial pose, held.
        pose: Option<XyzRpy>,
    },
    /// Joint positions of one arm.
    Posture {
        /// Unique among the tasks.
        name: String,
        /// The priority level, 3 or more.
        level: i64,
        /// The arm.
        arm: String,
        /// Joint numbers from 1.
        joints: Vec<i64>,
        /// The target positions (rad or m), one per joint; default the initial ones.
        positions: Option<Vec<f64>>,
        /// K: one number (1/s); default 1.
        gain: Option<f64>,
    },
}

/// A gain: one number for every component, or six `[x, y, z, rx, ry, rz]`.
#[derive(Clone, Debug, PartialEq)]
pub enum Gain {
    /// The same for every component.
    Scalar(f64),
    /// One per component.
    PerComponent(Vec<f64>),
}

impl<'de> Deserialize<'de> for Gain {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Gain, D::Error> {
        struct GainVisitor;
        impl<'de> Visitor<'de> for GainVisitor {
            type Value = Gain;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a list of six numbers [x, y, z, rx, ry, rz] (1/s)")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Gain, A::Error> {
                let mut values = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(Gain::PerComponent(values))
            }
        }
        deserializer.deserialize_any(GainVisitor)
    }
}

/// How a segment moves along its path in time.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ProfileName {
    /// Constant speed: the feed-forward velocity steps at both ends (recorded as reference steps).
    #[default]
    Constant,
    /// Quintic time scaling: zero velocity and acceleration at both ends.
    Smooth,
}

/// `[[task.segments]]`, tagged by `type`.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum SegmentFile {
    /// A straight line: at a velocity for a duration, or to a point in a duration.
    Line {
        /// World-frame velocity (m/s), 2 or 3 values.
        velocity: Option<Vec<f64>>,
        /// World-frame end point (m), 2 or 3 values.
        to: Option<Vec<f64>>,
        /// Duration (s).
        duration_s: f64,
        /// Time scaling.
        #[serde(default)]
        profile: ProfileName,
    },
    /// A circle starting where the previous segment ends.
    Circle {
        /// Radius (m).
        radius_m: f64,
        /// Normal of the circle's plane, world frame; the motion turns counter-clockwise about it.
        normal: Vec<f64>,
        /// Centre (m); the start point must lie on the circle.
        centre: Option<Vec<f64>>,
        /// Direction from the start point towards the centre (projected onto the plane), when no
        /// centre is given.
        centre_direction: Option<Vec<f64>>,
        /// Time of one turn (s).
        period_s: f64,
        /// Number of turns; default 1.
        turns: Option<f64>,
        /// Time scaling of the angle.
        #[serde(default)]
        profile: ProfileName,
    },
    /// Stay where the previous segment ended.
    Hold {
        /// Duration (s).
        duration_s: f64,
    },
}

/// Activation function name.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ActivationName {
    /// Eq. (15).
    #[default]
    Smooth,
    /// 0/1 switch.
    Binary,
    /// The cubic smoothstep `t²(3 − 2t)`, `t = 1 − α/β` (C¹; not the paper's).
    Cubic,
}

/// Orientation error name.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum OrientationErrorName {
    /// `log(R_d·Rᵀ)`.
    #[default]
    Log,
    /// `½·Σ rᵢ × r_dᵢ` (first order; not the paper's).
    Cross,
}

/// Repulsion target name.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RepulsionTargetName {
    /// Eq. (13): the nearer threshold.
    #[default]
    Threshold,
    /// The middle of the joint's range (not the paper's).
    Centre,
}

/// Priority of the joint-limit term.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum PriorityName {
    /// Decide from the redundancy the higher levels leave to each arm.
    #[default]
    #[serde(rename = "auto")]
    Auto,
    /// Eq. (16).
    #[serde(rename = "P_AB")]
    PAb,
    /// Eq. (18), arm A promoted.
    #[serde(rename = "P_IB")]
    PIb,
    /// Eq. (18), arm B promoted.
    #[serde(rename = "P_IA")]
    PIa,
    /// Both promoted.
    #[serde(rename = "I")]
    Identity,
}

/// Hierarchy form name.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum HierarchyName {
    /// Eq. (10)/(16): `J₁⁺v₁ + P₁J₂⁺v₂`.
    #[default]
    Paper,
    /// `(J₂P₁)⁺(v₂ − J₂q̇₁)`.
    Exact,
}

/// `[controller]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// `smooth`, `binary` or `cubic`.
    #[serde(default)]
    pub activation: ActivationName,
    /// `threshold` or `centre`: what the joint-limit repulsion pulls towards.
    #[serde(default)]
    pub repulsion_target: RepulsionTargetName,
    /// `log` or `cross`: the orientation error of the pose tasks.
    #[serde(default)]
    pub orientation_error: OrientationErrorName,
    /// `auto`, `P_AB`, `P_IB`, `P_IA` or `I`.
    #[serde(default)]
    pub priority: PriorityName,
    /// `paper` or `exact`.
    #[serde(default)]
    pub hierarchy: HierarchyName,
    /// Pseudo-inverse method; default damped.
    pub inverse: Option<InverseFile>,
    /// Uniform scaling of the command so that no joint exceeds this speed (rad/s or m/s); with
    /// hard bounds, the speed bound of joints whose entry gives none.
    pub max_joint_speed: Option<f64>,
    /// Hard joint bounds kept by saturation in the null space (default: on where a model's joint
    /// range or a `joint_limits` entry gives a position bound).
    pub hard_bounds: Option<bool>,
    /// With hard bounds: the periods between sending a command and the joints moving by it (the
    /// position bounds are kept where the command starts to act); default 0.
    pub latency_periods: Option<i64>,
    /// With hard bounds: how fast a level's scale may rise, per second (default: at once).
    pub max_scale_rise_per_s: Option<f64>,
    /// `relative` (the paper's stack) or `independent` (no relative task: each arm follows its
    /// own world trajectory, as two independent controllers would).
    #[serde(default)]
    pub coordination: CoordinationName,
}

/// How the two arms are coordinated.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CoordinationName {
    /// The relative task at level 1 (the paper).
    #[default]
    Relative,
    /// No relative task: B's tool follows A's desired pose composed with the desired relative pose.
    Independent,
}

/// `[controller.inverse]`, tagged by `method`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum InverseFile {
    /// Moore-Penrose with a relative rank tolerance.
    Exact {
        /// Default 1e-6.
        relative_tolerance: Option<f64>,
    },
    /// Damped least squares.
    Damped {
        /// ε, default 0.04.
        threshold: Option<f64>,
        /// λ_max, default 0.04.
        max_damping: Option<f64>,
    },
}

/// `[robot]`, tagged by `model`.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum RobotFile {
    /// Commanded velocities integrated exactly over each period.
    Ideal {},
    /// Low-level controllers with lag, delay, saturation and noisy joint sensors.
    Hardware(HardwareFile),
    /// Rigid-body physics (MuJoCo, cargo feature `mujoco`): servoed joints, the held object welded
    /// to every arm's tool.
    Mujoco(Box<crate::scenario::physics::PhysicsFile>),
}

impl Default for RobotFile {
    fn default() -> Self {
        RobotFile::Ideal {}
    }
}

/// A `[robot]` model's table as written: its own keys, the fields of `O` (a struct derived with
/// serde, every field optional), then one table `A` per arm, `[robot.NAME]`: any key not of `O`
/// names an arm, so a misspelled own key is read as an arm's table and its error lists the own
/// keys ([`ArmTables::own_keys`], from `O`'s fields: the keys are listed once, in `O`).
#[derive(Clone, Debug, Default)]
pub struct ArmTables<O, A> {
    /// The model's own keys.
    pub own: O,
    /// Per arm, by name.
    pub arms: BTreeMap<String, A>,
}

/// `[robot] model = "hardware"`: the noise's `seed` and one table per arm (an arm without a
/// table has a perfect low-level controller).
pub type HardwareFile = ArmTables<HardwareKeys, ArmHardwareFile>;

/// The hardware model's own keys.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct HardwareKeys {
    /// Seed of the measurement noise.
    pub seed: Option<u64>,
}

impl<'de, O: Deserialize<'de>, A> ArmTables<O, A> {
    /// The own keys: the names of `O`'s fields, as its derived `Deserialize` gives them to the
    /// deserializer.
    pub fn own_keys() -> &'static [&'static str] {
        field_names::<O>()
    }
}

/// The names of the fields of `T` (a struct deriving `Deserialize`), as its derived
/// `Deserialize` gives them to the deserializer; none for a type that is not such a struct.
fn field_names<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    let mut fields: &'static [&'static str] = &[];
    // Only records the fields: the result is always the error that stops `T` there.
    let _ = T::deserialize(FieldNames(&mut fields));
    fields
}

/// A deserializer that only records the field names of the struct asked of it.
struct FieldNames<'a>(&'a mut &'static [&'static str]);

impl<'de> Deserializer<'de> for FieldNames<'_> {
    type Error = de::value::Error;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(de::Error::custom("not a struct"))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Self::Error> {
        *self.0 = fields;
        Err(de::Error::custom("fields recorded"))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option
        unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
    }
}

impl<'de, O: Deserialize<'de>, A: Deserialize<'de>> Deserialize<'de> for ArmTables<O, A> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TablesVisitor<O, A>(std::marker::PhantomData<(O, A)>);
        impl<'de, O: Deserialize<'de>, A: Deserialize<'de>> Visitor<'de> for TablesVisitor<O, A> {
            type Value = ArmTables<O, A>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(
                    f,
                    "the model's own keys ({}) and one table per arm ([robot.NAME])",
                    ArmTables::<O, A>::own_keys().join(", ")
                )
            }
            fn visit_map<M: de::MapAccess<'de>>(self, map: M) -> Result<Self::Value, M::Error> {
                let mut arms = BTreeMap::new();
                // `O` reads its own keys as they come; the others are arms' tables, read on the way.
                let own = O::deserialize(de::value::MapAccessDeserializer::new(OwnKeysOnly {
                    map,
                    own: ArmTables::<O, A>::own_keys(),
                    arms: &mut arms,
                }))?;
                Ok(ArmTables { own, arms })
            }
        }
        deserializer.deserialize_map(TablesVisitor(std::marker::PhantomData))
    }
}

/// The `[robot]` map as `O` sees it: only its own keys; every other key's value is read on the
/// way as an arm's table into `arms`.
struct OwnKeysOnly<'a, M, A> {
    map: M,
    own: &'static [&'static str],
    arms: &'a mut BTreeMap<String, A>,
}

impl<'de, M: de::MapAccess<'de>, A: Deserialize<'de>> de::MapAccess<'de> for OwnKeysOnly<'_, M, A> {
    type Error = M::Error;

    fn next_key_seed<K: de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, M::Error> {
        while let Some(key) = self.map.next_key::<String>()? {
            if self.own.contains(&key.as_str()) {
                return seed
                    .deserialize(de::value::StringDeserializer::<M::Error>::new(key))
                    .map(Some);
            }
            let arm = self.map.next_value_seed(ArmTable {
                name: &key,
                own: self.own,
                table: std::marker::PhantomData::<A>,
            })?;
            if self.arms.insert(key.clone(), arm).is_some() {
                return Err(de::Error::custom(format!("duplicate arm `{key}`")));
            }
        }
        Ok(None)
    }

    fn next_value_seed<V: de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, M::Error> {
        self.map.next_value_seed(seed)
    }
}

/// The value of a key of `[robot]` that is not the model's own: an arm's table, or else an error
/// that names the key and the model's own keys (a misspelled `seed` is not an arm).
struct ArmTable<'a, A> {
    name: &'a str,
    own: &'static [&'static str],
    table: std::marker::PhantomData<A>,
}

impl<'de, A: Deserialize<'de>> de::DeserializeSeed<'de> for ArmTable<'_, A> {
    type Value = A;
    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<A, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de, A: Deserialize<'de>> Visitor<'de> for ArmTable<'_, A> {
    type Value = A;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "an arm's table [robot.{}]: `{}` is not one of the model's own keys ({})",
            self.name,
            self.name,
            self.own.join(", ")
        )
    }
    fn visit_map<M: de::MapAccess<'de>>(self, map: M) -> Result<A, M::Error> {
        A::deserialize(de::value::MapAccessDeserializer::new(map))
    }
    // A value that is not a table: an unknown key of [robot] (often an arm's key written outside
    // its table, or a misspelled own key), said so rather than as a type mismatch.
    fn visit_bool<E: de::Error>(self, _: bool) -> Result<A, E> {
        Err(self.unknown())
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<A, E> {
        Err(self.unknown())
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<A, E> {
        Err(self.unknown())
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<A, E> {
        Err(self.unknown())
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<A, E> {
        Err(self.unknown())
    }
    fn visit_seq<S: SeqAccess<'de>>(self, _: S) -> Result<A, S::Error> {
        Err(self.unknown())
    }
}

impl<'de, A: Deserialize<'de>> ArmTable<'_, A> {
    fn unknown<E: de::Error>(&self) -> E {
        let arm_keys = field_names::<A>();
        let quoted = |keys: &[&str]| {
            keys.iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        E::custom(format!(
            "unknown key `{}`: [robot] takes `model`, {} and one table per arm, [robot.NAME] \
             (e.g. [robot.a]); an arm's keys ({}) go in its table",
            self.name,
            quoted(self.own),
            quoted(arm_keys)
        ))
    }
}

/// `[robot.NAME]` of the hardware model.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmHardwareFile {
    /// First-order lag from commanded to actual joint velocity (s); 0: none.
    pub time_constant_s: Option<f64>,
    /// Whole control periods between a command and its application.
    pub delay_periods: Option<i64>,
    /// Joint velocity limits (rad/s or m/s): one number, or one per joint.
    pub max_joint_velocity: Option<Gain>,
    /// Standard deviation of the Gaussian noise on measured joint positions (rad or m).
    pub noise_std: Option<f64>,
}

/// `[log]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogFile {
    /// Write one row every this many steps (the last step is always written); default 1.
    pub every_steps: Option<i64>,
}

/// `[[expect]]`: a claim of the paper checked on this run, tagged by `check`.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ExpectFile {
    /// A summary value within bounds.
    Metric {
        /// Identifier, unique in the file (tests are named after it).
        id: String,
        /// The paper's claim, in words.
        paper: String,
        /// A summary key, e.g. `max_relative_position_error_m`.
        metric: String,
        /// Lower bound (inclusive).
        min: Option<f64>,
        /// Upper bound (inclusive).
        max: Option<f64>,
    },
    /// The smallest margin of a limited joint to its limits within bounds.
    JointMargin {
        /// Identifier.
        id: String,
        /// The paper's claim.
        paper: String,
        /// The arm's name (`arms.NAME`).
        arm: String,
        /// Joint number from 1; it must have a limit under `arms.X.joint_limits`.
        joint: i64,
        /// Lower bound of the margin (rad); `0` means the limit is kept.
        min_rad: Option<f64>,
        /// Upper bound of the margin (rad); `0` means the limit is crossed.
        max_rad: Option<f64>,
        /// Measure on a run with every repulsion gain h set to 0.
        #[serde(default)]
        without_avoidance: bool,
    },
    /// The ratio of two summary values of this run within bounds.
    Ratio {
        /// Identifier.
        id: String,
        /// The paper's claim.
        paper: String,
        /// Summary key of the numerator.
        numerator: String,
        /// Summary key of the denominator.
        denominator: String,
        /// Lower bound.
        min: Option<f64>,
        /// Upper bound.
        max: Option<f64>,
    },
    /// This run's summary value against the same value of another scenario's run.
    Compare {
        /// Identifier.
        id: String,
        /// The paper's claim.
        paper: String,
        /// Summary key.
        metric: String,
        /// The other scenario file, relative to this one.
        other: String,
        /// Lower bound of this / other.
        min_ratio: Option<f64>,
        /// Upper bound of this / other.
        max_ratio: Option<f64>,
    },
    /// Summary values shown beside a claim, not checked.
    Report {
        /// Identifier.
        id: String,
        /// The paper's claim.
        paper: String,
        /// Summary keys.
        metrics: Vec<String>,
    },
}
