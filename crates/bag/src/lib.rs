//! Robot recordings for objloc: ROS 2 bags (MCAP with CDR messages), ROS 1 bags (v2.0) and
//! CARMEN logs, read into one message model and streamed through the one
//! [`objloc_localizer::Localizer`]; the estimates written as an MCAP that Foxglove opens.
//!
//! | stage | module |
//! |---|---|
//! | the two wire formats (CDR, ROS 1), bounded | [`wire`] |
//! | the message model: Odometry, TF, LaserScan, Image, CameraInfo, Detection3DArray | [`msg`] |
//! | the containers: MCAP and ROS 1 bag, told apart by magic | [`recording`] |
//! | a CARMEN log as the same messages | [`carmen`] |
//! | the one "recording → Localizer" driver | [`driver`] |
//! | the estimates as MCAP (pose, particles, hypotheses, map, map→odom) | [`estimates`] |
//! | writers (MCAP, ROS 1 bag) and `ros2msg` schemas | [`writer`], [`schemas`] |
//! | why a recording was refused | [`error`] |
//!
//! Like the localizer, this crate depends on no simulator, evaluation or plotting code.

pub mod carmen;
pub mod driver;
pub mod error;
pub mod estimates;
pub mod msg;
pub mod recording;
pub mod schemas;
pub mod wire;
pub mod writer;

pub use driver::{DriveOptions, Event, Summary, Topics, drive};
pub use error::BagError;
pub use recording::{Format, ReadOptions, Recording, read};
