//! The real NAO over NAOqi: the qi protocol client of the crate
//! [`nbv_qi`] (re-exported here whole, so `nbv_nao::qi::Session` is
//! `nbv_qi::Session`) and, in [`executor`], the NAO body on top of it:
//! [`NaoqiExecutor`], the real NAO as a `MotionExecutor`, its odometry
//! [`NaoqiOdometry`] and the [`DepthSource`] trait (a recorded TUM RGB-D
//! directory, [`TumDepthPlayback`], is one).
//!
//! ```no_run
//! use nbv_nao::qi::{ClientConfig, Session, Value};
//! # fn main() -> Result<(), nbv_nao::qi::QiError> {
//! let session = Session::connect("tcp://127.0.0.1:9559", ClientConfig::default())?;
//! let motion = session.service("ALMotion")?;
//! let pos = motion.call("getRobotPosition", &[Value::Bool(false)])?;
//! println!("odometry {:?}", pos);
//! # Ok(()) }
//! ```
//!
//! TLS (NAOqi 2.9) is nbv-qi's feature `tls`, which nbv-nao's feature
//! `tls` turns on.

pub mod executor;

pub use executor::{
    DepthSource, NaoqiConfig, NaoqiExecutor, NaoqiOdometry, TumDepthPlayback, WalkMode,
    MAX_DEPTH_PIXELS,
};
pub use nbv_qi::*;
