use super::*;
use ipc_types::ProcessKind;

const BASE: &str = r#"[mission]
name = "t"
control_rate_hz = 50.0
time_limit_s = 100.0

[vehicle]
position_m = [0.0, 0.0, 50.0]
heading_deg = 0.0

[planner]
waypoints_m = [[0.0, 0.0, 50.0], [300.0, 0.0, 50.0]]
acceptance_radius_m = 10.0
vehicle_radius_m = 20.0
avoidance_radius_m = 150.0
max_pitch_cmd_deg = 45.0
algorithm = { kind = "vff", attract_magnitude = 1.0, track_magnitude = 0.5, repulse_magnitude = 3.0 }

[[obstacles]]
id = 1
position_m = [150.0, 0.0, 50.0]
radius_m = 60.0
"#;

/// Parses `BASE` with `edit` applied (`(from, to)` text replacements, or text appended when
/// `from` is empty) and compares the outcome: `Ok(())` or the (line, key, part of the message)
/// of the error.
fn check(edits: &[(&str, &str)], expected: Result<(), (usize, &str, &str)>) {
    let mut text = BASE.to_string();
    for (from, to) in edits {
        if from.is_empty() {
            text.push_str(to);
        } else {
            assert!(text.contains(from), "`{from}` not in the base text");
            text = text.replacen(from, to, 1);
        }
    }
    let got = LaunchFile::parse(Path::new("x.toml"), &text);
    match (got, expected) {
        (Ok(_), Ok(())) => {}
        (
            Err(LaunchError::Invalid {
                file,
                line,
                key,
                message,
            }),
            Err((l, k, m)),
        ) => {
            assert_eq!(file, PathBuf::from("x.toml"));
            assert_eq!((line, key.as_str()), (l, k), "{edits:?}: {message}");
            assert!(message.contains(m), "{edits:?}: `{message}` lacks `{m}`");
        }
        (got, expected) => panic!("{edits:?}: got {got:?}, expected {expected:?}"),
    }
}

#[test]
fn valid_files_parse() {
    check(&[], Ok(()));
    check(
        &[("", "\n[sonar]\nmodel = \"ideal\"\nrange_m = 200.0\n")],
        Ok(()),
    );
    check(&[("", "\n[plant]\nfin_limit_deg = 20.0\n")], Ok(()));
}

/// Every launch file the repository ships (`launch/`, `launch/encounters/`, the campaigns'
/// base) loads, planner configuration included; the refused examples of `launch/bad/` are the
/// bad-launch test's.
#[test]
fn every_shipped_launch_file_loads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    for dir in ["launch", "launch/encounters", "campaigns"] {
        for entry in std::fs::read_dir(root.join(dir)).expect("a launch folder") {
            let path = entry.expect("an entry").path();
            let is_launch = path.extension().is_some_and(|e| e == "toml")
                && (dir != "campaigns" || path.ends_with("encounter_base.toml"));
            if is_launch {
                files.push(path);
            }
        }
    }
    assert!(files.len() > 20, "only {} launch files found", files.len());
    for path in &files {
        let launch = LaunchFile::load(path).unwrap_or_else(|e| panic!("{e}"));
        launch
            .planner_config()
            .validate()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

#[test]
fn errors_name_line_and_key() {
    check(
        &[("time_limit_s = 100.0", "time_limit = 100.0")],
        Err((4, "mission.time_limit", "unknown field")),
    );
    check(
        &[("control_rate_hz = 50.0", "control_rate_hz = \"fast\"")],
        Err((3, "mission.control_rate_hz", "invalid type")),
    );
    check(
        &[("control_rate_hz = 50.0", "control_rate_hz = -5.0")],
        Err((3, "mission.control_rate_hz", "must be in")),
    );
    check(
        &[("control_rate_hz = 50.0", "control_rate_hz = nan")],
        Err((3, "mission.control_rate_hz", "finite")),
    );
    check(
        &[("time_limit_s = 100.0", "time_limit_s = 1e9")],
        Err((4, "mission.time_limit_s", "must be in")),
    );
    check(
        &[("name = \"t\"", "name = \"a b\"")],
        Err((2, "mission.name", "letters")),
    );
    check(
        &[("radius_m = 60.0", "radius_m = 0.0")],
        Err((21, "obstacles[0].radius_m", "must be in (0, 1000000]")),
    );
    // Beyond what the samples of a day's run could hold: refused here, not at run time.
    check(
        &[("radius_m = 60.0", "radius_m = 2.0e6")],
        Err((21, "obstacles[0].radius_m", "must be in (0, 1000000]")),
    );
    check(
        &[(
            "position_m = [150.0, 0.0, 50.0]",
            "position_m = [150.0, inf, 50.0]",
        )],
        Err((20, "obstacles[0].position_m[1]", "finite")),
    );
    check(
        &[(
            "",
            "\n[[obstacles]]\nid = 1\nposition_m = [1.0, 2.0, 3.0]\nradius_m = 5.0\n",
        )],
        Err((24, "obstacles[1].id", "used twice")),
    );
    check(
        &[("[vehicle]", "[vehicles]")],
        Err((6, "vehicles", "unknown field")),
    );
    check(
        &[("heading_deg = 0.0", "heading_deg = 0.0\npitch_deg = 95.0")],
        Err((9, "vehicle.pitch_deg", "inside")),
    );
    check(
        &[("", "\n[plant]\nfin_limit_deg = 80.0\n")],
        Err((24, "plant.fin_limit_deg", "beyond")),
    );
    check(
        &[("", "\n[sonar]\nmodel = \"ideal\"\nrange_m = -1.0\n")],
        Err((25, "sonar.range_m", "range_m")),
    );
    check(
        &[("[mission]\n", "[mission\n")],
        Err((1, "mission", "invalid table header")),
    );
    check(
        &[("id = 1", "id = -1")],
        Err((19, "obstacles[0].id", "invalid value")),
    );
    check(
        &[("[vehicle]", "[vehicles]  # a comment")],
        Err((6, "vehicles", "unknown field")),
    );
    check(
        &[("time_limit_s = 100.0\n", "")],
        Err((1, "mission.time_limit_s", "missing field")),
    );
    check(
        &[(
            "[300.0, 0.0, 50.0]]",
            "[300.0, 0.0, 50.0], [305.0, 0.0, 50.0]]",
        )],
        Err((11, "planner.waypoints_m[2]", "minimum turning radius")),
    );
    check(
        &[(
            "",
            "\n[[faults]]\nat_s = 1.0\nprocess = \"sonar\"\nkind = \"kill\"\nduration_s = nan\n",
        )],
        Err((27, "faults[0].duration_s", "finite")),
    );
}

#[test]
fn odd_text_never_panics() {
    // CRLF line ends and multi-byte characters around an error: still a line and a key.
    let text = BASE.replace('\n', "\r\n").replace(
        "name = \"t\"",
        "name = \"t\" # \u{e9}\u{e9}\r\nnom\u{e9} = 1",
    );
    match LaunchFile::parse(Path::new("z.toml"), &text) {
        Err(LaunchError::Invalid { line, key, .. }) => {
            assert_eq!((line, key.as_str()), (3, "mission.nom\u{e9}"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn capacity_is_enforced() {
    let extra: String = (2..=17)
        .map(|i| {
            format!("\n[[obstacles]]\nid = {i}\nposition_m = [1.0, 2.0, 3.0]\nradius_m = 5.0\n")
        })
        .collect();
    check(&[("", &extra)], Err((18, "obstacles", "at most 16")));
}

#[test]
fn missing_sections_are_named() {
    let without_planner: String = BASE
        .lines()
        .filter(|l| {
            !l.starts_with("waypoints")
                && !l.starts_with("acceptance")
                && !l.starts_with("vehicle_radius")
                && !l.starts_with("avoidance")
                && !l.starts_with("max_pitch")
                && !l.starts_with("algorithm")
                && *l != "[planner]"
        })
        .collect::<Vec<_>>()
        .join("\n");
    let got = LaunchFile::parse(Path::new("y.toml"), &without_planner);
    match got {
        Err(LaunchError::Invalid { message, .. }) => {
            assert!(message.contains("planner"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

/// A process and where it should run: CPUs, SCHED_FIFO priority, nice.
type Placement<'a> = (ProcessKind, &'a [usize], Option<i32>, Option<i32>);

/// `placed` for each process on `machine`.
fn check_placement(
    settings: &RealtimeSettings,
    machine: Machine,
    clock: ClockMode,
    want: &[Placement],
) {
    for (process, cpus, priority, nice) in want {
        let got = settings.placed(*process, &machine, clock);
        assert_eq!(
            (got.cpus.as_slice(), got.priority, got.nice),
            (*cpus, *priority, *nice),
            "{process:?} on {machine:?} in {clock:?}"
        );
    }
}

#[test]
fn the_control_loop_shares_a_cpu_and_the_observers_take_another() {
    use ProcessKind as P;
    let auto = RealtimeSettings::default();
    let off = RealtimeSettings {
        auto_placement: false,
        ..RealtimeSettings::default()
    };
    // The sonar's own table names its CPU.
    let own = RealtimeSettings {
        sonar: auv_os::OsOptions {
            cpus: vec![1],
            ..Default::default()
        },
        ..RealtimeSettings::default()
    };
    let two = |fifo| Machine {
        cpus: vec![0, 1],
        fifo_permitted: fifo,
        lockstep_loop_cpu: None,
    };
    let fifo = Some(AUTO_FIFO_PRIORITY);
    let nice = Some(LOGGER_NICE);
    check_placement(
        &auto,
        two(true),
        ClockMode::Realtime,
        &[
            (P::Plant, &[0], fifo, None),
            (P::Sonar, &[0], fifo, None),
            (P::Planner, &[0], fifo, None),
            (P::Autopilot, &[0], fifo, None),
            (P::Logger, &[1], None, nice),
            (P::Supervisor, &[1], None, None),
        ],
    );
    // Without the privilege: the same CPUs at normal priority.
    check_placement(
        &auto,
        two(false),
        ClockMode::Realtime,
        &[(P::Plant, &[0], None, None), (P::Logger, &[1], None, nice)],
    );
    // A run held to some CPUs (a cpuset, `taskset`) is placed on those.
    let held = Machine {
        cpus: vec![2, 5],
        ..two(true)
    };
    check_placement(
        &auto,
        held.clone(),
        ClockMode::Realtime,
        &[(P::Plant, &[2], fifo, None), (P::Logger, &[5], None, nice)],
    );
    check_placement(
        &auto,
        Machine {
            lockstep_loop_cpu: Some(5),
            ..held
        },
        ClockMode::Lockstep,
        &[
            (P::Plant, &[5], None, None),
            (P::Supervisor, &[2], None, None),
        ],
    );
    // Only a lockstep run under automatic placement on two CPUs or more claims one.
    let one = Machine {
        cpus: vec![0],
        ..two(true)
    };
    for (settings, machine, clock, claims) in [
        (&auto, two(true), ClockMode::Lockstep, true),
        (&auto, two(true), ClockMode::Realtime, false),
        (&off, two(true), ClockMode::Lockstep, false),
        (&auto, one.clone(), ClockMode::Lockstep, false),
    ] {
        assert_eq!(
            settings.claims_loop_cpu(&machine, clock),
            claims,
            "{machine:?} in {clock:?}"
        );
    }
    // Lockstep without a claimed CPU: nothing is filled in.
    check_placement(
        &auto,
        two(true),
        ClockMode::Lockstep,
        &[
            (P::Plant, &[], None, None),
            (P::Autopilot, &[], None, None),
            (P::Logger, &[], None, None),
            (P::Supervisor, &[], None, None),
        ],
    );
    // Lockstep with a claimed CPU: the loop on it at normal priority, the observers on the
    // others, not niced (the logger must keep up with the loop).
    let claimed = |cpus: usize, cpu| Machine {
        cpus: (0..cpus).collect(),
        lockstep_loop_cpu: Some(cpu),
        ..two(true)
    };
    check_placement(
        &auto,
        claimed(2, 1),
        ClockMode::Lockstep,
        &[
            (P::Plant, &[1], None, None),
            (P::Sonar, &[1], None, None),
            (P::Planner, &[1], None, None),
            (P::Autopilot, &[1], None, None),
            (P::Logger, &[0], None, None),
            (P::Supervisor, &[0], None, None),
        ],
    );
    check_placement(
        &auto,
        claimed(4, 2),
        ClockMode::Lockstep,
        &[
            (P::Planner, &[2], None, None),
            (P::Logger, &[0, 1, 3], None, None),
        ],
    );
    // A claim the machine does not have, placement off, or a process's own CPUs: as before.
    check_placement(
        &auto,
        claimed(2, 5),
        ClockMode::Lockstep,
        &[(P::Plant, &[], None, None), (P::Logger, &[], None, None)],
    );
    check_placement(
        &off,
        claimed(2, 0),
        ClockMode::Lockstep,
        &[(P::Plant, &[], None, None)],
    );
    check_placement(
        &own,
        claimed(2, 0),
        ClockMode::Lockstep,
        &[(P::Sonar, &[1], None, None), (P::Plant, &[0], None, None)],
    );
    // One CPU, automatic placement off, or a process's own CPUs: nothing is filled in.
    check_placement(
        &auto,
        one,
        ClockMode::Realtime,
        &[(P::Plant, &[], None, None)],
    );
    check_placement(
        &off,
        two(true),
        ClockMode::Realtime,
        &[(P::Plant, &[], None, None)],
    );
    check_placement(
        &own,
        two(true),
        ClockMode::Realtime,
        &[(P::Sonar, &[1], None, None), (P::Plant, &[0], fifo, None)],
    );
}

#[test]
fn real_time_runs_keep_idle_cpus_polling_unless_told_not_to() {
    let parsed = |extra: &str| {
        LaunchFile::parse(Path::new("x.toml"), &format!("{BASE}{extra}"))
            .expect("a valid launch file")
            .realtime
    };
    for (extra, clock, holds) in [
        ("", ClockMode::Realtime, true),
        ("", ClockMode::Lockstep, false),
        (
            "\n[realtime]\nidle_poll = false\n",
            ClockMode::Realtime,
            false,
        ),
        (
            "\n[realtime]\nidle_poll = true\n",
            ClockMode::Lockstep,
            false,
        ),
        // Independent of the placement.
        (
            "\n[realtime]\nauto_placement = false\n",
            ClockMode::Realtime,
            true,
        ),
    ] {
        assert_eq!(
            parsed(extra).holds_idle_poll(clock),
            holds,
            "`{extra}` in {clock:?}"
        );
    }
    check(
        &[("", "\n[realtime]\nidle_poll = 1\n")],
        Err((24, "realtime.idle_poll", "bool")),
    );
}
