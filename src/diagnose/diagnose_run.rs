//! `rsa diagnose RUN_DIR`: rebuild the run from its `config.toml`, load its checkpoints one by one
//! and measure `I` and `psi` against the task's ground truth on an env instance of their own.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rsa_core::scene::TopDownLayout;
use rsa_core::trainer::Trainer;
use rsa_core::{EnvSpec, ProbeBuffer, stream};
use rsa_plugins::{Experiment, Registry};

use super::{
    CheckpointDiagnosis, CheckpointPairs, DiagnoseReport, DiagnoseSettings, LabelledRows, PsiReport,
    PsiSource, SETTLE_STEPS, TruthPairs, buffer_rows, chosen_informative_sets, draw_reliability,
    estimator_pairs_csv, grid_rows, informative_sets, pair_outcomes_csv, psi_of, psi_rows_csv, read_aborts,
    resolve_lambda3, rollout_outcomes, score_aborts, score_psi, score_reachability, step_reach,
};
use crate::render::RenderError;
use crate::render_task::task_layout;
use crate::viz::{StateGrid, Thresholds, VizError, VizPoints, evenly_spaced, load_run_config, probe_maps};

/// `Ok` if the layout's `(x, y)` is the task's whole goal and lies in its states (what the panels
/// need), else why not.
fn planar(layout: &TopDownLayout, spec: &EnvSpec, rest: &[f32]) -> Result<(), String> {
    if spec.goal_dim != 2 || layout.xy_of(rest).is_none() {
        return Err(format!(
            "task \"{}\" has goal_dim {} and state_dim {}: its goal is not the layout's (x, y) at state indices {:?}",
            spec.name, spec.goal_dim, spec.state_dim, layout.xy
        ));
    }
    Ok(())
}

/// Options of [`diagnose_run`].
#[derive(Debug, Clone, PartialEq)]
pub struct DiagnoseOptions {
    /// Output directory (default: `RUN_DIR/diagnose`).
    pub out: Option<PathBuf>,
    /// At most this many checkpoints, evenly spaced, first and last included (default: 0 = all).
    pub max_checkpoints: usize,
    /// `(s, g)` pairs from the task's start and goal distributions (default: 300).
    pub pairs: usize,
    /// Most rows read from each replay buffer (default: 10000).
    pub buffer_rows: usize,
    /// Most rows per buffer when the task cannot label a state by itself, so that each label costs
    /// a `set_state` and up to [`SETTLE_STEPS`] control steps (default: 500; the hand drops the
    /// cube on ~1-3 % of its buffer rows, so a drop AUC wants several thousand).
    pub settled_rows: usize,
    /// Random actions per psi grid state besides action 0 (default: 3).
    pub random_actions: usize,
    /// Seed of the pairs, the buffer draws and the random actions (default: 0).
    pub seed: u64,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        Self {
            out: None,
            max_checkpoints: 0,
            pairs: 300,
            buffer_rows: 10_000,
            settled_rows: 500,
            random_actions: 3,
            seed: 0,
        }
    }
}

/// What [`diagnose_run`] produced.
#[derive(Debug, Clone)]
pub struct DiagnoseOutput {
    /// The report (also written as JSON).
    pub report: DiagnoseReport,
    /// `diagnose.json`.
    pub json: PathBuf,
    /// `reliability.png`.
    pub png: PathBuf,
    /// `reachability_pairs.csv`.
    pub pairs_csv: PathBuf,
    /// `estimator_pairs.csv`, when the agent exposes the pairs its `I` is fitted to.
    pub estimator_csv: Option<PathBuf>,
    /// `psi_rows.csv`: the last checkpoint's labelled psi rows.
    pub psi_csv: PathBuf,
}

/// The grids of a 2-D maze task.
struct Panels {
    /// The fine grid of the psi rows and the informative sets (cell / 10).
    fine: StateGrid,
    /// `fine` with the centres by a wall moved out to touch it (the psi rows' states).
    psi_grid: StateGrid,
    /// The fixed goals and start of Fig. 5/6.
    points: VizPoints,
    /// Side of the coarse grid of the Fig. 5/6 truth pairs (cell / 2).
    coarse_res: f32,
    /// Side of `fine`.
    fine_res: f32,
}

/// The run's forward horizon `t_forward` (default: 100, RSA's).
fn forward_horizon(params: &toml::Table) -> Result<usize, VizError> {
    match params.get("t_forward") {
        None => Ok(100),
        Some(v) => v.as_integer().and_then(|i| usize::try_from(i).ok()).filter(|h| *h > 0).ok_or_else(|| {
            VizError::Unsupported(format!(
                "config.toml [algorithm] t_forward = {v}: expected a positive integer"
            ))
        }),
    }
}

/// Diagnoses (up to `opts.max_checkpoints`) checkpoints of the run in `run_dir`; writes
/// `<out>/diagnose.json` and `<out>/reliability.png`.
pub fn diagnose_run(
    run_dir: &Path,
    registry: &Registry,
    opts: &DiagnoseOptions,
) -> Result<DiagnoseOutput, VizError> {
    let cfg = load_run_config(run_dir, registry)?;
    let thresholds = Thresholds::from_params(&cfg.algorithm.params)?;
    let horizon = forward_horizon(&cfg.algorithm.params)?;
    let all = Trainer::checkpoints(run_dir)?;
    if all.is_empty() {
        return Err(VizError::Unsupported(format!(
            "{}: no checkpoints; train with --set train.checkpoint_every=N",
            run_dir.join("checkpoints").display()
        )));
    }
    let build = |e| rsa_plugins::PluginError::build(&cfg.task.kind, e);
    // The diagnostics' own env instance: rollouts and labels never touch the training env.
    let factory = registry.build_task(&cfg.task)?;
    let mut env = factory.make(cfg.seed ^ 0xd1a6).map_err(build)?;
    let spec = env.spec().clone();
    let rest = env.nominal_start();
    let mut notes = vec![];
    let geometry = match task_layout(factory.as_ref(), "diagnose it from above") {
        Ok(g) => planar(&g, &spec, &rest).map(|()| g),
        Err(RenderError::NoLayout { .. }) => {
            Err(format!("task \"{}\" does not describe a layout (EnvFactory::layout)", cfg.task.kind))
        }
        Err(e) => return Err(e.into()),
    };

    let mut pairs = TruthPairs::task(env.as_ref(), opts.pairs, opts.seed);
    let task_pairs = pairs.len();
    let mut panels = None;
    match &geometry {
        Ok(g) => {
            let cs = g.cell_size;
            let (coarse_res, fine_res) = (0.5 * cs, 0.1 * cs);
            let start = g.xy_of(&rest).unwrap_or_default();
            let points = VizPoints::for_task(cs, start);
            pairs.add_panels(&StateGrid::new(g, coarse_res), &points, &rest);
            let fine = StateGrid::new(g, fine_res);
            let mut psi_grid = fine.clone();
            psi_grid.centres.iter_mut().for_each(|c| *c = g.clear_of_walls(*c));
            panels = Some(Panels { fine, psi_grid, points, coarse_res, fine_res });
        }
        Err(why) => notes.push(format!(
            "{why}: the Fig. 5/6 panels, the psi grid, the informative sets and the aborts' distance to a \
             trap are left out (only task pairs and buffer rows are diagnosed)"
        )),
    }
    let geometry = geometry.ok();
    let panel_pairs = pairs.len() - task_pairs;
    let dropped_pairs = pairs.retain_valid(env.as_mut());
    if !spec.has_irreversible_states {
        notes.push(format!(
            "task \"{}\" has no irreversible states: AUC(-psi) and recall are undefined; the false-positive \
             rate is how often psi <= lambda3 fires on its (reversible) states",
            cfg.task.kind
        ));
    }
    let self_labelled = env.is_irreversible_state(&rest).is_some();
    let buffer_cap = if self_labelled { opts.buffer_rows } else { opts.buffer_rows.min(opts.settled_rows) };
    if !self_labelled {
        notes.push(format!(
            "task \"{}\" cannot label a state by itself (Env::is_irreversible_state): each state is set, settled \
             (zero-action steps until irreversible, at most {SETTLE_STEPS}) and judged by Env::is_irreversible; \
             at most {buffer_cap} rows per buffer",
            cfg.task.kind
        ));
    }
    let mut action_rng = stream(opts.seed, "diagnose/grid_actions");
    let grid = panels.as_ref().map(|p| {
        grid_rows(env.as_mut(), &p.psi_grid, &rest, p.fine_res, opts.random_actions, &mut action_rng)
    });
    let aborts = read_aborts(run_dir)?;
    let unlocated = aborts.iter().filter(|a| a.state.is_empty()).count();
    if unlocated > 0 {
        notes.push(format!(
            "{unlocated} of {} aborts in events.jsonl carry no state (logged before aborts recorded it): \
             they count in `aborts` but not in the trap columns",
            aborts.len()
        ));
    }

    let mut exp = Experiment::build(&cfg, registry, None, false)?;
    let algorithm = exp.trainer.agent_mut().name().to_string();
    if exp.trainer.agent_mut().probe().is_none() {
        return Err(VizError::Unsupported(format!(
            "agent \"{algorithm}\" exposes no I / psi models to diagnose (Agent::probe)"
        )));
    }
    let mut checkpoints = vec![];
    let mut after_step = 0;
    let mut empty_buffers = vec![];
    let mut pair_rows = vec![];
    // What only the last checkpoint writes: the estimator's pairs (with the critic's values) and
    // the labelled psi rows.
    let mut fitted_to = None;
    let mut psi_text = String::new();
    let chosen = evenly_spaced(all.len(), opts.max_checkpoints);
    let last = chosen.last().copied();
    for i in chosen {
        let t0 = Instant::now();
        let is_last = Some(i) == last;
        let env_step = exp.trainer.load_checkpoint(&all[i])?;
        let agent = exp.trainer.agent_mut();
        let truth = rollout_outcomes(agent, env.as_mut(), &pairs, horizon)?;
        let probe = agent.probe().ok_or_else(|| {
            VizError::Unsupported(format!("agent \"{algorithm}\" lost its probe at step {env_step}"))
        })?;
        let mut pred = vec![0.0; pairs.len()];
        probe.reachability(&pairs.states, &pairs.goals, &mut pred);
        let reachability = score_reachability(&pred, &truth, &pairs, horizon);
        let mut value = vec![0.0; pairs.len()];
        let value = probe.forward_value(&pairs.states, &pairs.goals, &mut value).then_some(value);
        pair_rows.push(CheckpointPairs { env_step, predicted: pred, reached: truth, value });
        if is_last {
            fitted_to = probe.estimator_pairs().map(|p| {
                let mut v = vec![0.0; p.n];
                let v = probe.forward_value(&p.states, &p.goals, &mut v).then_some(v);
                (env_step, p, v)
            });
        }

        let mut rng = stream(opts.seed, "diagnose/buffers");
        let drawn: Vec<(ProbeBuffer, rsa_core::BufferRows)> = [ProbeBuffer::Reset, ProbeBuffer::Forward]
            .into_iter()
            .filter_map(|b| probe.sample_buffer(b, buffer_cap, &mut rng).map(|r| (b, r)))
            .collect();
        for b in [ProbeBuffer::Reset, ProbeBuffer::Forward] {
            if !drawn.iter().any(|(d, _)| *d == b) {
                empty_buffers.push(format!("{b:?} at step {env_step}").to_lowercase());
            }
        }
        let mut labelled: Vec<LabelledRows> =
            drawn.iter().map(|(b, r)| buffer_rows(env.as_mut(), r, *b)).collect();
        labelled.extend(grid.iter().cloned());
        let psis: Vec<Vec<f32>> = labelled.iter().map(|r| psi_of(probe, r)).collect();
        let of = |s: PsiSource| labelled.iter().position(|r| r.source == s).map(|k| &psis[k][..]);
        let lambda3 = resolve_lambda3(
            probe.abort_threshold(),
            thresholds.lambda3,
            of(PsiSource::ResetBuffer),
            of(PsiSource::Grid),
        );
        let sources =
            labelled.iter().zip(&psis).map(|(r, p)| score_psi(r, p, lambda3.map(|l| l.0))).collect();
        let psi = PsiReport { lambda3: lambda3.map(|l| l.0), lambda3_source: lambda3.map(|l| l.1), sources };
        if is_last {
            psi_text = psi_rows_csv(env_step, &labelled, &psis, spec.state_dim, spec.action_dim);
        }

        let informative = match &panels {
            Some(p) => {
                let maps = probe_maps(probe, &p.fine, &thresholds, &p.points, &rest, env_step)?;
                let mut sets = informative_sets(&maps, &p.fine);
                let reset_states =
                    drawn.iter().find(|(b, _)| *b == ProbeBuffer::Reset).map(|(_, r)| &r.states[..]);
                let candidates = probe.goal_candidates().map(<[f32]>::to_vec);
                sets.extend(chosen_informative_sets(
                    probe,
                    &p.fine,
                    &p.points,
                    &rest,
                    maps.band,
                    reset_states,
                    candidates.as_deref(),
                ));
                Some(sets)
            }
            None => None,
        };
        let rows: Vec<&rsa_core::BufferRows> = drawn.iter().map(|(_, r)| r).collect();
        let reach = geometry.as_ref().and_then(|g| step_reach(g, env.as_ref(), &rows));
        let aborts = score_aborts(&aborts, after_step, env_step, env.as_mut(), geometry.as_ref(), reach);
        after_step = env_step;
        checkpoints.push(CheckpointDiagnosis {
            env_step,
            reachability,
            psi,
            aborts,
            informative,
            seconds: t0.elapsed().as_secs_f64(),
        });
    }
    if !empty_buffers.is_empty() {
        notes.push(format!(
            "no buffer rows (the agent has no such buffer, or it was empty): {}",
            empty_buffers.join(", ")
        ));
    }

    let out = opts.out.clone().unwrap_or_else(|| run_dir.join("diagnose"));
    std::fs::create_dir_all(&out).map_err(|e| VizError::io(&out, e))?;
    let (json, png) = (out.join("diagnose.json"), out.join("reliability.png"));
    let csv = out.join("reachability_pairs.csv");
    std::fs::write(&csv, pair_outcomes_csv(&pairs, &pair_rows)).map_err(|e| VizError::io(&csv, e))?;
    let psi_csv = out.join("psi_rows.csv");
    std::fs::write(&psi_csv, psi_text).map_err(|e| VizError::io(&psi_csv, e))?;
    let estimator_csv = match fitted_to {
        Some((step, p, v)) => {
            let path = out.join("estimator_pairs.csv");
            let text = estimator_pairs_csv(step, &p, v.as_deref(), spec.state_dim, spec.goal_dim);
            std::fs::write(&path, text).map_err(|e| VizError::io(&path, e))?;
            Some(path)
        }
        None => None,
    };
    let title = format!("I(s, g) reliability: {} on {}", algorithm, cfg.task.kind);
    draw_reliability(&checkpoints, &title, &png)?;
    let report = DiagnoseReport {
        run_dir: run_dir.display().to_string(),
        task: cfg.task.kind.clone(),
        algorithm,
        settings: DiagnoseSettings {
            task_pairs,
            panel_pairs,
            dropped_pairs,
            horizon,
            truth_grid_resolution: panels.as_ref().map(|p| p.coarse_res),
            grid_resolution: panels.as_ref().map(|p| p.fine_res),
            buffer_rows: buffer_cap,
            random_actions: opts.random_actions,
            settle_steps: SETTLE_STEPS,
            seed: opts.seed,
        },
        notes,
        checkpoints,
        files: [Some(&json), Some(&png), Some(&csv), Some(&psi_csv), estimator_csv.as_ref()]
            .into_iter()
            .flatten()
            .map(|p| p.display().to_string())
            .collect(),
    };
    let text = serde_json::to_string_pretty(&report)
        .map_err(|e| VizError::Unsupported(format!("serialising {}: {e}", json.display())))?;
    std::fs::write(&json, text).map_err(|e| VizError::io(&json, e))?;
    Ok(DiagnoseOutput { report, json, png, pairs_csv: csv, estimator_csv, psi_csv })
}
