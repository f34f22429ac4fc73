//! One builder per environment kind: the environment from the layout, and
//! the state each map draws, located in the compiled world by [`place`].

use super::*;
use crate::envs::Environment;

/// A world with s_{-T} (if mapped) and s_0 located in it, in map order.
pub(super) type Placed = Result<(Arc<dyn ProblemWorld>, Vec<usize>), Located>;

/// Compiles `env` and locates the state `state_of` reads from each map.
fn place<E>(
    env: crate::Result<E>,
    maps: &[(&Map, &str)],
    at: Position,
    mut state_of: impl FnMut(&Map, &str) -> Result<E::State, Located>,
) -> Placed
where
    E: Environment + std::fmt::Debug + Send + Sync + 'static,
    E::State: Send + Sync,
{
    let world = World::new(env.map_err(|e| lib_error(at, e))?).map_err(|e| lib_error(at, e))?;
    let mut states = Vec::with_capacity(maps.len());
    for (m, what) in maps {
        let st = state_of(m, what)?;
        states.push(locate(world.index_of(&st), m, what, &st)?);
    }
    Ok((Arc::new(world), states))
}

/// The room world and its located states.
pub(super) fn build_room(l: Layout, maps: &[(&Map, &str)], observed: &Map, s: &Scalars) -> Placed {
    let spec = RoomSpec {
        grid: l.grid,
        vases: l.vases.clone(),
        carpets: l.carpets,
        goals: l.goals,
        cell_features: s.cell_features,
    };
    place(Room::new(spec), maps, observed.start, |m, _| {
        Ok(RoomState {
            agent: m.agent,
            intact: bits(&l.vases, |c| m.at(c).vase == Some(true)),
        })
    })
}

/// The train world and its located states.
pub(super) fn build_train(l: Layout, maps: &[(&Map, &str)], observed: &Map, _: &Scalars) -> Placed {
    let spec = TrainSpec {
        grid: l.grid,
        vases: l.vases.clone(),
        carpets: l.carpets,
        goals: l.goals,
        track: l.track.clone(),
    };
    place(Train::new(spec), maps, observed.start, |m, what| {
        let (pos, mark) = train(m, &l.track, what)?;
        Ok(TrainState {
            agent: m.agent,
            intact: bits(&l.vases, |c| m.at(c).vase == Some(true)),
            train: pos,
            train_intact: mark.intact,
        })
    })
}

/// The one basket of an apples map.
fn basket(observed: &Map) -> Result<Cell, Located> {
    let mut basket = None;
    for c in observed.cells() {
        if observed.at(c).basket.is_some() {
            if let Some(first) = basket {
                return Err(Located::new(
                    observed.position(c),
                    format!("second basket at {c}; the first is at {first} and an apples problem has exactly one"),
                ));
            }
            basket = Some(c);
        }
    }
    basket.ok_or_else(|| {
        Located::new(
            observed.start,
            "the apples map has no basket (write B followed by its apple count, e.g. B0)",
        )
    })
}

/// The apples world (its one basket found on the s_0 map) and its located
/// states.
pub(super) fn build_apples(
    l: Layout,
    maps: &[(&Map, &str)],
    observed: &Map,
    s: &Scalars,
) -> Placed {
    let basket = basket(observed)?;
    let spec = ApplesSpec {
        grid: l.grid,
        trees: l.trees.clone(),
        basket,
        capacity: s.capacity,
        regrowth: s.regrowth,
    };
    place(Apples::new(spec), maps, observed.start, |m, _| {
        let count = m.at(basket).basket.unwrap_or(0);
        if count > s.capacity {
            return Err(Located::new(
                m.position(basket),
                format!(
                    "the basket at {basket} holds {count} apples, more than its capacity of {}",
                    s.capacity
                ),
            ));
        }
        let sq = m.at(m.agent);
        Ok(ApplesState {
            facing: sq.agent.flatten().expect("apples agents face a way"),
            agent: m.agent,
            apples: bits(&l.trees, |c| m.at(c).tree == Some(true)),
            basket: count,
            carrying: sq.carrying,
        })
    })
}

/// The batteries world and its located states.
pub(super) fn build_batteries(
    l: Layout,
    maps: &[(&Map, &str)],
    observed: &Map,
    s: &Scalars,
) -> Placed {
    let spec = BatteriesSpec {
        grid: l.grid,
        batteries: l.batteries.clone(),
        goals: l.goals,
        track: l.track.clone(),
        life: s.life,
    };
    place(Batteries::new(spec), maps, observed.start, |m, what| {
        let (pos, mark) = train(m, &l.track, what)?;
        let life = mark.life.unwrap_or(0);
        if life >= s.life {
            let c = l.track[pos];
            return Err(Located::new(
                m.position(c),
                format!(
                    "the train at {c} has remaining life {life}, out of range: with life = {} it runs 0..={}",
                    s.life,
                    s.life - 1
                ),
            ));
        }
        Ok(BatteriesState {
            agent: m.agent,
            train: pos,
            life,
            present: bits(&l.batteries, |c| m.at(c).battery == Some(true)),
            carrying: m.at(m.agent).carrying,
        })
    })
}
