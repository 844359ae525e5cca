//! `[compare.slurm]`: the site settings of a sweep run through Slurm (partition, account, time
//! limit, cpus, memory, extra `#SBATCH` lines) and their validation.
//!
//! ```toml
//! [compare.slurm]
//! partition = "cpu"
//! account = "lab42"
//! time = "4:00:00"             # per cell
//! mem = "4G"
//! extra_sbatch = ["--qos=normal"]
//! ```

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::PluginError;

/// Options `rsa compare` sets itself; an `extra_sbatch` line may not set them.
const RESERVED: [&str; 8] = [
    "--array",
    "--dependency",
    "--output",
    "--error",
    "--job-name",
    "--kill-on-invalid-dep",
    "--parsable",
    "--wrap",
];
/// Short forms of [`RESERVED`] options.
const RESERVED_SHORT: [&str; 5] = ["-a", "-d", "-o", "-e", "-J"];

/// Scheduler settings of a Slurm sweep. Every field is optional; unset ones are left to the
/// site's defaults (the partition's time limit, memory per cpu, ...).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlurmConfig {
    /// Partition (`--partition`; several comma-separated) (default: the cluster's default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub partition: Option<String>,
    /// Account charged (`--account`) (default: the user's default account).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub account: Option<String>,
    /// Time limit of one cell (`--time`: `MM`, `MM:SS`, `HH:MM:SS`, `D-HH`, `D-HH:MM`,
    /// `D-HH:MM:SS`, `UNLIMITED`) (default: the partition's limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// Cpus per cell (`--cpus-per-task`); 0 = the runs' `threads` (default: 0).
    pub cpus_per_task: usize,
    /// Memory per cell (`--mem`: an integer with an optional K, M, G or T suffix; default: the
    /// site's default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mem: Option<String>,
    /// Cells running at once (the array's `%N` throttle); 0 = no limit (default: 0).
    pub max_parallel: usize,
    /// Time limit of the aggregation job (same format as `time`) (default: `"0:30:00"`).
    pub aggregate_time: String,
    /// More `#SBATCH` options for both jobs, one per entry, e.g. `"--qos=short"` (default: none).
    /// The options `rsa compare` sets itself (`--array`, `--dependency`, `--output`, ...) are refused.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub extra_sbatch: Vec<String>,
    /// The `rsa` binary the batch scripts run, on the compute nodes' filesystem (default: the
    /// running `rsa`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rsa: Option<PathBuf>,
}

impl Default for SlurmConfig {
    fn default() -> Self {
        Self {
            partition: None,
            account: None,
            time: None,
            cpus_per_task: 0,
            mem: None,
            max_parallel: 0,
            aggregate_time: "0:30:00".into(),
            extra_sbatch: vec![],
            rsa: None,
        }
    }
}

impl SlurmConfig {
    /// Checks every field; errors name the field (`compare.slurm.<field>`) and the allowed values.
    pub fn validate(&self) -> Result<(), PluginError> {
        let field = |f: &str| format!("compare.slurm.{f}");
        if let Some(p) = &self.partition {
            check_name(&field("partition"), p, "a partition name")?;
        }
        if let Some(a) = &self.account {
            check_name(&field("account"), a, "an account name")?;
        }
        if let Some(t) = &self.time {
            check_time(&field("time"), t)?;
        }
        check_time(&field("aggregate_time"), &self.aggregate_time)?;
        if let Some(m) = &self.mem {
            check_mem(&field("mem"), m)?;
        }
        for (i, line) in self.extra_sbatch.iter().enumerate() {
            check_extra(&format!("{}[{i}]", field("extra_sbatch")), line)?;
        }
        if let Some(r) = &self.rsa
            && (r.as_os_str().is_empty() || r.to_str().is_none_or(|s| s.contains(['\n', '\0'])))
        {
            return Err(PluginError::invalid(field("rsa"), r.display(), "a path to the rsa binary"));
        }
        Ok(())
    }

    /// The `extra_sbatch` options without a leading `#SBATCH`, trimmed.
    pub fn extra_options(&self) -> Vec<String> {
        self.extra_sbatch.iter().map(|l| strip_sbatch(l).to_string()).collect()
    }
}

fn strip_sbatch(line: &str) -> &str {
    let l = line.trim();
    l.strip_prefix("#SBATCH").map_or(l, str::trim)
}

/// Partition and account names: letters, digits and `_ . , - + @` (no spaces, quotes or newlines:
/// the value goes into an `#SBATCH` line).
fn check_name(field: &str, v: &str, what: &str) -> Result<(), PluginError> {
    let ok = !v.is_empty() && v.chars().all(|c| c.is_ascii_alphanumeric() || "_.,-+@".contains(c));
    if ok {
        Ok(())
    } else {
        Err(PluginError::invalid(
            field,
            format!("\"{v}\""),
            format!("{what}: letters, digits and _ . , - + @ (comma-separated for several)"),
        ))
    }
}

/// A Slurm time limit: `MM`, `MM:SS`, `HH:MM:SS`, `D-HH`, `D-HH:MM`, `D-HH:MM:SS`, or
/// `UNLIMITED` / `INFINITE`.
fn check_time(field: &str, v: &str) -> Result<(), PluginError> {
    let digits = |s: &str| !s.is_empty() && s.len() <= 6 && s.bytes().all(|b| b.is_ascii_digit());
    let ok = match v.split_once('-') {
        _ if v.eq_ignore_ascii_case("unlimited") || v.eq_ignore_ascii_case("infinite") => true,
        Some((days, rest)) => {
            digits(days) && {
                let parts: Vec<&str> = rest.split(':').collect();
                parts.len() <= 3 && parts.iter().all(|p| digits(p))
            }
        }
        None => {
            let parts: Vec<&str> = v.split(':').collect();
            parts.len() <= 3 && parts.iter().all(|p| digits(p))
        }
    };
    if ok {
        Ok(())
    } else {
        Err(PluginError::invalid(
            field,
            format!("\"{v}\""),
            "a Slurm time limit: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS or UNLIMITED",
        ))
    }
}

/// `--mem`: an integer with an optional K, M, G or T suffix.
fn check_mem(field: &str, v: &str) -> Result<(), PluginError> {
    let num = v.strip_suffix(['K', 'M', 'G', 'T', 'k', 'm', 'g', 't']).unwrap_or(v);
    if !num.is_empty() && num.len() <= 12 && num.bytes().all(|b| b.is_ascii_digit()) {
        Ok(())
    } else {
        Err(PluginError::invalid(
            field,
            format!("\"{v}\""),
            "memory per cell: an integer with an optional K, M, G or T suffix, e.g. \"4G\"",
        ))
    }
}

/// One extra `#SBATCH` option: starts with `-`, one line, not an option `rsa compare` sets.
fn check_extra(field: &str, line: &str) -> Result<(), PluginError> {
    let opt = strip_sbatch(line);
    if !opt.starts_with('-') || opt.contains(['\n', '\r', '\0']) {
        return Err(PluginError::invalid(
            field,
            format!("{line:?}"),
            "one sbatch option on one line, e.g. \"--qos=short\" (a leading #SBATCH is optional)",
        ));
    }
    let name = opt.split(['=', ' ', '\t']).next().unwrap_or(opt);
    let reserved = if name.starts_with("--") {
        RESERVED.contains(&name)
    } else {
        RESERVED_SHORT.iter().any(|r| opt.starts_with(r))
    };
    if reserved {
        return Err(PluginError::invalid(
            field,
            format!("{line:?}"),
            format!(
                "an option rsa compare does not set itself (it sets {} and {})",
                RESERVED.join(", "),
                RESERVED_SHORT.join(", ")
            ),
        ));
    }
    Ok(())
}
