//! A campaign on a real Slurm cluster of one node, brought up on this machine by the test:
//! `munged` with its own key and socket, `slurmctld` and `slurmd` with a configuration, ports,
//! state, spool, logs and pid files of their own in the test's scratch folder (no accounting
//! daemon), stopped by a guard whenever the test ends, failed or not.
//!
//! `scripts/slurm/submit.sh` submits the campaign as a job array of 4 shards and the merge job
//! that waits for them; the merged report must be the report of the same campaign flown in one
//! local folder, field for field but for wall times. Then the same campaign again, where one
//! shard's task is cancelled once it has written a result: the merge waits, the shard flies
//! again alone (`sbatch --array=I` of the same script) and the campaign completes with every run
//! once, into the same report.
//!
//! The runs are flown `--in-process`: it gives every run the real run's result (the campaign
//! test compares the two run by run), and 44 real runs twice, on a machine whose two cores are
//! busy with other work, would take the test past a few minutes. What this test checks is the
//! scheduler's side: the array, the shards' environment, the dependency, the merge, the rerun.
//!
//! Slurm and munge are Debian's packages `slurm-wlm` and `munge` (`.ci/run` installs them).

use auv_tests::campaign::{BASE, CAMPAIGN};
use auv_tests::{dir_events, terminate, wait_gone, wait_in_dir, Scratch};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const AUV: &str = env!("CARGO_BIN_EXE_auv");
const SCRIPTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/slurm");

/// The runs of [`CAMPAIGN`]: 22 encounters by two variants.
const RUNS: usize = 44;
const SHARDS: usize = 4;
/// How long the whole of one submission may take, on a busy machine.
const DEADLINE: Duration = Duration::from_secs(600);
/// How often the scheduler is asked.
const POLL: Duration = Duration::from_millis(200);

/// The programs the test needs, and the Debian package of each.
const PROGRAMS: [(&str, &str); 8] = [
    ("munged", "munge"),
    ("slurmctld", "slurm-wlm (slurmctld)"),
    ("slurmd", "slurm-wlm (slurmd)"),
    ("sbatch", "slurm-wlm (slurm-client)"),
    ("squeue", "slurm-wlm (slurm-client)"),
    ("scontrol", "slurm-wlm (slurm-client)"),
    ("scancel", "slurm-wlm (slurm-client)"),
    ("sinfo", "slurm-wlm (slurm-client)"),
];

/// Where `program` is: on PATH or in the system's sbin folders.
fn which(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin", "/usr/bin"].map(PathBuf::from))
        .map(|dir| dir.join(program))
        .find(|p| p.is_file())
}

/// Fails, naming the packages, when a program of Slurm's or munge's is missing.
fn require_slurm() {
    let missing: Vec<String> = PROGRAMS
        .iter()
        .filter(|(p, _)| which(p).is_none())
        .map(|(p, package)| format!("{p} (Debian package {package})"))
        .collect();
    assert!(
        missing.is_empty(),
        "Slurm is missing: {}; install them with \
         `apt-get install --no-install-recommends slurm-wlm munge`",
        missing.join(", ")
    );
}

/// The ids of the running processes whose name is one of Slurm's or munge's.
fn daemons_running() -> BTreeSet<(u32, String)> {
    let names = ["slurmctld", "slurmd", "slurmstepd", "munged"];
    std::fs::read_dir("/proc")
        .expect("/proc")
        .flatten()
        .filter_map(|e| {
            let pid: u32 = e.file_name().to_str()?.parse().ok()?;
            let comm = std::fs::read_to_string(e.path().join("comm")).ok()?;
            let comm = comm.trim().to_string();
            names.contains(&comm.as_str()).then_some((pid, comm))
        })
        .collect()
}

/// A free TCP port on the loopback (free when asked: nothing else here takes ports at random).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

/// A one-node Slurm cluster of the test's own; its Drop cancels its jobs and stops its daemons.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    /// Daemons by name, started last first.
    daemons: Vec<(&'static str, Child)>,
    /// Slurm's and munge's processes that were running before the test started its own.
    before: BTreeSet<(u32, String)>,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        require_slurm();
        let program = |p: &str| which(p).expect("found above");
        let mut cluster = Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
            daemons: Vec::new(),
            before: daemons_running(),
        };
        for sub in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(sub)).expect("folder");
        }
        // munged checks that its socket's folders are reachable by all and its key is its own.
        use std::os::unix::fs::PermissionsExt;
        for d in [dir.to_path_buf(), dir.join("munge")] {
            std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o755)).expect("mode");
        }
        let key = dir.join("munge/munge.key");
        let mut bytes = vec![0; 1024];
        {
            use std::io::Read;
            std::fs::File::open("/dev/urandom")
                .and_then(|mut f| f.read_exact(&mut bytes))
                .expect("/dev/urandom");
        }
        std::fs::write(&key, bytes).expect("munge key");
        std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o600)).expect("mode");
        let socket = dir.join("munge/munge.socket");
        let munge = |f: &str| format!("--{f}={}", dir.join("munge").join(f).display());
        cluster.spawn(
            "munged",
            Command::new(program("munged")).args([
                "--foreground".to_string(),
                // Past the checks of the scratch folder's parents, which the test does not own.
                "--force".to_string(),
                format!("--key-file={}", key.display()),
                format!("--socket={}", socket.display()),
                munge("pid-file"),
                munge("seed-file"),
                munge("log-file"),
            ]),
        );
        cluster.wait_for("munged's socket", |_| socket.exists());

        // This host, with its real CPUs and memory, as slurmd finds them.
        let found = Command::new(program("slurmd"))
            .arg("-C")
            .output()
            .expect("slurmd -C");
        let node = String::from_utf8_lossy(&found.stdout)
            .lines()
            .find(|l| l.starts_with("NodeName="))
            .unwrap_or_else(|| panic!("slurmd -C: {found:?}"))
            .to_string();
        let d = |sub: &str| dir.join(sub).display().to_string();
        let conf = format!(
            "ClusterName=auvtest\n\
             SlurmctldHost={host}(127.0.0.1)\n\
             SlurmctldPort={ctld}\n\
             SlurmdPort={slurmd}\n\
             SlurmUser=root\n\
             SlurmdUser=root\n\
             AuthType=auth/munge\n\
             CredType=cred/munge\n\
             AuthInfo=socket={socket}\n\
             StateSaveLocation={state}\n\
             SlurmdSpoolDir={spool}\n\
             SlurmctldPidFile={ctld_pid}\n\
             SlurmdPidFile={slurmd_pid}\n\
             SlurmctldLogFile={ctld_log}\n\
             SlurmdLogFile={slurmd_log}\n\
             ProctrackType=proctrack/linuxproc\n\
             TaskPlugin=task/none\n\
             JobAcctGatherType=jobacct_gather/none\n\
             AccountingStorageType=accounting_storage/none\n\
             JobCompType=jobcomp/none\n\
             SelectType=select/cons_tres\n\
             SelectTypeParameters=CR_CPU\n\
             MpiDefault=none\n\
             MailProg=/bin/true\n\
             ReturnToService=2\n\
             MinJobAge=3600\n\
             KillWait=5\n\
             {node} NodeAddr=127.0.0.1 State=UNKNOWN\n\
             PartitionName=auv Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
            host = node
                .split_whitespace()
                .next()
                .and_then(|n| n.strip_prefix("NodeName="))
                .expect("node name"),
            ctld = free_port(),
            slurmd = free_port(),
            socket = socket.display(),
            state = d("state"),
            spool = d("spool"),
            ctld_pid = d("slurmctld.pid"),
            slurmd_pid = d("slurmd.pid"),
            ctld_log = d("log/slurmctld.log"),
            slurmd_log = d("log/slurmd.log"),
        );
        std::fs::write(&cluster.conf, conf).expect("slurm.conf");
        let conf = cluster.conf.clone();
        for daemon in ["slurmctld", "slurmd"] {
            cluster.spawn(
                daemon,
                Command::new(program(daemon)).arg("-D").arg("-f").arg(&conf),
            );
        }
        cluster.wait_for("the node idle", |cluster| {
            cluster
                .output(cluster.command("sinfo").args(["-h", "-o", "%T"]))
                .is_some_and(|s| s.trim() == "idle")
        });
        cluster
    }

    /// Starts `name` in the foreground, its output into the log folder.
    fn spawn(&mut self, name: &'static str, command: &mut Command) {
        let log = |ext: &str| {
            std::fs::File::create(self.dir.join("log").join(format!("{name}.{ext}")))
                .expect("log file")
        };
        let child = command
            .current_dir(&self.dir)
            .stdin(Stdio::null())
            .stdout(log("out"))
            .stderr(log("err"))
            .spawn()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        self.daemons.push((name, child));
    }

    /// Waits, polling, until `done` holds; panics with the daemons' logs past the deadline.
    fn wait_for(&mut self, what: &str, mut done: impl FnMut(&Cluster) -> bool) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while !done(self) {
            let ended = self
                .daemons
                .iter_mut()
                .find_map(|(name, child)| Some((*name, child.try_wait().ok()??)));
            if let Some((name, status)) = ended {
                panic!("{name} ended ({status}) before {what}:\n{}", self.logs());
            }
            assert!(
                Instant::now() < deadline,
                "no {what} after a minute:\n{}",
                self.logs()
            );
            std::thread::sleep(POLL);
        }
    }

    /// The daemons' logs.
    fn logs(&self) -> String {
        let mut text = String::new();
        for entry in std::fs::read_dir(self.dir.join("log"))
            .into_iter()
            .flatten()
        {
            let path = entry.expect("log").path();
            let log = std::fs::read_to_string(&path).unwrap_or_default();
            text += &format!("--- {}\n{log}\n", path.display());
        }
        text
    }

    /// A Slurm command for this cluster.
    fn command(&self, program: &str) -> Command {
        let mut command = Command::new(which(program).expect("checked at the start"));
        command.env("SLURM_CONF", &self.conf);
        command
    }

    /// The command's standard output when it succeeded.
    fn output(&self, command: &mut Command) -> Option<String> {
        let output = command.output().ok()?;
        output
            .status
            .success()
            .then(|| String::from_utf8_lossy(&output.stdout).into_owned())
    }

    /// Each task of job `job` (an array's every task) by `scontrol show job`: its state, exit
    /// code and output file.
    fn tasks(&self, job: &str) -> Vec<Task> {
        let text = self
            .output(self.command("scontrol").args(["show", "job", "-o", job]))
            .unwrap_or_default();
        text.lines()
            .filter(|l| l.starts_with("JobId="))
            .map(|line| {
                let field = |name: &str| {
                    line.split_whitespace()
                        .find_map(|f| f.strip_prefix(&format!("{name}=")))
                        .unwrap_or_default()
                        .to_string()
                };
                Task {
                    array_task: field("ArrayTaskId").parse().ok(),
                    state: field("JobState"),
                    reason: field("Reason"),
                    exit: field("ExitCode"),
                    output: PathBuf::from(field("StdOut")),
                }
            })
            .collect()
    }

    /// Waits, asking the scheduler every [`POLL`], until `count` tasks of `job` have ended;
    /// returns them.
    fn wait_ended(&self, job: &str, count: usize) -> Vec<Task> {
        let deadline = Instant::now() + DEADLINE;
        loop {
            let tasks = self.tasks(job);
            if tasks.len() == count && tasks.iter().all(Task::ended) {
                return tasks;
            }
            assert!(
                Instant::now() < deadline,
                "job {job} not done after {DEADLINE:?}: {tasks:#?}\n{}",
                self.logs()
            );
            std::thread::sleep(POLL);
        }
    }

    /// Waits until the scheduler gives `reason` for job `job`.
    fn wait_reason(&self, job: &str, reason: &str) -> Task {
        let deadline = Instant::now() + DEADLINE;
        loop {
            let tasks = self.tasks(job);
            if let [task] = &tasks[..] {
                if task.reason == reason {
                    return task.clone();
                }
            }
            assert!(
                Instant::now() < deadline,
                "job {job} never {reason}: {tasks:#?}"
            );
            std::thread::sleep(POLL);
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Jobs first, so no job step outlives the daemons, then the daemons, last started first.
        if let Some(slurmctld) = self.daemons.iter_mut().find(|(n, _)| *n == "slurmctld") {
            if slurmctld.1.try_wait().is_ok_and(|s| s.is_none()) {
                let _ = self.command("scancel").args(["--user=root"]).output();
            }
        }
        let deadline = Instant::now() + Duration::from_secs(30);
        let steps = |before: &BTreeSet<(u32, String)>| -> Vec<u32> {
            daemons_running()
                .difference(before)
                .filter(|(_, n)| n == "slurmstepd")
                .map(|(p, _)| *p)
                .collect()
        };
        while !steps(&self.before).is_empty() && Instant::now() < deadline {
            std::thread::sleep(POLL);
        }
        for pid in steps(&self.before) {
            let _ = Command::new("kill")
                .args(["-KILL", &pid.to_string()])
                .status();
        }
        while let Some((_, mut child)) = self.daemons.pop() {
            terminate(child.id());
            if !wait_gone(child.id(), Duration::from_secs(20)) {
                let _ = child.kill();
            }
            let _ = child.wait();
        }
    }
}

/// One job, or one task of an array, as `scontrol` tells it.
#[derive(Debug, Clone)]
struct Task {
    array_task: Option<usize>,
    state: String,
    reason: String,
    exit: String,
    output: PathBuf,
}

impl Task {
    fn ended(&self) -> bool {
        !matches!(
            self.state.as_str(),
            "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING" | "SUSPENDED" | "REQUEUED"
        )
    }

    /// Completed with exit code 0, and nothing in its output says an error.
    fn assert_succeeded(&self) {
        let output = std::fs::read_to_string(&self.output)
            .unwrap_or_else(|e| panic!("{}: {e}", self.output.display()));
        assert_eq!(
            (self.state.as_str(), self.exit.as_str()),
            ("COMPLETED", "0:0"),
            "{self:?}: {output}"
        );
        let lower = output.to_lowercase();
        for word in ["error", "panicked", "warning", "refused", "cancelled"] {
            assert!(!lower.contains(word), "{self:?} says {word}: {output}");
        }
    }
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A campaign report without what the wall clock decided.
fn without_wall(mut report: Value) -> Value {
    let object = report.as_object_mut().expect("a report");
    object.remove("run_wall_s");
    for result in object["results"].as_array_mut().expect("results") {
        result.as_object_mut().expect("a result").remove("wall_s");
    }
    report
}

/// The run numbers of the results in a campaign folder.
fn result_indices(dir: &Path) -> Vec<usize> {
    let mut indices: Vec<usize> = std::fs::read_dir(dir.join("results"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .filter_map(|p| json(&p)["index"].as_u64().map(|k| k as usize))
        .collect();
    indices.sort_unstable();
    indices
}

/// `scripts/slurm/submit.sh campaign.toml OUT SHARDS --in-process`: the array's and the
/// merge's job ids.
fn submit(cluster: &Cluster, scratch: &Scratch, out: &str) -> (String, String) {
    let output = Command::new(Path::new(SCRIPTS).join("submit.sh"))
        .args(["campaign.toml", out, &SHARDS.to_string(), "--in-process"])
        .env("SLURM_CONF", &cluster.conf)
        .env("AUV", AUV)
        .current_dir(&scratch.path)
        .output()
        .expect("submit.sh");
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "submit.sh: {text}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let id = |label: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(label))
            .map(|id| id.trim().to_string())
            .unwrap_or_else(|| panic!("submit.sh names no {label}: {text}"))
    };
    (id("campaign array job:"), id("merge job:"))
}

/// The array's tasks, checked: one per shard, each completed without an error, having flown
/// its shard's runs.
fn check_array(tasks: &[Task]) {
    let ids: BTreeSet<usize> = tasks.iter().filter_map(|t| t.array_task).collect();
    assert_eq!(ids, (0..SHARDS).collect(), "{tasks:#?}");
    for task in tasks {
        task.assert_succeeded();
        let output = std::fs::read_to_string(&task.output).expect("output");
        let shard = format!("shard {}/{SHARDS}", task.array_task.expect("a task"));
        assert!(output.contains(&shard), "{task:?}: {output}");
    }
}

#[test]
fn a_campaign_flies_as_a_slurm_job_array_into_the_report_of_the_whole() {
    require_slurm();
    let scratch = Scratch::new("slurm");
    let started = Instant::now();
    scratch.write("base.toml", BASE);
    scratch.write("campaign.toml", CAMPAIGN);

    // The campaign flown here, in one folder: the report to compare with.
    let output = Command::new(AUV)
        .args([
            "campaign",
            "campaign.toml",
            "--out",
            "local",
            "--in-process",
        ])
        .current_dir(&scratch.path)
        .output()
        .expect("auv campaign");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let local = json(&scratch.path.join("local/report.json"));
    assert_eq!(local["runs"], RUNS);
    let expected = without_wall(local.clone());

    let cluster = Cluster::start(&scratch.path.join("slurm"));

    // The array and the merge, as submitted: the merge runs once every shard is done.
    let (array, merge) = submit(&cluster, &scratch, "cluster");
    check_array(&cluster.wait_ended(&array, SHARDS));
    let merged = cluster.wait_ended(&merge, 1);
    merged[0].assert_succeeded();
    let out = scratch.path.join("cluster");
    assert_eq!(
        result_indices(&out.join("shards")),
        (0..RUNS).collect::<Vec<_>>()
    );
    let report = json(&out.join("report/report.json"));
    assert_eq!(without_wall(report), expected);
    for failed in local["failed"].as_array().expect("failed") {
        let file = failed["launch_file"].as_str().expect("launch file");
        assert!(out.join("report").join(file).exists(), "{file}");
    }

    // Again, and shard `victim`'s task is cancelled once it has written a result.
    let victim = 2;
    let out = scratch.path.join("resumed");
    let shards = out.join("shards");
    let (array, merge) = submit(&cluster, &scratch, "resumed");
    let task = format!("{array}_{victim}");
    let mine = |dir: &Path| {
        result_indices(dir)
            .into_iter()
            .filter(|k| k % SHARDS == victim)
            .count()
    };
    assert!(
        wait_in_dir(
            &shards.join("results"),
            dir_events::CREATED | dir_events::MOVED_IN,
            DEADLINE,
            || mine(&shards) >= 1
        ),
        "shard {victim} wrote no result"
    );
    cluster
        .command("scancel")
        .arg(&task)
        .status()
        .expect("scancel");
    let tasks = cluster.wait_ended(&array, SHARDS);
    let cancelled = tasks
        .iter()
        .find(|t| t.array_task == Some(victim))
        .expect("the victim");
    assert_eq!(cancelled.state, "CANCELLED", "{tasks:#?}");
    let said = std::fs::read_to_string(&cancelled.output).expect("output");
    assert!(said.contains("CANCELLED"), "{said}");
    let flown = mine(&shards);
    assert!(
        flown < RUNS / SHARDS,
        "shard {victim} flew all its {flown} runs before it was cancelled"
    );
    for t in tasks.iter().filter(|t| t.array_task != Some(victim)) {
        t.assert_succeeded();
    }
    // The merge cannot start: one of the tasks it waits for failed.
    let pending = cluster.wait_reason(&merge, "DependencyNeverSatisfied");
    assert_eq!(pending.state, "PENDING");

    // The shard alone, by the same script, and the merge made to wait for it instead.
    let again = cluster
        .output(
            cluster
                .command("sbatch")
                .arg("--parsable")
                .arg(format!("--array={victim}"))
                .arg(format!("--output={}/again-%A_%a.out", out.display()))
                .arg(Path::new(SCRIPTS).join("campaign.sbatch"))
                .args(["campaign.toml", "resumed/shards", "--in-process"])
                .env("SHARDS", SHARDS.to_string())
                .env("AUV", AUV)
                .current_dir(&scratch.path),
        )
        .expect("sbatch of the shard");
    let again = again.trim().split(';').next().expect("job id").to_string();
    assert!(cluster
        .command("scontrol")
        .args(["update", &format!("JobId={merge}")])
        .arg(format!("Dependency=afterok:{again}"))
        .status()
        .expect("scontrol update")
        .success());
    let rerun = cluster.wait_ended(&again, 1);
    rerun[0].assert_succeeded();
    let text = std::fs::read_to_string(&rerun[0].output).expect("output");
    assert!(
        text.contains(&format!(
            "shard {victim}/{SHARDS}: {} runs, {flown} done already",
            RUNS / SHARDS
        )),
        "{text}"
    );
    cluster.wait_ended(&merge, 1)[0].assert_succeeded();
    assert_eq!(result_indices(&shards), (0..RUNS).collect::<Vec<_>>());
    let report = json(&out.join("report/report.json"));
    assert_eq!(without_wall(report), expected);

    // Every daemon the test started is stopped, and no job step is left.
    let before = cluster.before.clone();
    drop(cluster);
    let left: Vec<_> = daemons_running().difference(&before).cloned().collect();
    assert!(left.is_empty(), "left running: {left:?}");
    eprintln!("slurm test: {:?}", started.elapsed());
}
