//! A small campaign the campaign tests fly: [`BASE`], a short level track at 10 Hz, and
//! [`CAMPAIGN`], 22 generated encounters by two variants (44 runs) over it.

/// A short level track at 10 Hz: a debug build flies a run in a few seconds.
pub const BASE: &str = r#"
[mission]
name = "base"
control_rate_hz = 10.0
time_limit_s = 300.0

[vehicle]
position_m = [0.0, 0.0, 100.0]
heading_deg = 0.0

[planner]
waypoints_m = [[0.0, 0.0, 100.0], [300.0, 0.0, 100.0]]
acceptance_radius_m = 10.0
vehicle_radius_m = 20.0
avoidance_radius_m = 150.0
max_pitch_cmd_deg = 45.0
algorithm = { kind = "mvff" }

[sonar]
model = "ideal"
range_m = 300.0
"#;

/// 22 encounters (two of each class) flown by the default planner and by the paper's MVFF.
pub const CAMPAIGN: &str = r#"
[campaign]
name = "t"
base = "base.toml"
seed = 3

[[variants]]
name = "default"

[[variants]]
name = "paper"
set = { "planner.extensions.profile" = "paper" }

[encounters]
count = 22
tracks = [{ name = "short", waypoints_m = [[0.0, 0.0, 100.0], [300.0, 0.0, 100.0]] }]
meeting_time_s = [30.0, 50.0]
min_start_separation_m = 120.0
"#;
