//! The commands of the library and the options each takes, with a
//! command's own default, value name and words where it has them.

use super::declaration;
use crate::options::choices::Choice;
use crate::Opt;

/// A command of the library, as every front end offers it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Command {
    /// The likelihood and its gradient at a given theta.
    Gradient,
    /// An inference of theta_Alice.
    Infer,
    /// A method scored by the paper's protocol.
    Evaluate,
    /// Why RLSP inferred what it did.
    Explain,
    /// The conflict report.
    Conflicts,
    /// The questions worth most, answered.
    Ask,
    /// The paper's Table 1.
    Table1,
}

/// The options of every command that infers theta_Alice: the posterior's
/// and each inference's.
const POSTERIOR: [Opt; 18] = [
    Opt::Start,
    Opt::Horizon,
    Opt::Temperature,
    Opt::Prior,
    Opt::PriorStd,
    Opt::TaskPrior,
    Opt::TaskPriorStd,
    Opt::Init,
    Opt::Seed,
    Opt::Steps,
    Opt::LearningRate,
    Opt::Tolerance,
    Opt::Samples,
    Opt::BurnIn,
    Opt::StepSize,
    Opt::Draws,
    Opt::Tune,
    Opt::Chains,
];

impl Command {
    /// Every command.
    pub const ALL: [Command; 7] = [
        Command::Gradient,
        Command::Infer,
        Command::Evaluate,
        Command::Explain,
        Command::Conflicts,
        Command::Ask,
        Command::Table1,
    ];

    /// The command's name (the command line's subcommand).
    pub fn name(self) -> &'static str {
        match self {
            Command::Gradient => "gradient",
            Command::Infer => "infer",
            Command::Evaluate => "evaluate",
            Command::Explain => "explain",
            Command::Conflicts => "conflicts",
            Command::Ask => "ask",
            Command::Table1 => "table1",
        }
    }

    /// The library's default of `opt` in this command, in words (the
    /// conflict report and the questions read a posterior by default;
    /// explain's evidence curve has its own longest horizon).
    pub fn default_text(self, opt: Opt) -> Option<String> {
        match (self, opt) {
            (Command::Conflicts, Opt::Inference) => Some(
                crate::options::ConflictInference::default()
                    .name()
                    .to_string(),
            ),
            (Command::Ask, Opt::Inference) => {
                Some(crate::options::ASK_INFERENCE.name().to_string())
            }
            (Command::Explain, Opt::MaxHorizon) => Some("the larger of 2 H and H + 5".into()),
            _ => crate::options::default_text(opt),
        }
    }

    /// Where a command takes an option in its own way: its own value name
    /// and words (the gradient's theta is where the gradient is taken;
    /// evaluate's robot temperature may be a list).
    fn own(self, opt: Opt) -> Option<(&'static str, &'static str)> {
        Some(match (self, opt) {
            (Command::Gradient, Opt::Theta) => (
                "V1,..|NAME=V,..|true|spec",
                "The theta at which to take the likelihood and its gradient: one value per feature, name=value pairs (unnamed features 0), `true` or `spec`.",
            ),
            (Command::Gradient, Opt::Reward) => (
                "FILE",
                "Instead of theta, a reward per state (|S| numbers separated by commas, spaces or newlines, or a JSON array): prints d log p / d r per state, for a reward model of any form.",
            ),
            (Command::Gradient, Opt::Horizon) => ("N", "Alice's horizon H_A in actions."),
            (Command::Evaluate, Opt::RobotTemperature) => (
                "T|T1,T2,..|sweep",
                "The robot's planning temperature (0 = hard), a comma-separated list, or `sweep` for 0,0.1,0.5,1,5,10; the reference policy for theta_true plans at the same temperature.",
            ),
            (Command::Conflicts | Command::Ask, Opt::Inference) => (
                "INFERENCE",
                "The posterior read: NUTS draws, the Laplace Gaussian's, or the random walk's (nuts, laplace or sampling).",
            ),
            (Command::Explain, Opt::Theta) => (
                "V1,..|NAME=V,..|true|spec",
                "Explain this reward instead of inferring theta_Alice: one value per feature, name=value pairs (unnamed features 0), `true` or `spec`.",
            ),
            _ => return None,
        })
    }

    /// The name of `opt`'s value in this command's help.
    pub fn value_name(self, opt: Opt) -> &'static str {
        self.own(opt)
            .map_or(declaration(opt).value_name, |(v, _)| v)
    }

    /// The help the command line shows for `opt` in this command: the
    /// declaration's words, or the command's own (without the closing full
    /// stop, as clap writes help), then the default once (`[default:
    /// 0.1]`).
    pub fn help(self, opt: Opt) -> String {
        let words = self.own(opt).map_or(declaration(opt).help, |(_, h)| h);
        let help = words.trim_end_matches('.');
        match self.default_text(opt) {
            Some(d) => format!("{help} [default: {d}]"),
            None => help.to_string(),
        }
    }

    /// Every option the command takes, the memory budget included.
    pub fn options(self) -> Vec<Opt> {
        use Opt::*;
        let own: &[Opt] = match self {
            Command::Gradient => &[Theta, Reward, Start, Horizon, Temperature, Algorithm],
            Command::Infer => &[Inference, Combine, AnswerLog],
            Command::Evaluate => &[
                Method,
                Theta,
                ThetaAlice,
                Reward,
                Combine,
                Weight,
                Inference,
                RobotTemperature,
                RobotHorizon,
                LivingReward,
                Baseline,
                Auxiliary,
                AuxiliaryCount,
                AuxiliarySeed,
                AuxiliaryDiscount,
                RolloutSeed,
                Risk,
                AnswerLog,
            ],
            Command::Explain => &[Theta, MaxHorizon, Top, Inference],
            Command::Conflicts => &[Inference, Confidence],
            Command::Ask => &[
                Queries,
                Acquisition,
                Questions,
                Candidates,
                Answers,
                Risk,
                Inference,
                Host,
                Port,
                Log,
                Resume,
                Sessions,
            ],
            Command::Table1 => &[Methods],
        };
        let posterior: &[Opt] = match self {
            Command::Gradient | Command::Table1 => &[],
            _ => &POSTERIOR,
        };
        let mut all: Vec<Opt> = own.iter().chain(posterior).copied().collect();
        all.push(MaxMemory);
        all.dedup();
        all
    }
}
