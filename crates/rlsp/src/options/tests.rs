//! The options layer: defaults filled in as the library's own `Default`s
//! say, the divergences the two front ends once had, and the wording.

use super::*;
use crate::evaluation::{Inference, Method};
use crate::inference::{Initial, PriorFamily};
use crate::penalties::Baseline;
use crate::{Opt, Problem, RlspError};

fn room() -> Problem {
    Problem::by_name("room/default").unwrap()
}

fn refused_option(result: Result<impl std::fmt::Debug>) -> Opt {
    match result.as_ref().map_err(RlspError::option) {
        Err(Some(option)) => option,
        _ => panic!("expected a refused option, got {result:?}"),
    }
}

#[test]
fn nothing_given_is_rlsp_at_the_library_defaults() {
    let p = room();
    let expected = RlspParams {
        initial: Some(p.start.clone()),
        horizon: Some(p.horizon),
        temperature: Some(p.temperature),
        ..RlspParams::default()
    };
    assert_eq!(RlspOptions::default().resolve(&p, 1.0).unwrap(), expected);
    assert_eq!(
        MethodOptions::default().resolve(&p).unwrap(),
        Method::Rlsp(expected)
    );
}

#[test]
fn each_method_named_alone_is_its_default() {
    let p = room();
    for &(name, kind) in MethodKind::VALUES {
        let opts = MethodOptions {
            method: Some(kind),
            ..Default::default()
        };
        let resolved = opts.resolve(&p).unwrap();
        assert_eq!(resolved.name(), name);
        if kind != MethodKind::Rlsp {
            assert_eq!(Some(resolved), Method::by_name(name), "{name}");
        }
    }
}

#[test]
fn every_inference_is_reached_with_its_defaults() {
    let p = room();
    for &(name, kind) in InferenceKind::VALUES {
        let opts = RlspOptions {
            inference: Some(kind),
            ..Default::default()
        };
        let inference = opts.resolve(&p, 1.0).unwrap().inference;
        let expected = match kind {
            InferenceKind::GradientAscent => Inference::GradientAscent(Default::default()),
            InferenceKind::Laplace => Inference::Laplace(Default::default()),
            InferenceKind::Sampling => Inference::Sampling(Default::default()),
            InferenceKind::Nuts => Inference::Nuts(Default::default()),
        };
        assert_eq!(inference, expected, "{name}");
    }
}

#[test]
fn options_the_method_does_not_use_are_refused() {
    let p = room();
    // Python once scored this and ignored both.
    let spec = MethodOptions {
        method: Some(MethodKind::Spec),
        weight: Some(3.0),
        rlsp: RlspOptions {
            steps: Some(999),
            ..Default::default()
        },
        ..Default::default()
    };
    assert_eq!(refused_option(spec.resolve(&p)), Opt::Weight);
    let spec = MethodOptions {
        weight: None,
        ..spec
    };
    assert_eq!(refused_option(spec.resolve(&p)), Opt::Steps);
    let nuts_with_lr = RlspOptions {
        inference: Some(InferenceKind::Nuts),
        learning_rate: Some(0.2),
        ..Default::default()
    };
    assert_eq!(
        refused_option(nuts_with_lr.resolve(&p, 1.0)),
        Opt::LearningRate
    );
    let zero_seeded = RlspOptions {
        init: Some(InitKind::Zero),
        seed: Some(3),
        ..Default::default()
    };
    assert_eq!(refused_option(zero_seeded.resolve(&p, 1.0)), Opt::Seed);
    let baseline_on_deviation = MethodOptions {
        method: Some(MethodKind::Deviation),
        impact: ImpactOptions {
            baseline: Some(Baseline::Start),
            ..Default::default()
        },
        ..Default::default()
    };
    assert_eq!(
        refused_option(baseline_on_deviation.resolve(&p)),
        Opt::Baseline
    );
    let both = MethodOptions {
        theta: Some(vec![0.0; 4]),
        theta_alice: Some(vec![0.0; 4]),
        ..Default::default()
    };
    assert_eq!(refused_option(both.resolve(&p)), Opt::Theta);
    let bayesian_saved = MethodOptions {
        theta_alice: Some(vec![0.0; 4]),
        weight: Some(2.0),
        rlsp: RlspOptions {
            combine: Some(CombineKind::Bayesian),
            ..Default::default()
        },
        ..Default::default()
    };
    assert_eq!(refused_option(bayesian_saved.resolve(&p)), Opt::Weight);
    let many_chains = RlspOptions {
        inference: Some(InferenceKind::Nuts),
        chains: Some(300),
        ..Default::default()
    };
    assert_eq!(refused_option(many_chains.resolve(&p, 1.0)), Opt::Chains);
    let gradient_for_conflicts = ConflictOptions {
        rlsp: RlspOptions {
            inference: Some(InferenceKind::GradientAscent),
            ..Default::default()
        },
        ..Default::default()
    };
    assert_eq!(
        refused_option(gradient_for_conflicts.resolve(&p)),
        Opt::Inference
    );
}

#[test]
fn the_options_that_apply_are_used() {
    let p = room();
    let opts = MethodOptions {
        method: Some(MethodKind::Reachability),
        weight: Some(0.25),
        impact: ImpactOptions {
            baseline: Some(Baseline::Start),
            ..Default::default()
        },
        ..Default::default()
    };
    assert_eq!(
        opts.resolve(&p).unwrap(),
        Method::Reachability {
            weight: 0.25,
            baseline: Baseline::Start
        }
    );
    let rlsp = RlspOptions {
        start: Some(StartOption::Named(StartKind::Uniform)),
        prior: Some(PriorFamily::Laplace),
        prior_std: Some(2.0),
        init: Some(InitKind::Zero),
        ..Default::default()
    };
    let params = rlsp.resolve(&p, 1.0).unwrap();
    assert_eq!(params.initial, Some(Initial::Uniform));
    assert_eq!(
        (params.prior, params.prior_std),
        (PriorFamily::Laplace, 2.0)
    );
    match params.inference {
        Inference::GradientAscent(a) => assert_eq!(a.init, crate::inference::Init::Zero),
        other => panic!("{other:?}"),
    }
    // A saved theta_Alice is combined with theta_spec by lambda.
    let saved = MethodOptions {
        theta_alice: Some(vec![1.0, 0.0, 0.0, 0.0]),
        weight: Some(2.0),
        ..Default::default()
    };
    let Method::Theta(theta) = saved.resolve(&p).unwrap() else {
        panic!("a saved theta_Alice is a given reward");
    };
    assert_eq!(theta[0], p.theta_spec[0] + 2.0);
}

#[test]
fn names_and_aliases_parse_to_one_value() {
    fn round_trip<T: Choice + std::fmt::Debug>() {
        for &(name, value) in T::VALUES {
            assert_eq!(T::parse(name).unwrap(), value);
            assert_eq!(value.name(), name);
        }
        assert_eq!(refused_option(T::parse("no-such-value")), T::OPTION);
    }
    round_trip::<MethodKind>();
    round_trip::<InferenceKind>();
    round_trip::<CombineKind>();
    round_trip::<InitKind>();
    round_trip::<AuxiliaryKind>();
    round_trip::<StartKind>();
    round_trip::<ConflictInference>();
    round_trip::<PriorFamily>();
    round_trip::<Baseline>();
    // The Python package's old spelling.
    assert_eq!(
        InferenceKind::parse("gradient").unwrap(),
        InferenceKind::GradientAscent
    );
}

#[test]
fn the_default_texts_are_the_defaults() {
    use crate::inference::{GradientAscentParams, NutsParams};
    let text = |o| default_text(o).unwrap();
    assert_eq!(
        text(Opt::LearningRate),
        GradientAscentParams::default().learning_rate.to_string()
    );
    assert_eq!(text(Opt::Tune), NutsParams::default().tune.to_string());
    assert_eq!(text(Opt::Inference), "gradient-ascent");
    assert_eq!(text(Opt::Method), "rlsp");
    assert!(default_text(Opt::Theta).is_none());
    for opt in Opt::ALL {
        if !matches!(
            opt,
            Opt::Theta
                | Opt::ThetaAlice
                | Opt::Reward
                | Opt::MaxHorizon
                | Opt::Log
                | Opt::Resume
                | Opt::AnswerLog
        ) {
            assert!(default_text(opt).is_some(), "{opt:?} has no default text");
        }
    }
}

#[test]
fn messages_name_the_option_neutrally_without_a_front_end() {
    let p = room();
    let spec = MethodOptions {
        method: Some(MethodKind::Spec),
        rlsp: RlspOptions {
            steps: Some(9),
            ..Default::default()
        },
        ..Default::default()
    };
    let text = spec.resolve(&p).unwrap_err().to_string();
    assert_eq!(
        text,
        "`steps` applies to method rlsp, not with `method = spec`; drop it"
    );
    assert!(!text.contains("--"), "{text}");
}

#[test]
fn a_reward_per_state_scores_as_the_same_reward_given_as_theta() {
    let p = room();
    let reward = p.mdp().reward(&p.theta_spec).unwrap();
    let given = MethodOptions {
        reward: Some(reward),
        ..Default::default()
    };
    let method = given.resolve(&p).unwrap();
    assert!(matches!(method, Method::Reward(_)));
    let params = crate::evaluation::EvaluationParams::default();
    let by_reward = crate::evaluation::evaluate(&p, &method, &params).unwrap();
    let by_spec = crate::evaluation::evaluate(&p, &Method::Spec, &params).unwrap();
    assert_eq!(by_reward.score, by_spec.score);
    assert_eq!(by_reward.policy, by_spec.policy);
    assert!(by_reward.reward.theta.is_empty());
}

#[test]
fn a_reward_per_state_excludes_theta_and_methods_and_needs_one_entry_per_state() {
    let p = room();
    let n = p.mdp().n_states();
    let with = |o: MethodOptions| {
        MethodOptions {
            reward: Some(vec![0.0; n]),
            ..o
        }
        .resolve(&p)
    };
    let theta = Some(p.theta_spec.clone());
    assert_eq!(
        refused_option(with(MethodOptions {
            theta,
            ..Default::default()
        })),
        Opt::Reward
    );
    let method = Some(MethodKind::Spec);
    assert_eq!(
        refused_option(with(MethodOptions {
            method,
            ..Default::default()
        })),
        Opt::Method
    );
    let weight = Some(2.0);
    assert_eq!(
        refused_option(with(MethodOptions {
            weight,
            ..Default::default()
        })),
        Opt::Weight
    );
    let short = Method::Reward(vec![0.0; n - 1]);
    let e = crate::evaluation::evaluate(&p, &short, &Default::default()).unwrap_err();
    assert_eq!(refused_option(Err::<(), _>(e)), Opt::Reward);
}

#[test]
fn the_acquisition_names_cover_every_rule_in_order() {
    use crate::queries::Acquisition;
    let named: Vec<Acquisition> = Acquisition::VALUES.iter().map(|&(_, a)| a).collect();
    assert_eq!(named, Acquisition::ALL.to_vec());
    assert_eq!(Acquisition::parse("volume").unwrap(), Acquisition::Volume);
    let e = Acquisition::parse("best").unwrap_err();
    assert_eq!(e.option(), Some(Opt::Acquisition));
}

#[test]
fn a_session_takes_the_library_defaults_and_refuses_what_it_cannot_use() {
    use crate::options::{AskOptions, DEFAULT_QUERIES};
    let p = room();
    let (params, ask, n) = AskOptions::default().resolve(&p).unwrap();
    assert_eq!(n, DEFAULT_QUERIES);
    assert!(matches!(
        params.inference,
        crate::evaluation::Inference::Nuts(_)
    ));
    assert_eq!(ask, crate::queries::AskParams::default());
    for (opts, opt) in [
        (
            AskOptions {
                queries: Some(0),
                ..Default::default()
            },
            Opt::Queries,
        ),
        (
            AskOptions {
                candidates: Some(0),
                ..Default::default()
            },
            Opt::Candidates,
        ),
        (
            AskOptions {
                rlsp: RlspOptions {
                    inference: Some(InferenceKind::GradientAscent),
                    ..Default::default()
                },
                ..Default::default()
            },
            Opt::Inference,
        ),
    ] {
        let e = opts.resolve(&p).unwrap_err();
        assert_eq!(e.option(), Some(opt), "{e}");
    }
}
