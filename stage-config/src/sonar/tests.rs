//! The `[sonar]` section: parsing, defaults, unknown keys, validation naming the key, and the
//! round trip through TOML that the supervisor makes.

use super::{RealisticConfig, SonarConfig, SonarModel};

/// `text` parses and validates to `expected`, or fails with a message containing the `Err`
/// text (for validation errors, starting with it: the key).
fn check(text: &str, expected: Result<SonarModel, &str>) {
    let parsed = toml::from_str::<SonarConfig>(text);
    match (parsed, expected) {
        (Ok(config), Ok(model)) => {
            assert_eq!(config.model, model, "{text}");
            assert_eq!(config.validate(), Ok(()), "{text}");
            // The supervisor hands the section on as TOML: it must come back the same.
            let written = toml::to_string(&config).expect("serialises");
            let again: SonarConfig = toml::from_str(&written).expect("parses again");
            assert_eq!(again, config, "{written}");
        }
        (Ok(config), Err(key)) => {
            let error = config.validate().expect_err(text).to_string();
            assert!(
                error.starts_with(key),
                "{text}: `{error}` should start with `{key}`"
            );
        }
        (Err(e), Err(part)) => {
            assert!(e.to_string().contains(part), "{text}: `{e}` lacks `{part}`");
        }
        (Err(e), Ok(_)) => panic!("{text}: {e}"),
    }
}

#[test]
fn sonar_section() {
    check(
        "model = \"ideal\"\nrange_m = 250.0",
        Ok(SonarModel::Ideal { range_m: 250.0 }),
    );
    check(
        "model = \"realistic\"",
        Ok(SonarModel::Realistic(RealisticConfig::default())),
    );
    check(
        "model = \"realistic\"\nmax_range_m = 200.0\nseed = 7\nconfirm_hits = 2",
        Ok(SonarModel::Realistic(RealisticConfig {
            max_range_m: 200.0,
            seed: 7,
            confirm_hits: 2,
            ..RealisticConfig::default()
        })),
    );
    // Unknown keys and models.
    check("model = \"ideal\"\nrange = 250.0", Err("unknown field"));
    check(
        "model = \"realistic\"\nmax_range = 200.0",
        Err("unknown field"),
    );
    check(
        "model = \"ideal\"\nrange_m = 1.0\nseed = 3",
        Err("unknown field"),
    );
    check("model = \"magic\"", Err("unknown variant"));
    check("range_m = 250.0", Err("model"));
    check("model = \"realistic\"\nseed = -1", Err("expected u64"));
    // Validation names the key.
    for (text, key) in [
        ("model = \"ideal\"\nrange_m = -1.0", "range_m"),
        ("model = \"ideal\"\nrange_m = nan", "range_m"),
        ("max_range_m = 0.0", "max_range_m"),
        ("max_range_m = inf", "max_range_m"),
        ("half_fov_horizontal_deg = 0.0", "half_fov_horizontal_deg"),
        ("half_fov_horizontal_deg = 181.0", "half_fov_horizontal_deg"),
        ("half_fov_vertical_deg = 90.5", "half_fov_vertical_deg"),
        ("scan_rate_hz = 0.0", "scan_rate_hz"),
        ("range_std_m = 0.0", "range_std_m"),
        ("range_std_m = 1000.0", "range_std_m"),
        ("azimuth_std_deg = -0.5", "azimuth_std_deg"),
        ("elevation_std_deg = 11.0", "elevation_std_deg"),
        ("detection_probability = 0.0", "detection_probability"),
        ("detection_probability = 1.1", "detection_probability"),
        ("false_alarms_per_scan = -0.1", "false_alarms_per_scan"),
        ("false_alarms_per_scan = nan", "false_alarms_per_scan"),
        ("false_alarm_radius_m = 0.0", "false_alarm_radius_m"),
        ("process_noise_psd_m2ps3 = -1e-3", "process_noise_psd_m2ps3"),
        ("initial_velocity_std_mps = 0.0", "initial_velocity_std_mps"),
        ("gate_probability = 1.0", "gate_probability"),
        ("gate_probability = 0.0", "gate_probability"),
        ("confirm_window = 0", "confirm_window"),
        ("confirm_window = 33", "confirm_window"),
        ("confirm_hits = 0", "confirm_hits"),
        ("confirm_hits = 5", "confirm_hits"),
        ("delete_misses = 0", "delete_misses"),
        ("max_coast_s = 0.0", "max_coast_s"),
        ("max_tracks = 0", "max_tracks"),
    ] {
        let text = if text.starts_with("model") {
            text.to_string()
        } else {
            format!("model = \"realistic\"\n{text}")
        };
        check(&text, Err(key));
    }
    // Valid edge values.
    check(
        concat!(
            "model = \"realistic\"\nfalse_alarms_per_scan = 0.0\n",
            "process_noise_psd_m2ps3 = 0.0\ndetection_probability = 1.0"
        ),
        Ok(SonarModel::Realistic(RealisticConfig {
            false_alarms_per_scan: 0.0,
            process_noise_psd_m2ps3: 0.0,
            detection_probability: 1.0,
            ..RealisticConfig::default()
        })),
    );
}

#[test]
fn seeds_that_toml_cannot_carry_are_refused() {
    let config = SonarConfig {
        model: SonarModel::Realistic(RealisticConfig {
            seed: u64::MAX,
            ..RealisticConfig::default()
        }),
    };
    let error = config.validate().expect_err("too big").to_string();
    assert!(error.starts_with("seed"), "{error}");
}

#[test]
fn the_sonar_launch_file_holds_the_defaults() {
    let text = include_str!("../../../launch/fig17_sonar.toml");
    let launch: toml::Table = toml::from_str(text).expect("the launch file parses");
    let section = launch.get("sonar").expect("a [sonar] section").clone();
    let config: SonarConfig = section.try_into().expect("a valid [sonar] section");
    assert_eq!(
        config.model,
        SonarModel::Realistic(RealisticConfig::default())
    );
}
