//! A real one-node Slurm cluster in a temporary directory, for tests: munged, slurmctld and
//! slurmd on free ports, stopped (TERM by pid file, then wait) when dropped. Needs root and the
//! Debian packages slurmctld, slurmd, slurm-client and munge (`make deps` installs them); without
//! them it fails, saying so. `SLURM_CONF` is set on the commands it makes, never globally.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One cluster at a time per test binary (each test starts its own).
pub static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

const PROGRAMS: [&str; 9] =
    ["munged", "mungekey", "runuser", "slurmctld", "slurmd", "sbatch", "sinfo", "scontrol", "scancel"];

/// A running cluster.
pub struct SlurmCluster {
    base: PathBuf,
    conf: PathBuf,
}

fn find(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin", "/usr/bin"].map(PathBuf::from))
        .map(|d| d.join(program))
        .find(|p| p.is_file())
}

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("Uid:")).map(|l| l.split_whitespace().nth(1) == Some("0"))
        })
        .unwrap_or(false)
}

fn run(c: &mut Command, what: &str) -> Output {
    let o = c.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        o.status.success(),
        "{what} failed ({}): {}{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// A port nobody listens on now (the OS's choice).
fn free_port() -> (TcpListener, u16) {
    let l = TcpListener::bind("0.0.0.0:0").expect("a free port");
    let port = l.local_addr().expect("its address").port();
    (l, port)
}

fn alive(pid: &str) -> bool {
    // A zombie (state Z) has exited; only its parent has yet to reap it.
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .is_ok_and(|s| s.rsplit(')').next().and_then(|r| r.split_whitespace().next()) != Some("Z"))
}

fn wait_for(what: &str, timeout: Duration, mut done: impl FnMut() -> bool) -> bool {
    let t = Instant::now();
    while t.elapsed() < timeout {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    eprintln!("timed out after {timeout:?} waiting for {what}");
    false
}

impl SlurmCluster {
    /// Starts a cluster under a fresh temporary directory named after `name`.
    pub fn start(name: &str) -> Self {
        let missing: Vec<&str> = PROGRAMS.iter().copied().filter(|p| find(p).is_none()).collect();
        assert!(
            missing.is_empty(),
            "the Slurm tests need a Slurm installation, and {} not found: `make deps` installs the \
             packages slurmctld slurmd slurm-client munge (apt-get install --no-install-recommends ...)",
            missing.join(", ")
        );
        assert!(is_root(), "the Slurm tests start slurmd, which needs root; run them as root");
        let base = std::env::temp_dir().join(format!("rsa_slurm_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        for d in ["munge", "state", "spool", "run", "log"] {
            std::fs::create_dir_all(base.join(d)).expect("cluster dirs");
        }
        let munge = base.join("munge");
        let key = munge.join("munge.key");
        let socket = munge.join("munge.socket");
        run(Command::new("mungekey").arg("--create").arg(format!("--keyfile={}", key.display())), "mungekey");
        // munged refuses a socket directory without execute permission for all (0700).
        run(Command::new("chown").arg("munge:munge").arg(&munge).arg(&key), "chown munge");
        run(Command::new("chmod").arg("0755").arg(&munge), "chmod munge dir");
        run(Command::new("chmod").arg("0400").arg(&key), "chmod munge key");
        run(
            Command::new("runuser").args(["-u", "munge", "--", "munged"]).args([
                format!("--key-file={}", key.display()),
                format!("--socket={}", socket.display()),
                format!("--pid-file={}", munge.join("munged.pid").display()),
                format!("--log-file={}", munge.join("munged.log").display()),
                format!("--seed-file={}", munge.join("munged.seed").display()),
            ]),
            "munged",
        );
        let cluster = Self { conf: base.join("slurm.conf"), base };
        assert!(
            wait_for("the munge socket", Duration::from_secs(10), || socket.exists()),
            "{}",
            cluster.logs()
        );
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname").expect("the host name");
        let host = host.trim().split('.').next().unwrap_or("localhost").to_string();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let ((l1, ctld), (l2, d)) = (free_port(), free_port());
        drop((l1, l2));
        std::fs::write(&cluster.conf, slurm_conf(&cluster.base, &host, cpus, ctld, d)).expect("slurm.conf");
        run(cluster.command("slurmctld").arg("-f").arg(&cluster.conf).arg("-c"), "slurmctld");
        run(cluster.command("slurmd").arg("-f").arg(&cluster.conf), "slurmd");
        let idle = wait_for("the node to be idle", Duration::from_secs(30), || {
            cluster
                .command("sinfo")
                .args(["-h", "-N", "-o", "%t"])
                .output()
                .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "idle")
        });
        assert!(idle, "the cluster did not come up\n{}", cluster.logs());
        cluster
    }

    /// `program` with `SLURM_CONF` pointing at this cluster.
    pub fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    /// The job's `JobState` (first record), or `None` once it is unknown.
    pub fn job_state(&self, id: &str) -> Option<String> {
        let o = self.command("scontrol").args(["-o", "show", "job", id]).output().ok()?;
        let out = String::from_utf8_lossy(&o.stdout);
        out.split_whitespace().find_map(|w| w.strip_prefix("JobState=")).map(str::to_string)
    }

    /// Waits until job `id` has ended and returns its final `scontrol` line.
    pub fn wait_ended(&self, id: &str, timeout: Duration) -> String {
        let ended = |s: &str| !matches!(s, "PENDING" | "RUNNING" | "COMPLETING" | "CONFIGURING" | "REQUEUED");
        let ok =
            wait_for(&format!("job {id} to end"), timeout, || self.job_state(id).is_some_and(|s| ended(&s)));
        let o = self.command("scontrol").args(["-o", "show", "job", id]).output().expect("scontrol");
        let line = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(ok, "job {id} did not end: {line}\n{}", self.logs());
        line
    }

    /// The daemons' logs, for a failure message.
    pub fn logs(&self) -> String {
        let mut s = String::new();
        for f in ["log/slurmctld.log", "log/slurmd.log", "munge/munged.log"] {
            let text = std::fs::read_to_string(self.base.join(f)).unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(15).collect();
            s.push_str(&format!("--- {f} (last lines)\n"));
            for l in tail.iter().rev() {
                s.push_str(l);
                s.push('\n');
            }
        }
        s
    }

    fn stop_daemon(pid_file: &Path) {
        let Ok(pid) = std::fs::read_to_string(pid_file) else { return };
        let pid = pid.trim().to_string();
        if pid.is_empty() || !alive(&pid) {
            return;
        }
        let _ = Command::new("kill").args(["-TERM", &pid]).status();
        if !wait_for(&format!("pid {pid} ({}) to exit", pid_file.display()), Duration::from_secs(10), || {
            !alive(&pid)
        }) {
            let _ = Command::new("kill").args(["-KILL", &pid]).status();
        }
    }
}

impl Drop for SlurmCluster {
    fn drop(&mut self) {
        // Jobs a failed test left behind, then the daemons: by pid file only, never by name.
        let _ = self.command("scancel").args(["--user", "root"]).output();
        Self::stop_daemon(&self.base.join("run/slurmd.pid"));
        Self::stop_daemon(&self.base.join("run/slurmctld.pid"));
        Self::stop_daemon(&self.base.join("munge/munged.pid"));
        if std::thread::panicking() {
            eprintln!("the cluster's files are kept in {}", self.base.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.base);
        }
    }
}

fn slurm_conf(base: &Path, host: &str, cpus: usize, ctld_port: u16, d_port: u16) -> String {
    let b = base.display();
    format!(
        "ClusterName=rsatest
SlurmctldHost={host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={b}/munge/munge.socket
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
StateSaveLocation={b}/state
SlurmdSpoolDir={b}/spool
SlurmctldPidFile={b}/run/slurmctld.pid
SlurmdPidFile={b}/run/slurmd.pid
SlurmctldLogFile={b}/log/slurmctld.log
SlurmdLogFile={b}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=bf_interval=1,sched_interval=1
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
MinJobAge=30
MaxArraySize=10001
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP
"
    )
}
