//! `imu-lab reproduce` end to end with few EKF passes (the full run, 300 and 1000 passes, is the release
//! command that writes docs/thesis-reproduction.md): the four experiments' tables, every entry, the truth
//! and printed columns, and the one-line reasons where the thesis's method cannot give its printed values.

mod common;

#[test]
fn reproduce_writes_one_table_per_experiment_with_the_reasons() {
    let out = common::tmp("reproduce-cli", "repro.md");
    let (ok, stdout, stderr) = common::run([
        "reproduce",
        "--out",
        out.to_str().unwrap(),
        "--mag-passes",
        "3",
        "--gyro-passes",
        "1",
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("wrote"), "{stdout}");
    let md = std::fs::read_to_string(&out).unwrap();
    for section in [
        "## 6.3.1 Magnetometer",
        "## 6.3.2 Gyrometer",
        "## 6.3.3 Accelerometer",
        "## 6.4 Distance",
    ] {
        assert!(md.contains(section), "{section} missing");
    }
    // Every entry, with the truth and the thesis's printed value side by side.
    assert!(md.contains("| K,x | 1.376 | 1.389 |"), "{md}");
    assert!(md.contains("| bias_m,z | -50.300 | -49.891 |"), "{md}");
    assert!(md.contains("| S_g,x | 1.7600 | 1.1785 |"), "{md}");
    assert!(md.contains("| bias_a,z | -3.1000 | -3.1352 |"), "{md}");
    // The reasons, with the measured numbers.
    assert!(md.contains("|K (0 - bias_m)| = 63.6 uT > B"), "{md}");
    assert!(md.contains("S_g,x 1.1785 for a true 1.76"), "{md}");
    assert!(md.contains("6.3.2's table digit for digit"), "{md}");
    assert!(md.contains("bounds of +-2 exclude the truth"), "{md}");
    assert!(md.contains("needs at least 9"), "{md}");
    // The thesis PSO stops at its +-2 bound on bias_a,x (truth 2.5).
    let row = md
        .lines()
        .find(|l| l.starts_with("| bias_a,x |"))
        .expect("bias_a,x row");
    assert!(row.contains("| 2.0000 |"), "{row}");
}
