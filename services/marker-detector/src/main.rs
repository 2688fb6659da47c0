//! `marker-detector`: object poses from AprilTags. `run` is the daemon; `detect` prints the tags of
//! one image; `calibrate` fits intrinsics to chessboard images; `extrinsics` finds the camera's pose
//! from the table's tags; `record` renders a recording of a scenario's table with ground truth;
//! `bench` measures detection and latency.

use std::path::PathBuf;

use anyhow::Result;
use assist_perception::apriltag::DetectorOptions;
use assist_perception::tracking::{FullSearch, SweepGrid, TrackingOptions};
use clap::{Parser, Subcommand, ValueEnum};
use marker_detector::sim_camera::SimCamera;
use marker_detector::source::Source;
use marker_detector::{bench, commands, CalibrationFiles};

/// `--full-search`: [`FullSearch`] without its parameters.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum SearchMode {
    InFrame,
    Background,
    Sweep,
}

impl SearchMode {
    /// The mode, with a grid of `cols` × `rows` tiles overlapping by `overlap_px` for the sweep.
    fn with(self, cols: usize, rows: usize, overlap_px: usize) -> FullSearch {
        match self {
            SearchMode::InFrame => FullSearch::InFrame,
            SearchMode::Background => FullSearch::Background,
            SearchMode::Sweep => FullSearch::Sweep(SweepGrid {
                cols,
                rows,
                overlap_px,
            }),
        }
    }
}

/// `--sweep-grid COLSxROWS`, each at least 1.
fn parse_grid(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--sweep-grid {s:?}: expected COLSxROWS with each at least 1, e.g. 4x3");
    let (c, r) = s.split_once('x').ok_or_else(bad)?;
    match (c.trim().parse(), r.trim().parse()) {
        (Ok(c @ 1..), Ok(r @ 1..)) => Ok((c, r)),
        _ => Err(bad()),
    }
}

#[derive(Parser)]
#[command(version, about = "Object poses from AprilTag markers")]
struct Cli {
    /// The calibration folder (camera.yml, tags.toml, camera_extrinsics.toml, objects, scenarios).
    #[arg(long, default_value = "calibration")]
    calibration: PathBuf,
    /// Quad decimation (1 = full resolution).
    #[arg(long, default_value_t = 2.0)]
    decimate: f32,
    /// Detector threads.
    #[arg(long, default_value_t = 1)]
    threads: i32,
    /// Gaussian blur before quad detection, px (0: none).
    #[arg(long, default_value_t = 0.0)]
    sigma: f32,
    /// Do not snap the decimated quads' edges to strong gradients.
    #[arg(long)]
    no_refine_edges: bool,
    /// Sharpening of the decoded tag image.
    #[arg(long, default_value_t = 0.25)]
    decode_sharpening: f64,
    /// Largest number of corrected bits accepted (0–3).
    #[arg(long, default_value_t = 2)]
    max_hamming: i32,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The daemon: frames from exactly one of `--images`, `--video`, `--device`, `--ros2`, `--simulate`;
    /// ObjectPoses out.
    Run {
        /// A PNG sequence folder (with `timestamps.txt`), replayed at its times.
        #[arg(long)]
        images: Option<PathBuf>,
        /// A video file (FFV1 is lossless).
        #[arg(long)]
        video: Option<PathBuf>,
        /// A ROS 2 image topic, as configured in this file (relative to the calibration folder,
        /// e.g. camera_ros2.toml): sensor_msgs/Image or CompressedImage.
        #[arg(long)]
        ros2: Option<PathBuf>,
        /// A V4L2 camera device, e.g. /dev/video0.
        #[arg(long)]
        device: Option<PathBuf>,
        /// The simulated camera over this scenario's table (for runs with the simulated robot:
        /// the objects it moves are rendered where it puts them).
        #[arg(long)]
        simulate: Option<String>,
        /// Frame rate of the simulated camera, Hz.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Replay without waiting for the timestamps.
        #[arg(long)]
        fast: bool,
        /// Start the sequence again at its end.
        #[arg(long = "loop")]
        repeat: bool,
        /// Intrinsics, relative to the calibration folder.
        #[arg(long, default_value = "camera.yml")]
        intrinsics: PathBuf,
        /// Tag map, relative to the calibration folder.
        #[arg(long, default_value = "tags.toml")]
        tags: PathBuf,
        /// Extrinsics (`t_table_camera`), relative to the calibration folder; `none` to rely on the
        /// table's tags in every frame.
        #[arg(long, default_value = "camera_extrinsics.toml")]
        extrinsics: String,
        /// Tracking: with `--full-search in-frame` or `background`, a full-frame search at least
        /// every this many frames (and whenever a tag is lost), the frames between searched only
        /// around the last tags; 1 searches every frame whole (in every mode).
        #[arg(long, default_value_t = TrackingOptions::default().full_frame_every)]
        full_frame_every: u32,
        /// How tracking finds new and lost tags: one tile of a grid per frame (`sweep`), full-frame
        /// searches in the frame (`in-frame`), or on their own thread (`background`: no frame
        /// waits for one; a lost or new tag is missing for the frames the search takes).
        #[arg(long, value_enum, default_value_t = SearchMode::Sweep)]
        full_search: SearchMode,
        /// The sweep's grid, columns x rows.
        #[arg(long, default_value = "4x3", value_parser = parse_grid)]
        sweep_grid: (usize, usize),
        /// Overlap of the sweep's tiles, px: the largest tag (corner box side) a tile contains whole.
        #[arg(long, default_value_t = SweepGrid::default().overlap_px)]
        sweep_overlap_px: usize,
        /// Processed frames shared as JPEG with their tags on `assist/camera_image` (the live view,
        /// recordings), at most this many per second; 0: none.
        #[arg(long, default_value_t = 5.0)]
        image_rate_hz: f64,
        /// Their JPEG quality, 0–100.
        #[arg(long, default_value_t = 80)]
        jpeg_quality: i32,
    },
    /// Detects the tags of one image: one line (or JSON object) per tag.
    Detect {
        /// The image.
        #[arg(long)]
        image: PathBuf,
        /// JSON lines: id, corners [[x,y]×4 in libapriltag order], center; with intrinsics R
        /// (row-major) and t (m).
        #[arg(long)]
        json: bool,
        /// fx,fy,cx,cy in px, for the per-tag pose.
        #[arg(long)]
        intrinsics: Option<String>,
        /// Tag size (black square edge), m, for the per-tag pose.
        #[arg(long)]
        tag_size_m: Option<f64>,
    },
    /// Fits intrinsics to chessboard images and writes them as OpenCV FileStorage YAML.
    Calibrate {
        /// Inner corners, columns x rows (e.g. 9x6).
        #[arg(long, default_value = "9x6")]
        board: String,
        /// Square edge, m.
        #[arg(long, default_value_t = 0.025)]
        square_m: f64,
        /// Output YAML.
        #[arg(long)]
        out: PathBuf,
        /// The images.
        images: Vec<PathBuf>,
    },
    /// The camera's pose in the table frame from one image of the table's tags.
    Extrinsics {
        /// The image.
        #[arg(long)]
        image: PathBuf,
        /// Output TOML (e.g. calibration/camera_extrinsics.toml).
        #[arg(long)]
        out: PathBuf,
    },
    /// Renders a recording of a scenario's table (PNG sequence, timestamps, ground truth).
    Record {
        /// Scenario whose objects are drawn.
        #[arg(long, default_value = "linear_pour")]
        scenario: String,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Frames.
        #[arg(long, default_value_t = 90)]
        frames: usize,
        /// Frame rate, Hz.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// A move: OBJECT:x,y,yaw_deg@start_s+duration_s (e.g. glass:-0.05,0.05,25@1+1).
        #[arg(long = "move")]
        moves: Vec<String>,
    },
    /// Detection time (1 and 2 threads) and frame-to-message latency; writes perception.{json,md}.
    Bench {
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// A PNG recording to time on (default: 60 frames rendered here, `bench::BENCH_MOTION`).
        #[arg(long)]
        images: Option<PathBuf>,
        /// pupil-apriltags' timing on the same frames (`scripts/pupil/bench_pupil.py`).
        #[arg(long)]
        pupil_json: Option<PathBuf>,
    },
}

/// libapriltag's options of the command line.
fn detector_options(cli: &Cli) -> DetectorOptions {
    DetectorOptions {
        decimate: cli.decimate,
        threads: cli.threads,
        sigma: cli.sigma,
        refine_edges: !cli.no_refine_edges,
        decode_sharpening: cli.decode_sharpening,
        max_hamming: cli.max_hamming.clamp(0, 3),
    }
}

fn main() -> Result<()> {
    assist_ipc::logging::init();
    let cli = Cli::parse();
    let options = detector_options(&cli);
    match cli.command {
        Command::Run {
            images,
            video,
            device,
            ros2,
            simulate,
            fps,
            fast,
            repeat,
            intrinsics,
            tags,
            extrinsics,
            full_frame_every,
            full_search,
            sweep_grid: (cols, rows),
            sweep_overlap_px,
            image_rate_hz,
            jpeg_quality,
        } => {
            let tracking = TrackingOptions {
                full_frame_every,
                search: full_search.with(cols, rows, sweep_overlap_px),
                ..TrackingOptions::default()
            };
            let source = match (images, video, device, ros2, simulate) {
                (Some(d), None, None, None, None) => Source::images(d, fast, repeat)?,
                (None, Some(v), None, None, None) => Source::video(v),
                (None, None, Some(d), None, None) => Source::device(d)?,
                (None, None, None, Some(c), None) => Source::ros2(&cli.calibration.join(c))?,
                (None, None, None, None, Some(s)) => {
                    Source::Simulated(Box::new(SimCamera::new(&cli.calibration, &s, fps)?))
                }
                _ => anyhow::bail!(
                    "give exactly one of --images DIR, --video FILE, --device PATH, --ros2 CONFIG, --simulate SCENARIO"
                ),
            };
            let files = CalibrationFiles {
                intrinsics,
                tags,
                extrinsics: (extrinsics != "none").then(|| PathBuf::from(extrinsics)),
            };
            let images = marker_detector::ImageOptions {
                rate_hz: image_rate_hz,
                jpeg_quality,
            };
            marker_detector::run(&cli.calibration, &files, source, options, Some(tracking), images)
        }
        Command::Detect {
            image,
            json,
            intrinsics,
            tag_size_m,
        } => commands::detect(&image, json, intrinsics.as_deref(), tag_size_m, &options),
        Command::Calibrate {
            board,
            square_m,
            out,
            images,
        } => commands::calibrate(&board, square_m, &out, &images),
        Command::Extrinsics { image, out } => commands::extrinsics(&cli.calibration, &image, &out, &options),
        Command::Record {
            scenario,
            out,
            frames,
            fps,
            moves,
        } => commands::record(&cli.calibration, &scenario, &out, frames, fps, &moves),
        Command::Bench {
            out,
            images,
            pupil_json,
        } => bench::run(&cli.calibration, &out, images.as_deref(), pupil_json.as_deref()),
    }
}
