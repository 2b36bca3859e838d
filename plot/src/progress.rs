//! The one progress-bar style of every long job (box pools, farm cases, training, studies):
//! `<what> [bar] pos/len [elapsed < eta] message`, on stderr, hidden when it is not a
//! terminal (indicatif's default), so logs of background jobs stay clean.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps labelled `what`.
pub fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    // The template is a constant apart from `what`, which is escaped, so it always parses.
    let what = what.replace('{', "{{").replace('}', "}}");
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{what} {{bar:30}} {{pos}}/{{len}} [{{elapsed}} < {{eta}}] {{msg}}"
    )) {
        pb.set_style(style);
    }
    pb
}
