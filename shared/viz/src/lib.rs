//! The loop as Foxglove sees it. [`scene`] holds the cell ([`SceneModel`], immutable, and
//! [`SceneData`], the kinematics buffers) and turns measured messages into frame transforms
//! ([`frames`]: one tree rooted at `table`) and joint states; [`entities`] draws the predicted
//! keyframes, the goals and the planned path as scene entities; [`camera`] the scene camera's frame,
//! calibration, images and tags; [`schema`] gives our own JSON
//! messages real schemas; [`metrics`] the REBA and latency numbers to plot; [`channels`] holds the Foxglove channels and logs each message to them;
//! [`session`] subscribes to the iceoryx2 topics and feeds the channels to an MCAP file
//! (`assistctl record`) and a WebSocket server (`assistctl view`). Frames and units: table frame
//! (x away from the person, z up, the top at z = 0), m, rad, times in ns since the Unix epoch.

pub mod camera;
pub mod channels;
pub mod convert;
pub mod entities;
pub mod frames;
pub mod metrics;
pub mod scene;
pub mod schema;
pub mod session;

pub use scene::{SceneData, SceneModel};
pub use session::{run, SessionOptions, SessionSummary, FLUSH_PERIOD};
