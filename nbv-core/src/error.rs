//! Error types shared by the workspace.
//!
//! Each crate has one error enum; these are the ones the traits of this crate
//! return. Every variant names what was wrong so that a person can act on it.
//!
//! An error caused by another error (another crate's, or one of these) keeps
//! that error as its [`std::error::Error::source`], in an [`ErrorSource`],
//! instead of flattening it into text; the message still shows it, so a
//! report that prints only the message reads as before.

use std::error::Error as StdError;
use std::fmt;
use std::sync::Arc;

use nalgebra::Point3;
use thiserror::Error;

/// The error that caused another: any `Error + Send + Sync + 'static`,
/// shared (an [`Arc`]) so that the errors carrying it stay `Clone`.
///
/// It is not itself an [`std::error::Error`]: it dereferences to the
/// original error, so the carrying error's
/// [`source`](std::error::Error::source) is that error and can be
/// downcast to its type:
///
/// ```
/// use nbv_core::{CoreError, ErrorSource, ExecError};
/// use std::error::Error;
///
/// let cause = CoreError::Empty { what: "depth image", width: 0, height: 4 };
/// let e = ExecError::invalid_request_from("capture", cause.clone());
/// assert_eq!(e.source().unwrap().downcast_ref::<CoreError>(), Some(&cause));
/// assert_eq!(e.to_string(), format!("invalid request: capture: {cause}"));
/// ```
#[derive(Clone)]
pub struct ErrorSource(Arc<dyn StdError + Send + Sync + 'static>);

impl ErrorSource {
    /// Wraps `error`.
    pub fn new<E: StdError + Send + Sync + 'static>(error: E) -> Self {
        Self(Arc::new(error))
    }

    /// The original error as its concrete type, if it is an `E`.
    pub fn downcast_ref<E: StdError + 'static>(&self) -> Option<&E> {
        self.0.downcast_ref::<E>()
    }
}

impl<E: StdError + Send + Sync + 'static> From<E> for ErrorSource {
    fn from(error: E) -> Self {
        Self::new(error)
    }
}

impl std::ops::Deref for ErrorSource {
    type Target = dyn StdError + Send + Sync + 'static;

    fn deref(&self) -> &Self::Target {
        &*self.0
    }
}

impl fmt::Debug for ErrorSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&*self.0, f)
    }
}

impl fmt::Display for ErrorSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&*self.0, f)
    }
}

/// `what: source`, or whichever of the two is there (the messages of the
/// variants with a `what` and an optional source).
struct Caused<'a>(&'a str, &'a Option<ErrorSource>);

impl fmt::Display for Caused<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.0.is_empty(), self.1) {
            (_, None) => f.write_str(self.0),
            (true, Some(s)) => write!(f, "{s}"),
            (false, Some(s)) => write!(f, "{}: {s}", self.0),
        }
    }
}

fn caused<'a>(what: &'a str, source: &'a Option<ErrorSource>) -> Caused<'a> {
    Caused(what, source)
}

/// Errors of the core value types (bad parameters, NaN, empty images).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A value that must be finite is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NotFinite {
        /// What the value is (e.g. "feet pose x").
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A value outside its admissible range.
    #[error("{what} = {value} is out of range: {expected}")]
    OutOfRange {
        /// What the value is.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// A human description of the admissible range.
        expected: &'static str,
    },
    /// An image or grid whose buffer does not match its dimensions.
    #[error("{what}: buffer has {len} elements but dimensions say {expected}")]
    SizeMismatch {
        /// What the buffer is.
        what: &'static str,
        /// Elements present.
        len: usize,
        /// Elements expected from the dimensions.
        expected: usize,
    },
    /// An image or grid with a zero dimension.
    #[error("{what} has a zero dimension ({width} x {height})")]
    Empty {
        /// What the buffer is.
        what: &'static str,
        /// Width (or first dimension).
        width: usize,
        /// Height (or second dimension).
        height: usize,
    },
}

/// Errors of a [`crate::VolumeMap`].
///
/// `Clone` but not `PartialEq`: a cause ([`ErrorSource`]) has no equality;
/// compare with `matches!`.
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum MapError {
    /// The frame's sensor pose has a NaN or infinite component; the map is unchanged.
    #[error("depth frame pose is not finite; the map was left unchanged")]
    NonFinitePose,
    /// The frame itself is malformed (wrong buffer size, bad intrinsics).
    #[error("invalid depth frame: {0}")]
    InvalidFrame(#[from] CoreError),
    /// A query or parameter that makes no sense for this map
    /// ([`MapError::invalid_parameter`], or
    /// [`MapError::invalid_parameter_from`] when another check found it).
    #[error("invalid map parameter {parameter}: {}", caused(.reason, .source))]
    InvalidParameter {
        /// The parameter (e.g. `"ground map parameters"`, `"cell"`).
        parameter: &'static str,
        /// What is wrong with it and what would be right; empty when the
        /// source says it.
        reason: String,
        /// The error of the check that rejected it, if one did.
        #[source]
        source: Option<ErrorSource>,
    },
    /// The map could not allocate what the operation needs.
    #[error("map out of memory budget: {0}")]
    Memory(String),
}

impl MapError {
    /// [`MapError::InvalidParameter`] without a source.
    pub fn invalid_parameter(parameter: &'static str, reason: impl Into<String>) -> Self {
        MapError::InvalidParameter {
            parameter,
            reason: reason.into(),
            source: None,
        }
    }

    /// [`MapError::InvalidParameter`] rejected by `source` (whose message
    /// says why).
    pub fn invalid_parameter_from(parameter: &'static str, source: impl Into<ErrorSource>) -> Self {
        MapError::InvalidParameter {
            parameter,
            reason: String::new(),
            source: Some(source.into()),
        }
    }
}

/// Errors of a [`crate::Localizer`].
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum LocalizationError {
    /// No pose is known for the requested time.
    #[error("no pose available for stamp {stamp} s: {}", caused(.reason, .source))]
    Unavailable {
        /// Requested time, seconds.
        stamp: f64,
        /// Why; empty when the source says it.
        reason: String,
        /// The error that kept the pose from being known, if any.
        #[source]
        source: Option<ErrorSource>,
    },
    /// Tracking was lost (markers occluded, odometry diverged).
    #[error("localization lost: {}", caused(.what, .source))]
    Lost {
        /// What was lost; empty when the source says it.
        what: String,
        /// The error that lost it, if any.
        #[source]
        source: Option<ErrorSource>,
    },
}

impl LocalizationError {
    /// [`LocalizationError::Unavailable`] at `stamp` (seconds), without a
    /// source.
    pub fn unavailable(stamp: f64, reason: impl Into<String>) -> Self {
        LocalizationError::Unavailable {
            stamp,
            reason: reason.into(),
            source: None,
        }
    }

    /// [`LocalizationError::Unavailable`] at `stamp` (seconds), caused by
    /// `source`.
    pub fn unavailable_from(stamp: f64, source: impl Into<ErrorSource>) -> Self {
        LocalizationError::Unavailable {
            stamp,
            reason: String::new(),
            source: Some(source.into()),
        }
    }

    /// [`LocalizationError::Lost`] without a source.
    pub fn lost(what: impl Into<String>) -> Self {
        LocalizationError::Lost {
            what: what.into(),
            source: None,
        }
    }

    /// [`LocalizationError::Lost`] caused by `source`.
    pub fn lost_from(source: impl Into<ErrorSource>) -> Self {
        LocalizationError::Lost {
            what: String::new(),
            source: Some(source.into()),
        }
    }
}

/// Errors of a [`crate::MotionExecutor`].
///
/// Errors returned by `execute` and `observe` are recorded by the planner,
/// which goes on from the robot's new state (see
/// [`crate::PlannerConfig::max_consecutive_failures`]), except
/// [`ExecError::Stopped`], which ends the run with
/// [`crate::Termination::RobotFault`]; errors of `initial_scan` and `plan`
/// end the run.
///
/// The variants with a `what` carry an optional `source`, the error that
/// caused them (their message is `what: source`); build them with the
/// constructors ([`ExecError::invalid_request`],
/// [`ExecError::invalid_request_from`], ...).
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum ExecError {
    /// The robot touched the environment (simulation: contact with the true scene).
    #[error("contact with the environment: {what}")]
    Contact {
        /// What touched what.
        what: String,
    },
    /// The robot fell or lost balance.
    #[error("the robot fell: {}", caused(.what, .source))]
    Fall {
        /// Where and how; empty when the source says it.
        what: String,
        /// The error that reported the fall, if any.
        #[source]
        source: Option<ErrorSource>,
    },
    /// Localization failed during the motion.
    #[error(transparent)]
    Localization(#[from] LocalizationError),
    /// A request the executor cannot carry out (unknown primitive, bad plan).
    #[error("invalid request: {}", caused(.what, .source))]
    InvalidRequest {
        /// What was asked and why it cannot be done; empty when the source
        /// says it.
        what: String,
        /// The error that rejected it, if any.
        #[source]
        source: Option<ErrorSource>,
    },
    /// The robot or its server stopped answering.
    #[error("robot communication failed: {}", caused(.what, .source))]
    Communication {
        /// The call or exchange that failed; empty when the source says it.
        what: String,
        /// The transport's or server's error, if any.
        #[source]
        source: Option<ErrorSource>,
    },
    /// A call did not finish in time.
    #[error("timed out after {seconds} s: {what}")]
    Timeout {
        /// What timed out.
        what: String,
        /// Seconds waited.
        seconds: f64,
    },
    /// The map used for planning failed.
    #[error(transparent)]
    Map(#[from] MapError),
    /// Anything else the executor wants to report.
    #[error("{}", caused(.what, .source))]
    Other {
        /// What happened; empty when the source says it.
        what: String,
        /// The error behind it, if any.
        #[source]
        source: Option<ErrorSource>,
    },
    /// The executor stopped the robot after a fault it cannot go on from
    /// (a real robot that fell, stopped answering or timed out: the cause).
    /// The planner ends the run with [`crate::Termination::RobotFault`]
    /// instead of trying the next view.
    #[error("the robot was stopped: {0}")]
    Stopped(Box<ExecError>),
}

/// The constructors of the `what` + optional `source` variants.
macro_rules! exec_constructors {
    ($($variant:ident: $plain:ident, $from:ident;)*) => {
        $(
            #[doc = concat!("[`ExecError::", stringify!($variant), "`] without a source.")]
            pub fn $plain(what: impl Into<String>) -> Self {
                ExecError::$variant {
                    what: what.into(),
                    source: None,
                }
            }

            #[doc = concat!(
                "[`ExecError::", stringify!($variant), "`] caused by `source`, ",
                "`what` saying where (empty: the source says it all)."
            )]
            pub fn $from(what: impl Into<String>, source: impl Into<ErrorSource>) -> Self {
                ExecError::$variant {
                    what: what.into(),
                    source: Some(source.into()),
                }
            }
        )*
    };
}

impl ExecError {
    exec_constructors! {
        Fall: fall, fall_from;
        InvalidRequest: invalid_request, invalid_request_from;
        Communication: communication, communication_from;
        Other: other, other_from;
    }

    /// `self` with `context` (e.g. the motion it happened in) put in front
    /// of its `what`, for the variants that have one; others unchanged.
    pub fn in_context(self, context: &str) -> Self {
        match self {
            ExecError::Fall { what, source } => ExecError::Fall {
                what: prefixed(context, what),
                source,
            },
            ExecError::InvalidRequest { what, source } => ExecError::InvalidRequest {
                what: prefixed(context, what),
                source,
            },
            ExecError::Communication { what, source } => ExecError::Communication {
                what: prefixed(context, what),
                source,
            },
            ExecError::Other { what, source } => ExecError::Other {
                what: prefixed(context, what),
                source,
            },
            e => e,
        }
    }

    /// The fault itself: the cause of a [`ExecError::Stopped`] (innermost),
    /// `self` otherwise.
    pub fn cause(&self) -> &ExecError {
        match self {
            ExecError::Stopped(inner) => ExecError::cause(inner),
            e => e,
        }
    }
}

fn prefixed(context: &str, what: String) -> String {
    if what.is_empty() {
        context.to_owned()
    } else {
        format!("{context}: {what}")
    }
}

/// Errors that end a [`crate::Planner`] run.
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// A configuration value is out of range.
    #[error("invalid planner configuration: {parameter}: {}", caused(.reason, .source))]
    InvalidConfig {
        /// The [`crate::PlannerConfig`] field (e.g. `"gain_threshold"`).
        parameter: &'static str,
        /// What is wrong and what would be right; empty when the source
        /// says it.
        reason: String,
        /// The error of the field's own check (`ground`, `known_free`), if
        /// that check rejected it.
        #[source]
        source: Option<ErrorSource>,
    },
    /// The generator produced a candidate with a non-finite pose.
    #[error("candidate {index} has a non-finite view or feet pose")]
    InvalidCandidate {
        /// Index in the generated batch.
        index: usize,
    },
    /// The evaluator returned the wrong number of gains or a NaN gain.
    #[error("gain evaluator misbehaved: {}", caused(.what, .source))]
    Evaluator {
        /// What it returned and what was expected; empty when the source
        /// says it.
        what: String,
        /// The error that found it out (the lazy selection's check), if any.
        #[source]
        source: Option<ErrorSource>,
    },
    /// The map failed (bad frame, bad parameter).
    #[error(transparent)]
    Map(#[from] MapError),
    /// The executor failed in a step that cannot be recovered from.
    #[error("executor failed during {step}: {source}")]
    Executor {
        /// The Algorithm 1 function that failed.
        step: &'static str,
        /// The underlying error.
        source: ExecError,
    },
    /// Invalid POI (NaN, non-positive radius, outside the map).
    #[error(
        "invalid point of interest (centre ({:.3}, {:.3}, {:.3}) m, radius {radius} m): {reason}",
        .center.x, .center.y, .center.z
    )]
    InvalidPoi {
        /// The POI's centre, map frame, metres.
        center: Point3<f64>,
        /// The POI's radius, metres.
        radius: f64,
        /// What is wrong and what would be right.
        reason: String,
    },
}

impl PlannerError {
    /// [`PlannerError::InvalidConfig`] without a source.
    pub fn invalid_config(parameter: &'static str, reason: impl Into<String>) -> Self {
        PlannerError::InvalidConfig {
            parameter,
            reason: reason.into(),
            source: None,
        }
    }

    /// [`PlannerError::InvalidConfig`] rejected by the field's own check.
    pub fn invalid_config_from(parameter: &'static str, source: impl Into<ErrorSource>) -> Self {
        PlannerError::InvalidConfig {
            parameter,
            reason: String::new(),
            source: Some(source.into()),
        }
    }

    /// [`PlannerError::Evaluator`] without a source.
    pub fn evaluator(what: impl Into<String>) -> Self {
        PlannerError::Evaluator {
            what: what.into(),
            source: None,
        }
    }
}
