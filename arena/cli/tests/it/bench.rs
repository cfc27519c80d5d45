//! `arena bench`: the table names every section with a measured number, and `--json` gives the
//! same measurements as one object for scripts.

use crate::common::{arena_output as run, assert_ok as ok, text};

#[test]
fn bench_prints_its_table_and_the_same_as_json() {
    let args = [
        "bench",
        "--plugins",
        "rush,idle",
        "--seconds",
        "0.05",
        "--threads",
        "1",
    ];
    let out = run(&args);
    ok(&out);
    let t = text(&out);
    for needle in [
        "world steps/s",
        "matches/s per strategy pair",
        "decide time per plugin",
        "thread scaling",
    ] {
        assert!(t.contains(needle), "table lacks {needle:?}:\n{t}");
    }

    let mut json_args = args.to_vec();
    json_args.push("--json");
    let out = run(&json_args);
    ok(&out);
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    let world = v["world"].as_array().expect("world rows");
    assert_eq!(world.len(), 3, "V5, V9 and V20");
    assert!(
        world
            .iter()
            .all(|w| w["steps_per_s"].as_f64().is_some_and(|x| x > 0.0))
    );
    let pairs = v["pairs"].as_array().expect("pair rows");
    let blues: Vec<&str> = pairs.iter().filter_map(|p| p["blue"].as_str()).collect();
    assert_eq!(blues, ["rush", "idle"]);
    assert!(v["machine"]["cpus"].as_u64().is_some_and(|c| c >= 1));
    let threads = v["threads"].as_array().expect("scaling rows");
    assert_eq!(threads.len(), 1, "--threads 1");
}
