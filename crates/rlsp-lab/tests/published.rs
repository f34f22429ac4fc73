//! Golden numbers: Table 1 (docs/model.md section 8) against the scores
//! measured with the authors' published code.

use rlsp_lab::experiments::claims::PUBLISHED_SCORES;

/// The authors' published scores are given to three decimals, so ours must
/// round to them: within half a unit of the third decimal.
const THREE_DECIMALS: f64 = 0.0005;

#[test]
fn table1_matches_the_published_scores() {
    let cells = rlsp::table1::table1().unwrap();
    assert_eq!(cells.len(), 24);
    for (i, problem) in rlsp::PROBLEM_NAMES.iter().enumerate() {
        for (j, method) in ["spec", "deviation", "reachability", "rlsp"]
            .iter()
            .enumerate()
        {
            let expected = PUBLISHED_SCORES[i][j];
            let cell = cells
                .iter()
                .find(|c| c.problem == *problem && c.method == *method)
                .unwrap();
            assert!(
                (cell.score - expected).abs() <= THREE_DECIMALS,
                "{problem} {method}: {} vs the published {expected}",
                cell.score
            );
        }
    }
}

#[test]
fn the_table1_command_and_the_table1_experiment_agree_bit_for_bit() {
    use rlsp::evaluation::Method;
    use rlsp_lab::experiments::{run_cell, table1_cells, Scale};
    let methods = Method::all();
    let scores = rlsp::table1::table1_of(&methods).unwrap();
    let cells = table1_cells(&methods, Scale::Published);
    assert_eq!(scores.len(), cells.len());
    for (score, cell) in scores.iter().zip(&cells) {
        let problem = rlsp::Problem::by_name(cell.problem).unwrap();
        let record = &run_cell(cell, &problem).unwrap()[0];
        assert_eq!(
            (score.problem, score.method),
            (record.problem, record.method)
        );
        assert_eq!(
            score.score.to_bits(),
            record.score.to_bits(),
            "{} {}",
            score.problem,
            score.method
        );
    }
}
