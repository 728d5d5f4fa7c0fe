//! Frame timing: a window of recent frames, summarised for benchmarks and the page's API.

use std::collections::VecDeque;

/// The last [`FrameStats::WINDOW`] frames' start times and CPU durations (milliseconds, from
/// any monotonic clock: `performance.now()` on the web).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// `(start, duration)` per frame, oldest first.
    frames: VecDeque<(f64, f64)>,
}

/// A summary of [`FrameStats`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSummary {
    /// Frames in the window.
    pub frames: usize,
    /// Mean CPU time per frame (the driver's update, planning, readouts, scene, upload,
    /// encode, submit, present), ms.
    pub cpu_mean_ms: f64,
    /// Median CPU time per frame, ms.
    pub cpu_median_ms: f64,
    /// 95th percentile of the CPU time, ms.
    pub cpu_p95_ms: f64,
    /// Longest CPU time, ms.
    pub cpu_max_ms: f64,
    /// Mean time between the starts of consecutive frames, ms (`NaN` with one frame). With
    /// continuous redraw this is the display's frame interval, or longer when frames are late.
    pub interval_mean_ms: f64,
    /// Frames per second from the mean interval (`NaN` with one frame).
    pub fps: f64,
}

impl FrameStats {
    /// Frames kept (two seconds at 60 fps).
    pub const WINDOW: usize = 120;

    /// Records a frame that started at `start_ms` and took `duration_ms`.
    pub fn record(&mut self, start_ms: f64, duration_ms: f64) {
        if self.frames.len() == Self::WINDOW {
            self.frames.pop_front();
        }
        self.frames.push_back((start_ms, duration_ms));
    }

    /// Forgets every frame (say, before a benchmark window).
    pub fn clear(&mut self) {
        self.frames.clear();
    }

    /// The summary of the window, `None` when empty.
    pub fn summary(&self) -> Option<FrameSummary> {
        let (&(first, _), &(last, _)) = (self.frames.front()?, self.frames.back()?);
        let n = self.frames.len();
        let mut cpu: Vec<f64> = self.frames.iter().map(|f| f.1).collect();
        cpu.sort_by(f64::total_cmp);
        let p95 = cpu[((n as f64 * 0.95).ceil() as usize).clamp(1, n) - 1];
        let interval = if n > 1 {
            (last - first) / (n - 1) as f64
        } else {
            f64::NAN
        };
        Some(FrameSummary {
            frames: n,
            cpu_mean_ms: cpu.iter().sum::<f64>() / n as f64,
            cpu_median_ms: cpu[(n - 1) / 2],
            cpu_p95_ms: p95,
            cpu_max_ms: cpu[n - 1],
            interval_mean_ms: interval,
            fps: 1000.0 / interval,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summarises_the_window() {
        let mut stats = FrameStats::default();
        assert_eq!(stats.summary(), None);
        stats.record(0.0, 2.0);
        let one = stats.summary().unwrap();
        assert_eq!((one.frames, one.cpu_mean_ms), (1, 2.0));
        assert!(one.fps.is_nan());
        for i in 1..200 {
            stats.record(f64::from(i) * 16.0, if i % 20 == 0 { 10.0 } else { 1.0 });
        }
        let s = stats.summary().unwrap();
        assert_eq!(s.frames, FrameStats::WINDOW);
        assert!((s.interval_mean_ms - 16.0).abs() < 1e-9);
        assert!((s.fps - 62.5).abs() < 1e-9);
        assert_eq!(s.cpu_max_ms, 10.0);
        assert_eq!(s.cpu_median_ms, 1.0);
        // 6 of 120 frames (5 %) took 10 ms: the 95th percentile (nearest rank) is still 1 ms.
        assert_eq!(s.cpu_p95_ms, 1.0);
        stats.clear();
        assert_eq!(stats.summary(), None);
    }
}
