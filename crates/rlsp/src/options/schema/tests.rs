//! The declarations against the checks they drive.
use super::*;

#[test]
fn every_option_is_declared_in_order() {
    for (d, opt) in DECLARATIONS.iter().zip(Opt::ALL) {
        assert_eq!(d.opt, opt);
        // A switch takes no value, so it has no value name.
        let switch = matches!(d.kind, Kind::Switch);
        assert!(
            !d.help.is_empty() && (switch || !d.value_name.is_empty()),
            "{opt:?}"
        );
        // A default is stated once: by default_text, not in the help.
        if crate::options::default_text(opt).is_some() {
            assert!(!d.help.contains("[default"), "{opt:?}");
        }
    }
}

#[test]
fn counts_are_range_checked_as_declared() {
    assert_eq!(check_count(Opt::Steps, 7).unwrap(), 7);
    for bad in [-1, crate::options::MAX_STEPS as i128 + 1, i128::MAX] {
        let err = check_count(Opt::Steps, bad).unwrap_err();
        assert_eq!(err.option(), Some(Opt::Steps));
    }
    assert!(check_count(Opt::Draws, 0).is_err());
    assert_eq!(
        check_count(Opt::Seed, u64::MAX as i128).unwrap() as u64,
        u64::MAX
    );
    assert!(check_count(Opt::Seed, u64::MAX as i128 + 1).is_err());
    assert_eq!(parse_count(Opt::Chains, " 4 ").unwrap(), 4);
    for text in [
        "",
        "x",
        "1.5",
        "-3",
        "99999999999999999999999999999999999999999",
    ] {
        assert!(parse_count(Opt::Chains, text).is_err(), "{text}");
    }
    // Not a count.
    assert!(check_count(Opt::Temperature, 1).is_err());
}

#[test]
fn numbers_are_range_checked_as_declared() {
    assert_eq!(check_number(Opt::Confidence, 0.9).unwrap(), 0.9);
    for bad in [0.5, 1.0, f64::NAN, f64::INFINITY] {
        assert!(check_number(Opt::Confidence, bad).is_err());
    }
    assert!(check_number(Opt::AuxiliaryDiscount, 0.999).is_ok());
    assert!(check_number(Opt::AuxiliaryDiscount, 0.0).is_err());
    assert!(check_number(Opt::Tolerance, 0.0).is_ok());
    assert!(check_number(Opt::Temperature, 0.0).is_err());
    assert_eq!(parse_number(Opt::Weight, "-2.5").unwrap(), -2.5);
    for text in ["", "wide", "inf", "nan"] {
        assert!(parse_number(Opt::Weight, text).is_err(), "{text}");
    }
}

#[test]
fn each_command_lists_each_option_once() {
    for c in Command::ALL {
        let opts = c.options();
        for o in &opts {
            assert_eq!(opts.iter().filter(|x| *x == o).count(), 1, "{c:?} {o:?}");
        }
        assert!(opts.contains(&Opt::MaxMemory));
    }
    // Every declared option serves some command.
    for opt in Opt::ALL {
        assert!(
            Command::ALL.iter().any(|c| c.options().contains(&opt)),
            "{opt:?}"
        );
    }
}
