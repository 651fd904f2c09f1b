# The claim ledger: every quantitative or qualitative claim that the three reproduced papers
# make about their results (table cells, figures, stated reductions, "converges after N",
# "X succeeds where Y fails"), written by hand from the papers' plain-text copies (the files
# named under papers: below). Loaded by peginhole.ledger.load_claims(); notebooks record
# measured values against these ids with Run.record(claim_id, values) or
# Run.record_paired(claim_id, a, b); code and plots read the papers' numbers from here with
# peginhole.ledger.paper_value(claim_id).
#
# Ids: <paper>.<source>.<what>, lowercase [a-z0-9_] parts joined by dots.
#   <paper>  p1 = Zou et al. (000), p2 = Hou et al. FLDVTSP-RL (001), p3 = passive compliance (002),
#            w = Whitney's quasi-static peg-in-hole theory (not a paper of the collection: the
#            theory notebook 00 validates the 3D simulator against; its formulas are derived in
#            peginhole.sim.quasistatic, and "paper_value" is the theory's value)
#   <source> table1, fig10, sec4c, ... as the paper names the table / figure / section
#   <what>   the quantity; decimals are written without a dot (sigma 0.01 -> sigma001,
#            0.5 mm -> 0p5mm) because dots separate the id's parts.
# Notebooks: p1 -> "01" (searching phase, III-A/IV-A) or "02" (inserting phase and entire
#   process, III-B/IV-B/IV-C); p2 -> "03"; p3 -> "04"; w -> "00".
#
# Fields of a claim: id, notebook, source, claim, paper_value, unit, compare, note, and
#   role        reproduction (default) | consistency_check (follows from our own model's
#               definitions: reported apart, never counted as a reproduction) |
#               paper_inconsistent (the paper's own numbers contradict its statement; needs
#               computation: the calculation, shown in the report)
#   control     <claim id> of the reference the claim is read against: the paper's own baseline
#               or expert succeeding where the paper says it does (a positive control, in the same
#               notebook). Every claim that names one -- a negative claim ("X fails", "does not
#               converge", a 0% cell), a table cell or a trend read relative to the control's arm --
#               is *not testable* unless the control is *reproduced*.
#   testable    false (with reason) for a claim that cannot fail under the run's protocol
#
# Comparison kinds (compare.kind); the verdict rules are in peginhole.ledger and the README:
#   close       paper_value +- tol (absolute) or rel_tol (relative); the whole CI must lie in the band
#   at_least / at_most   threshold; cap_param (at_most): the run parameter that bounds the
#               measured value, so that the claim is not testable unless it exceeds the threshold
#   holds       one boolean per seed (>= 80% of seeds reproduce, <= 20% refute)
#   paired      "A beats B": arms [A, B], direction greater | less, measure difference (A - B,
#               default) | reduction ((B - A) / |B|), threshold (default 0); both arms per seed.
#               A differential claim ("X degrades the stiffer arms more than the 1x arm") is a
#               paired claim whose arms are the two arms' per-seed changes (a difference of
#               differences).
#   cap (any kind but trend)   the run parameter holding the step budget of a capped quantity
#               (steps to success, assembly time: a failed run counts at the cap). The notebook
#               records each arm's runs with their success flags; when any arm has more than 20%
#               of its runs at the cap the comparison is *not testable* ("censored: A succeeds in
#               x%, B in y%"), otherwise the arms are restricted mean times to the cap. The row
#               shows both success rates and each arm's time over successful runs.
#   trend       over <condition>, conditions [values], direction increasing | decreasing; one row
#               of values per seed over the conditions, judged by a pooled Kendall tau
#
# Units and conventions:
#   - success rates as fractions in [0, 1] (90% -> 0.9), unit "fraction";
#   - reductions / improvements as fractions of the baseline, (baseline - ours) / baseline
#     (18% fewer steps -> 0.18), unit "fraction";
#   - other quantities in the unit the paper states them in (mm, deg, N, Nm, s, steps,
#     episodes); the unit field names it (for paired claims: the arms' unit). (The library's
#     APIs are SI; the notebook converts.)
#   - qualitative claims: paper_value null; "holds" records 1/0 per seed, "paired" both arms
#     per seed, "trend" one row per seed.
#
# Tolerances (compare.kind close) are chosen for a simulation replication, not a re-run of the
# authors' hardware or MATLAB code:
#   - success rates: +-0.1 near the extremes (>= 0.9 or <= 0.1); +-0.15 for intermediate rates,
#     because a 50-test success ratio near 0.5 has a binomial standard error of ~0.07 by itself
#     (2 SE ~ 0.14) before any run-to-run variation of the learner, which the papers do not report;
#   - reductions / improvements whose size depends on the simulator (step counts, times) are
#     "at_least" half the stated value (18% -> threshold 0.09; for paired reductions the same
#     threshold): what a replication can fairly test is the direction and the rough size, not
#     the exact percentage of a real robot; the measured percentage is still shown beside the
#     paper's in the report;
#   - "converges after N episodes" is "at_most" 1.5 N: converging sooner in a cleaner
#     simulator does not contradict the claim, converging much later does;
#   - analytic or near-analytic quantities (noise-induced error bounds, model statics) get a
#     relative tolerance stated in their note.

papers:
  p1:
    file: 000_d02d2e47f5339295.txt
    title: "Learning-based Optimization Algorithms Combining Force Control Strategies for Peg-in-Hole Assembly"
    notebooks: ["01", "02"]
  p2:
    file: 001_8ef4fd43e3da71b7.txt
    title: "Fuzzy Logic-Driven Variable Time-Scale Prediction-Based Reinforcement Learning for Robotic Multiple Peg-in-Hole Assembly"
    notebooks: ["03"]
  p3:
    file: 002_6e3bb8bc0dd28835.txt
    title: "Compliant Manipulation for Peg-in-Hole: is Passive Compliance a Key to Learn Contact Motion?"
    notebooks: ["04"]
  w:
    file: null
    title: "Quasi-static assembly of compliantly supported rigid parts (D. E. Whitney, ASME J. Dyn. Sys., Meas., Control 104, 1982), after Simunovic: the theory the 3D simulator is validated against"
    notebooks: ["00"]

claims:
  # ======================================================================================
  # p3: passive compliance (paper 002) -> notebook 04
  # Setting unless stated: 2D, 3-DOF arm with series torsional springs (Table I), 40 mm peg,
  # 50 mm hole (10 mm gap), policy-gradient learning with 300 trials of 2 s, control period
  # 0.01 s, simulation at 1 kHz (RK4), evaluation by 50 tests of the learned policy; success =
  # peg bottom within 5 mm of the hole bottom.
  # ======================================================================================
  - id: p3.sec3a.gravity_deflection_max
    notebook: "04"
    source: "Section III-A"
    claim: "Table I springs give less than 10 mm tip deflection by gravity with the arm stretched horizontally"
    paper_value: 10.0
    unit: mm
    compare: {kind: at_most, threshold: 10.0}
    role: paper_inconsistent
    computation: >-
      Table I statics for the horizontally stretched arm, small angles, point masses at the
      link tips (0.5, 0.5, 0.1 kg at 0.3, 0.6, 0.65 m), g = 9.81 m/s^2: joint torques 5.05,
      1.81, 0.05 Nm over K = 50, 20, 5 Nm/rad give spring deflections 0.101, 0.091, 0.010 rad;
      tip sag = 0.101 x 0.65 + 0.091 x 0.35 + 0.010 x 0.05 m = 98 mm, not < 10 mm.
    note: >-
      A design statement ("selected for a manipulator to have less than 10mm deflection by
      gravity when it is fully stretched horizontally"), checkable by statics with Table I.
      A small-angle estimate with the point masses at the link tips (0.5, 0.5, 0.1 kg at
      0.3, 0.6, 0.65 m; K = 50, 20, 5 Nm/rad; g = 9.81 m/s^2) gives spring deflections of
      ~0.10, ~0.09, ~0.01 rad and a tip deflection near 0.1 m, about ten times the stated
      bound, so this claim is expected not to hold for Table I as printed. The notebook
      computes it from the simulator's model (one value; deterministic).
  - id: p3.sec4c.success_after_300_trials
    notebook: "04"
    source: "Section IV-C"
    claim: "After 300 trials the original-stiffness arm inserts the peg with 100% success (noise-free)"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: >-
      Text claim of IV-C and the conclusion ("300 trials allows the perfect peg-in-hole
      motion"). Same condition as Table II 'original' (p3.table2.success_1x); kept separate
      because the text does not say it was measured over 50 tests. A notebook may record the
      same per-seed values for both.
  - id: p3.fig5.learning_curve_converges
    notebook: "04"
    source: "Fig. 5"
    claim: "The learning curve (cost E(w) per trial) decreases and settles within 300 trials at the original stiffness"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      The figure itself is missing from the text; its caption and the IV-C text imply a
      converging curve. Per seed: 1 if the mean cost of the last 50 trials is below that of
      the first 50 and the curve is flat at the end (the notebook states its exact test).
  - id: p3.fig5.learning_curve_falls
    notebook: "04"
    source: "Fig. 5"
    claim: "The learning curve (cost E(w) per trial) falls within 300 trials at the original stiffness"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      The "decreases" half of p3.fig5.learning_curve_converges, read apart from "settles": per
      seed 1 if the mean cost of the last sixth of the trials is below half that of the first
      sixth (the notebook states the test).
  - id: p3.fig5.learning_curve_settles
    notebook: "04"
    source: "Fig. 5"
    claim: "The learning curve (cost E(w) per trial) settles within 300 trials at the original stiffness"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      The "settles" half of p3.fig5.learning_curve_converges, read apart from "falls": per seed
      1 if the last two sixths of the trials differ in mean cost by less than 10% of the first
      sixth's (a flat tail, wherever it lies; a curve can settle high).
  - id: p3.fig6.wx_pushes_to_goal
    notebook: "04"
    source: "Fig. 6"
    claim: "Learned w_x at theta = 0 pushes the peg towards the hole's x position"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      "w_x pushes a manipulator to the goal position". Per seed: 1 if, over the bins visited
      in training at theta = 0, sign(w_x) is opposite to sign(x - x_hole) in most bins.
  - id: p3.fig6.wy_pulls_down
    notebook: "04"
    source: "Fig. 6"
    claim: "Learned w_y at theta = 0 always pulls the peg down towards the hole"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: "\"w_y always pulls it down to the goal\". Per seed: 1 if w_y < 0 (downwards) at every node of the theta = 0 plane that took part in at least 50 control steps of training (a node touched once carries only noise)."
  - id: p3.fig6.wtheta_rotates_upright
    notebook: "04"
    source: "Fig. 6"
    claim: "Learned w_theta rotates the peg towards vertical"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      "w_theta rotates it to the vertically straight". Fig. 6 shows only theta = 0, where
      this cannot be seen; the notebook tests it on the theta != 0 bins (sign(w_theta)
      opposite to sign(theta) in most visited bins) and says so.
  - id: p3.fig7.two_approach_patterns
    notebook: "04"
    source: "Fig. 7"
    claim: "From the right of the hole the learned policy rotates the peg clockwise a little; from the left it slides the peg on the surface"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      Per seed: 1 if rollouts started right of the hole show a clockwise peg rotation before
      insertion larger than those started left of it, which stay near theta = 0 while
      sliding. Sign convention for "clockwise" is the notebook's (counter-clockwise positive
      angles, viewed with y up) and is stated there.
  - id: p3.table2.success_1x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio of the learned policy with the original stiffness (noise-free, 100 Hz control)"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: "Table II row 'original'; 50 tests after 300 training trials."
  - id: p3.table2.success_2x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio with 2x stiffness (noise-free, 100 Hz control)"
    paper_value: 0.9
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
  - id: p3.table2.success_3x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio with 3x stiffness (noise-free, 100 Hz control)"
    paper_value: 0.5
    unit: fraction
    compare: {kind: close, tol: 0.15}
    control: p3.table2.success_1x
    note: "Intermediate rate: tol 0.15 (see header)."
  - id: p3.table2.success_4x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio with 4x stiffness (noise-free, 100 Hz control)"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
  - id: p3.table2.success_8x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio with 8x stiffness (noise-free, 100 Hz control)"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
  - id: p3.table2.success_decreases_with_stiffness
    notebook: "04"
    source: "Table II / Section V-A"
    claim: "Success ratio decreases as stiffness goes 1x, 2x, 3x, 4x, 8x"
    paper_value: null
    unit: ""
    compare: {kind: trend, over: stiffness, conditions: [1, 2, 3, 4, 8], direction: decreasing}
    control: p3.table2.success_1x
    note: >-
      Section V-A's title claim "performance degradation with stiffer springs". One row per
      seed: the five Table II success ratios (50 tests each); judged by the pooled Kendall
      tau over seeds x stiffnesses with its seed-bootstrap CI (module docstring of
      peginhole.ledger).
  - id: p3.fig8.slower_learning_with_stiffness
    notebook: "04"
    source: "Fig. 8 / Section V-A"
    claim: "Learning is slower as the stiffness increases"
    paper_value: null
    unit: ""
    compare: {kind: trend, over: stiffness, conditions: [1, 2, 3, 4, 8], direction: increasing}
    control: p3.table2.success_1x
    note: >-
      Fig. 8 is missing from the text. One row per seed: the number of trials the running
      mean (10 trials) of the cost needs to fall to 60% of its first value, at 1x, 2x, 3x,
      4x, 8x (a stiffness that never gets there counts as the number of trials run); judged
      by the pooled Kendall tau over seeds x stiffnesses.
  - id: p3.fig8.no_convergence_100x
    notebook: "04"
    source: "Fig. 8 / Section V-A"
    claim: "With 100x stiffness (almost rigid links) the learning curve does not converge in 300 trials"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    control: p3.fig5.learning_curve_converges
    note: >-
      The 100x arm appears only in the text and Fig. 8, not in Table II. Per seed: 1 if the
      cost of the last 50 trials is not clearly below the first 50 (the notebook states its
      test, the same one as p3.fig5.learning_curve_converges with the verdict inverted). A
      negative claim: it counts only if the same test finds convergence at the original
      stiffness (the positive control).
  - id: p3.sec5a.small_gap_success
    notebook: "04"
    source: "Section V-A"
    claim: "The policy trained with a 10 mm gap also works with a 0.5 mm gap between peg and hole"
    paper_value: null
    unit: fraction
    compare: {kind: at_least, threshold: 0.9}
    control: p3.table2.success_1x
    note: >-
      The paper gives no number ("the same policy works for 0.5mm gap"). Read as: the
      original-stiffness policy, trained with a 40 mm peg in a 50 mm hole, evaluated in 50
      tests with a 0.5 mm gap (hole 40.5 mm), succeeds in at least 90% of them. Threshold
      0.9 chosen as "works" next to the 100% of the 10 mm gap.
  - id: p3.sec5b.noise_position_error
    notebook: "04"
    source: "Section V-B"
    claim: "Encoder noise sigma_n = 0.01 causes at most about +-17 mm error of the sensed peg position"
    paper_value: 17.0
    unit: mm
    compare: {kind: close, rel_tol: 0.25}
    role: consistency_check
    note: >-
      Noise is added to "all the encoders" and clipped at 2 sigma_n; read sigma_n in rad on
      the joint-angle and spring-displacement encoders. The worst case depends on the arm's
      pose near the hole, which the paper does not give exactly (it gives only the tile
      ranges), hence rel_tol 0.25. Measured as the maximum sensed-minus-true peg position
      error over the evaluation rollouts.
  - id: p3.sec5b.noise_angle_error
    notebook: "04"
    source: "Section V-B"
    claim: "Encoder noise sigma_n = 0.01 causes at most about +-3.5 deg error of the sensed peg angle"
    paper_value: 3.5
    unit: deg
    compare: {kind: close, rel_tol: 0.15}
    role: consistency_check
    note: >-
      With three joints each off by at most 2 sigma_n = 0.02 rad the peg angle is off by at
      most 0.06 rad = 3.44 deg, which matches the stated 3.5 deg; rel_tol 0.15 covers whether
      the spring encoders add to it.
  - id: p3.sec5b.noise_force_error
    notebook: "04"
    source: "Section V-B"
    claim: "Encoder noise sigma_n = 0.01 causes at most about +-1.5 Nm error of the sensed joint torques"
    paper_value: 1.5
    unit: Nm
    compare: {kind: close, rel_tol: 0.15}
    role: consistency_check
    note: >-
      Read as the error of the force measure |k1 phi1| + |k2 phi2| + |k3 phi3| of the cost
      function: (50 + 20 + 5) Nm/rad x 0.02 rad = 1.5 Nm exactly at the 2 sigma_n clip.
  - id: p3.sec5b.errors_proportional_to_noise
    notebook: "04"
    source: "Section V-B"
    claim: "Larger encoder noise yields proportionally larger position and force errors"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    role: consistency_check
    note: "Per seed: 1 if the maximum errors at sigma_n = 0.02 and 0.04 are within 20% of 2x and 4x those at 0.01."
  - id: p3.table3.success_sigma001_1x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, original stiffness"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
    note: "Trained 300 trials with the noise, evaluated in 50 tests (the paper: 'three simulations ... with 1x, 2x, 3x and 4x')."
  - id: p3.table3.success_sigma001_2x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, 2x stiffness"
    paper_value: 0.95
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
  - id: p3.table3.success_sigma001_3x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, 3x stiffness"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
    note: "0% here although the same arm reaches 50% without noise (Table II)."
  - id: p3.table3.success_sigma001_4x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, 4x stiffness"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
  - id: p3.table3.success_sigma002_1x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.02, original stiffness"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
  - id: p3.table3.success_sigma002_2x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.02, 2x stiffness"
    paper_value: 0.7
    unit: fraction
    compare: {kind: close, tol: 0.15}
    control: p3.table2.success_1x
    note: "Intermediate rate: tol 0.15. The 3x and 4x cells at sigma_n = 0.02 and 0.04 are '-' (not run) in the paper and have no claim."
  - id: p3.table3.success_sigma004_1x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.04, original stiffness"
    paper_value: 0.82
    unit: fraction
    compare: {kind: close, tol: 0.15}
    control: p3.table2.success_1x
    note: "Intermediate rate: tol 0.15."
  - id: p3.table3.success_sigma004_2x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.04, 2x stiffness"
    paper_value: 0.14
    unit: fraction
    compare: {kind: close, tol: 0.15}
    control: p3.table2.success_1x
    note: "Intermediate rate: tol 0.15."
  - id: p3.table3.compliance_more_robust
    notebook: "04"
    source: "Table III / Section V-B"
    claim: "At every noise level the softer arm succeeds more often than the stiffer ones"
    paper_value: null
    unit: ""
    compare: {kind: trend, over: stiffness, conditions: [1, 2, 3, 4], direction: decreasing}
    control: p3.table2.success_1x
    note: >-
      "passive compliance also provides with more robustness to noise". One row per seed and
      noise level (rows grouped by seed): the success ratios at 1x, 2x, 3x, 4x stiffness;
      the pooled Kendall tau counts only pairs inside one row, so the noise levels'
      different success levels do not count as a trend.
  - id: p3.table3.success_2x_drops_with_noise
    notebook: "04"
    source: "Table III / Section V-B"
    claim: "The 2x arm's success ratio falls as the noise grows from 0.01 to 0.02 to 0.04"
    paper_value: null
    unit: ""
    compare: {kind: trend, over: noise, conditions: [0.01, 0.02, 0.04], direction: decreasing}
    control: p3.table2.success_1x
    note: >-
      "The second robot also shows robust success ratios though it decrease rapidly as noise
      increases". One row per seed: the 2x success ratios at sigma_n = 0.01, 0.02, 0.04. The
      other half of the sentence ("default stiffness shows almost perfect performance
      regardless of the size of noise") is the three original-stiffness cells
      p3.table3.success_sigma00*_1x.
  - id: p3.table4.success_10hz_1x
    notebook: "04"
    source: "Table IV"
    claim: "Success ratio with 0.1 s control period (10 Hz), original stiffness"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    control: p3.table2.success_1x
    note: "Noise-free; 300 trials and 50 tests as in Table II, control period 0.1 s instead of 0.01 s."
  - id: p3.table4.success_10hz_2x
    notebook: "04"
    source: "Table IV"
    claim: "Success ratio with 0.1 s control period (10 Hz), 2x stiffness"
    paper_value: 0.58
    unit: fraction
    compare: {kind: close, tol: 0.15}
    control: p3.table2.success_1x
    note: "Intermediate rate: tol 0.15."
  - id: p3.table4.success_10hz_3x
    notebook: "04"
    source: "Table IV"
    claim: "Success ratio with 0.1 s control period (10 Hz), 3x stiffness"
    paper_value: 0.46
    unit: fraction
    compare: {kind: close, tol: 0.15}
    control: p3.table2.success_1x
    note: "Intermediate rate: tol 0.15."
  - id: p3.table4.slower_sampling_degrades_stiffer
    notebook: "04"
    source: "Table IV / Section V-C"
    claim: "Slower sampling (10 Hz instead of 100 Hz) degrades the 2x and 3x arms more than the original arm"
    paper_value: null
    unit: fraction
    compare: {kind: paired, arms: [2x/3x change, 1x change], direction: less}
    control: p3.table2.success_1x
    note: >-
      A difference of differences, per seed: the change of the success ratio from 100 Hz
      (Table II) to 10 Hz (Table IV) of the stiffer arms (mean of 2x and 3x) against the same
      change of the original arm (1x), which the paper keeps at 1.0. Read against the 1x arm
      so that a drop every stiffness shows is not taken for the stiffer arms' degradation.
      The paper calls the drop "slightly degraded", although its numbers are 0.9 -> 0.58 for
      2x and 0.5 -> 0.46 for 3x.

  # --- the same Table II-IV claims measured with the impulse contact model (pymunk,
  # restitution 0.5) instead of the paper's virtual spring: notebook 04 runs both side by side
  # (the rows above are the paper's contact).
  - id: p3.impulse.table2.success_1x
    notebook: '04'
    source: Table II
    claim: Success ratio of the learned policy with the original stiffness (noise-free, 100 Hz control)
      [impulse contact model]
    paper_value: 1.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table2.success_1x.
  - id: p3.impulse.table2.success_2x
    notebook: '04'
    source: Table II
    claim: Success ratio with 2x stiffness (noise-free, 100 Hz control) [impulse contact model]
    paper_value: 0.9
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table2.success_2x.
  - id: p3.impulse.table2.success_3x
    notebook: '04'
    source: Table II
    claim: Success ratio with 3x stiffness (noise-free, 100 Hz control) [impulse contact model]
    paper_value: 0.5
    unit: fraction
    compare:
      kind: close
      tol: 0.15
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table2.success_3x.
  - id: p3.impulse.table2.success_4x
    notebook: '04'
    source: Table II
    claim: Success ratio with 4x stiffness (noise-free, 100 Hz control) [impulse contact model]
    paper_value: 0.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table2.success_4x.
  - id: p3.impulse.table2.success_8x
    notebook: '04'
    source: Table II
    claim: Success ratio with 8x stiffness (noise-free, 100 Hz control) [impulse contact model]
    paper_value: 0.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table2.success_8x.
  - id: p3.impulse.table2.success_decreases_with_stiffness
    notebook: '04'
    source: Table II / Section V-A
    claim: Success ratio decreases as stiffness goes 1x, 2x, 3x, 4x, 8x [impulse contact model]
    paper_value: null
    unit: ''
    compare:
      kind: trend
      over: stiffness
      conditions:
      - 1
      - 2
      - 3
      - 4
      - 8
      direction: decreasing
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table2.success_decreases_with_stiffness.
  - id: p3.impulse.table3.success_sigma001_1x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.01, original stiffness [impulse contact model]
    paper_value: 1.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma001_1x.
  - id: p3.impulse.table3.success_sigma001_2x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.01, 2x stiffness [impulse contact model]
    paper_value: 0.95
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma001_2x.
  - id: p3.impulse.table3.success_sigma001_3x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.01, 3x stiffness [impulse contact model]
    paper_value: 0.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma001_3x.
  - id: p3.impulse.table3.success_sigma001_4x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.01, 4x stiffness [impulse contact model]
    paper_value: 0.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma001_4x.
  - id: p3.impulse.table3.success_sigma002_1x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.02, original stiffness [impulse contact model]
    paper_value: 1.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma002_1x.
  - id: p3.impulse.table3.success_sigma002_2x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.02, 2x stiffness [impulse contact model]
    paper_value: 0.7
    unit: fraction
    compare:
      kind: close
      tol: 0.15
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma002_2x.
  - id: p3.impulse.table3.success_sigma004_1x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.04, original stiffness [impulse contact model]
    paper_value: 0.82
    unit: fraction
    compare:
      kind: close
      tol: 0.15
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma004_1x.
  - id: p3.impulse.table3.success_sigma004_2x
    notebook: '04'
    source: Table III
    claim: Success ratio with encoder noise sigma_n = 0.04, 2x stiffness [impulse contact model]
    paper_value: 0.14
    unit: fraction
    compare:
      kind: close
      tol: 0.15
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_sigma004_2x.
  - id: p3.impulse.table3.compliance_more_robust
    notebook: '04'
    source: Table III / Section V-B
    claim: At every noise level the softer arm succeeds more often than the stiffer ones [impulse contact
      model]
    paper_value: null
    unit: ''
    compare:
      kind: trend
      over: stiffness
      conditions:
      - 1
      - 2
      - 3
      - 4
      direction: decreasing
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.compliance_more_robust.
  - id: p3.impulse.table3.success_2x_drops_with_noise
    notebook: '04'
    source: Table III / Section V-B
    claim: The 2x arm's success ratio falls as the noise grows from 0.01 to 0.02 to 0.04 [impulse contact
      model]
    paper_value: null
    unit: ''
    compare:
      kind: trend
      over: noise
      conditions:
      - 0.01
      - 0.02
      - 0.04
      direction: decreasing
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table3.success_2x_drops_with_noise.
  - id: p3.impulse.table4.success_10hz_1x
    notebook: '04'
    source: Table IV
    claim: Success ratio with 0.1 s control period (10 Hz), original stiffness [impulse contact model]
    paper_value: 1.0
    unit: fraction
    compare:
      kind: close
      tol: 0.1
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table4.success_10hz_1x.
  - id: p3.impulse.table4.success_10hz_2x
    notebook: '04'
    source: Table IV
    claim: Success ratio with 0.1 s control period (10 Hz), 2x stiffness [impulse contact model]
    paper_value: 0.58
    unit: fraction
    compare:
      kind: close
      tol: 0.15
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table4.success_10hz_2x.
  - id: p3.impulse.table4.success_10hz_3x
    notebook: '04'
    source: Table IV
    claim: Success ratio with 0.1 s control period (10 Hz), 3x stiffness [impulse contact model]
    paper_value: 0.46
    unit: fraction
    compare:
      kind: close
      tol: 0.15
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table4.success_10hz_3x.
  - id: p3.impulse.table4.slower_sampling_degrades_stiffer
    notebook: '04'
    source: Table IV / Section V-C
    claim: Slower sampling (10 Hz instead of 100 Hz) degrades the 2x and 3x arms more than the original arm [impulse contact model]
    paper_value: null
    unit: fraction
    compare:
      kind: paired
      arms:
      - 2x/3x change
      - 1x change
      direction: less
    control: p3.impulse.table2.success_1x
    note: Measured with the impulse contact model (pymunk, restitution 0.5) on the same arm model; the paper's
      contact is the row p3.table4.slower_sampling_degrades_stiffer.

  # ======================================================================================
  # p1: Zou et al. (paper 000), searching phase (III-A, IV-A) -> notebook 01
  # Real robot: UR arm, ATI F/T sensor, aluminium peg and hole with 1 mm clearance. Search:
  # MLP (sklearn MLPClassifier, hidden [100, 50], Adam, ReLU) on [Fx, Fy, Mx, My] -> one of
  # four 0.5 mm moves; data on a 0.2 mm grid within +-10 mm of the hole centre.
  # Label numbering: Table 1 gives labels 0-3 without names. We read 0 = up (+y), 1 = down
  # (-y), 2 = left (-x), 3 = right (+x): the order of the paper's label rules ("move up",
  # "move down", "move left", "move right") and of the move table in the authors' public
  # search code (pengzou1/urrobot-peg-in-hole, search_hole_test.py: +y, -y, -x, +x).
  # Quirk of the label rules: the strict inequalities leave the diagonal Py = -Px with Px > 0
  # unlabelled, and the 0.2 mm grid hits it; the notebook says how it labels those points.
  # ======================================================================================
  - id: p1.table1.accuracy
    notebook: "01"
    source: "Table 1 / Section III-A"
    claim: "MLP average accuracy over the four direction labels"
    paper_value: 0.79
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: >-
      "The average accuracy of the four labels was 79%". Read as accuracy on held-out data;
      the mean of Table 1's recalls (balanced accuracy) is also 0.79, the mean precision
      0.795 and the mean F1 0.79, so the reading barely matters. The paper does not give its
      train/test split. Our measurement carries the error model of notebook 01, section 1 (F/T
      noise with the robot's vibration, one tare per collection and its drift, a tilt per press,
      the error of the estimated hole centre), and each seed collects its own data; accuracy over
      the model's magnitude and the plate-top stiffness is in section 3.
    simulator: >-
      the accuracy depends on the measurement-error model's magnitude and on the plate-top
      stiffness, both the simulator's (notebook 01, section 3 shows by how much); the verdict is
      read at the model fixed from datasheets before any run (1x) on the simulator's default
      compliant top, neither chosen by this number
  - id: p1.table1.precision_up
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 0 (move up, +y)"
    paper_value: 0.70
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.recall_up
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 0 (move up, +y)"
    paper_value: 0.80
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.f1_up
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 0 (move up, +y)"
    paper_value: 0.74
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.precision_down
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 1 (move down, -y)"
    paper_value: 0.88
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.recall_down
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 1 (move down, -y)"
    paper_value: 0.91
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.f1_down
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 1 (move down, -y)"
    paper_value: 0.90
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.precision_left
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 2 (move left, -x)"
    paper_value: 0.77
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.recall_left
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 2 (move left, -x)"
    paper_value: 0.74
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.f1_left
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 2 (move left, -x)"
    paper_value: 0.75
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.precision_right
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 3 (move right, +x)"
    paper_value: 0.83
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.recall_right
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 3 (move right, +x)"
    paper_value: 0.71
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.table1.f1_right
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 3 (move right, +x)"
    paper_value: 0.76
    unit: fraction
    compare: {kind: close, tol: 0.1}
    simulator: >-
      which labels come out well or badly changes with the simulated plate top and the error
      magnitude (notebook 01, section 3: the recall of every label and the lowest one in each
      cell of the sensitivity table), and on a rigid top the arm's servo coupling sets the
      moments of a flat press (section 2), so the per-label pattern is the simulator's
  - id: p1.sec3a.contact_force_regulated
    notebook: "01"
    source: "Section III-A / Fig. 3"
    claim: "The hybrid force/position controller holds the normal contact force near its target during the search"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      "it can be proven that this control system can stabilize the contact force near the
      target value so that safety and stability during the searching phase is ensured". Per
      seed: 1 if after every search move on the flat plate (more than 2 mm from the hole
      centre) the force loop settles Fz inside its band within the settle cap, and Fz never
      reaches the env's 80 N safety threshold. A settled reading is in the band by
      construction, so the test is that the force settles at all. Moves within 2 mm are left
      out: there the peg rides down the 1 mm chamfer or falls into the hole (the aim of the
      search), which no force loop settles; the notebook reports them separately. Target
      5 N with a 0.5 N band (the authors' search code holds Fz = 5 N).
  - id: p1.fig8.search_success
    notebook: "01"
    source: "Fig. 8 / Section IV-A"
    claim: "The MLP search finds the hole from position errors in all four diagonal directions"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: >-
      "The four group experiments were all successful" (one run each for left-up, left-down,
      right-up, right-down starts; only caption (d) survives). Measured as the success rate
      over starts drawn in all four quadrants; success = the peg drops more than 3 mm below
      its start height (P_z criterion of IV-A), with 0.5 mm search increments.
  - id: p1.fig8.search_steps_small
    notebook: "01"
    source: "Fig. 8 / Section IV-A"
    claim: "The MLP search needs only a small number of search steps"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      The paper gives no number ("with a small number of searching steps"; Fig. 8 is
      missing). Read as: the mean number of 0.5 mm moves is at most twice the fewest moves
      that can reach the hole with four-direction moves, (|dx| + |dy|) / 0.5 mm; per seed 1
      if that holds. The notebook states the exact bound it uses.

  # ======================================================================================
  # p1: Zou et al. (paper 000), inserting phase and entire process (III-B, IV-B, IV-C)
  # -> notebook 02. Fuzzy Q-learning chooses impedance damping from {50, 75, 100} (units not
  # stated in the paper) with learning rate 0.3 and discount 0.5; goal depth 36 mm; at most
  # 50 steps an episode; episodes start from a fixed pose with a small angle error about x.
  # Eq. (2) of the paper swaps epsilon and 1 - epsilon; the notebook explores with the usual
  # reading (random with probability epsilon) and says so.
  # ======================================================================================
  - id: p1.fig10.convergence_episodes
    notebook: "02"
    source: "Fig. 10 / Section IV-B"
    claim: "Fuzzy Q-learning converges after about 160 training episodes"
    paper_value: 160
    unit: episodes
    compare: {kind: at_most, threshold: 240, cap_param: episodes}
    note: >-
      "the algorithm rapidly converged after 160 episodes". Threshold 1.5 x 160 (see
      header). Convergence episode: the first episode after which a moving average of
      assembly steps stays within a band of its final value (peginhole.stats.settling_episode);
      the notebook states the window and band. The measured episode cannot exceed the number
      of episodes trained, so with 240 or fewer training episodes the claim cannot fail (not
      testable, cap_param); the notebook trains 280, so it can.
  - id: p1.fig10.steps_reduction
    notebook: "02"
    source: "Fig. 10 / Section IV-B"
    claim: "Training decreases the assembly steps by about 18%"
    paper_value: 0.18
    unit: fraction
    compare: {kind: at_least, threshold: 0.09, cap: k_max}
    note: >-
      "The assembly steps decreased by approximately 18%". Measured per seed as (first
      window - greedy phase) / first window: the mean steps of the first training episodes
      (a window the notebook states) against the mean over every episode after exploration
      has ended (the greedy phase), so that the verdict does not rest on one moment of a
      curve that keeps moving. at_least half the stated value (header). The notebook prints
      beside it the ceiling: the same reduction to the best fixed damping of the action set.
  - id: p1.fig10.reward_increase
    notebook: "02"
    source: "Fig. 10 / Section IV-B"
    claim: "Training increases the accumulated episode reward by about 21%"
    paper_value: 0.21
    unit: fraction
    compare: {kind: at_least, threshold: 0.105}
    note: >-
      "the accumulative reward of the entire episode increased by 21%". The reward (8) can be
      negative (r2 <= 0 every step), so the increase is measured as (greedy phase - first
      window) / |first window| over the same episodes as p1.fig10.steps_reduction. at_least
      half the stated value.
  - id: p1.fig11.constant_impedance_succeeds
    notebook: "02"
    source: "Fig. 11 / Section IV-B"
    claim: "From the training start pose both the learned policy and the constant impedance controller complete the insertion"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      "both two methods executed the inserting phase successfully". The constant controller
      has M_d = 0.008 on six axes and B_d = [500 500 500 75 75]: only five damping values are
      printed for six axes; the notebook takes 75 for the sixth (rotation about z) and says so.
      Per seed: the final greedy policy and the constant controller each complete at least
      90 % of their runs from the training start (10 sensor-noise seeds per learning seed).
  - id: p1.fig11.fewer_steps_than_constant
    notebook: "02"
    source: "Fig. 11 / Section IV-B"
    claim: "The learned variable-damping policy needs fewer assembly steps than the constant impedance controller"
    paper_value: null
    unit: steps
    compare: {kind: paired, arms: [learned, constant], direction: less, cap: k_max}
    note: >-
      Same start pose as in training. Per seed: the assembly steps of the final greedy policy
      and of the constant controller over the same sensor-noise seeds (10 per learning seed),
      as a paired comparison of restricted means (a failed run counts with the 50-step cap).
  - id: p1.fig11.smaller_force_than_constant
    notebook: "02"
    source: "Fig. 11 / Section IV-B"
    claim: "The learned policy inserts with smaller contact forces than the constant impedance controller"
    paper_value: null
    unit: N
    compare: {kind: paired, arms: [learned, constant], direction: less}
    note: >-
      Per seed: the peak |F| (translational contact force) of the learned policy and of the
      constant controller, each a mean over the same sensor-noise seeds, as a paired comparison.
  - id: p1.fig11.smaller_torque_than_constant
    notebook: "02"
    source: "Fig. 11 / Section IV-B"
    claim: "The learned policy inserts with smaller contact torques than the constant impedance controller"
    paper_value: null
    unit: Nm
    compare: {kind: paired, arms: [learned, constant], direction: less}
    note: >-
      Per seed: the peak |M| (contact moment) of the learned policy and of the constant
      controller, each a mean over the same sensor-noise seeds, as a paired comparison.
  - id: p1.fig12.larger_contact_at_new_pose
    notebook: "02"
    source: "Fig. 12 / Section IV-B"
    claim: "A larger initial rotation about x than in training leads to larger contact forces"
    paper_value: null
    unit: N
    compare: {kind: paired, arms: [new pose, training pose], direction: greater}
    control: p1.fig12.learned_succeeds_new_pose
    note: >-
      Per seed: the learned policy's peak |F| from the new pose and from the training pose
      (each a mean over its runs), as a paired comparison. The paper reads the loads of a
      successful insertion from the new pose, so the claim is conditional on the learned
      policy succeeding there (its control); a failed run wedges and its peak measures the
      wedge. The torques of the same sentence are p1.fig12.larger_torque_at_new_pose.
  - id: p1.fig12.larger_torque_at_new_pose
    notebook: "02"
    source: "Fig. 12 / Section IV-B"
    claim: "A larger initial rotation about x than in training leads to larger contact torques"
    paper_value: null
    unit: Nm
    compare: {kind: paired, arms: [new pose, training pose], direction: greater}
    control: p1.fig12.learned_succeeds_new_pose
    note: >-
      Per seed: the learned policy's peak |M| from the new pose and from the training pose
      (each a mean over its runs), as a paired comparison; conditional on the learned policy
      succeeding from the new pose, as p1.fig12.larger_contact_at_new_pose.
  - id: p1.fig12.constant_fails_new_pose
    notebook: "02"
    source: "Fig. 12 / Section IV-B"
    claim: "From the larger initial angle the constant impedance controller fails"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    control: p1.fig11.constant_impedance_succeeds
    note: >-
      Failure = goal depth (36 mm) not reached within the 50-step cap, or jamming / a force
      beyond the safety bound. The paper does not give the new angle; the notebook states
      the one it uses and that it is fixed before looking at the results. A negative claim:
      its positive control is the same controller succeeding from the training pose. Per
      seed: every run of the constant controller from the new pose fails.
  - id: p1.fig12.learned_succeeds_new_pose
    notebook: "02"
    source: "Fig. 12 / Section IV-B"
    claim: "From the larger initial angle the learned fuzzy Q-learning policy still completes the insertion"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      The "X succeeds where Y fails" claim together with p1.fig12.constant_fails_new_pose.
      Per seed: every run of the final greedy policy from the new pose succeeds.
  - id: p1.sec4c.entire_success_rate
    notebook: "02"
    source: "Section IV-C"
    claim: "Search followed by insertion succeeds in 25 of 25 tasks from random initial positions"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: >-
      "the task was executed 25 times with random initial positions ... a 100% success
      rate". The range of the random initial positions is not stated; the notebook uses
      the search data range (+-10 mm per axis) and says so. One simulation per task: the
      approach lowers the peg onto the plate, the search (notebook 01's committed classifier)
      starts where the approach left it, the insertion (the seed's learned policy) where the
      search left it; the peg keeps the training tilt (4 deg about x) until the insertion.
      The 25 tasks are dealt out over the learning seeds; one value per seed (its success
      fraction); the notebook also gives the count over all tasks with its exact binomial
      interval, and a constant-damping insertion on the same tasks.

  # ======================================================================================
  # p2: Hou et al., FLDVTSP-RL (paper 001) -> notebook 03
  # Real ABB robot, dual peg-in-hole: peg 29.96 mm, hole 30.00 mm (0.04 mm clearance), axes
  # 200 mm apart, three chamfer sizes; safety threshold [80 N, 5 Nm]; episodes capped at 200
  # steps (Fig. 14 text). Initial position "uniform within [-0.03, 0.03] mm" (ambiguous next
  # to the 0.04 mm clearance, see the papers' README), orientation within +-0.5 deg;
  # the notebook states its reading. RL: 100 training episodes each, then 30 evaluation runs
  # of the learned policy (100 for Fig. 19). "Assembly time" is read as steps per episode at
  # a fixed control period; reductions are ratios, so the unit cancels.
  # Forces and cumulants are normalised to [-1, 1] (Section IV-B), so prediction errors are
  # in those normalised units (unit "normalized").
  # ======================================================================================
  - id: p2.fig7.random_pose_complicates_forces
    notebook: "03"
    source: "Fig. 7 / Section IV-B"
    claim: "F/T signals from random initial poses are more complicated than from a fixed initial pose"
    paper_value: null
    unit: normalized
    compare: {kind: paired, arms: [random pose, fixed pose], direction: greater}
    note: >-
      Data collection with the behaviour policy (19), 1000 steps. Per seed, both arms: the
      across-episode spread (standard deviation at equal step index, averaged over the six
      channels) of the F/T signals with random initial poses and with a fixed one, recorded
      with record_paired.
  - id: p2.fig8.hit_force_prediction_error
    notebook: "03"
    source: "Fig. 8 / Section IV-B"
    claim: "GVFs learn the six forces/moments at the moment the pegs hit the holes accurately (cumulant (20))"
    paper_value: null
    unit: normalized
    compare: {kind: at_most, threshold: 0.1}
    note: >-
      "accurate enough compared with the true value"; no number is given. Measured as the
      RMSE between the learned prediction and the true return over the last 200 steps
      (the paper plots those), averaged over the six predictions, in normalised force units
      (range [-1, 1]); threshold 0.1 = 5% of that range, our choice.
  - id: p2.sec4b.time_scale_gamma096
    notebook: "03"
    source: "Section IV-B"
    claim: "With gamma = 0.96 the prediction's time scale is 25 steps"
    paper_value: 25
    unit: steps
    compare: {kind: close, rel_tol: 0.05}
    role: consistency_check
    note: >-
      "when gamma = 0.96, the true value of learned predictions is equal to the time scale
      25", i.e. T = 1 / (1 - gamma) from gamma = 1 - 1/T of Section II-B. It follows from
      the definitions, so it is a consistency check of our GVF code (e.g. the true return of
      a constant unit cumulant with that gamma), not a reproduction.
  - id: p2.fig9.small_gamma_more_accurate
    notebook: "03"
    source: "Fig. 9 / Section IV-B"
    claim: "Predictions with a smaller discount rate are learned more accurately than those with a larger one"
    paper_value: null
    unit: normalized
    compare: {kind: trend, over: discount rate, direction: increasing}
    note: >-
      Event cumulant (21) ('pegs hit the holes') at four discount rates (the paper does not
      list them; the notebook states its four and passes them as the trend's conditions).
      One row per seed: the normalised RMSE (error divided by the true return's scale 1/(1 -
      gamma)) at each discount rate; the claim is that it increases with gamma (pooled
      Kendall tau).
  - id: p2.fig10.offpolicy_prediction_error_pi1
    notebook: "03"
    source: "Fig. 10(a) / Section IV-B"
    claim: "Off-policy TD(lambda) learns force predictions for target policy pi1 (22) from behaviour-policy data accurately"
    paper_value: null
    unit: normalized
    compare: {kind: at_most, threshold: 0.1}
    note: >-
      "accurate at most of the time steps". True values from rollouts that follow pi1 itself.
      RMSE over the last 200 steps in normalised force units, threshold 0.1 as for Fig. 8.
  - id: p2.fig10.error_grows_far_target
    notebook: "03"
    source: "Fig. 10(b) / Section IV-B"
    claim: "The prediction error is larger for target policy pi2 (23), which is further from the behaviour policy, than for pi1"
    paper_value: null
    unit: normalized
    compare: {kind: paired, arms: [pi2, pi1], direction: greater}
    note: >-
      Per seed, both arms: the RMSE for pi2 and for pi1 (same data, same learner), recorded
      with record_paired.
  - id: p2.fig11.time_reduction_dqn
    notebook: "03"
    source: "Fig. 11(b) / Section IV-C1 / Abstract"
    claim: "FLDVTSP-DQN decreases the assembly time by about 44% compared with DQN"
    paper_value: 0.44
    unit: fraction
    compare: {kind: paired, arms: [FLDVTSP-DQN, DQN], direction: greater, measure: reduction, threshold: 0.22, cap: max_steps}
    note: >-
      Per seed, both arms: the mean steps of FLDVTSP-DQN and of DQN over the 30 evaluation
      runs after 100 training episodes each (the paper's Fig. 11 axis "episode assembly
      time" could also mean the training curve; we use the 30 evaluation runs that the text
      describes just before it); a failed run counts with the 200-step cap. The ledger forms
      the per-seed reduction (DQN - FLDVTSP-DQN) / DQN; at least half the stated value
      (header).
  - id: p2.fig11.more_reward_dqn
    notebook: "03"
    source: "Fig. 11(a) / Section IV-C1"
    claim: "FLDVTSP-DQN obtains more reward per episode than DQN"
    paper_value: null
    unit: ""
    compare: {kind: paired, arms: [FLDVTSP-DQN, DQN], direction: greater}
    note: >-
      Per seed, both arms: the mean episode reward (11) over the evaluation runs of FLDVTSP-
      DQN and of DQN.
  - id: p2.fig12.deeper_insertion_dqn
    notebook: "03"
    source: "Fig. 12(a) / Fig. 13 / Section IV-C1"
    claim: "FLDVTSP-DQN reaches a deeper average insertion depth than DQN"
    paper_value: null
    unit: mm
    compare: {kind: paired, arms: [FLDVTSP-DQN, DQN], direction: greater}
    note: >-
      "FLDVTSP-DQN can achieve an average deeper insertion depth"; compared at equal step
      counts (the depth trajectories of Fig. 12(a)). Per seed, both arms: the mean depth
      over the 30 runs, averaged over the step index.
  - id: p2.fig12.narrower_action_space_dqn
    notebook: "03"
    source: "Fig. 12(b) / Section IV-C1"
    claim: "FLDVTSP-DQN explores a narrower region of the action space than DQN"
    paper_value: null
    unit: ""
    compare: {kind: paired, arms: [FLDVTSP-DQN, DQN], direction: less}
    note: >-
      The paper shows a t-SNE picture. We measure the spread of the executed Cartesian
      commands u_t over all training steps, not t-SNE: the square root of the trace of their
      covariance, each axis divided by the typical agents' step bound (0.5 mm, 0.25 deg) so
      that translations and rotations count alike; per seed, both arms.
  - id: p2.fig13.within_safety_dqn
    notebook: "03"
    source: "Fig. 13 / Section IV-C1"
    claim: "Both FLDVTSP-DQN and DQN complete the 30 evaluation assemblies within the safety threshold [80 N, 5 Nm]"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: "Per seed: 1 if no F/T sample of either method exceeds 80 N or 5 Nm in the 30 runs."
  - id: p2.fig14.success_tight_fldvtsp_dqn
    notebook: "03"
    source: "Fig. 14 / Section IV-C1"
    claim: "With the tight clearance (peg 29.98 mm, hole 30.00 mm) FLDVTSP-DQN succeeds in all 30 runs within 200 steps"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: "Policies trained at the 0.04 mm clearance, evaluated 30 times at 0.02 mm without retraining."
  - id: p2.fig14.dqn_fails_sometimes_tight
    notebook: "03"
    source: "Fig. 14 / Section IV-C1"
    claim: "With the tight clearance typical DQN sometimes does not finish within 200 steps (below 100% success)"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    control: p2.fig14.success_tight_fldvtsp_dqn
    note: >-
      The "X succeeds where Y fails" claim with p2.fig14.success_tight_fldvtsp_dqn, which is
      its positive control (the same success measurement at the same clearance). Per seed: 1
      if DQN's success rate over the 30 runs is below 1.
  - id: p2.fig14.less_time_tight_dqn
    notebook: "03"
    source: "Fig. 14(b) / Section IV-C1"
    claim: "With the tight clearance FLDVTSP-DQN completes the assembly in less time than DQN"
    paper_value: null
    unit: steps
    compare: {kind: paired, arms: [FLDVTSP-DQN, DQN], direction: less, cap: max_steps}
    note: >-
      No percentage is given for DQN at the tight clearance. Per seed, both arms: the mean
      steps (failures at the cap).
  - id: p2.fig15.time_reduction_ddpg
    notebook: "03"
    source: "Fig. 15(b) / Section IV-C2 / Abstract"
    claim: "FLDVTSP-DDPG decreases the assembly time by about 24% compared with DDPG"
    paper_value: 0.24
    unit: fraction
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: greater, measure: reduction, threshold: 0.12, cap: max_steps}
    note: >-
      Same measure as p2.fig11.time_reduction_dqn (30 evaluation runs, action threshold b =
      0.2); per seed both arms' mean steps. At least half the stated value.
  - id: p2.fig15.more_reward_ddpg
    notebook: "03"
    source: "Fig. 15(a) / Section IV-C2"
    claim: "FLDVTSP-DDPG receives more reward per episode than DDPG"
    paper_value: null
    unit: ""
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: greater}
    note: >-
      Per seed, both arms: the mean episode reward over the evaluation runs.
  - id: p2.fig16.deeper_insertion_ddpg
    notebook: "03"
    source: "Fig. 16(a) / Section IV-C2"
    claim: "FLDVTSP-DDPG completes the search phase and reaches a deeper insertion depth than DDPG"
    paper_value: null
    unit: mm
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: greater}
    note: >-
      Per seed, both arms: the mean depth as in p2.fig12.deeper_insertion_dqn. That FLDVTSP-
      DDPG finishes the search phase in every run shows in
      p2.fig18.success_tight_fldvtsp_ddpg and in the notebook.
  - id: p2.fig16.narrower_action_space_ddpg
    notebook: "03"
    source: "Fig. 16(b) / Section IV-C2"
    claim: "FLDVTSP-DDPG explores a narrower region of the action space than DDPG"
    paper_value: null
    unit: ""
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: less}
    note: >-
      Measured as for p2.fig12.narrower_action_space_dqn (spread of executed commands, not
      t-SNE); per seed, both arms.
  - id: p2.fig17.within_safety_ddpg
    notebook: "03"
    source: "Fig. 17 / Section IV-C2"
    claim: "Both FLDVTSP-DDPG and DDPG stay within the safety threshold [80 N, 5 Nm] in the 30 evaluation runs"
    paper_value: null
    unit: ""
    compare: {kind: holds}
  - id: p2.fig17.smaller_force_ddpg
    notebook: "03"
    source: "Fig. 17 / Section IV-C2"
    claim: "FLDVTSP-DDPG assembles with smaller assembly force than DDPG"
    paper_value: null
    unit: N
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: less}
    note: >-
      Per seed, both arms: the mean over runs of the peak |F|.
  - id: p2.fig18.success_tight_fldvtsp_ddpg
    notebook: "03"
    source: "Fig. 18 / Section IV-C2"
    claim: "With the tight clearance FLDVTSP-DDPG succeeds in all 30 runs within 200 steps"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p2.fig18.success_tight_ddpg
    notebook: "03"
    source: "Fig. 18 / Section IV-C2"
    claim: "With the tight clearance typical DDPG also succeeds in all 30 runs within 200 steps"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p2.fig18.time_reduction_tight_ddpg
    notebook: "03"
    source: "Fig. 18(b) / Section IV-C2"
    claim: "With the tight clearance FLDVTSP-DDPG decreases the assembly time by about 24.7% compared with DDPG"
    paper_value: 0.247
    unit: fraction
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: greater, measure: reduction, threshold: 0.12, cap: max_steps}
    control: p2.fig18.success_tight_ddpg
    note: >-
      Same measure as p2.fig15.time_reduction_ddpg at the 0.02 mm clearance. At least about
      half the stated value (0.1235 rounded to 0.12).
  - id: p2.fig18.more_reward_tight_ddpg
    notebook: "03"
    source: "Fig. 18(a) / Section IV-C2"
    claim: "With the tight clearance FLDVTSP-DDPG receives more reward than DDPG"
    paper_value: null
    unit: ""
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: greater}
    control: p2.fig18.success_tight_ddpg
    note: >-
      Per seed, both arms: the mean episode reward at the 0.02 mm clearance.
  - id: p2.fig19.fastest_vs_model_based
    notebook: "03"
    source: "Fig. 19 / Section IV-C3"
    claim: "FLDVTSP-DDPG needs less assembly time than DDPG, Dyna-DDPG, BE-DDPG and GPS with a linear-Gaussian dynamic model"
    paper_value: null
    unit: ""
    compare: {kind: holds, cap: max_steps}
    note: >-
      All trained with the same settings (100 real episodes), each evaluated 100 times from the
      same initial poses. Per seed: 1 if FLDVTSP-DDPG's mean steps (a failed run at the
      200-step cap) is strictly the lowest of the five (DDPG, Dyna-DDPG, BE-DDPG, GPS).
  - id: p2.fig19.less_time_than_ddpg
    notebook: "03"
    source: "Fig. 19 / Section IV-C3"
    claim: "FLDVTSP-DDPG needs less assembly time than DDPG"
    paper_value: null
    unit: steps
    compare: {kind: paired, arms: [FLDVTSP-DDPG, DDPG], direction: less, cap: max_steps}
    note: >-
      Per seed, both arms: the mean steps over 100 evaluation runs from the same initial
      poses, a failed run counted at the 200-step cap. DDPG: typical DDPG of part 2, evaluated 100 times (its first 30 runs are Fig. 15's).
  - id: p2.fig19.less_time_than_dyna
    notebook: "03"
    source: "Fig. 19 / Section IV-C3"
    claim: "FLDVTSP-DDPG needs less assembly time than Dyna-DDPG"
    paper_value: null
    unit: steps
    compare: {kind: paired, arms: [FLDVTSP-DDPG, Dyna-DDPG], direction: less, cap: max_steps}
    note: >-
      Per seed, both arms: the mean steps over 100 evaluation runs from the same initial
      poses, a failed run counted at the 200-step cap. Dyna-DDPG: Dyna-DDPG (imagined rollouts from the fitted linear-Gaussian model).
  - id: p2.fig19.less_time_than_be
    notebook: "03"
    source: "Fig. 19 / Section IV-C3"
    claim: "FLDVTSP-DDPG needs less assembly time than BE-DDPG"
    paper_value: null
    unit: steps
    compare: {kind: paired, arms: [FLDVTSP-DDPG, BE-DDPG], direction: less, cap: max_steps}
    note: >-
      Per seed, both arms: the mean steps over 100 evaluation runs from the same initial
      poses, a failed run counted at the 200-step cap. BE-DDPG: BE-DDPG (model transitions around every real step).
  - id: p2.fig19.less_time_than_gps
    notebook: "03"
    source: "Fig. 19 / Section IV-C3"
    claim: "FLDVTSP-DDPG needs less assembly time than GPS"
    paper_value: null
    unit: steps
    compare: {kind: paired, arms: [FLDVTSP-DDPG, GPS], direction: less, cap: max_steps}
    note: >-
      Per seed, both arms: the mean steps over 100 evaluation runs from the same initial
      poses, a failed run counted at the 200-step cap. GPS: guided policy search with a time-varying linear-Gaussian model.

  # ======================================================================================
  # w: Whitney's quasi-static theory -> notebook 00 (validation of the 3D simulator)
  # D. E. Whitney, "Quasi-static assembly of compliantly supported rigid parts", ASME J. Dyn.
  # Sys., Meas., Control 104 (1982), after Simunovic's analyses. The formulas (two-point depth,
  # wedging condition, jamming diagram) are derived in peginhole.sim.quasistatic under the
  # theory's assumptions: rigid bodies, Coulomb friction, quasi-static motion; the jamming diagram
  # also without the small-tilt steps, at the measured tilt (the claims use that form).
  # The scene is Insert-v0's single 30 mm peg with a 1 mm x 45 deg chamfer. "Seeds" here are
  # independent scripted episodes (a clearance and tilt, a repetition with its own sensor noise,
  # a grid point, ...); the notebook states which.
  # ======================================================================================
  - id: w.twopoint.depth_residual_corrected
    notebook: "00"
    source: "Whitney (1982), two-point contact geometry, with the simulator's rounded edges and contact overlaps"
    claim: "A peg held at a fixed tilt and pushed in stalls at the two-point depth of the same construction with both contact edges rounded by the simulator's 0.1 mm margin and the hole widened by the two walls' contact overlaps, at the tilt the arm actually holds"
    paper_value: 0.0
    unit: mm
    compare: {kind: close, tol: 0.02}
    note: >-
      One value per valid episode (stalled off the floor with both walls touching; clearances
      1, 0.5, 0.2, 0.04 mm x commanded two-point depths): stall depth of the tip centre minus
      z2 + rho (cos th - sin th + tan(beta/2)) + (delta- + delta+)/tan th at the measured tilt,
      rho = 0.1 mm, beta = 45 deg, delta-/delta+ the deepest overlap of the contact points on
      each side of the axis at the stall. Band: the tightest clearance the simulator is audited
      to, 0.02 mm. The sharp-edged z2 is reported beside it in notebook 00 with the offset the
      rounds and overlaps predict for it.
  - id: w.wedging.deep_cannot_wedge
    notebook: "00"
    source: "Whitney (1982), wedging condition"
    claim: "Deeper than mu D (lambda = l/(mu D) > 1) a wedge is impossible: after a squeeze the peg in two-point contact cannot be held by a pure push (no lateral force or moment about the tip)"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      Per valid episode with measured lambda > 1 (frictions 0.3, 0.4, 0.5 x commanded lambda
      1.3, 1.6; ideal sensor): the wrench loop presses the moment 3 r F_z below the stall's,
      releases to the pure push at F_z = 5 N and holds it 100 steps; 1 unless the last 10 steps
      delivered the pure push within the acceptance tolerance while the tip moved less than
      0.05 mm. Valid: stalled in two-point contact, squeeze delivered, lambda at least 0.2 from 1,
      and the push held or the tip moved (notebook 00 section 2).
  - id: w.wedging.shallow_can_wedge
    notebook: "00"
    source: "Whitney (1982), wedging condition"
    claim: "Shallower than mu D (lambda < 1) a wedge is possible: after a squeeze the peg in two-point contact is held by a pure push (no lateral force or moment about the tip), a static state inside the slide region"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    control: w.wedging.deep_cannot_wedge
    note: >-
      The theory says possible, held by a squeeze of the parts along the line joining the
      contacts; rigid parts keep one only while pressed (here: the solver's contact overlap), so
      the squeeze is loaded first. Per valid episode with measured lambda < 1 (frictions 0.3,
      0.4, 0.5 x commanded lambda 0.5, 0.75), the protocol of w.wedging.deep_cannot_wedge: 1 if
      the pure push was delivered and the tip moved less than 0.05 mm. The same pushes released
      from the stall without a squeeze are shown beside them in notebook 00.
  - id: w.jamming.inside_moves
    notebook: "00"
    source: "Whitney (1982), jamming diagram, at the measured tilt"
    claim: "Applied force/moment ratios at the tip inside the slide region cannot be held: pushed across its boundary, the peg in two-point contact moves in"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      Per counted crossing cell (mu = 0.3, lambda about 1.5, F_z = 5 N; two-point cells across
      the finite-tilt two-point line, corner cells across a one-point side, both contacts): the
      wrench loop moves the target 0.6 r F_z (or 0.9 F_z) inside; 1 if the tip moved 0.05 mm,
      0 if the target inside was delivered with the tip static. Counted: steady ratios, F_z at
      least half its setpoint, the peg in its starting contact (notebook 00 section 3).
  - id: w.jamming.outside_holds
    notebook: "00"
    source: "Whitney (1982), jamming diagram, at the measured tilt"
    claim: "Applied force/moment ratios at the tip outside the slide region jam the peg in two-point contact"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    control: w.jamming.inside_moves
    note: >-
      Per delivered hold cell that the finite-tilt statics put outside the slide region at the
      delivered ratios and the tilt and l of the decision: below the two-point line, or beyond
      a corner below the moment one contact alone balances. Delivered: the mean ratios of the
      last 10 steps within 0.1/mu in F_x/F_z and 0.15 in M/(r F_z) of the target. 1 if the tip
      moved less than 0.05 mm over the hold.
  - id: w.jamming.twopoint_line
    notebook: "00"
    source: "Whitney (1982), jamming diagram: the two-point line at the measured tilt"
    claim: "Pushed across the two-point line, the peg starts to slide at the applied M/(r F_z) of the finite-tilt two-point line"
    paper_value: 0.0
    unit: M/(r F_z)
    compare: {kind: close, tol: 0.15}
    note: >-
      Per counted two-point crossing cell that moved: the delivered M/(r F_z) over the 10 steps
      before the tip had moved 0.05 mm, minus the finite-tilt line at the delivered F_x/F_z and
      the tilt and l then (peginhole.sim.quasistatic.exact_two_point_line). Band: the acceptance
      tolerance in M/(r F_z), a tenth of the commanded lambda. Whitney's small-angle line is
      reported beside it in notebook 00.
  - id: w.jamming.onepoint_corners
    notebook: "00"
    source: "Whitney (1982), jamming diagram: the one-point sides at the measured tilt"
    claim: "Pushed across a one-point side, the peg starts to slide at the F_x/F_z of the finite-tilt corner: -1/mu at the wall, cot(tilt + atan mu) at the mouth"
    paper_value: 0.0
    unit: F_x/F_z
    compare: {kind: close, tol: 0.33}
    note: >-
      Per counted corner crossing cell that moved (wall and mouth corners, both contacts): the
      delivered F_x/F_z over the 10 steps before the tip had moved 0.05 mm minus the corner's
      (peginhole.sim.quasistatic.exact_corners at the tilt and l then). With a wrench source
      the one-point sides are crossed at their corners: beyond a corner one contact alone
      balances only one moment. Band: the acceptance tolerance in F_x/F_z, 0.1/mu. Whitney's
      small-angle corners (+-1/mu) are reported beside it in notebook 00.
  - id: w.rcc.tip_lower_peak_force
    notebook: "00"
    source: "Whitney (1982), remote centre compliance"
    claim: "With the compliance centre at the peg tip the peak contact force is lower than with it at the wrist, from the same initial error"
    paper_value: null
    unit: N
    compare: {kind: paired, arms: [tip, wrist], direction: less}
    note: >-
      Per seed (the direction of the 0.6 mm / 1 deg initial error drawn from it), both arms at
      the same lateral compliance at the tip and the same rotational damping (15 Nm s/rad; the
      wrist law translates with 1500 N s/m against the tip law's 1000): the largest contact
      force magnitude of the insertion.
  - id: w.rcc.tip_deeper
    notebook: "00"
    source: "Whitney (1982), remote centre compliance"
    claim: "With the compliance centre at the peg tip the peg goes deeper in the same number of steps than with it at the wrist"
    paper_value: null
    unit: mm
    compare: {kind: paired, arms: [tip, wrist], direction: greater}
    note: >-
      Per seed, both arms at the same lateral compliance at the tip (as
      w.rcc.tip_lower_peak_force): the insertion depth reached within rcc_steps control steps
      (the push speed, push_force_n over the axial damping, bounds it).
  - id: w.rcc.tip_inserts_more
    notebook: "00"
    source: "Whitney (1982), remote centre compliance"
    claim: "With the compliance centre at the peg tip the peg is inserted more often than with it at the wrist, from the same initial error"
    paper_value: null
    unit: fraction
    compare: {kind: paired, arms: [tip, wrist], direction: greater}
    note: >-
      Per seed, both arms at the same lateral compliance at the tip (as
      w.rcc.tip_lower_peak_force): 1 if the tip reached rcc_goal_mm within rcc_steps, else 0.

