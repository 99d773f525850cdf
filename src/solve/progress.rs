//! The run loop's progress bar and the path of the last good state.

use crate::io::snapshots::Snapshots;
use indicatif::{ProgressBar, ProgressStyle};

/// The newest state on disk: the checkpoint, else the last snapshot.
pub(super) fn last_good_state(dir: Option<&std::path::Path>, snaps: Option<&Snapshots>) -> String {
    let cp = dir
        .map(|d| d.join(super::checkpoint::FILE))
        .filter(|p| p.exists());
    cp.or_else(|| snaps.and_then(|s| s.last_path()))
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "none written (no output directory)".into())
}

pub(super) fn progress_bar(show: bool, end: f64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}% ETA {eta} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    tracing::info!(target: "runup::progress", end_time = end, "solving");
    bar
}
