//! The scenario parser on any input: a value or a clear one-line error naming the file, never a
//! panic. Inputs are scenario-shaped TOML with keys drawn from the schema (and misspellings),
//! values of every type and absurd sizes, and raw bytes.

use bucklebot_scenario::Scenario;
use proptest::prelude::*;

const TABLES: [&str; 9] =
    ["system", "dimensionless", "physical", "run", "initial", "output", "stepper", "world", "[microbot]"];
const KEYS: [&str; 34] = [
    "kind",
    "n",
    "force_ratio",
    "force",
    "lambda",
    "rot_diffusion",
    "bias_rate",
    "trans_diffusion",
    "inertia",
    "beam_thickness_mm",
    "beam_length_mm",
    "inertial",
    "duration",
    "dt",
    "noise",
    "seed",
    "runs",
    "error_tol",
    "tilt",
    "alpha",
    "angle",
    "settled",
    "sample_interval",
    "frame_times",
    "frame_interval",
    "frame_points",
    "trajectory",
    "summary",
    "max_output_gb",
    "checkpoint_interval",
    "degree",
    "max_iter",
    "file",
    "lamda",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop_oneof![Just(0.0), Just(-1.0), Just(1e300), Just(1e-300), -1e3..1e3f64]
            .prop_map(|x| format!("{x:?}")),
        prop_oneof![Just("nan".to_string()), Just("inf".to_string()), Just("-inf".to_string())],
        any::<i64>().prop_map(|i| i.to_string()),
        any::<bool>().prop_map(|b| b.to_string()),
        prop_oneof![Just("bucklebot"), Just("single"), Just("tail"), Just("chain"), Just("x/y"), Just("")]
            .prop_map(|s| format!("\"{s}\"")),
        prop::collection::vec(-10.0..10.0f64, 0..4).prop_map(|v| format!("{v:?}")),
    ]
}

fn scenario_text() -> impl Strategy<Value = String> {
    let line = (0..KEYS.len(), value()).prop_map(|(k, v)| format!("{} = {v}\n", KEYS[k]));
    let table = (0..TABLES.len(), prop::collection::vec(line, 0..6))
        .prop_map(|(t, lines)| format!("[{}]\n{}", TABLES[t], lines.concat()));
    prop::collection::vec(table, 0..8).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn any_scenario_shaped_text_gives_a_plan_or_one_line_error(text in scenario_text()) {
        if let Err(e) = Scenario::from_toml_str(&text) {
            let message = e.to_string();
            prop_assert!(!message.is_empty() && !message.contains('\n'), "{:?} for\n{}", message, text);
            prop_assert!(e.is_input(), "{} is not an input error", message);
        }
    }

    #[test]
    fn any_bytes_give_an_error_not_a_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = Scenario::from_toml_str(&text) {
            prop_assert!(!e.to_string().contains('\n'));
        }
    }
}

/// A near-miss of the minimal scenario: the key, the table and the line are named.
#[test]
fn a_misspelt_key_is_named_with_its_table_and_line() {
    let text =
        "[system]\nkind = \"bucklebot\"\n[dimensionless]\nforce = 40\nlamda = 0.3\n[run]\nduration = 1\n";
    let e = Scenario::from_toml_str(text).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("lamda") && e.contains("line 5") && e.contains("[dimensionless]"), "{e}");
}
