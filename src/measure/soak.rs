//! A soak: thousands of frames of an animation through one technique prepared once, with
//! the device's GPU objects, the process's resident memory and (where the caller counts
//! it) its live heap sampled as it runs, and every frame checked for GPU errors.
//!
//! A technique that moves must make nothing per frame that it does not free: after the
//! first frames, its GPU objects stay the same count and the process's memory stays flat.
//! [`Soak::check`] says so or names what grew.

use super::motion::Player;
use super::{Method, RowError};
use crate::memory::resident_bytes;
use gnomon_geometry::animation::Animation;
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{GpuContext, GpuObjects};
use std::time::Instant;

/// What the soak saw at one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoakSample {
    /// Frames rendered so far.
    pub frame: usize,
    /// The process's resident set, bytes (where the system reports it).
    pub resident_bytes: Option<u64>,
    /// Live heap bytes, where the caller counts them (a counting global allocator).
    pub heap_bytes: Option<usize>,
    /// The device's GPU objects.
    pub objects: GpuObjects,
}

/// A soak's samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Soak {
    /// Frames rendered.
    pub frames: usize,
    /// Wall time of the frames, seconds.
    pub seconds: f64,
    /// A sample after the first frame, then every `every` frames, and after the last.
    pub samples: Vec<SoakSample>,
}

impl Soak {
    /// The sample at or just after `frame` (the first where none is).
    #[must_use]
    pub fn at(&self, frame: usize) -> Option<&SoakSample> {
        self.samples
            .iter()
            .find(|s| s.frame >= frame)
            .or(self.samples.last())
    }

    /// Checks that from the sample at `from` to the last, the GPU objects did not change
    /// and the resident set and the heap grew by at most `tolerance` (0.05: 5%).
    ///
    /// # Errors
    /// What grew, by how much, between which frames.
    pub fn check(&self, from: usize, tolerance: f64) -> Result<(), String> {
        let (Some(start), Some(end)) = (self.at(from), self.samples.last()) else {
            return Err("no samples".into());
        };
        let mut problems = Vec::new();
        if start.objects != end.objects {
            problems.push(format!(
                "GPU objects at frame {}: {}; at frame {}: {}",
                start.frame, start.objects, end.frame, end.objects
            ));
        }
        let grew = |name: &str, a: Option<f64>, b: Option<f64>, problems: &mut Vec<String>| {
            if let (Some(a), Some(b)) = (a, b)
                && b > a * (1.0 + tolerance)
            {
                problems.push(format!(
                    "{name} grew {:.1}% from frame {} to frame {} ({:.1} MiB to {:.1} MiB)",
                    100.0 * (b / a - 1.0),
                    start.frame,
                    end.frame,
                    a / 1048576.0,
                    b / 1048576.0
                ));
            }
        };
        let f = |v: Option<u64>| v.map(|v| v as f64);
        grew(
            "resident memory",
            f(start.resident_bytes),
            f(end.resident_bytes),
            &mut problems,
        );
        let h = |v: Option<usize>| v.map(|v| v as f64);
        grew(
            "the heap",
            h(start.heap_bytes),
            h(end.heap_bytes),
            &mut problems,
        );
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }

    /// The relative growth of the resident set from the sample at `from` to the last.
    #[must_use]
    pub fn resident_growth(&self, from: usize) -> Option<f64> {
        let a = self.at(from)?.resident_bytes? as f64;
        let b = self.samples.last()?.resident_bytes? as f64;
        Some(b / a - 1.0)
    }

    /// The relative growth of the live heap from the sample at `from` to the last.
    #[must_use]
    pub fn heap_growth(&self, from: usize) -> Option<f64> {
        let a = self.at(from)?.heap_bytes? as f64;
        let b = self.samples.last()?.heap_bytes? as f64;
        Some(b / a - 1.0)
    }
}

/// Renders `frames` frames of `animation` on `rest` through `method`, prepared once, looping
/// the animation every `loop_frames` frames; samples every `every` frames (and after the
/// first and the last). `heap` reads the live heap where the caller counts it.
///
/// # Errors
/// An animation that does not play on the scene, a method that cannot be prepared, and
/// any GPU error of any frame (the device's uncaptured errors checked at each sample).
#[allow(clippy::too_many_arguments)]
pub fn soak(
    gpu: &GpuContext,
    rest: &Scene,
    animation: &Animation,
    view: Option<&str>,
    size: (u32, u32),
    method: &Method,
    frames: usize,
    loop_frames: usize,
    every: usize,
    heap: Option<&dyn Fn() -> usize>,
) -> Result<Soak, RowError> {
    let mut player = Player::new(rest, animation, view, size, method)?;
    let times = animation.frame_times(loop_frames.max(1));
    let mut samples = Vec::new();
    let started = Instant::now();
    for k in 0..frames {
        // The frame's clock keeps growing across loops, as a host's does.
        let clock = k as f32 * animation.duration / times.len() as f32;
        player
            .frame(gpu, times[k % times.len()], clock)
            .map_err(|e| RowError::Failed(format!("frame {k}: {e}")))?;
        let done = k + 1;
        if done == 1 || done.is_multiple_of(every.max(1)) || done == frames {
            gpu.check_health()
                .map_err(|e| RowError::Failed(format!("by frame {done}: {e}")))?;
            samples.push(SoakSample {
                frame: done,
                resident_bytes: resident_bytes(),
                heap_bytes: heap.map(|h| h()),
                objects: gpu.objects()?,
            });
        }
    }
    Ok(Soak {
        frames,
        seconds: started.elapsed().as_secs_f64(),
        samples,
    })
}
