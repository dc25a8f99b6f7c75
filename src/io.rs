//! Files and lines: grasps as JSON (mm, rotation rows), grasp files, the answer lines of
//! `graspik solve` and `Model.solveGraspFile`, and the one driver that solves a grasp file for
//! both.
//!
//! There is one parser, [`GraspSpec::from_value`], which names the field of every value of the
//! wrong type (`grasps[1].fingertips[2].position[1]`).

use glam::{Mat3, Vec3};
use serde::Serialize;

use crate::collision::{Collider, Obstacle};
use crate::error::{Error, Result};
use crate::grasp::{Grasp, MAX_POSITION_MM};
use crate::json::{kind, parse_strict};
use crate::kinematics::Pose;
use crate::solver::{Deadline, Solution, SolverConfig, Start};

/// JSON form of one fingertip target. Unknown keys are ignored.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingertipSpec {
    /// Contact point (mm).
    pub position: [f64; 3],
    /// Rotation rows `[[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]`; column 2 is the
    /// fingertip's outward normal (into the object).
    pub rotation: [[f64; 3]; 3],
}

/// JSON form of a grasp. Unknown keys are ignored.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraspSpec {
    /// One target per finger, in finger order.
    pub fingertips: Vec<FingertipSpec>,
    /// The grasped object as given (mm, degrees), if any ([`Obstacle::from_value`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object: Option<serde_json::Value>,
}

impl From<&Grasp> for GraspSpec {
    /// The JSON form (mm, rotation rows).
    fn from(g: &Grasp) -> GraspSpec {
        GraspSpec {
            fingertips: g
                .targets()
                .iter()
                .map(|t| FingertipSpec {
                    position: t.pos.to_array().map(f64::from),
                    rotation: t.rotation_rows().map(|r| r.map(f64::from)),
                })
                .collect(),
            object: g.object().map(|o| o.spec.clone()),
        }
    }
}

/// Parses one grasp `{"fingertips": [...]}`; errors name the field.
pub fn parse_grasp(text: &str) -> Result<Grasp> {
    let v = parse_strict(text)?;
    grasp_of_value(&v)
}

/// One grasp from parsed JSON: its fingertips and, if given, its `"object"` (a sphere, box,
/// capsule or cylinder, [`Obstacle::from_value`]).
pub fn grasp_of_value(v: &serde_json::Value) -> Result<Grasp> {
    let grasp = GraspSpec::from_value(v)?.build()?;
    let object = match v.get("object") {
        None | Some(serde_json::Value::Null) => None,
        Some(o) => Some(Obstacle::from_value(o, "object", false)?),
    };
    Ok(grasp.with_object(object))
}

impl GraspSpec {
    /// Validates and converts (finite values, rotations within [`ROTATION_TOLERANCE`]).
    pub fn build(&self) -> Result<Grasp> {
        let mut targets = Vec::with_capacity(self.fingertips.len());
        for (k, f) in self.fingertips.iter().enumerate() {
            let at = |field: &str| format!("fingertips[{k}].{field}");
            let mut pos = [0.0f32; 3];
            for (i, &v) in f.position.iter().enumerate() {
                pos[i] = within(v, f64::from(MAX_POSITION_MM)).map_err(|why| {
                    Error::grasp(
                        at(&format!("position[{i}]")),
                        format!("{} {why} of mm", crate::error::shown(v)),
                    )
                })?;
            }
            let mut rows = [[0.0f32; 3]; 3];
            for (i, row) in f.rotation.iter().enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    rows[i][j] = within(v, 2.0).map_err(|why| {
                        Error::grasp(
                            at(&format!("rotation[{i}][{j}]")),
                            format!("{} {why}", crate::error::shown(v)),
                        )
                    })?;
                }
            }
            let r = Mat3::from_cols(
                Vec3::from(rows[0]),
                Vec3::from(rows[1]),
                Vec3::from(rows[2]),
            )
            .transpose();
            targets.push(Pose::new(r, Vec3::from(pos)));
        }
        Grasp::new(targets)
    }
}

/// `v` as f32 when it is finite and within ±`limit`; otherwise what is wrong with it.
fn within(v: f64, limit: f64) -> std::result::Result<f32, String> {
    if !v.is_finite() {
        return Err("is not a finite number".into());
    }
    if v.abs() > limit {
        return Err(format!("is beyond the accepted range ±{limit:.0e}"));
    }
    Ok(v as f32)
}

/// Parses a grasp file. The outer JSON must be valid; each grasp is then validated on its own so
/// that one bad grasp does not hide the others: the result has one entry per grasp, errors
/// naming `grasps[i]` and the field (`grasps[1].fingertips[2].position[1]`).
pub fn parse_grasp_file(text: &str) -> Result<Vec<Result<Grasp>>> {
    let doc = parse_strict(text)?;
    let grasps = doc
        .get("grasps")
        .ok_or_else(|| Error::grasp("grasps", "missing: a grasp file is {\"grasps\": [...]}"))?
        .as_array()
        .ok_or_else(|| Error::grasp("grasps", "expected an array of grasps"))?;
    Ok(grasps
        .iter()
        .enumerate()
        .map(|(i, v)| grasp_of_value(v).map_err(|e| e.within(&format!("grasps[{i}]"))))
        .collect())
}

impl GraspSpec {
    /// Reads a grasp from parsed JSON, naming the field of any value of the wrong type.
    /// Unknown keys are ignored.
    pub fn from_value(v: &serde_json::Value) -> Result<GraspSpec> {
        let tips = v
            .get("fingertips")
            .ok_or_else(|| {
                Error::grasp("fingertips", "missing: a grasp is {\"fingertips\": [...]}")
            })?
            .as_array()
            .ok_or_else(|| {
                Error::grasp(
                    "fingertips",
                    format!(
                        "expected an array of fingertips, got {}",
                        kind(v.get("fingertips"))
                    ),
                )
            })?;
        let fingertips = tips
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let at = |field: &str| format!("fingertips[{k}].{field}");
                let position = numbers::<3>(t.get("position"), &at("position"), "mm")?;
                let rows = t
                    .get("rotation")
                    .and_then(|r| r.as_array())
                    .filter(|r| r.len() == 3)
                    .ok_or_else(|| {
                        Error::grasp(
                            at("rotation"),
                            format!(
                                "expected 3 rows of 3 numbers, got {}",
                                kind(t.get("rotation"))
                            ),
                        )
                    })?;
                let mut rotation = [[0.0; 3]; 3];
                for (i, row) in rows.iter().enumerate() {
                    rotation[i] = numbers::<3>(Some(row), &at(&format!("rotation[{i}]")), "")?;
                }
                Ok(FingertipSpec { position, rotation })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(GraspSpec {
            fingertips,
            object: v.get("object").filter(|o| !o.is_null()).cloned(),
        })
    }
}

/// A JSON array of exactly N numbers, errors naming `at[i]`.
fn numbers<const N: usize>(
    v: Option<&serde_json::Value>,
    at: &str,
    unit: &str,
) -> Result<[f64; N]> {
    let arr = v
        .and_then(|v| v.as_array())
        .filter(|a| a.len() == N)
        .ok_or_else(|| {
            Error::grasp(
                at,
                format!("expected an array of {N} numbers, got {}", kind(v)),
            )
        })?;
    let mut out = [0.0; N];
    for (i, x) in arr.iter().enumerate() {
        out[i] = x.as_f64().ok_or_else(|| {
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" ({unit})")
            };
            Error::grasp(
                format!("{at}[{i}]"),
                format!(
                    "expected a number{unit}, got {}",
                    crate::json::kind(Some(x))
                ),
            )
        })?;
    }
    Ok(out)
}

/// One line of the answer to a grasp file, the format of `graspik solve` and of the JS
/// `Model.solveGraspFile`: `{"found", "joints" (degrees), "iterations", "retrials",
/// "objective", "micros"}` (`micros` only where timed), or `{"found": false, "error": {"at",
/// "message"}}` for a grasp that could not be read or solved. Numbers are printed as the f32
/// they are, in their shortest form.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AnswerLine {
    /// A solve's answer.
    Solved {
        /// Whether FK of `joints` meets ε.
        found: bool,
        /// The joints (degrees), the model's joint-vector layout.
        joints: Vec<f32>,
        /// Iterations over all trials.
        iterations: u32,
        /// Restarts.
        retrials: u32,
        /// Mean objective F of `joints`.
        objective: f32,
        /// What ended a solve that found nothing: `iterations`, `time` or `unreachable`.
        #[serde(skip_serializing_if = "Option::is_none")]
        ended: Option<&'static str>,
        /// Why an unreachable grasp is (the fingers, the distance and the bound, mm).
        #[serde(skip_serializing_if = "Option::is_none")]
        reason: Option<String>,
        /// With a scene or object: the smallest signed distance over the checked pairs (mm).
        #[serde(skip_serializing_if = "Option::is_none")]
        clearance_mm: Option<f32>,
        /// With a scene or object: the closest pair, `[link, obstacle or link]`.
        #[serde(skip_serializing_if = "Option::is_none")]
        closest: Option<[String; 2]>,
        /// Time of the solve (µs), where measured.
        #[serde(skip_serializing_if = "Option::is_none")]
        micros: Option<u64>,
    },
    /// A grasp that could not be read or solved.
    Failed {
        /// Always false.
        found: bool,
        /// What was wrong and where.
        error: AnswerError,
    },
}

/// The error of an [`AnswerLine::Failed`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AnswerError {
    /// Path into the file, e.g. `grasps[1].fingertips[2].position[1]`.
    pub at: String,
    /// The whole message.
    pub message: String,
}

impl AnswerLine {
    /// The line for a solve's answer, `micros` when timed.
    #[must_use]
    pub fn solved(model: &crate::HandArm, sol: &Solution, micros: Option<u64>) -> AnswerLine {
        AnswerLine::Solved {
            found: sol.found,
            joints: model.to_units(&sol.joints),
            iterations: sol.iterations,
            retrials: sol.retrials,
            objective: sol.objective,
            ended: (!sol.found).then(|| sol.ended.name()),
            reason: sol.ended.reason().map(str::to_string),
            clearance_mm: sol.clearance_mm,
            closest: sol.closest.clone(),
            micros,
        }
    }

    /// The line for one grasp's outcome: its answer, or its error.
    #[must_use]
    pub fn of(
        model: &crate::HandArm,
        outcome: &Result<Solution>,
        micros: Option<u64>,
    ) -> AnswerLine {
        match outcome {
            Ok(sol) => AnswerLine::solved(model, sol, micros),
            Err(e) => AnswerLine::failed(e),
        }
    }

    /// The line for a grasp that could not be read or solved.
    #[must_use]
    pub fn failed(e: &Error) -> AnswerLine {
        AnswerLine::Failed {
            found: false,
            error: AnswerError {
                at: e.at().to_string(),
                message: e.to_string(),
            },
        }
    }

    /// The line as compact JSON.
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("plain data serialises")
    }
}

/// Solves grasp `index` of a grasp file (as parsed: the grasp or its error) from `start`, with
/// `config` and, if given, a wall-clock budget `(ms, clock)`; errors name `grasps[index]`.
/// One grasp of [`SolveEach`]; callers that solve grasps in parallel use it directly.
pub fn solve_grasp(
    model: &crate::HandArm,
    index: usize,
    grasp: Result<Grasp>,
    config: &SolverConfig,
    start: Start,
    budget: Option<(f64, fn() -> f64)>,
) -> Result<Solution> {
    solve_grasp_in(model, index, grasp, config, start, budget, None)
}

/// [`solve_grasp`] in a scene: collision-free answers only ([`SolverConfig::solve_in`]).
pub fn solve_grasp_in(
    model: &crate::HandArm,
    index: usize,
    grasp: Result<Grasp>,
    config: &SolverConfig,
    start: Start,
    budget: Option<(f64, fn() -> f64)>,
    collider: Option<&std::sync::Arc<Collider>>,
) -> Result<Solution> {
    grasp.and_then(|g| {
        let deadline = budget
            .map(|(ms, clock)| Deadline::after_ms(ms, clock))
            .transpose()?;
        config
            .solve_in(model, &g, start, collider, deadline.as_ref())
            .map_err(|e| e.within(&format!("grasps[{index}]")))
    })
}

/// Solves grasps in order, each from the default start or, with `warm_start`, from the previous
/// grasp's answer (found or not; a grasp that could not be read keeps the one before). An error
/// names its grasp (`grasps[i]...`). The driver of `graspik solve` and `Model.solveGraspFile`.
pub struct SolveEach<'a> {
    model: &'a crate::HandArm,
    config: SolverConfig,
    warm_start: bool,
    budget: Option<(f64, fn() -> f64)>,
    grasps: std::iter::Enumerate<std::vec::IntoIter<Result<Grasp>>>,
    previous: Option<Vec<f32>>,
    collider: Option<std::sync::Arc<Collider>>,
}

impl<'a> SolveEach<'a> {
    /// The grasps of a parsed grasp file ([`parse_grasp_file`]), to be solved with `config`.
    #[must_use]
    pub fn new(
        model: &'a crate::HandArm,
        grasps: Vec<Result<Grasp>>,
        config: SolverConfig,
        warm_start: bool,
    ) -> SolveEach<'a> {
        SolveEach {
            model,
            config,
            warm_start,
            budget: None,
            grasps: grasps.into_iter().enumerate(),
            previous: None,
            collider: None,
        }
    }

    /// Each solve collision-free in `collider`'s scene (with each grasp's object).
    #[must_use]
    pub fn in_scene(mut self, collider: Option<std::sync::Arc<Collider>>) -> SolveEach<'a> {
        self.collider = collider;
        self
    }

    /// Each solve within `budget_ms` of wall-clock time on `clock` (ms); the error names
    /// `budget_ms` unless it is in (0, 10⁷].
    pub fn within(mut self, budget_ms: f64, clock: fn() -> f64) -> Result<SolveEach<'a>> {
        Deadline::after_ms(budget_ms, clock)?;
        self.budget = Some((budget_ms, clock));
        Ok(self)
    }
}

impl Iterator for SolveEach<'_> {
    type Item = Result<Solution>;

    fn next(&mut self) -> Option<Result<Solution>> {
        let (i, grasp) = self.grasps.next()?;
        let start = match (&self.previous, self.warm_start) {
            (Some(q), true) => Start::From(q.clone()),
            _ => Start::Sequence,
        };
        let solved = solve_grasp_in(
            self.model,
            i,
            grasp,
            &self.config,
            start,
            self.budget,
            self.collider.as_ref(),
        );
        if let Ok(sol) = &solved {
            self.previous = Some(sol.joints.clone());
        }
        Some(solved)
    }
}
