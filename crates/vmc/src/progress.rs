//! The progress bar of a long command.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `total` trials.
pub fn trials(total: u64) -> ProgressBar {
    bar(total, "trials")
}

/// A bar of `total` steps counted in `unit` (0: the length grows later).
pub fn bar(total: u64, unit: &str) -> ProgressBar {
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}} left)"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb
}
