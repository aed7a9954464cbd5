//! An evaluation's settings as a library caller gives them: named after `eval`'s long flags
//! (`max_tilt` for `--max-tilt`), parsed by the same clap definitions into the same
//! [`EvalConfig`], so that every default, range and message is the command line's.

use clap::{CommandFactory, Parser};

use super::{Cli, Command};
use crate::eval::EvalConfig;

/// One setting's value: a switch (`no_robot=True`) or a flag's value as its text (`"20"`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Setting {
    /// A flag without a value: given when true, left out when false.
    Switch(bool),
    /// A flag's value, written as on the command line.
    Value(String),
}

/// The flags of `eval` that are about the run rather than an object's evaluation: where it writes,
/// which part of the inputs it takes, what it prints, how many threads (the caller's own
/// parameter where it has one).
const RUN_FLAGS: [&str; 7] = ["out", "resume", "shard", "quiet", "verbose", "jobs", "allow-failures"];

/// The evaluation `settings` ask for: each name is a long flag of `eval` with `_` for `-`, checked
/// and parsed as the command line would parse it. The error is the command line's message
/// (without its `error: ` and usage lines), or names the setting that is not one.
pub(crate) fn eval_config(settings: &[(String, Setting)]) -> Result<EvalConfig, String> {
    let command = Cli::command();
    let eval = command.find_subcommand("eval").expect("the eval subcommand exists");
    let mut argv = vec!["cutsim".to_string(), "eval".to_string()];
    for (name, setting) in settings {
        let long = name.replace('_', "-");
        let arg = eval.get_arguments().find(|a| {
            a.get_long() == Some(long.as_str())
                || a.get_all_aliases().is_some_and(|aliases| aliases.contains(&long.as_str()))
        });
        let arg = match arg {
            Some(arg) if !RUN_FLAGS.contains(&long.as_str()) => arg,
            Some(_) => {
                return Err(format!(
                    "{name} is not a setting of an evaluation (it is about a whole run of `cutsim eval`)"
                ))
            }
            None => {
                return Err(format!(
                    "unknown setting {name}; the settings are: {}",
                    setting_names(eval).join(", ")
                ))
            }
        };
        match (setting, arg.get_action().takes_values()) {
            (Setting::Switch(true), false) => argv.push(format!("--{long}")),
            (Setting::Switch(false), false) => {}
            (Setting::Value(value), true) => argv.push(format!("--{long}={value}")),
            (Setting::Switch(_), true) => {
                return Err(format!("{name} takes a value (--{long} <{}>), not a switch", value_name(arg)))
            }
            (Setting::Value(_), false) => return Err(format!("{name} is a switch: give True or False")),
        }
    }
    let cli = Cli::try_parse_from(&argv).map_err(|e| clap_message(&e))?;
    let Command::Eval(args) = cli.command else { unreachable!("the command line starts with eval") };
    args.config()
}

/// The names `eval_config` takes, in `eval --help`'s order.
fn setting_names(eval: &clap::Command) -> Vec<String> {
    eval.get_arguments()
        .filter_map(|a| a.get_long())
        .filter(|long| !RUN_FLAGS.contains(long) && *long != "help")
        .map(|long| long.replace('-', "_"))
        .collect()
}

fn value_name(arg: &clap::Arg) -> String {
    arg.get_value_names()
        .and_then(|names| names.first())
        .map_or_else(|| arg.get_id().as_str().to_uppercase(), ToString::to_string)
}

/// clap's message without `error: ` and the usage lines after it.
fn clap_message(error: &clap::Error) -> String {
    let text = error.render().to_string();
    let first = text.split("\n\n").next().unwrap_or(&text).trim();
    first.strip_prefix("error: ").unwrap_or(first).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::PlaneMethod;

    fn config(settings: &[(&str, Setting)]) -> Result<EvalConfig, String> {
        let settings: Vec<(String, Setting)> =
            settings.iter().map(|(n, s)| (n.to_string(), s.clone())).collect();
        eval_config(&settings)
    }

    fn value(v: &str) -> Setting {
        Setting::Value(v.into())
    }

    #[test]
    fn no_settings_are_the_defaults() {
        assert_eq!(config(&[]).unwrap(), EvalConfig::default());
    }

    #[test]
    fn settings_reach_the_config_as_their_flags_do() {
        let got = config(&[("no_robot", Setting::Switch(true)), ("plane", value("normal:1,0,0"))]).unwrap();
        assert_eq!(got.robot, None);
        assert_eq!(got.plane, PlaneMethod::Normal([1.0, 0.0, 0.0]));
        let kept = config(&[("no_robot", Setting::Switch(false)), ("max_tilt", value("20"))]).unwrap();
        assert!((kept.robot.unwrap().max_tilt - 20f64.to_radians()).abs() < 1e-15);
        // A value that starts with '-' is a value, not a flag.
        let at = config(&[("placement", value("fixed")), ("at", value("-0.05,0.3,0.3"))]).unwrap();
        assert_eq!(at.robot.unwrap().at, [-0.05, 0.3, 0.3]);
        // Aliases are names too.
        assert_eq!(config(&[("ik_iters", value("7"))]).unwrap().robot.unwrap().ik_max_sweeps, 7);
    }

    #[test]
    fn bad_settings_carry_the_command_lines_message() {
        let tilt = config(&[("max_tilt", value("95"))]).unwrap_err();
        assert_eq!(
            tilt,
            "invalid value '95' for '--max-tilt <MAX_TILT>': 95 is not an angle from 0 to 90 degrees"
        );
        let units = config(&[("units", value("mm"))]).unwrap_err();
        assert!(units.starts_with("--units mm says what one file unit is"), "{units}");
        let unknown = config(&[("max_tilts", value("5"))]).unwrap_err();
        assert!(
            unknown.starts_with("unknown setting max_tilts; the settings are: max_input_mb, up, plane"),
            "{unknown}"
        );
        assert!(!unknown.contains("jobs") && !unknown.contains(" out,"), "{unknown}");
        let run = config(&[("out", value("x"))]).unwrap_err();
        assert_eq!(run, "out is not a setting of an evaluation (it is about a whole run of `cutsim eval`)");
        let switch = config(&[("max_tilt", Setting::Switch(true))]).unwrap_err();
        assert_eq!(switch, "max_tilt takes a value (--max-tilt <MAX_TILT>), not a switch");
        assert_eq!(
            config(&[("no_robot", value("1"))]).unwrap_err(),
            "no_robot is a switch: give True or False"
        );
    }
}
