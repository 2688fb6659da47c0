//! The ROS 2 edges of the system: DDS through a pure-Rust ROS 2 client (ros2-client over RustDDS,
//! no ROS installation), verified on the wire against Eclipse Cyclone DDS (`scripts/ros2/`).
//! The iceoryx2 topics stay the system's inside; ROS 2 is its edge to hardware and other machines.
//!
//! - [`messages`]: the ROS 2 messages we speak, in their CDR layout;
//! - [`config`]: `calibration/robot/ros2.toml` (domain, networks, topics, tolerances);
//! - [`node`]: our participant and node, with the ROS 2 default QoS;
//! - [`arm_link`]: one arm's controller topics, joint names learned from its JointState;
//! - [`driver`]: [`driver::Ros2Driver`], the robot adapter's driver for joint trajectory
//!   controllers;
//! - [`kinect`]: the Azure Kinect ROS driver's body tracking as Kinect frames;
//! - [`camera`]: camera images (Image, CompressedImage, CameraInfo) as the marker detector's frames;
//! - [`outputs`]: the person, the goals and the prediction out to ROS 2 (`assistctl ros2-out`).

pub mod arm_link;
pub mod camera;
pub mod config;
pub mod driver;
pub mod kinect;
pub mod messages;
pub mod node;
pub mod outputs;

pub use config::Ros2Config;
pub use driver::Ros2Driver;
