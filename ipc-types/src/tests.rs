use super::*;
use std::collections::BTreeSet;

fn type_name_of<T: ZeroCopySend>() -> &'static str {
    // SAFETY: `type_name` is unsafe only because a wrong name breaks iceoryx2's type check.
    unsafe { <T as ZeroCopySend>::type_name() }
}

/// What a test needs of each topic, gathered through [`for_each_topic`].
#[derive(Debug, PartialEq)]
struct Seen {
    name: &'static str,
    type_name: &'static str,
    size: usize,
    align: usize,
    instances: Vec<(ProcessKind, String)>,
}

#[derive(Default)]
struct Gather(Vec<Seen>);

impl TopicVisitor for Gather {
    type Error = std::convert::Infallible;
    fn visit<T: Topic>(&mut self) -> Result<(), Self::Error> {
        let sample = T::default();
        assert_eq!(sample.validate(), Ok(()), "default {} is valid", T::NAME);
        let json = serde_json::to_value(sample).expect("serialises");
        let schema = serde_json::to_value(schemars::schema_for!(T)).expect("schema");
        let props = schema["properties"]
            .as_object()
            .expect("schema has properties");
        for key in json.as_object().expect("object").keys() {
            assert!(
                props.contains_key(key),
                "{}: `{key}` not in schema",
                T::NAME
            );
        }
        self.0.push(Seen {
            name: T::NAME,
            type_name: type_name_of::<T>(),
            size: core::mem::size_of::<T>(),
            align: core::mem::align_of::<T>(),
            instances: T::instances(),
        });
        Ok(())
    }
}

fn every_topic() -> Vec<Seen> {
    let mut gather = Gather::default();
    let Ok(()) = for_each_topic(&mut gather);
    gather.0
}

/// One row per topic: its type name, size and alignment, pinned so that a layout change is a
/// deliberate act (a new type-name version), never an accident; and every topic of
/// [`for_each_topic`] has its row.
#[test]
fn layouts_and_names_are_pinned() {
    let pinned: &[(&str, &str, usize, usize)] = &[
        ("auv/nav_state", "auv.NavState.v1", 168, 8),
        (
            "auv/obstacle_truth",
            "auv.ObstacleTruth.v1",
            32 + 16 * 64,
            8,
        ),
        (
            "auv/obstacle_tracks",
            "auv.ObstacleTracks.v1",
            32 + 16 * 360,
            8,
        ),
        ("auv/guidance", "auv.Guidance.v2", 664, 8),
        ("auv/fin_command", "auv.FinCommand.v1", 64, 8),
        ("auv/actuators", "auv.Actuators.v1", 80, 8),
        ("auv/supervisor_event", "auv.SupervisorEvent.v1", 136, 8),
        ("auv/run_control", "auv.RunControl.v2", 48, 8),
        ("auv/stage_timing", "auv.StageTiming.v1", 72, 8),
    ];
    let seen: Vec<_> = every_topic()
        .iter()
        .map(|t| (t.name, t.type_name, t.size, t.align))
        .collect();
    assert_eq!(seen, pinned);
}

#[test]
fn every_service_name_is_unique_and_has_one_publisher() {
    let mut names = BTreeSet::new();
    for topic in every_topic() {
        for (_, name) in &topic.instances {
            assert!(names.insert(name.clone()), "{name} twice");
        }
    }
    assert_eq!(
        StageTiming::service_name(ProcessKind::Plant),
        "auv/stage_timing/plant"
    );
    assert_eq!(NavState::service_name(ProcessKind::Sonar), "auv/nav_state");
}

#[test]
fn planner_never_reads_truth() {
    assert!(!ObstacleTruth::SUBSCRIBERS.contains(&ProcessKind::Planner));
    assert!(ObstacleTracks::SUBSCRIBERS.contains(&ProcessKind::Planner));
}

fn check_invalid<T: Topic>(mutate: impl Fn(&mut T), expected: SampleError) {
    let mut sample = T::default();
    mutate(&mut sample);
    assert_eq!(sample.validate(), Err(expected), "{}", T::NAME);
}

#[test]
fn validation_refuses_bad_numbers() {
    check_invalid::<NavState>(
        |s| s.position_m[1] = f64::NAN,
        SampleError::NotFinite("position_m"),
    );
    check_invalid::<NavState>(
        |s| s.header.sim_time_s = f64::INFINITY,
        SampleError::NotFinite("header.sim_time_s"),
    );
    check_invalid::<ObstacleTracks>(
        |s| s.count = 17,
        SampleError::CountTooLarge {
            count: 17,
            capacity: 16,
        },
    );
    check_invalid::<ObstacleTracks>(
        |s| {
            s.count = 2;
            s.tracks[1].velocity_mps[2] = f64::NEG_INFINITY;
        },
        SampleError::NotFinite("track.velocity_mps"),
    );
    check_invalid::<ObstacleTruth>(
        |s| {
            s.count = 1;
            s.obstacles[0].radius_m = -1.0;
        },
        SampleError::OutOfRange {
            field: "obstacle.radius_m",
            value: -1.0,
        },
    );
    check_invalid::<FinCommand>(
        |s| s.rudder_cmd_rad = 1.0,
        SampleError::OutOfRange {
            field: "rudder_cmd_rad",
            value: 1.0,
        },
    );
    check_invalid::<Guidance>(
        |s| s.heading_cmd_rad = f64::NAN,
        SampleError::NotFinite("heading_cmd_rad"),
    );
    // Entries beyond the count are not looked at.
    let mut tracks = ObstacleTracks::default();
    tracks.tracks[5].position_m[0] = f64::NAN;
    assert_eq!(tracks.validate(), Ok(()));
}

#[test]
fn arrays_serialise_their_valid_entries_only() {
    let mut truth = ObstacleTruth {
        count: 2,
        ..Default::default()
    };
    truth.obstacles[1].id = 7;
    let json = serde_json::to_value(truth).expect("serialises");
    assert_eq!(json["obstacles"].as_array().map(Vec::len), Some(2));
    assert_eq!(json["obstacles"][1]["id"], 7);
    // Their schemas say so: at most MAX_OBSTACLES entries (the attribute takes a literal).
    for (schema, field) in [
        (schemars::schema_for!(ObstacleTruth), "obstacles"),
        (schemars::schema_for!(ObstacleTracks), "tracks"),
    ] {
        let schema = serde_json::to_value(schema).expect("schema");
        assert_eq!(
            schema["properties"][field]["maxItems"], MAX_OBSTACLES,
            "{field}"
        );
    }
}

#[test]
fn event_text_round_trips_and_is_cut_at_a_char_boundary() {
    let event = SupervisorEvent::new(
        Header::new(3, 0.3),
        event_kind::PROCESS_EXITED,
        ProcessKind::Sonar,
        1.0,
        "sonar exited",
    );
    assert_eq!(event.text(), "sonar exited");
    let long = "é".repeat(EVENT_TEXT_LEN);
    let cut = SupervisorEvent::new(Header::default(), 0, ProcessKind::Plant, 0.0, &long);
    assert_eq!(cut.text(), "é".repeat(EVENT_TEXT_LEN / 2));
    assert_eq!(
        serde_json::to_value(event).expect("json")["text"],
        "sonar exited"
    );
}

/// A corrupted sample of every pipeline topic fails validation with its header intact.
fn check_corrupt<T: Topic>() {
    for how in [Corruption::Nan, Corruption::OutOfRange] {
        let mut sample = T::default();
        sample.header_mut().cycle = 7;
        sample.corrupt(how);
        assert!(sample.validate().is_err(), "{} {how:?} passes", T::NAME);
        assert_eq!(sample.header().cycle, 7);
        assert!(sample.header().validate().is_ok());
    }
}

#[test]
fn corruption_is_always_caught() {
    check_corrupt::<NavState>();
    check_corrupt::<ObstacleTruth>();
    check_corrupt::<ObstacleTracks>();
    check_corrupt::<Guidance>();
    check_corrupt::<FinCommand>();
    check_corrupt::<Actuators>();
}

#[test]
fn each_stage_reads_its_producers_timing() {
    assert_eq!(
        StageTiming::subscribers_of(ProcessKind::Planner),
        [
            ProcessKind::Logger,
            ProcessKind::Supervisor,
            ProcessKind::Autopilot
        ]
    );
    assert_eq!(
        StageTiming::subscribers_of(ProcessKind::Logger),
        [ProcessKind::Supervisor]
    );
    assert_eq!(
        StageTiming::subscribers_of(ProcessKind::Autopilot),
        [
            ProcessKind::Logger,
            ProcessKind::Supervisor,
            ProcessKind::Plant
        ]
    );
}

/// A sample read back from its JSON (as the logger writes it) is the sample, bit for bit.
fn check_round_trip<T>(sample: T)
where
    T: Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
{
    let json = serde_json::to_string(&sample).expect("serialises");
    let back: T = serde_json::from_str(&json).expect("deserialises");
    assert_eq!(back, sample, "{json}");
}

#[test]
fn every_sample_reads_back_from_its_json() {
    let header = Header {
        cycle: 41,
        sim_time_s: 0.1 + 0.2,
        publish_ns: u64::MAX - 3,
    };
    check_round_trip(NavState {
        header,
        position_m: [1.0 / 3.0, -2.5e-12, 7e9],
        euler_rad: [0.1, -0.2, 3.1],
        propeller_radps: 150.25,
        ..Default::default()
    });
    let mut truth = ObstacleTruth {
        header,
        count: 2,
        ..Default::default()
    };
    truth.obstacles[1].id = 9;
    truth.obstacles[1].radius_m = 12.5;
    truth.obstacles[0].velocity_mps = [0.0, -1.0 / 7.0, 0.5];
    check_round_trip(truth);
    let mut tracks = ObstacleTracks {
        header,
        count: 1,
        ..Default::default()
    };
    tracks.tracks[0].covariance[2][5] = 1e-3;
    tracks.tracks[0].status = track_status::CONFIRMED;
    check_round_trip(tracks);
    let mut guidance = Guidance {
        header,
        ..Default::default()
    };
    guidance.alpha = [0.25, 0.75];
    check_round_trip(guidance);
    check_round_trip(FinCommand {
        header,
        rudder_cmd_rad: -0.3,
        ..Default::default()
    });
    check_round_trip(StageTiming {
        header,
        flags: 5,
        ..Default::default()
    });
    check_round_trip(SupervisorEvent::new(
        header,
        event_kind::DEADLINE_MISS,
        ProcessKind::Planner,
        0.004,
        "late: é",
    ));
    check_round_trip(RunControl {
        header,
        started: 1,
        run_until_cycle: 77,
        ..Default::default()
    });
}

#[test]
fn a_count_that_disagrees_with_the_entries_is_refused() {
    let json = serde_json::json!({
        "header": {"cycle": 0, "sim_time_s": 0.0, "publish_ns": 0},
        "count": 3,
        "obstacles": [],
    });
    assert!(serde_json::from_value::<ObstacleTruth>(json).is_err());
}

#[test]
fn clock_stamps_are_logged_as_text_every_json_reader_keeps() {
    // (stamp, JSON of the header's stamp)
    for stamp in [0, 1, 1 << 53, (1 << 53) + 1, u64::MAX] {
        let header = Header {
            cycle: 2,
            sim_time_s: 0.1,
            publish_ns: stamp,
        };
        let json = serde_json::to_value(header).expect("serialises");
        assert_eq!(json["publish_ns"], serde_json::json!(stamp.to_string()));
        let timing = serde_json::to_value(StageTiming {
            header,
            input_received_ns: stamp,
            output_sent_ns: stamp,
            input_published_ns: stamp,
            ..Default::default()
        })
        .expect("serialises");
        for key in ["input_received_ns", "output_sent_ns", "input_published_ns"] {
            assert_eq!(timing[key], serde_json::json!(stamp.to_string()), "{key}");
        }
        // Logs written before hold numbers: read too.
        let old = serde_json::json!({"cycle": 2, "sim_time_s": 0.1, "publish_ns": stamp});
        assert_eq!(serde_json::from_value::<Header>(old).ok(), Some(header));
    }
    for bad in ["-1", "1e3", "18446744073709551616", ""] {
        let json = serde_json::json!({"cycle": 2, "sim_time_s": 0.1, "publish_ns": bad});
        assert!(serde_json::from_value::<Header>(json).is_err(), "{bad:?}");
    }
    // The schema says so.
    let schema = serde_json::to_value(schemars::schema_for!(Header)).expect("schema");
    assert_eq!(schema["properties"]["publish_ns"]["type"], "string");
    assert_eq!(
        schema["properties"]["publish_ns"]["pattern"],
        "^[0-9]{1,20}$"
    );
}
