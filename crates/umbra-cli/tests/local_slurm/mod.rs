//! A one-machine Slurm cluster for tests: a fresh munge key, `munged`, `slurmctld` and
//! `slurmd` on the local host (Debian's `munge` and `slurm-wlm`), each in the foreground as a
//! child process, with every file (configuration, state, spool, logs, socket) in a temporary
//! directory and free TCP ports, so that it touches nothing of the machine's own. Dropping the
//! [`Cluster`] cancels its jobs and stops every daemon it started by its process id (SIGTERM,
//! then SIGKILL), also when the test fails.
//!
//! `slurm.conf` uses `ProctrackType=proctrack/linuxproc` and `TaskPlugin=task/none` (no cgroups,
//! as in a container), one node `localhost` with 4 CPUs, one partition.

use std::fs;
use std::io::Read;
use std::net::TcpListener;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A running local cluster.
pub struct Cluster {
    pub dir: tempfile::TempDir,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
}

/// A TCP port that is free now.
fn free_port() -> std::io::Result<u16> {
    Ok(TcpListener::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// Waits up to `secs` for `ready`, checking every 100 ms.
pub fn wait_for(secs: f64, mut ready: impl FnMut() -> bool) -> bool {
    let t = Instant::now();
    while t.elapsed().as_secs_f64() < secs {
        if ready() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    ready()
}

impl Cluster {
    /// Starts munged, slurmctld and slurmd, and waits until the node is idle.
    pub fn start() -> Result<Cluster, String> {
        let dir = tempfile::Builder::new()
            .prefix("slurm")
            .tempdir()
            .map_err(|e| e.to_string())?;
        let mut c = Cluster {
            conf: dir.path().join("slurm.conf"),
            dir,
            daemons: Vec::new(),
        };
        c.start_daemons()?;
        Ok(c)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn spawn(&mut self, name: &'static str, cmd: &mut Command) -> Result<(), String> {
        let log = fs::File::create(self.path(&format!("log/{name}.out"))).map_err(|e| e.to_string())?;
        let err = log.try_clone().map_err(|e| e.to_string())?;
        let child = cmd
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err)
            .spawn()
            .map_err(|e| format!("cannot start {name}: {e}"))?;
        self.daemons.push((name, child));
        Ok(())
    }

    /// The end of a daemon's log, for error messages.
    pub fn log(&self, name: &str) -> String {
        let text = fs::read_to_string(self.path(&format!("log/{name}.out"))).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        lines[lines.len().saturating_sub(8)..].join("\n")
    }

    fn start_daemons(&mut self) -> Result<(), String> {
        let io = |e: std::io::Error| e.to_string();
        for d in ["munge", "state", "spool", "log"] {
            fs::create_dir(self.path(d)).map_err(io)?;
        }
        let key = self.path("munge/munge.key");
        let mut bytes = vec![0u8; 1024];
        fs::File::open("/dev/urandom")
            .and_then(|mut f| f.read_exact(&mut bytes))
            .map_err(io)?;
        fs::write(&key, &bytes).map_err(io)?;
        fs::set_permissions(&key, fs::Permissions::from_mode(0o400)).map_err(io)?;
        let socket = self.path("munge/socket");
        let munged = self.path("munge/munged");
        self.spawn(
            "munged",
            Command::new("munged")
                .args(["--foreground", "--force"])
                .arg(format!("--socket={}", socket.display()))
                .arg(format!("--key-file={}", key.display()))
                .arg(format!("--log-file={}.log", munged.display()))
                .arg(format!("--pid-file={}.pid", munged.display()))
                .arg(format!("--seed-file={}.seed", munged.display())),
        )?;
        if !wait_for(10.0, || socket.exists()) {
            return Err(format!("munged did not start: {}", self.log("munged")));
        }
        let (ctld, slurmd) = (free_port().map_err(io)?, free_port().map_err(io)?);
        let d = self.dir.path().display().to_string();
        let conf = format!(
            "ClusterName=umbratest\nSlurmctldHost=localhost\nSlurmctldPort={ctld}\nSlurmdPort={slurmd}\n\
             SlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\nCredType=cred/munge\n\
             AuthInfo=socket={}\nStateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
             SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
             SlurmctldLogFile={d}/log/slurmctld.log\nSlurmdLogFile={d}/log/slurmd.log\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
             JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n\
             SchedulerType=sched/builtin\nSelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n\
             MpiDefault=none\nReturnToService=2\nSlurmdParameters=config_overrides\nMinJobAge=600\n\
             NodeName=localhost NodeAddr=127.0.0.1 CPUs=4 RealMemory=1000 State=UNKNOWN\n\
             PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n",
            socket.display()
        );
        fs::write(&self.conf, conf).map_err(io)?;
        let conf = self.conf.clone();
        self.spawn(
            "slurmctld",
            Command::new("slurmctld").arg("-D").arg("-i").arg("-f").arg(&conf),
        )?;
        self.spawn(
            "slurmd",
            Command::new("slurmd")
                .arg("-D")
                .arg("-f")
                .arg(&conf)
                .args(["-N", "localhost"]),
        )?;
        let idle = wait_for(30.0, || {
            let o = self.run("sinfo", &["-h", "-o", "%T"]);
            o.status.success() && String::from_utf8_lossy(&o.stdout).trim() == "idle"
        });
        if !idle {
            return Err(format!(
                "the node did not come up: slurmctld: {}\nslurmd: {}",
                self.log("slurmctld"),
                self.log("slurmd")
            ));
        }
        Ok(())
    }

    /// A Slurm client command (`sbatch`, `squeue`...) for this cluster, in `cwd`.
    pub fn command(&self, program: &str, cwd: &Path) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf).current_dir(cwd);
        c
    }

    /// Runs a client command in the cluster's directory.
    pub fn run(&self, program: &str, args: &[&str]) -> Output {
        self.command(program, self.dir.path())
            .args(args)
            .output()
            .unwrap_or_else(|e| panic!("cannot run {program}: {e}"))
    }

    /// A job's (or array task's, `ID_K`) state, from `scontrol show job`: `COMPLETED`,
    /// `PENDING`...
    pub fn state(&self, job: &str) -> String {
        let o = self.run("scontrol", &["show", "job", job]);
        let text = String::from_utf8_lossy(&o.stdout);
        text.split_whitespace()
            .find_map(|w| w.strip_prefix("JobState="))
            .unwrap_or("UNKNOWN")
            .to_string()
    }

    /// Why a pending job waits (`squeue %r`: `Dependency`, `DependencyNeverSatisfied`).
    pub fn reason(&self, job: &str) -> String {
        let o = self.run("squeue", &["-h", "-j", job, "-o", "%r"]);
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    }

    /// Waits until no job is running or could still run; false after `secs`.
    pub fn wait_idle(&self, secs: f64) -> bool {
        wait_for(secs, || {
            let o = self.run("squeue", &["-h", "-o", "%T %r"]);
            let text = String::from_utf8_lossy(&o.stdout);
            o.status.success() && text.lines().all(|l| l.ends_with("DependencyNeverSatisfied"))
        })
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if self.daemons.len() == 3 {
            let _ = self
                .command("scancel", self.dir.path())
                .arg("--user=root")
                .output();
        }
        // Stop them by pid, newest first: SIGTERM, then SIGKILL after 5 s.
        for (_, child) in self.daemons.iter_mut().rev() {
            let pid = child.id().to_string();
            let _ = Command::new("kill").args(["-TERM", &pid]).status();
            let stopped = wait_for(5.0, || matches!(child.try_wait(), Ok(Some(_))));
            if !stopped {
                let _ = child.kill();
                let _ = child.wait();
            }
        }
    }
}
