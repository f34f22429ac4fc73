//! Convergence diagnostics of several chains (Vehtari, Gelman, Simpson,
//! Carpenter and Bürkner 2021, "Rank-normalization, folding, and
//! localization: an improved R-hat"): rank-normalised split R-hat, bulk and
//! tail effective sample sizes, and the posterior summary built on them.
//!
//! Every function takes one feature's draws as `chains` slices of equal
//! length, in draw order.

/// Per-feature summary of a multi-chain posterior sample.
#[derive(Clone, Debug, PartialEq)]
pub struct PosteriorSummary {
    /// Posterior mean over all chains and draws.
    pub mean: Vec<f64>,
    /// Standard deviation over all chains and draws (denominator n - 1).
    pub std: Vec<f64>,
    /// The 5%, 50% and 95% quantiles (linear interpolation between order
    /// statistics), one triple per feature.
    pub quantiles: Vec<[f64; 3]>,
    /// Bulk effective sample size: [`ess`] of the rank-normalised split
    /// chains.
    pub ess_bulk: Vec<f64>,
    /// Tail effective sample size: the smaller [`ess`] of the indicators of
    /// the 5% and 95% quantiles, on split chains.
    pub ess_tail: Vec<f64>,
    /// Rank-normalised split R-hat: the larger of the R-hats of the
    /// rank-normalised draws and of their folded version |x - median|.
    pub rhat: Vec<f64>,
}

impl PosteriorSummary {
    /// Summarises `n_features` features whose draws are laid out `[c, d, f]`
    /// (chain, draw, feature), `draws` per chain.
    ///
    /// # Panics
    /// If `values.len() != chains * draws * n_features` with `chains` the
    /// length implied (internal: the samplers build the layout).
    pub fn from_draws(values: &[f64], n_chains: usize, n_draws: usize, n_features: usize) -> Self {
        assert_eq!(values.len(), n_chains * n_draws * n_features);
        let mut out = Self {
            mean: Vec::with_capacity(n_features),
            std: Vec::with_capacity(n_features),
            quantiles: Vec::with_capacity(n_features),
            ess_bulk: Vec::with_capacity(n_features),
            ess_tail: Vec::with_capacity(n_features),
            rhat: Vec::with_capacity(n_features),
        };
        for f in 0..n_features {
            let per_chain: Vec<Vec<f64>> = (0..n_chains)
                .map(|c| {
                    (0..n_draws)
                        .map(|d| values[(c * n_draws + d) * n_features + f])
                        .collect()
                })
                .collect();
            let chains: Vec<&[f64]> = per_chain.iter().map(Vec::as_slice).collect();
            let pooled: Vec<f64> = per_chain.concat();
            let n = pooled.len() as f64;
            let mean = pooled.iter().sum::<f64>() / n;
            let ss: f64 = pooled.iter().map(|x| (x - mean) * (x - mean)).sum();
            out.mean.push(mean);
            out.std.push(if pooled.len() > 1 {
                (ss / (n - 1.0)).sqrt()
            } else {
                0.0
            });
            let mut sorted = pooled;
            sorted.sort_by(f64::total_cmp);
            out.quantiles.push([
                quantile(&sorted, 0.05),
                quantile(&sorted, 0.5),
                quantile(&sorted, 0.95),
            ]);
            out.ess_bulk.push(ess_bulk(&chains));
            out.ess_tail.push(ess_tail(&chains));
            out.rhat.push(rhat(&chains));
        }
        out
    }
}

/// The `p`-quantile of sorted values by linear interpolation between order
/// statistics (Hyndman and Fan's type 7, the default of R and numpy); NaN
/// for no values (a chain of one draw has empty halves).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Each chain cut into its first and second half (a middle draw of an odd
/// length is dropped), so that a chain drifting within itself shows as two
/// chains that disagree.
fn split(chains: &[&[f64]]) -> Vec<Vec<f64>> {
    chains
        .iter()
        .flat_map(|c| {
            let half = c.len() / 2;
            [c[..half].to_vec(), c[c.len() - half..].to_vec()]
        })
        .collect()
}

/// Normal scores of the pooled ranks: z = Phi^-1((r - 3/8) / (S + 1/4))
/// with r the average rank over ties (Blom's offset, as in Vehtari et al.).
fn rank_normalise(chains: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut pooled: Vec<(f64, usize, usize)> = chains
        .iter()
        .enumerate()
        .flat_map(|(c, x)| x.iter().enumerate().map(move |(d, &v)| (v, c, d)))
        .collect();
    pooled.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total = pooled.len() as f64;
    let mut out: Vec<Vec<f64>> = chains.iter().map(|c| vec![0.0; c.len()]).collect();
    let mut i = 0;
    while i < pooled.len() {
        let mut j = i;
        while j + 1 < pooled.len() && pooled[j + 1].0 == pooled[i].0 {
            j += 1;
        }
        // Ranks are 1-based; ties share the average of theirs.
        let rank = (i + j) as f64 / 2.0 + 1.0;
        let z = normal_quantile((rank - 0.375) / (total + 0.25));
        for &(_, c, d) in &pooled[i..=j] {
            out[c][d] = z;
        }
        i = j + 1;
    }
    out
}

/// R-hat of (already split) chains: sqrt(var+ / W), with W the mean
/// within-chain variance and var+ = (n - 1)/n W + B/n. NaN when W = 0.
fn basic_rhat(chains: &[Vec<f64>]) -> f64 {
    let n = chains[0].len() as f64;
    let m = chains.len() as f64;
    if n < 2.0 || m < 2.0 {
        return f64::NAN;
    }
    let means: Vec<f64> = chains.iter().map(|c| c.iter().sum::<f64>() / n).collect();
    let within = chains
        .iter()
        .zip(&means)
        .map(|(c, mu)| c.iter().map(|x| (x - mu) * (x - mu)).sum::<f64>() / (n - 1.0))
        .sum::<f64>()
        / m;
    let grand = means.iter().sum::<f64>() / m;
    let between_over_n = means.iter().map(|x| (x - grand) * (x - grand)).sum::<f64>() / (m - 1.0);
    ((n - 1.0) / n + between_over_n / within).sqrt()
}

/// Rank-normalised split R-hat of one feature: the larger of the
/// rank-normalised R-hat (location) and that of the folded draws
/// |x - median| (scale). Values near 1 say the chains agree; Vehtari et al.
/// recommend below 1.01. NaN if the draws never vary.
pub fn rhat(chains: &[&[f64]]) -> f64 {
    let split = split(chains);
    let mut sorted: Vec<f64> = split.concat();
    sorted.sort_by(f64::total_cmp);
    let median = quantile(&sorted, 0.5);
    let folded: Vec<Vec<f64>> = split
        .iter()
        .map(|c| c.iter().map(|x| (x - median).abs()).collect())
        .collect();
    let location = basic_rhat(&rank_normalise(&split));
    let scale = basic_rhat(&rank_normalise(&folded));
    location.max(scale)
}

/// Bulk effective sample size of one feature: [`ess`] of the
/// rank-normalised split chains.
pub fn ess_bulk(chains: &[&[f64]]) -> f64 {
    let z = rank_normalise(&split(chains));
    ess_of(&z)
}

/// Tail effective sample size of one feature: the smaller [`ess`] of the
/// split chains' indicators I(x <= q05) and I(x <= q95), the precision of
/// the 5% and 95% quantiles.
pub fn ess_tail(chains: &[&[f64]]) -> f64 {
    let split = split(chains);
    let mut sorted: Vec<f64> = split.concat();
    sorted.sort_by(f64::total_cmp);
    [0.05, 0.95]
        .iter()
        .map(|&p| {
            let q = quantile(&sorted, p);
            let indicators: Vec<Vec<f64>> = split
                .iter()
                .map(|c| c.iter().map(|&x| f64::from(u8::from(x <= q))).collect())
                .collect();
            ess_of(&indicators)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Effective sample size of `chains` (not split here) by the multi-chain
/// autocorrelation of Vehtari et al. (their eq. 10): rho_t = 1 - (W -
/// mean_m acov_m(t)) / var+, summed by Geyer's initial monotone sequence.
pub fn ess(chains: &[&[f64]]) -> f64 {
    let owned: Vec<Vec<f64>> = chains.iter().map(|c| c.to_vec()).collect();
    ess_of(&owned)
}

fn ess_of(chains: &[Vec<f64>]) -> f64 {
    let m = chains.len();
    let n = chains.first().map_or(0, Vec::len);
    let total = (m * n) as f64;
    if n < 4 {
        return total;
    }
    let centred: Vec<Vec<f64>> = chains
        .iter()
        .map(|c| {
            let mu = c.iter().sum::<f64>() / n as f64;
            c.iter().map(|x| x - mu).collect()
        })
        .collect();
    // Mean over chains of the lag-t autocovariance (denominator n).
    let mean_acov = |t: usize| -> f64 {
        centred
            .iter()
            .map(|d| {
                d[..n - t]
                    .iter()
                    .zip(&d[t..])
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
            })
            .sum::<f64>()
            / (n * m) as f64
    };
    let nf = n as f64;
    let mean_var = mean_acov(0) * nf / (nf - 1.0);
    let mut var_plus = mean_var * (nf - 1.0) / nf;
    if m > 1 {
        let means: Vec<f64> = chains.iter().map(|c| c.iter().sum::<f64>() / nf).collect();
        let grand = means.iter().sum::<f64>() / m as f64;
        var_plus += means.iter().map(|x| (x - grand) * (x - grand)).sum::<f64>() / (m - 1) as f64;
    }
    if var_plus.is_nan() || var_plus <= 0.0 {
        // The draws never vary: they hold one value's worth of information.
        return 1.0;
    }
    let rho = |t: usize| 1.0 - (mean_var - mean_acov(t)) / var_plus;
    // Geyer: pair sums P_k = rho_{2k} + rho_{2k+1} while positive, each
    // lowered to the smallest before it; tau = -1 + 2 sum_k P_k.
    let mut sum = 0.0;
    let mut previous = f64::INFINITY;
    let mut t = 0;
    while t + 1 < n {
        let pair = if t == 0 { 1.0 } else { rho(t) } + rho(t + 1);
        if pair <= 0.0 {
            break;
        }
        previous = previous.min(pair);
        sum += previous;
        t += 2;
    }
    let tau = (2.0 * sum - 1.0).max(1.0 / total.log10());
    total / tau
}

/// The standard normal quantile function Phi^-1(p) for 0 < p < 1, by
/// Acklam's rational approximation (relative error below 1.2e-9, far below
/// what rank normalisation needs).
pub(crate) fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        let r = (-2.0 * q.ln()).sqrt();
        (((((C[0] * r + C[1]) * r + C[2]) * r + C[3]) * r + C[4]) * r + C[5])
            / ((((D[0] * r + D[1]) * r + D[2]) * r + D[3]) * r + 1.0)
    };
    const LOW: f64 = 0.02425;
    if p < LOW {
        tail(p)
    } else if p > 1.0 - LOW {
        -tail(1.0 - p)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn normal_quantiles_match_tables() {
        // Standard normal table values (Abramowitz and Stegun 26.2).
        assert!(normal_quantile(0.5).abs() < 1e-12);
        assert!((normal_quantile(0.975) - 1.959963985).abs() < 1e-8);
        assert!((normal_quantile(0.01) + 2.326347874).abs() < 1e-8);
        assert!((normal_quantile(0.999) - 3.090232306).abs() < 1e-8);
    }

    fn iid(chains: usize, n: usize, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..chains)
            .map(|_| (0..n).map(|_| StandardNormal.sample(&mut rng)).collect())
            .collect()
    }

    #[test]
    fn independent_draws_have_full_ess_and_rhat_one() {
        let x = iid(4, 1000, 3);
        let chains: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
        for e in [ess_bulk(&chains), ess_tail(&chains), ess(&chains)] {
            // 4000 independent draws: ESS within Monte-Carlo noise of 4000.
            assert!(e > 3000.0 && e < 5500.0, "{e}");
        }
        let r = rhat(&chains);
        assert!(r < 1.01, "{r}");
    }

    #[test]
    fn a_shifted_chain_raises_rhat() {
        let mut x = iid(4, 1000, 4);
        for v in &mut x[0] {
            *v += 1.0;
        }
        let chains: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
        assert!(rhat(&chains) > 1.05);
    }

    #[test]
    fn an_autocorrelated_chain_has_low_ess() {
        // AR(1) with phi = 0.9: tau = (1 + phi) / (1 - phi) = 19.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut x = vec![0.0; 40_000];
        for i in 1..x.len() {
            let z: f64 = StandardNormal.sample(&mut rng);
            x[i] = 0.9 * x[i - 1] + z;
        }
        let e = ess(&[&x]);
        let expected = 40_000.0 / 19.0;
        assert!((e / expected - 1.0).abs() < 0.2, "{e} vs {expected}");
    }

    #[test]
    fn constant_draws_have_ess_one_and_nan_rhat() {
        let x = [vec![2.0; 100], vec![2.0; 100]];
        let chains: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
        assert_eq!(ess(&chains), 1.0);
        assert!(rhat(&chains).is_nan());
    }

    #[test]
    fn one_draw_per_chain_gives_nan_rhat_not_a_panic() {
        // Split chains of one draw have empty halves: nothing to compare.
        let chains: [&[f64]; 4] = [&[0.1], &[0.2], &[0.3], &[0.4]];
        assert!(rhat(&chains).is_nan());
        assert!(quantile(&[], 0.5).is_nan());
        let _ = (ess_bulk(&chains), ess_tail(&chains));
    }

    #[test]
    fn quantiles_interpolate() {
        let sorted = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&sorted, 0.5), 2.0);
        assert!((quantile(&sorted, 0.05) - 0.2).abs() < 1e-12);
    }
}
