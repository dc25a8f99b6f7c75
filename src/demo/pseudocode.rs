//! The paper's Section IV algorithm as pseudocode, in its own names, and the lines one recorded
//! iteration of the paper's method ran, each with the values it used: what the page's stepper
//! lights. The sequence is read off the solver's own step report of the iteration
//! ([`StepReport`]: the joints OptimizeArm and OptimizeFinger chose and their curves, the
//! decrement test of every tenth iteration, the retrial), not simulated. A lit line is the one
//! that has just run.

use serde::Serialize;

use crate::kinematics::HandArm;
use crate::solver::{Curve, JointMove, Status, StepReport, Tolerances};

/// The pseudocode, line by line (the paper's listing; `i = i + 1` and `REPEAT`, implicit in
/// the printed text, made explicit).
pub const LINES: [&str; 22] = [
    "InverseKinematics(F*₁, …, F*_K)",
    "  i = 0",
    "  REPEAT",
    "    retry = 0",
    "    Θ_ini = StartConfiguration()",
    "    REPEAT",
    "      i = i + 1",
    "      θ_j = OptimizeArm(F*₁, …, F*_K, Θ)",
    "      MoveJoint(θ_j)",
    "      FOR k = 1 TO K DO",
    "        (θ_ik, F_k) = OptimizeFinger(F*_k)",
    "        MoveJoint(θ_ik)",
    "      END FOR",
    "      F = (1/K) Σ F_k",
    "      IF i mod 10 = 0 THEN",
    "        IF (F_ant − F)/F < δ THEN retry = 1",
    "        F_ant = F",
    "      END IF",
    "      IF F < ε RETURN (θ₁, …, θ_N)",
    "    WHILE i < I_max AND retry = 0",
    "  WHILE i < I_max",
    "  RETURN solution not found",
];

/// Indices into [`LINES`], each named after its line.
#[allow(missing_docs)]
pub mod line {
    pub const HEAD: u8 = 0;
    pub const I0: u8 = 1;
    pub const OUTER: u8 = 2;
    pub const RETRY0: u8 = 3;
    pub const START: u8 = 4;
    pub const INNER: u8 = 5;
    pub const INCREMENT: u8 = 6;
    pub const ARM: u8 = 7;
    pub const MOVE_ARM: u8 = 8;
    pub const FOR: u8 = 9;
    pub const FINGER: u8 = 10;
    pub const MOVE_FINGER: u8 = 11;
    pub const END_FOR: u8 = 12;
    pub const MEAN: u8 = 13;
    pub const MOD10: u8 = 14;
    pub const DECREMENT: u8 = 15;
    pub const F_ANT: u8 = 16;
    pub const END_IF: u8 = 17;
    pub const RETURN: u8 = 18;
    pub const WHILE_INNER: u8 = 19;
    pub const WHILE_OUTER: u8 = 20;
    pub const NOT_FOUND: u8 = 21;
}

/// One line run, and the values it used (name, value as shown).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LineRun {
    /// Index into [`LINES`].
    pub line: u8,
    /// The iteration it belongs to (1-based; the lines before the first belong to it too).
    pub iteration: u32,
    /// The trial (0: the first start).
    pub trial: u32,
    /// The variables it read or wrote.
    pub watch: Vec<(String, String)>,
}

fn deg_or_mm(model: &HandArm, joint: usize, v: f32) -> String {
    match model.kind(joint) {
        crate::kinematics::JointKind::Revolute => format!("{:.2}°", v.to_degrees()),
        crate::kinematics::JointKind::Prismatic => format!("{v:.2} mm"),
    }
}

/// Whether the move stopped short of its curve's unconstrained minimum (a limit took it).
fn clamped(c: &Curve, to: f32) -> bool {
    let free = if c.quadratic {
        if c.a > 0.0 {
            -c.b / (2.0 * c.a)
        } else {
            return true;
        }
    } else {
        libm::atan2f(-c.b, -c.a)
    };
    let gap = if c.quadratic {
        (to - free).abs()
    } else {
        let d = (to - free).rem_euclid(std::f32::consts::TAU);
        d.min(std::f32::consts::TAU - d)
    };
    gap > 1e-3
}

fn move_watch(model: &HandArm, m: &JointMove, what: &str) -> Vec<(String, String)> {
    let c = &m.curve;
    vec![
        (what.into(), model.joint_name(m.joint)),
        (
            "a, b, c".into(),
            format!("{:.4}, {:.4}, {:.4}", c.a, c.b, c.c),
        ),
        (
            "minimum taken".into(),
            format!(
                "{} → {}",
                deg_or_mm(model, m.joint, m.from),
                deg_or_mm(model, m.joint, m.to)
            ),
        ),
        (
            "limit clamped it".into(),
            if clamped(c, m.to) { "yes" } else { "no" }.into(),
        ),
        (
            "objective".into(),
            format!("{:.3e} → {:.3e}", m.objective_before, m.objective_after),
        ),
    ]
}

/// The lines iteration `r` ran, in order: the run's opening lines first when it is the first
/// iteration, the retrial's (a new `StartConfiguration`) last when it ended with one, and the
/// end of the algorithm when it was the last. `f_ant` is the `F_ant` the iteration began with;
/// `warm`: the run began from a given configuration, not `StartConfiguration()`.
#[must_use]
pub fn iteration_lines(
    model: &HandArm,
    r: &StepReport,
    tolerances: &Tolerances,
    f_ant: Option<f32>,
    warm: bool,
) -> Vec<LineRun> {
    let (i, trial) = (r.iteration, r.trial);
    let mut out = Vec::new();
    let mut push = |line: u8, watch: Vec<(String, String)>| {
        out.push(LineRun {
            line,
            iteration: i,
            trial,
            watch,
        });
    };
    let kv = |k: &str, v: String| (k.to_string(), v);
    if i == 1 {
        push(line::HEAD, vec![kv("K", model.finger_count().to_string())]);
        push(line::I0, vec![kv("i", "0".into())]);
        push(line::OUTER, Vec::new());
        push(line::RETRY0, vec![kv("retry", "0".into())]);
        let start = if warm {
            "the configuration given (a warm start: StartConfiguration not called)"
        } else {
            "arm: the start sequence's first point, fingers: mid-range"
        };
        push(line::START, vec![kv("Θ_ini", start.into())]);
        push(line::INNER, Vec::new());
    }
    push(
        line::INCREMENT,
        vec![kv("i", i.to_string()), kv("trial", trial.to_string())],
    );
    if let Some(m) = &r.arm {
        push(line::ARM, move_watch(model, m, "joint chosen"));
        push(
            line::MOVE_ARM,
            vec![kv(
                &model.joint_name(m.joint),
                deg_or_mm(model, m.joint, m.to),
            )],
        );
    }
    for (k, m) in r.fingers.iter().enumerate() {
        push(line::FOR, vec![kv("k", (k + 1).to_string())]);
        if let Some(m) = m {
            let mut w = move_watch(model, m, "joint chosen");
            w.push(kv("F_k", format!("{:.3e}", m.objective_after)));
            push(line::FINGER, w);
            push(
                line::MOVE_FINGER,
                vec![kv(
                    &model.joint_name(m.joint),
                    deg_or_mm(model, m.joint, m.to),
                )],
            );
        }
    }
    push(line::END_FOR, Vec::new());
    push(
        line::MEAN,
        vec![kv("F", format!("{:.4e}", r.objective_after))],
    );
    push(
        line::MOD10,
        vec![
            kv("i mod 10", (i % 10).to_string()),
            kv("taken", (r.check.is_some()).to_string()),
        ],
    );
    if let Some(c) = &r.check {
        let rel = c
            .relative
            .map_or("— (no F_ant yet)".to_string(), |v| format!("{v:.4}"));
        push(
            line::DECREMENT,
            vec![
                kv(
                    "F_ant",
                    f_ant.map_or("unset".into(), |v| format!("{v:.4e}")),
                ),
                kv("F", format!("{:.4e}", r.objective_after)),
                kv("(F_ant − F)/F", rel),
                kv("δ", format!("{}", tolerances.delta)),
                kv("retry", if c.retrial { "1" } else { "0" }.into()),
            ],
        );
        push(
            line::F_ANT,
            vec![kv("F_ant", format!("{:.4e}", r.objective_after))],
        );
        push(line::END_IF, Vec::new());
    }
    let found = r.status == Status::Found;
    push(
        line::RETURN,
        vec![
            kv("F", format!("{:.4e}", r.objective_after)),
            kv("ε", format!("{}", tolerances.epsilon)),
            kv("returns", found.to_string()),
        ],
    );
    if found {
        return out;
    }
    let budget = tolerances.max_iterations;
    let retry = r.retrial || (r.check.as_ref().is_some_and(|c| c.retrial));
    push(
        line::WHILE_INNER,
        vec![
            kv("i < I_max", (i < budget).to_string()),
            kv("retry", if retry { "1" } else { "0" }.into()),
        ],
    );
    if r.status == Status::NotFound || i >= budget {
        push(line::WHILE_OUTER, vec![kv("i < I_max", "false".into())]);
        push(line::NOT_FOUND, vec![kv("i", i.to_string())]);
    } else if r.retrial {
        push(line::WHILE_OUTER, vec![kv("i < I_max", "true".into())]);
        push(line::RETRY0, vec![kv("retry", "0".into())]);
        push(
            line::START,
            vec![kv(
                "Θ_ini",
                format!(
                    "arm: the start sequence's next point (trial {}), fingers: mid-range",
                    trial + 1
                ),
            )],
        );
        push(line::INNER, Vec::new());
    }
    out
}
