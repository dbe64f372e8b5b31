# auvmodel vehicle spec, schema 1.
# Frame: Fossen body axes (x forward, y starboard, z down) at frame.reference_point; SI units
#   (m, s, kg, N, rad).  Positive direction of a DOF = +x/+y/+z or right-handed rotation.
# Damping: positive D-matrix entries, tau_damp = -(D_L + D_Q|nu|) nu, per DOF:
#   linear [N s/m | N m s/rad], quadratic [N s^2/m^2 | N m s^2/rad^2].
#   SNAME derivatives are their negatives: X_u = -surge.linear, X_u|u| = -surge.quadratic;
#   Y_v, Y_v|v| (sway); Z_w, Z_w|w| (heave); K_p, K_p|p| (roll); M_q, M_q|q| (pitch);
#   N_r, N_r|r| (yaw).
# Margins: interval spanned by the sources; percent = max |source - nominal| / nominal.
auvmodel_spec: 1
vehicle: null
conventions:
  frame: Fossen body axes (x forward, y starboard, z down)
  damping: tau = -(D_L + D_Q|nu|) nu; positive D entries
  units: SI (m, s, kg, N, rad)
frame:
  reference_point:
    name: origin
    position: [0.0, 0.0, 0.0]
    assumed: true
    note: 'no reference point given: the origin of the inputs'
fluid: {rho: 1023.0, g: null}
damping:
  surge:
    nominal: {linear: 5.37945, quadratic: 25.0}
    units: {linear: N s/m, quadratic: N s^2/m^2}
    margin:
      linear:
        interval: [0.0089, 10.75]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: 99.83455557724304
        nominal_ci95: null
        nominal_ci95_is: 'not computed: no interval from data for pool-experiment, cfx-published (a published
          fit or a dropped term)'
        source_ci95: {}
      quadratic:
        interval: [21.4, 28.6]
        interval_is: span of the sources' point values, each widened by half its direction difference
        percent: 14.400000000000004
        nominal_ci95: null
        nominal_ci95_is: 'not computed: no interval from data for pool-experiment, cfx-published (a published
          fit or a dropped term)'
        source_ci95: {}
      spread: measured from 2 sources
      speed_range: [0.0, 0.5]
      force_spread_percent: 94.76147758662036
      force_band_at_max_speed: {min: 7.154450000000001, nominal: 8.939725, max: 10.725}
      method_name: weighted
      method: nominal = weighted mean of the sources' symmetric fits (Yang et al. 2015); interval = span
        of the sources; percent = max |source - nominal| / nominal
      disagreement:
        statistic: Cochran's Q on predicted forces (Birge ratio, I^2)
        n_sources: 2
        flagged: true
        note: the two sources disagree (Birge ratio 19.9, p = 4.8e-88 at 0.25); with two sources which
          one is off cannot be told
        q: 395.6695559098247
        degrees_of_freedom: 1
        p_value: 4.8264807729863465e-88
        birge_ratio: 19.891444289186865
        i_squared: 0.9974726385058852
        worst_speed: 0.25
        common_speed_range: [0.0, 0.5]
        forces_at_worst_speed:
          pool-experiment: {force: 4.025, sigma: 0.10268045820608662}
          cfx-published: {force: 1.789725, sigma: 0.04565708895972382}
        outlier: null
        outlier_z: null
        birge_ratio_without_outlier: null
        floor_percent: 5.0
      rho_scaling: []
      n_sources: 2
    weights: {}
    sources:
      pool-experiment:
        kind: experiment
        reference: Yang et al. 2015, J Intell Robot Syst, Table 9 (pool experiment)
        rho: null
        model: published
        symmetric:
          linear: 10.75
          quadratic: 21.4
          half_difference: [0.0, 0.0]
          speed_range: [0.0, 0.5]
          ci95: {linear: null, quadratic: null}
        directions: {}
        inputs:
        - path: fixtures/ciscrea/published/experiment_table9.yaml
          sha256: 6c56f07d3554f4be57a5d4ea87dda2d741ba2d0f2803fda61f347d6339ab5ae9
          read_as: published-fit
        owner: fit-damping
      cfx-published:
        kind: cfd
        reference: Yang et al. 2015, J Intell Robot Syst, Table 8 (ANSYS CFX)
        rho: 1023.0
        model: published
        symmetric:
          linear: 0.0089
          quadratic: 28.6
          half_difference: [0.0, 0.0]
          speed_range: [0.0, 0.5]
          ci95: {linear: null, quadratic: null}
        directions: {}
        inputs:
        - path: fixtures/ciscrea/published/cfx_table8.yaml
          sha256: 727bb675cb43ba7c753e72535d9fb222e19fd859cf1f5c4f1e8804ef44f2647a
          read_as: published-fit
        owner: fit-damping
provenance:
  assumptions:
  - 'pool-experiment surge: fluid density of the published fit not stated'
  - spec fluid rho = 1023 kg/m^3, taken from the inputs
  commands:
  - auvmodel fit-damping (golden)
tool: {name: auvmodel, version: GOLDEN}
