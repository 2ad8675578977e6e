//! Planar arms: an arm whose revolute joints all turn about parallel axes (and whose prismatic
//! joints, if any, slide across them) moves its tool only in the plane normal to those axes and
//! turns it only about that normal, at every configuration: if the axes are parallel at one
//! configuration, moving any joint turns the others about an axis parallel to them, so they stay
//! parallel. A task row that asks for anything else can never be moved: the row of the Jacobian is
//! zero for ever, the damped inverse damps the whole level for ever (σ_min = 0) and the row's error
//! is never corrected. Such a row is an error; a part of a reference that leaves the plane, in rows
//! no task controls, is a note.

use nalgebra::{Matrix3, Matrix6x3, Rotation3, Vector3};

use super::{Builder, Result};
use crate::scenario::Note;
use dualarm::kinematics::{Arm, KinematicsData};
use dualarm::model::JointKind;
use dualarm::spatial::{Component, Components, Pose};

/// Directions closer than this (the sine of their angle) count as parallel, and components below
/// it as zero: the axes of a planar model file are parallel to rounding, far below it.
const PARALLEL: f64 = 1e-9;

/// The unit normal of the plane `arm` moves in (world frame), if it is planar: every revolute
/// axis parallel to the first, every prismatic axis perpendicular to it (at least one revolute
/// joint). Read from the Jacobian at q = 0 (any configuration gives the same answer).
pub(super) fn plane_normal(arm: &Arm) -> Option<Vector3<f64>> {
    let model = &arm.model;
    let mut data = KinematicsData::new(model);
    data.update(model, &vec![0.0; model.dof()]).ok()?;
    let world = arm.world_from_base.rotation.matrix();
    let jacobian = data.jacobian_in_base();
    let mut normal: Option<Vector3<f64>> = None;
    let mut sliding = Vec::new();
    for (c, joint) in model.joints().iter().enumerate() {
        let col = jacobian.column(c);
        match joint.kind {
            JointKind::Revolute => {
                let axis = world * Vector3::new(col[3], col[4], col[5]);
                match normal {
                    None => normal = Some(axis.normalize()),
                    Some(n) if n.cross(&axis).norm() > PARALLEL * axis.norm() => return None,
                    Some(_) => {}
                }
            }
            JointKind::Prismatic => sliding.push(world * Vector3::new(col[0], col[1], col[2])),
        }
    }
    let n = normal?;
    sliding
        .iter()
        .all(|axis| n.dot(axis).abs() <= PARALLEL * axis.norm())
        .then_some(n)
}

/// The twists a planar arm can make, in a frame where its plane's normal is `n` (unit): two
/// linear directions in the plane, the turn about `n`.
fn motions(n: &Vector3<f64>) -> Matrix6x3<f64> {
    // Any vector not parallel to n gives the plane's first direction.
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = n.cross(&helper).normalize();
    let v = n.cross(&u);
    let mut m = Matrix6x3::zeros();
    m.fixed_view_mut::<3, 1>(0, 0).copy_from(&u);
    m.fixed_view_mut::<3, 1>(0, 1).copy_from(&v);
    m.fixed_view_mut::<3, 1>(3, 2).copy_from(n);
    m
}

/// The components of `rows` a planar motion (normal `n`, in the rows' frame) can never move, and
/// whether the rows together ask more than it has (their motions' rank below their count).
fn unmoved(rows: Components, n: &Vector3<f64>) -> (Vec<Component>, bool) {
    let m = motions(n);
    let never: Vec<Component> = rows
        .iter()
        .filter(|c| m.row(*c as usize).norm() <= PARALLEL)
        .collect();
    let selected: Vec<usize> = rows.iter().map(|c| c as usize).collect();
    let mut picked = nalgebra::DMatrix::<f64>::zeros(selected.len(), 3);
    for (i, &r) in selected.iter().enumerate() {
        for k in 0..3 {
            picked[(i, k)] = m[(r, k)];
        }
    }
    let rank = picked.rank(PARALLEL);
    (never, rank < selected.len())
}

/// The components a planar motion of normal `n` (in the rows' frame) moves: `x, y, rz` for the
/// normal z, in general the rows not fixed by it.
fn moved(n: &Vector3<f64>) -> Components {
    let m = motions(n);
    Components::from_list(
        &Component::ALL
            .into_iter()
            .filter(|c| m.row(*c as usize).norm() > PARALLEL)
            .collect::<Vec<_>>(),
    )
}

fn names(list: &[Component]) -> String {
    list.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
}

fn vector(v: &Vector3<f64>) -> String {
    // Rounded to 1e-12 so that an axis of rounding noise reads as written.
    let r = |x: f64| (x * 1e12).round() / 1e12 + 0.0;
    format!("[{}, {}, {}]", r(v.x), r(v.y), r(v.z))
}

impl Builder<'_> {
    /// An error at `key` if `rows` (of `what`, a task in a frame where the plane's normal is `n`)
    /// ask a component the arms can never move; `who` says which arms move in a plane
    /// (`arm a moves only in a plane`) and `frame` names the rows' frame.
    pub(super) fn planar_rows(
        &self,
        rows: Components,
        n: &Vector3<f64>,
        key: &str,
        what: &str,
        who: &str,
        frame: &str,
    ) -> Result<()> {
        let (never, short) = unmoved(rows, n);
        if !short {
            return Ok(());
        }
        let can = moved(n);
        let asked = if never.is_empty() {
            format!(
                "{} rows ({rows}) of the 3 motions it has: two along the plane, one turn about \
                 its normal",
                rows.count()
            )
        } else {
            let default = if rows == Components::ALL {
                "; all six is the default when components is not given"
            } else {
                ""
            };
            format!("{} (the rows {rows} are asked{default})", names(&never))
        };
        Err(self.invalid(
            key,
            format!(
                "{who} (normal {} in {frame}: every joint axis along it), so \
                 {what} can never move {asked}: the rows would stay zero (with the damped \
                 inverse, the whole level damped for ever); ask a subset of the plane's {can}",
                vector(n)
            ),
        ))
    }

    /// A note at `key` if the displacement `d` (world, m) of a segment leaves the master's plane
    /// (normal `n`).
    pub(super) fn off_plane_segment(
        &self,
        d: &Vector3<f64>,
        n: &Vector3<f64>,
        key: &str,
        master: &str,
    ) -> Option<Note> {
        let along = d.dot(n);
        (along.abs() > PARALLEL * d.norm().max(1.0)).then(|| {
            Note::new(
                self.path,
                key,
                format!(
                    "the segment moves {} m along the normal {} of the plane arm {master} moves \
                     in, which it can never follow: its tool keeps to the plane, on the \
                     segment's projection onto it",
                    (along * 1e12).round() / 1e12,
                    vector(n)
                ),
            )
        })
    }

    /// A note at `key` if a circle of normal `normal` (world, unit) turns out of the master's
    /// plane (normal `n`).
    pub(super) fn off_plane_circle(
        &self,
        normal: &Vector3<f64>,
        n: &Vector3<f64>,
        key: &str,
        master: &str,
    ) -> Option<Note> {
        (!parallel(normal, n)).then(|| {
            Note::new(
                self.path,
                key,
                format!(
                    "the circle's plane is not the plane arm {master} moves in (normal {}), \
                     which it can never leave: its tool keeps to its plane, on the circle's \
                     projection onto it",
                    vector(n)
                ),
            )
        })
    }

    /// A note at `key` if `rows` (a held arm's projector rows, world frame) hold components its
    /// plane (normal `n`) never moves: they add nothing to its projector.
    pub(super) fn planar_projector(
        &self,
        rows: Components,
        n: &Vector3<f64>,
        key: &str,
        arm: &str,
    ) -> Option<Note> {
        let (never, _) = unmoved(rows, n);
        (!never.is_empty()).then(|| {
            Note::new(
                self.path,
                key,
                format!(
                    "arm {arm} moves only in a plane (normal {}), so its Jacobian's rows {} are \
                     zero: they add nothing to its projector",
                    vector(n),
                    names(&never)
                ),
            )
        })
    }
}

impl Builder<'_> {
    /// A note at `key` if the pose `desired` differs from `start` (both in one frame, where the
    /// plane's normal is `n`) by what planar arms can never change: a move along the normal, a
    /// turn about an axis in the plane. `what` names the pose's task; those parts stay as they
    /// start.
    pub(super) fn off_plane_pose(
        &self,
        desired: &Pose,
        start: &Pose,
        n: &Vector3<f64>,
        key: &str,
        what: &str,
    ) -> Option<Note> {
        let along = (desired.translation.vector - start.translation.vector).dot(n);
        let tilt = tilt(&desired.rotation, &start.rotation, n);
        let round = |x: f64| (x * 1e12).round() / 1e12;
        (along.abs() > PARALLEL || tilt > PARALLEL).then(|| {
            Note::new(
                self.path,
                key,
                format!(
                    "this pose is {} m along the normal {} of the plane and {} rad of turn out \
                     of it from the start, which {what} can never reach: those parts stay as \
                     they start, the rows in the plane are kept",
                    round(along),
                    vector(n),
                    round(tilt)
                ),
            )
        })
    }
}

impl Builder<'_> {
    /// An error at `key` if `arm` (named `name`) is planar and `target` (world) lies off its plane or turns out
    /// of it (measured from the tool at `q`, any configuration: both stay the same), which no
    /// configuration reaches.
    pub(super) fn off_plane_target(
        &self,
        arm: &Arm,
        name: &str,
        target: &Pose,
        q: &[f64],
        key: &str,
    ) -> Option<crate::scenario::ScenarioError> {
        let n = plane_normal(arm)?;
        let mut data = KinematicsData::new(&arm.model);
        data.update(&arm.model, q).ok()?;
        let tool = arm.world_from_base * data.base_from_tool();
        let along = (target.translation.vector - tool.translation.vector).dot(&n);
        let tilt = tilt(&target.rotation, &tool.rotation, &n);
        let round = |x: f64| (x * 1e12).round() / 1e12;
        (along.abs() > PARALLEL || tilt > PARALLEL).then(|| {
            self.invalid(
                key,
                format!(
                    "arm {name} moves only in a plane (normal {} in the world: every joint axis \
                     along it), and this pose is {} m off it and {} rad of turn out of it: no \
                     configuration reaches it (give a pose in the plane, turned about its normal)",
                    vector(&n),
                    round(along),
                    round(tilt)
                ),
            )
        })
    }
}

/// The angle (rad) by which `desired` turns the plane's normal `n` out of it, against `start`
/// (both `frame ← tool`): the tool's axis along `n` at the start, turned by `desired`, makes
/// this angle with `n` (a turn about `n` alone gives 0).
fn tilt(desired: &Rotation3<f64>, start: &Rotation3<f64>, n: &Vector3<f64>) -> f64 {
    let turned = desired * start.inverse_transform_vector(n);
    turned.cross(n).norm().atan2(turned.dot(n))
}

/// Whether two planes' unit normals are parallel (the planes parallel, maybe apart).
pub(super) fn parallel(m: &Vector3<f64>, n: &Vector3<f64>) -> bool {
    m.cross(n).norm() <= PARALLEL
}

/// `n` (world) in the frame whose rotation is `world_from_frame`.
pub(super) fn in_frame(n: &Vector3<f64>, world_from_frame: &Matrix3<f64>) -> Vector3<f64> {
    world_from_frame.tr_mul(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualarm::model::samples;
    use dualarm::spatial::pose_from_xyz_rpy;

    #[test]
    fn a_planar_chain_has_the_normal_of_its_axes_and_a_spatial_one_none() {
        let planar = Arm {
            model: samples::planar(&[1.0, 1.0, 0.5]),
            world_from_base: pose_from_xyz_rpy([1.0, 2.0, 3.0], [0.5, 0.0, 0.0]),
        };
        let n = plane_normal(&planar).unwrap();
        let expected = planar.world_from_base.rotation * Vector3::z();
        assert!(n.cross(&expected).norm() < 1e-12, "{n}");
        let lwr = Arm {
            model: samples::lwr4plus(),
            world_from_base: Pose::identity(),
        };
        assert_eq!(plane_normal(&lwr), None);
    }

    #[test]
    fn the_rows_a_plane_cannot_move() {
        let z = Vector3::z();
        assert_eq!(unmoved(Components::PLANAR, &z), (vec![], false));
        assert_eq!(unmoved(Components::PLANAR_POSITION, &z), (vec![], false));
        assert_eq!(
            unmoved(Components::ALL, &z),
            (vec![Component::Z, Component::Rx, Component::Ry], true)
        );
        assert_eq!(moved(&z), Components::PLANAR);
        // A tilted plane moves every linear row, but not three at once.
        let tilted = Vector3::new(1.0, 0.0, 1.0).normalize();
        assert_eq!(unmoved(Components::POSITION, &tilted), (vec![], true));
        assert_eq!(
            unmoved(
                Components::from_list(&[Component::X, Component::Y]),
                &tilted
            ),
            (vec![], false)
        );
    }
}
