//! What the machine can hold: every size a user gives (states, joints, rows) is checked against
//! the memory it needs before anything is allocated, so that a large request is an error that
//! says so instead of an abort.

use anyhow::bail;

/// Bytes of one `armdyn::Data` for `nv` joints: about 2 KB of per-joint buffers, and with
/// `matrices` the nv × nv results it reserves on first use (M, C, the Cholesky factor) and a
/// `Derivatives` workspace's six (∂τ/∂q, ∂τ/∂q̇, ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹, ∂g/∂q).
pub fn data_bytes(nv: usize, matrices: bool) -> f64 {
    let n = nv as f64;
    let m = if matrices { 9.0 * 8.0 * n * n } else { 0.0 };
    m + 2048.0 * n
}

/// The memory available to this process (bytes): `MemAvailable` of /proc/meminfo, else 4 GiB.
pub fn available_bytes() -> f64 {
    let from_proc = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024.0)
    });
    from_proc.unwrap_or(4.0 * f64::from(1u32 << 30))
}

/// An error unless `bytes` fits in 90% of the available memory; `what` says what needs it.
pub fn ensure_fits(what: &str, bytes: f64) -> anyhow::Result<()> {
    let available = available_bytes();
    if bytes > 0.9 * available {
        bail!(
            "{what} needs about {}, but this machine has {} of memory available",
            human(bytes),
            human(available)
        );
    }
    Ok(())
}

/// A byte count as `12.3 GB`.
pub fn human(bytes: f64) -> String {
    match bytes {
        b if b >= 1e12 => format!("{:.1} TB", b / 1e12),
        b if b >= 1e9 => format!("{:.1} GB", b / 1e9),
        b if b >= 1e6 => format!("{:.1} MB", b / 1e6),
        b => format!("{:.0} kB", b / 1e3),
    }
}
