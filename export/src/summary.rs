//! Human-readable summary of a validated policy blob.

use std::fmt::Write;
use wakesteer_runtime::Policy;

/// Multi-line summary: settings, scaling, provenance, and each actor's layers.
pub fn summary(policy: &Policy<'_>, blob_len: usize) -> String {
    let h = policy.header();
    let p = &h.provenance;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "wakesteer policy blob v{} ({} bytes, CRC ok)",
        policy.format_version(),
        blob_len
    );
    let kind_note = if policy.format_version() == wakesteer_runtime::FORMAT_V1 {
        " (inferred: format v1)"
    } else {
        ""
    };
    let _ = writeln!(s, "  kind               {:?}{kind_note}", h.kind);
    let _ = writeln!(s, "  turbines in farm   {}", h.n_turbines);
    let _ = writeln!(s, "  control interval   {} s", h.control_interval_s);
    let _ = writeln!(s, "  action mode        {:?}", h.mode());
    let _ = writeln!(
        s,
        "  yaw range          [{}, {}] deg",
        h.yaw_min_deg, h.yaw_max_deg
    );
    let _ = writeln!(
        s,
        "  yaw rate limit     {} deg/s ({} deg per interval)",
        h.yaw_rate_deg_s,
        h.yaw_rate_deg_s * h.control_interval_s
    );
    let _ = writeln!(
        s,
        "  yaw dead band      {} deg{}",
        h.yaw_deadband_deg,
        if h.yaw_deadband_deg > 0.0 {
            ""
        } else {
            " (none)"
        }
    );
    let _ = writeln!(
        s,
        "  sliding window     {} steps ({} s)",
        h.window_len,
        h.window_len as f32 * h.control_interval_s
    );
    let names = ["ws", "mean ws", "wd", "mean wd", "yaw", "mean yaw"];
    for (n, r) in names.iter().zip(h.obs_ranges.iter()) {
        let _ = writeln!(s, "  scale {:<12} [{}, {}] -> [-1, 1]", n, r.lo, r.hi);
    }
    let _ = writeln!(
        s,
        "  valid ws           [{}, {}] m/s, |yaw| <= {} deg",
        h.ws_valid_min_ms, h.ws_valid_max_ms, h.yaw_valid_abs_max_deg
    );
    let source = p.source.name();
    let delta = p
        .delta_max_pct
        .map_or("none".to_string(), |d| format!("{d} %"));
    let _ = writeln!(
        s,
        "  provenance         {source}, seed {}, {} steps, delta_max {delta}, config 0x{:016x}",
        p.seed, p.train_steps, p.config_hash
    );
    for a in policy.actors() {
        let shape: Vec<String> =
            std::iter::once(a.layers.first().map_or(0, |l| l.inputs).to_string())
                .chain(
                    a.layers
                        .iter()
                        .map(|l| format!("{}({:?})", l.outputs, l.activation)),
                )
                .collect();
        let _ = writeln!(
            s,
            "  actor turbine {}    {}  [{} MACs]",
            a.turbine,
            shape.join("-"),
            a.mac_count()
        );
    }
    s
}
