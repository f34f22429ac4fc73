//! Unit tests of the orchard's rules and its compiled MDP.

use super::*;
use crate::envs::{run_actions, World};
use crate::inference::adjoint::Outcomes;

fn paper_apples() -> Apples {
    Apples::new(ApplesSpec {
        grid: Grid {
            width: 3,
            height: 5,
        },
        trees: vec![Cell::new(0, 0), Cell::new(2, 0), Cell::new(2, 4)],
        basket: Cell::new(1, 2),
        capacity: 10,
        regrowth: 0.1,
    })
    .unwrap()
}

fn state(facing: Direction, x: usize, y: usize, apples: u64) -> ApplesState {
    ApplesState {
        facing,
        agent: Cell::new(x, y),
        apples,
        basket: 0,
        carrying: false,
    }
}

#[test]
fn rows_stepped_once_per_post_decision_state_equal_rows_stepped_per_pair() {
    for regrowth in [0.1, 0.5, 0.0, 1.0] {
        let env = Apples::new(ApplesSpec {
            capacity: 2,
            regrowth,
            ..paper_apples().spec
        })
        .unwrap();
        let world = World::new(env.clone()).unwrap();
        let keyed = world.mdp();
        let every_pair =
            super::super::compile(&env, &world.raw_to_index, &world.index_to_raw, false).unwrap();
        assert_eq!(keyed.to_rows(), every_pair.to_rows(), "regrowth {regrowth}");
        assert_eq!(keyed.is_deterministic(), every_pair.is_deterministic());
        // The keys group the pairs exactly as bit-identical rows do, in
        // the same order, so the kernels' sums run in the same order.
        let (a, b) = (Outcomes::new(keyed), Outcomes::new(&every_pair));
        assert_eq!(a.moves(), b.moves(), "regrowth {regrowth}");
        if regrowth > 0.0 && regrowth < 1.0 {
            assert!(keyed.n_rows() * 4 < keyed.n_states() * keyed.n_actions());
        }
    }
}

#[test]
fn paper_orchard_has_7744_states_and_the_paper_cell_order() {
    let env = paper_apples();
    let cells: Vec<_> = env.free_cells().iter().map(|c| (c.x, c.y)).collect();
    assert_eq!(
        cells,
        vec![
            (0, 1),
            (0, 2),
            (0, 3),
            (0, 4),
            (1, 0),
            (1, 1),
            (1, 3),
            (1, 4),
            (2, 1),
            (2, 2),
            (2, 3)
        ]
    );
    let world = World::new(env).unwrap();
    assert_eq!(world.mdp().n_states(), 7744);
    assert_eq!(world.mdp().n_features(), 14);
    assert!(!world.mdp().is_deterministic());
}

#[test]
fn regrowth_outcomes_sum_to_one_and_a_picked_apple_does_not_regrow() {
    let env = paper_apples();
    // At (1,0) facing west towards the full tree (0,0); tree (2,0) empty.
    let s = state(Direction::West, 1, 0, 0b101);
    let mut out = Vec::new();
    env.step(&s, INTERACT, &mut out);
    // Only tree 1 was empty before the step: two outcomes.
    assert_eq!(out.len(), 2);
    assert!((out.iter().map(|o| o.1).sum::<f64>() - 1.0).abs() < 1e-15);
    for (next, p) in &out {
        assert!(next.carrying);
        assert_eq!(next.apples & 1, 0, "the tree just picked stays empty");
        let regrown = next.apples & 0b010 != 0;
        assert!((p - if regrown { 0.1 } else { 0.9 }).abs() < 1e-15);
    }
    // All three empty: eight outcomes.
    for a in 0..6 {
        out.clear();
        env.step(&state(Direction::North, 1, 1, 0), a, &mut out);
        assert_eq!(out.len(), 8);
        assert!((out.iter().map(|o| o.1).sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn moves_turn_and_trees_block() {
    let env = paper_apples();
    let s = state(Direction::South, 1, 1, 0b111);
    // North from (1,1) to (1,0); west is the tree (0,0): turn only.
    let t = run_actions(&env, &s, "NW");
    assert_eq!((t.agent, t.facing), (Cell::new(1, 0), Direction::West));
    // South from (1,1) is the basket: blocked.
    let t = run_actions(&env, &s, "S");
    assert_eq!((t.agent, t.facing), (Cell::new(1, 1), Direction::South));
    // Stay and interact never turn.
    let t = run_actions(&env, &s, "XI");
    assert_eq!(t.facing, Direction::South);
}

#[test]
fn apples_go_into_the_basket_or_are_lost() {
    let env = paper_apples();
    // Pick from (0,0) standing at (1,0) facing west, walk to (1,1), face
    // south to the basket and drop.
    let s = state(Direction::West, 1, 0, 0b111);
    let t = run_actions(&env, &s, "ISI");
    assert_eq!(t.basket, 1);
    assert!(!t.carrying);
    // Dropping anywhere else loses the apple.
    let t = run_actions(&env, &s, "IEI");
    assert_eq!((t.basket, t.carrying), (0, false));
    // A full basket does not overflow.
    let full = ApplesState {
        basket: 10,
        carrying: true,
        ..state(Direction::South, 1, 1, 0b111)
    };
    let t = run_actions(&env, &full, "I");
    assert_eq!((t.basket, t.carrying), (10, false));
    // Interacting with an empty tree does nothing.
    let t = run_actions(&env, &state(Direction::West, 1, 0, 0b110), "I");
    assert!(!t.carrying);
}

#[test]
fn features_count_apples_and_locate_the_agent() {
    let env = paper_apples();
    let s = ApplesState {
        basket: 2,
        carrying: true,
        ..state(Direction::South, 1, 1, 0b101)
    };
    let mut f = vec![0.0; 14];
    env.features(&s, &mut f);
    assert_eq!(&f[..3], &[2.0, 2.0, 1.0]);
    // (1,1) is the sixth free cell.
    assert_eq!(f[3 + 5], 1.0);
    assert_eq!(f.iter().skip(3).sum::<f64>(), 1.0);
}
