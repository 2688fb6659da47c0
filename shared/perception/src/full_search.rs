//! A full-frame tag search on its own thread, so that no frame waits for it: the frame is copied
//! into a buffer the thread owns for the search (the buffer comes back with the result and is
//! reused), one search at a time.

use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::thread::JoinHandle;

use crate::apriltag::{Detection, Detector, DetectorOptions};
use crate::camera::GrayImage;

/// The search thread and its channels.
pub struct BackgroundSearch {
    jobs: Option<Sender<GrayImage>>,
    done: Receiver<(GrayImage, Vec<Detection>)>,
    spare: Option<GrayImage>,
    in_flight: bool,
    thread: Option<JoinHandle<()>>,
}

impl BackgroundSearch {
    /// Starts the thread with its own detector of `options`.
    pub fn spawn(options: &DetectorOptions) -> Self {
        let (jobs, inbox) = mpsc::channel::<GrayImage>();
        let (outbox, done) = mpsc::channel();
        let options = *options;
        let thread = std::thread::Builder::new()
            .name("tag-search".into())
            .spawn(move || {
                let mut detector = Detector::new(&options);
                while let Ok(image) = inbox.recv() {
                    let found = detector.detect_image(&image);
                    if outbox.send((image, found)).is_err() {
                        return;
                    }
                }
            })
            .expect("spawning the tag search thread");
        Self {
            jobs: Some(jobs),
            done,
            spare: None,
            in_flight: false,
            thread: Some(thread),
        }
    }

    /// Whether a search is under way.
    pub fn in_flight(&self) -> bool {
        self.in_flight
    }

    /// Starts a search of (a copy of) `image` unless one is under way; whether it started.
    pub fn submit(&mut self, image: &GrayImage) -> bool {
        if self.in_flight {
            return false;
        }
        let mut copy = self.spare.take().unwrap_or_else(|| GrayImage {
            width: 0,
            height: 0,
            data: Vec::new(),
        });
        copy.width = image.width;
        copy.height = image.height;
        copy.data.clear();
        copy.data.extend_from_slice(&image.data);
        self.in_flight = self.jobs.as_ref().is_some_and(|j| j.send(copy).is_ok());
        self.in_flight
    }

    /// The tags of the finished search, if it has finished (without blocking).
    pub fn poll(&mut self) -> Option<Vec<Detection>> {
        match self.done.try_recv() {
            Ok((buffer, found)) => {
                self.spare = Some(buffer);
                self.in_flight = false;
                Some(found)
            }
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                self.in_flight = false;
                None
            }
        }
    }
}

impl Drop for BackgroundSearch {
    fn drop(&mut self) {
        // Closing the job channel ends the thread after its current search.
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
