//! The progress bar of a long command.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `total` trials (0: the length is set later).
pub fn trials(total: u64) -> ProgressBar {
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} trials ({eta} left)",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb
}
