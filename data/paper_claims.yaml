# The claim ledger: every quantitative or qualitative claim that the three reproduced papers
# make about their results (table cells, figures, stated reductions, "converges after N",
# "X succeeds where Y fails"), written by hand from the plain-text copies in
# /work/shared/papers/. Loaded by peginhole.ledger.load_claims(); notebooks record measured
# values (one per seed) against these ids with Run.record(claim_id, values).
#
# Ids: <paper>.<source>.<what>, lowercase [a-z0-9_] parts joined by dots.
#   <paper>  p1 = Zou et al. (000), p2 = Hou et al. FLDVTSP-RL (001), p3 = passive compliance (002)
#   <source> table1, fig10, sec4c, ... as the paper names the table / figure / section
#   <what>   the quantity; decimals are written without a dot (sigma 0.01 -> sigma001,
#            0.5 mm -> 0p5mm) because dots separate the id's parts.
# Notebooks: p1 -> "01" (searching phase, III-A/IV-A) or "02" (inserting phase and entire
#   process, III-B/IV-B/IV-C); p2 -> "03"; p3 -> "04".
#
# Units and conventions:
#   - success rates as fractions in [0, 1] (90% -> 0.9), unit "fraction";
#   - reductions / improvements as fractions of the baseline, (baseline - ours) / baseline
#     (18% fewer steps -> 0.18), unit "fraction";
#   - other quantities in the unit the paper states them in (mm, deg, N, Nm, s, steps,
#     episodes); the unit field names it. (The library's APIs are SI; the notebook converts.)
#   - qualitative claims: compare kind "holds", paper_value null; the notebook records 1/0
#     per seed for whether the claim holds in that seed.
#
# Tolerances (compare.kind close) are chosen for a simulation replication, not a re-run of the
# authors' hardware or MATLAB code:
#   - success rates: +-0.1 near the extremes (>= 0.9 or <= 0.1); +-0.15 for intermediate rates,
#     because a 50-test success ratio near 0.5 has a binomial standard error of ~0.07 by itself
#     (2 SE ~ 0.14) before any run-to-run variation of the learner, which the papers do not report;
#   - reductions / improvements whose size depends on the simulator (step counts, times) are
#     "at_least" half the stated value (18% -> threshold 0.09): what a replication can fairly
#     test is the direction and the rough size, not the exact percentage of a real robot; the
#     measured percentage is still shown beside the paper's in the report;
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
    note: "\"w_y always pulls it down to the goal\". Per seed: 1 if w_y < 0 (downwards) in the visited bins at theta = 0."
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
  - id: p3.table2.success_3x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio with 3x stiffness (noise-free, 100 Hz control)"
    paper_value: 0.5
    unit: fraction
    compare: {kind: close, tol: 0.15}
    note: "Intermediate rate: tol 0.15 (see header)."
  - id: p3.table2.success_4x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio with 4x stiffness (noise-free, 100 Hz control)"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p3.table2.success_8x
    notebook: "04"
    source: "Table II"
    claim: "Success ratio with 8x stiffness (noise-free, 100 Hz control)"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p3.table2.success_decreases_with_stiffness
    notebook: "04"
    source: "Table II / Section V-A"
    claim: "Success ratio does not increase as stiffness goes 1x, 2x, 3x, 4x, 8x"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      Section V-A's title claim "performance degradation with stiffer springs". Per seed: 1
      if the five success ratios are non-increasing with stiffness, allowing 0.05 of
      evaluation noise between neighbours (stated in the notebook).
  - id: p3.fig8.slower_learning_with_stiffness
    notebook: "04"
    source: "Fig. 8 / Section V-A"
    claim: "Learning is slower as the stiffness increases"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      Fig. 8 is missing from the text. Per seed: 1 if the number of trials the cost needs to
      fall to a fixed fraction of its initial value is non-decreasing over 1x, 2x, 3x, 4x, 8x
      (a stiffness that never gets there counts as 300+); the notebook states the fraction.
  - id: p3.fig8.no_convergence_100x
    notebook: "04"
    source: "Fig. 8 / Section V-A"
    claim: "With 100x stiffness (almost rigid links) the learning curve does not converge in 300 trials"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      The 100x arm appears only in the text and Fig. 8, not in Table II. Per seed: 1 if the
      cost of the last 50 trials is not clearly below the first 50 (the notebook states its
      test, the same one as p3.fig5.learning_curve_converges with the verdict inverted).
  - id: p3.sec5a.small_gap_success
    notebook: "04"
    source: "Section V-A"
    claim: "The policy trained with a 10 mm gap also works with a 0.5 mm gap between peg and hole"
    paper_value: null
    unit: fraction
    compare: {kind: at_least, threshold: 0.9}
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
    note: "Per seed: 1 if the maximum errors at sigma_n = 0.02 and 0.04 are within 20% of 2x and 4x those at 0.01."
  - id: p3.table3.success_sigma001_1x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, original stiffness"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: "Trained 300 trials with the noise, evaluated in 50 tests (the paper: 'three simulations ... with 1x, 2x, 3x and 4x')."
  - id: p3.table3.success_sigma001_2x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, 2x stiffness"
    paper_value: 0.95
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p3.table3.success_sigma001_3x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, 3x stiffness"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: "0% here although the same arm reaches 50% without noise (Table II)."
  - id: p3.table3.success_sigma001_4x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.01, 4x stiffness"
    paper_value: 0.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p3.table3.success_sigma002_1x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.02, original stiffness"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p3.table3.success_sigma002_2x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.02, 2x stiffness"
    paper_value: 0.7
    unit: fraction
    compare: {kind: close, tol: 0.15}
    note: "Intermediate rate: tol 0.15. The 3x and 4x cells at sigma_n = 0.02 and 0.04 are '-' (not run) in the paper and have no claim."
  - id: p3.table3.success_sigma004_1x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.04, original stiffness"
    paper_value: 0.82
    unit: fraction
    compare: {kind: close, tol: 0.15}
    note: "Intermediate rate: tol 0.15."
  - id: p3.table3.success_sigma004_2x
    notebook: "04"
    source: "Table III"
    claim: "Success ratio with encoder noise sigma_n = 0.04, 2x stiffness"
    paper_value: 0.14
    unit: fraction
    compare: {kind: close, tol: 0.15}
    note: "Intermediate rate: tol 0.15."
  - id: p3.table3.compliance_more_robust
    notebook: "04"
    source: "Table III / Section V-B"
    claim: "At every noise level the softer arm succeeds at least as often as the stiffer ones (1x >= 2x >= 3x >= 4x)"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      "passive compliance also provides with more robustness to noise". Per seed: 1 if the
      success ratios are non-increasing with stiffness at each sigma_n that was run,
      allowing 0.05 of evaluation noise between neighbours.
  - id: p3.table3.success_2x_drops_with_noise
    notebook: "04"
    source: "Table III / Section V-B"
    claim: "The 2x arm's success ratio falls as the noise grows from 0.01 to 0.02 to 0.04, while the original arm stays high"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      "The second robot also shows robust success ratios though it decrease rapidly as noise
      increases"; "default stiffness shows almost perfect performance regardless of the size
      of noise". Per seed: 1 if the 2x ratios are strictly decreasing over the three noise
      levels and the 1x ratio is >= 0.8 at every level.
  - id: p3.table4.success_10hz_1x
    notebook: "04"
    source: "Table IV"
    claim: "Success ratio with 0.1 s control period (10 Hz), original stiffness"
    paper_value: 1.0
    unit: fraction
    compare: {kind: close, tol: 0.1}
    note: "Noise-free; 300 trials and 50 tests as in Table II, control period 0.1 s instead of 0.01 s."
  - id: p3.table4.success_10hz_2x
    notebook: "04"
    source: "Table IV"
    claim: "Success ratio with 0.1 s control period (10 Hz), 2x stiffness"
    paper_value: 0.58
    unit: fraction
    compare: {kind: close, tol: 0.15}
    note: "Intermediate rate: tol 0.15."
  - id: p3.table4.success_10hz_3x
    notebook: "04"
    source: "Table IV"
    claim: "Success ratio with 0.1 s control period (10 Hz), 3x stiffness"
    paper_value: 0.46
    unit: fraction
    compare: {kind: close, tol: 0.15}
    note: "Intermediate rate: tol 0.15."
  - id: p3.table4.slower_sampling_degrades_stiffer
    notebook: "04"
    source: "Table IV / Section V-C"
    claim: "At 10 Hz the original arm keeps its success ratio while the 2x and 3x arms degrade relative to 100 Hz"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      Per seed: 1 if the 1x ratio at 10 Hz is >= 0.9 and the 2x and 3x ratios at 10 Hz are
      no higher than at 100 Hz (Table II) plus 0.05. The paper calls the drop "slightly
      degraded", although its numbers are 0.9 -> 0.58 for 2x and 0.5 -> 0.46 for 3x; the
      test checks only the direction.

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
      train/test split. A simulated F/T signal without sensor noise may well give a higher
      accuracy; that would be a difference of the simulator and is reported as such.
  - id: p1.table1.precision_up
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 0 (move up, +y)"
    paper_value: 0.70
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.recall_up
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 0 (move up, +y)"
    paper_value: 0.80
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.f1_up
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 0 (move up, +y)"
    paper_value: 0.74
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.precision_down
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 1 (move down, -y)"
    paper_value: 0.88
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.recall_down
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 1 (move down, -y)"
    paper_value: 0.91
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.f1_down
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 1 (move down, -y)"
    paper_value: 0.90
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.precision_left
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 2 (move left, -x)"
    paper_value: 0.77
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.recall_left
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 2 (move left, -x)"
    paper_value: 0.74
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.f1_left
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 2 (move left, -x)"
    paper_value: 0.75
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.precision_right
    notebook: "01"
    source: "Table 1"
    claim: "MLP precision for label 3 (move right, +x)"
    paper_value: 0.83
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.recall_right
    notebook: "01"
    source: "Table 1"
    claim: "MLP recall for label 3 (move right, +x)"
    paper_value: 0.71
    unit: fraction
    compare: {kind: close, tol: 0.1}
  - id: p1.table1.f1_right
    notebook: "01"
    source: "Table 1"
    claim: "MLP F1 score for label 3 (move right, +x)"
    paper_value: 0.76
    unit: fraction
    compare: {kind: close, tol: 0.1}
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
      seed: 1 if, after each 0.5 mm move has settled, |Fz - Fz_target| is within the band
      that triggers the next move, and Fz never exceeds a safety bound (the notebook states
      both; the authors' code uses a 0.5 N band around 15 N).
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
    compare: {kind: at_most, threshold: 240}
    note: >-
      "the algorithm rapidly converged after 160 episodes". Threshold 1.5 x 160 (see header).
      Convergence episode: the first episode after which a moving average of assembly steps
      stays within a band of its final value; the notebook states the window and band.
  - id: p1.fig10.steps_reduction
    notebook: "02"
    source: "Fig. 10 / Section IV-B"
    claim: "Training decreases the assembly steps by about 18%"
    paper_value: 0.18
    unit: fraction
    compare: {kind: at_least, threshold: 0.09}
    note: >-
      "The assembly steps decreased by approximately 18%". Measured as (steps early in
      training - steps after convergence) / steps early in training, each a mean over a
      window of episodes that the notebook states. at_least half the stated value (header).
  - id: p1.fig10.reward_increase
    notebook: "02"
    source: "Fig. 10 / Section IV-B"
    claim: "Training increases the accumulated episode reward by about 21%"
    paper_value: 0.21
    unit: fraction
    compare: {kind: at_least, threshold: 0.105}
    note: >-
      "the accumulative reward of the entire episode increased by 21%". The reward (8) can be
      negative (r2 <= 0 every step), so the increase is measured as (late - early) / |early|
      over the same windows as p1.fig10.steps_reduction. at_least half the stated value.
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
  - id: p1.fig11.fewer_steps_than_constant
    notebook: "02"
    source: "Fig. 11 / Section IV-B"
    claim: "The learned variable-damping policy needs fewer assembly steps than the constant impedance controller"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: "Same start pose as in training. Per seed: 1 if the learned policy's step count is below the constant controller's."
  - id: p1.fig11.smaller_force_than_constant
    notebook: "02"
    source: "Fig. 11 / Section IV-B"
    claim: "The learned policy inserts with smaller contact forces than the constant impedance controller"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: "Per seed: 1 if the peak |F| (translational contact force) of the learned policy is below the constant controller's."
  - id: p1.fig11.smaller_torque_than_constant
    notebook: "02"
    source: "Fig. 11 / Section IV-B"
    claim: "The learned policy inserts with smaller contact torques than the constant impedance controller"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: "Per seed: 1 if the peak |M| (contact moment) of the learned policy is below the constant controller's."
  - id: p1.fig12.larger_contact_at_new_pose
    notebook: "02"
    source: "Fig. 12 / Section IV-B"
    claim: "A larger initial rotation about x than in training leads to larger contact forces and torques"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: "Per seed: 1 if the learned policy's peak force and peak torque are larger from the new pose than from the training pose."
  - id: p1.fig12.constant_fails_new_pose
    notebook: "02"
    source: "Fig. 12 / Section IV-B"
    claim: "From the larger initial angle the constant impedance controller fails"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: >-
      Failure = goal depth (36 mm) not reached within the 50-step cap, or jamming / a force
      beyond the safety bound. The paper does not give the new angle; the notebook states
      the one it uses and that it is fixed before looking at the results.
  - id: p1.fig12.learned_succeeds_new_pose
    notebook: "02"
    source: "Fig. 12 / Section IV-B"
    claim: "From the larger initial angle the learned fuzzy Q-learning policy still completes the insertion"
    paper_value: null
    unit: ""
    compare: {kind: holds}
    note: "The \"X succeeds where Y fails\" claim together with p1.fig12.constant_fails_new_pose."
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
      the search data range (+-10 mm) and the training angle error and says so.
