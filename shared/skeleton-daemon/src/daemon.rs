//! `skeleton-adapter run`: the daemon. Frames come from a recording (replayed at their timestamps,
//! or as fast as possible) or live from a body-tracking bridge: one offline_processor frame object
//! (`{"timestamp_usec": …, "bodies": [{"body_id": …, "joint_positions": [[x,y,z] ×32 mm], …}]}`) per
//! UDP datagram on loopback, since the Kinect SDK is not available here. Every frame is retargeted
//! (warm start); HumanPosture (the newest fit, with its residual per joint) is published at
//! `rate_hz`; the status reports the input rate, rejected frames and the REBA score of the newest
//! posture. Malformed frames are logged once per kind and counted. SIGINT/SIGTERM stop it.

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use assist_ergonomics::reba::RebaConfig;
use assist_ergonomics::reba_angles::{reba_score, PostureContext};
use assist_ipc::{now_ns, status_reply, Domain, InputMeter, StatusServer, TopicPublisher};
use assist_model::human::profile::SubjectProfile;
use assist_model::update_frame_placements;
use assist_msgs::services::{self, daemons};
use assist_msgs::{fixed_text, Header, HumanPosture, Payload, MAX_HUMAN_JOINTS};
use assist_skeleton::camera::KinectCalibration;
use assist_skeleton::orientation::{calibrate, LiveCalibration, CALIBRATION_BODIES};
use assist_skeleton::recording::{Frame, Recording};
use assist_skeleton::retarget::{fitted_subject_model, Retargeter};

/// Where frames come from.
pub enum Source {
    /// A recording.
    File {
        /// The file.
        path: PathBuf,
        /// Do not wait for the timestamps.
        fast: bool,
        /// Start again at the end.
        repeat: bool,
    },
    /// Live frames on UDP.
    Udp(String),
}

impl Source {
    /// From the command line: exactly one of `input` and `udp`.
    pub fn from_args(input: Option<PathBuf>, udp: Option<String>, fast: bool, repeat: bool) -> Result<Self> {
        match (input, udp) {
            (Some(path), None) => Ok(Source::File { path, fast, repeat }),
            (None, Some(addr)) => Ok(Source::Udp(addr)),
            _ => bail!("give exactly one of --input FILE and --udp ADDRESS"),
        }
    }
}

/// Runs the daemon; `orientation_weight` (m per rad) weighs the Kinect joint orientations in the
/// fit, calibrated on the replayed recording, or on a live stream's first
/// [`CALIBRATION_BODIES`] bodies (positions only until then; live input keeps the profile's
/// stature).
pub fn run(
    calibration: &Path,
    source: &Source,
    rate_hz: f64,
    subject: &Path,
    orientation_weight: f64,
) -> Result<()> {
    let profile = SubjectProfile::from_file(calibration.join(subject))?;
    let cam = KinectCalibration::load(calibration.join("kinect.toml"))?;
    let recording = match source {
        Source::File { path, .. } => Some(Recording::load(path)?),
        Source::Udp(_) => None,
    };
    // Segment scaling from the recording (live input keeps the profile's stature).
    let bodies: Vec<_> = recording
        .iter()
        .flat_map(|rec| rec.frames.iter().filter_map(|f| f.bodies.first()))
        .collect();
    let fitted = fitted_subject_model(&profile, &bodies, &subject.display().to_string())?;
    let (model, stature_m) = (fitted.model, fitted.stature_m);
    let nq = model.nq();
    if nq > MAX_HUMAN_JOINTS {
        bail!("the model has {nq} joints, HumanPosture carries {MAX_HUMAN_JOINTS}");
    }
    let mut retargeter = Retargeter::new(model, cam.t_table_camera())?;
    retargeter.set_orientations(calibrate(&retargeter, &bodies, orientation_weight)?);
    // Live input: the orientation offsets are calibrated on the stream's first bodies.
    let mut live_calibration = LiveCalibration::new(if recording.is_none() {
        orientation_weight
    } else {
        0.0
    });
    let table_in_camera = (cam.t_table_camera().inverse() * nalgebra::Point3::origin()).coords;
    let mut data = assist_model::Data::new(retargeter.model());

    let domain = Domain::from_env()?;
    let node = domain.node(daemons::SKELETON_ADAPTER)?;
    let mut posture_pub = TopicPublisher::<HumanPosture>::new(&node, services::HUMAN_POSTURE)?;
    let status = StatusServer::new(&node, daemons::SKELETON_ADAPTER)?;
    let socket = match source {
        Source::Udp(addr) => {
            let s = UdpSocket::bind(addr).with_context(|| format!("binding {addr}"))?;
            s.set_read_timeout(Some(Duration::from_millis(20)))?;
            Some(s)
        }
        Source::File { .. } => None,
    };
    eprintln!(
        "skeleton-adapter: subject stature {:.3} m, {} orientation terms, domain prefix {}, pid {}",
        stature_m,
        retargeter.orientations().map_or(0, |t| t.len()),
        domain.prefix,
        std::process::id()
    );

    let started = Instant::now();
    let period = Duration::from_secs_f64(1.0 / rate_hz.max(0.1));
    let mut next_publish = Instant::now();
    let mut errors = 0u64;
    let mut frames_in = InputMeter::new("kinect frames");
    let mut last_error = String::new();
    let mut logged = std::collections::HashSet::new();
    let mut q: Option<Vec<f64>> = None;
    let mut residual = [0f32; 32];
    let mut stamp_ns = 0u64;
    let mut reba = 0.0;
    let mut track: Option<u32> = None;
    let mut cursor = 0usize;
    let mut replay_start = Instant::now();
    let mut buf = vec![0u8; 65536];
    loop {
        if node.wait(Duration::ZERO).is_err() {
            eprintln!("skeleton-adapter: stopping after {} frames", frames_in.received);
            break;
        }
        // One frame from the source, if one is due.
        let mut frame: Option<Frame> = None;
        match (&recording, source) {
            (Some(rec), Source::File { fast, repeat, .. }) => {
                if cursor >= rec.frames.len() {
                    if *repeat && !rec.frames.is_empty() {
                        cursor = 0;
                        replay_start = Instant::now();
                    } else {
                        eprintln!(
                            "skeleton-adapter: end of the recording after {} frames",
                            frames_in.received
                        );
                        break;
                    }
                }
                let f = &rec.frames[cursor];
                let due = Duration::from_micros(f.timestamp_us.saturating_sub(rec.frames[0].timestamp_us));
                if *fast || replay_start.elapsed() >= due {
                    frame = Some(f.clone());
                    cursor += 1;
                } else {
                    // Saturating: the clock moved on since the check above.
                    std::thread::sleep(
                        due.saturating_sub(replay_start.elapsed())
                            .min(Duration::from_millis(5)),
                    );
                }
            }
            _ => {
                if let Some(s) = &socket {
                    if let Ok(n) = s.recv(&mut buf) {
                        let text = String::from_utf8_lossy(&buf[..n]);
                        match Recording::parse(&format!("{{\"frames\": [{text}]}}"), "udp frame") {
                            Ok(mut r) if !r.frames.is_empty() => frame = r.frames.pop(),
                            Ok(r) => {
                                frames_in.reject();
                                let why = r
                                    .skipped
                                    .first()
                                    .map_or("empty frame".to_owned(), |s| s.1.clone());
                                if logged.insert("malformed") {
                                    eprintln!("skeleton-adapter: rejected a UDP frame (further ones only counted): {why}");
                                }
                                last_error = why;
                            }
                            Err(e) => {
                                frames_in.reject();
                                if logged.insert("json") {
                                    eprintln!("skeleton-adapter: rejected a UDP datagram (further ones only counted): {e}");
                                }
                                last_error = e.to_string();
                            }
                        }
                    }
                }
            }
        }
        if let Some(f) = frame {
            // The tracked body if it is still there, else the body nearest the table.
            if let Some(body) = Recording::select(&f, track, Some(&table_in_camera)) {
                track = Some(body.id);
                match live_calibration.push(&mut retargeter, body) {
                    Ok(true) => eprintln!(
                        "skeleton-adapter: {} orientation terms calibrated on the first {CALIBRATION_BODIES} live bodies",
                        retargeter.orientations().map_or(0, |t| t.len())
                    ),
                    Ok(false) => {}
                    Err(e) => {
                        errors += 1;
                        last_error = format!("orientation calibration: {e}");
                    }
                }
                let mut qq = q.take().unwrap_or_else(|| retargeter.initial_guess(body));
                match retargeter.fit(body, &mut qq, &mut data) {
                    Ok(fit) => {
                        for (r, v) in residual.iter_mut().zip(fit.residual_m) {
                            *r = if v.is_finite() { v as f32 } else { 0.0 };
                        }
                        update_frame_placements(retargeter.model(), &mut data);
                        let ctx = PostureContext {
                            left_arm_supported: profile.cane.is_some(),
                            ..PostureContext::default()
                        };
                        if let Ok(r) = reba_score(retargeter.model(), &data, &ctx, &RebaConfig::default()) {
                            reba = f64::from(r.reba);
                        }
                        frames_in.accept();
                        stamp_ns = now_ns();
                    }
                    Err(e) => {
                        errors += 1;
                        last_error = e.to_string();
                    }
                }
                q = Some(qq);
            }
        }
        if Instant::now() >= next_publish {
            next_publish += period;
            if let Some(qv) = &q {
                let mut m = HumanPosture::zeroed();
                m.header = Header::new(posture_pub.next_seq(), stamp_ns);
                m.nq = nq as u32;
                m.q[..nq].copy_from_slice(qv);
                m.residual_m = residual;
                if let Err(e) = posture_pub.send(&m) {
                    errors += 1;
                    last_error = e.to_string();
                }
            }
        }
        let answered = status.serve(|rid| {
            let mut st = status_reply(daemons::SKELETON_ADAPTER, rid, started);
            st.n_inputs = 1;
            st.inputs[0] = frames_in.status();
            st.degraded = u32::from(frames_in.age().is_none_or(|a| a > Duration::from_secs(1)));
            st.errors = errors;
            st.reba = reba;
            st.last_error = fixed_text(&last_error);
            st
        });
        if let Err(e) = answered {
            errors += 1;
            last_error = e.to_string();
        }
    }
    Ok(())
}
